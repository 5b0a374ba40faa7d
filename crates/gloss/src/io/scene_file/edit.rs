//! Keys of a scene file set from outside it (the command line's `gloss
//! compare --vary objects.0.material.shininess=8,64`, a batch job's `vary`
//! table, docs/batch.md): the file's text is read into a
//! value tree (TOML or JSON alike), each value put at its key path — tables
//! made on the way where the file has none — and the tree handed to the
//! library's scene loader as JSON text. So a value is checked by the same
//! schema, with the same messages, as if the file said it
//! (docs/scene-format.md); only the line and column of the changed text
//! mean nothing to the user, and a failure is told as the `--vary` that
//! caused it instead.
//!
//! A key path is a scene key's path in the file: table keys and list
//! indices (from 0) separated by dots — `render.samples`,
//! `objects.1.texture.filter` — or with brackets as the loader's messages
//! write them (`objects[1].texture.filter`); a list entry may also be
//! named by its `name` key (`objects.globe.material.kd`). A value is a
//! TOML value (`8`, `0.5`, `[1, 0, 0]`, `{ shape = "cube" }`, `"text"`),
//! or a bare word taken as a string (`sphere`).

use std::path::Path;

use super::{self as scene_file, Format};
use crate::error::{Error, Result};
use serde_json::{Map, Value};

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    /// A table's key, or the list entry whose `name` is this.
    Key(String),
    /// A list's entry, from 0.
    Index(usize),
}

/// A scene key and the value to put there.
#[derive(Clone, Debug, PartialEq)]
pub struct Edit {
    /// The key path as the user wrote it.
    key: String,
    steps: Vec<Step>,
    /// The value as the user wrote it, and as a tree.
    text: String,
    value: Value,
    /// Where the edit was asked for, as errors name it: `--vary` (the
    /// default) or a batch job's `vary`.
    origin: &'static str,
}

impl Edit {
    /// `key` (a key path) set to `value` (a TOML value or a bare word).
    /// A malformed path is an error naming it.
    pub fn new(key: &str, value: &str) -> std::result::Result<Edit, String> {
        Ok(Edit {
            key: key.to_string(),
            steps: parse_path(key)?,
            text: value.to_string(),
            value: parse_value(value),
            origin: "--vary",
        })
    }

    /// The same edit, its errors naming `origin` (e.g. `"vary"` for a batch
    /// job's table) instead of `--vary`.
    pub fn from_origin(self, origin: &'static str) -> Edit {
        Edit { origin, ..self }
    }

    /// The key path as given.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The value as given.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// `KEY=VALUE`, as given.
    pub fn shown(&self) -> String {
        format!("{}={}", self.key, self.text)
    }
}

/// `objects.0.material.kd` or `objects[0].material.kd` → its steps.
fn parse_path(key: &str) -> std::result::Result<Vec<Step>, String> {
    let bad =
        |why: &str| format!("'{key}' is not a scene key path ({why}), e.g. objects.0.material.kd");
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if name.is_empty() && rest.is_empty() {
            return Err(bad("an empty key"));
        }
        if !name.is_empty() {
            steps.push(match name.parse::<usize>() {
                Ok(i) => Step::Index(i),
                Err(_) => Step::Key(name.to_string()),
            });
        }
        while !rest.is_empty() {
            let (index, after) = rest.split_once(']').ok_or_else(|| bad("a [ without ]"))?;
            let i = index
                .trim()
                .parse::<usize>()
                .map_err(|_| bad("an index in [ ] is a whole number"))?;
            steps.push(Step::Index(i));
            rest = match after.strip_prefix('[') {
                Some(r) => r,
                None if after.is_empty() => "",
                None => return Err(bad("text after ]")),
            };
        }
    }
    match steps.first() {
        Some(Step::Key(_)) => Ok(steps),
        _ => Err(bad("it starts with a table key")),
    }
}

/// A TOML value, else the text itself as a string.
fn parse_value(text: &str) -> Value {
    toml::from_str::<Map<String, Value>>(&format!("v = {text}"))
        .ok()
        .and_then(|mut m| m.remove("v"))
        .unwrap_or_else(|| Value::String(text.to_string()))
}

/// A scene that has no keys (the built-in one, a model alone) cannot take
/// `edit`: an error that says so and what can be varied instead.
pub fn check_has_keys(path: Option<&Path>, edit: &Edit) -> Result<()> {
    let what = match path {
        None => "the built-in scene is made in code: it has no scene file".to_string(),
        Some(p) if crate::io::model_file::is_model_file(p) => {
            format!("{} is a model, not a scene file", p.display())
        }
        Some(_) => return Ok(()),
    };
    Err(Error::Invalid {
        what: edit.origin,
        message: format!(
            "{}: {what}, so a scene key cannot be set in it; give a scene file \
             (docs/scene-format.md), or vary an option of `gloss render` such as shading",
            edit.key
        ),
    })
}

/// Loads the scene file `text` (in `format`, read from `path`) with `edits`
/// applied, through `build`. A failure is the file's own error when the
/// file fails without the edits too (with its own line and column), else
/// an error naming the edits.
pub fn load<T>(
    text: &str,
    format: Format,
    path: &Path,
    edits: &[Edit],
    build: impl Fn(&str, Format) -> Result<T>,
) -> Result<T> {
    let edited = edited_text(text, format, path, edits)?;
    build(&edited, Format::Json).map_err(|e| match build(text, format) {
        Err(own) => own,
        Ok(_) => blame(e, path, edits),
    })
}

/// Parses (without loading any file) the scene file at `path` with
/// `edits` applied: the cheap check of every value before any rendering.
pub fn check(path: &Path, edits: &[Edit]) -> Result<()> {
    let text = scene_file::read_text(&crate::io::resolve::Disk, path)?;
    load(&text, Format::from_path(path), path, edits, |t, f| {
        scene_file::parse(t, f, path).map(drop)
    })
}

/// The scene text with `edits` applied, as JSON. The file's own mistakes
/// are reported first, at their lines.
fn edited_text(text: &str, format: Format, path: &Path, edits: &[Edit]) -> Result<String> {
    scene_file::parse(text, format, path)?;
    let mut root: Value = match format {
        Format::Toml => toml::from_str(text).map_err(|e| unreadable(path, e, edits))?,
        Format::Json => serde_json::from_str(text.trim_start_matches('\u{feff}'))
            .map_err(|e| unreadable(path, e, edits))?,
    };
    for e in edits {
        set(&mut root, e).map_err(|why| Error::Invalid {
            what: e.origin,
            message: format!("{}: {}: {why}", e.shown(), path.display()),
        })?;
    }
    serde_json::to_string(&root).map_err(|e| unreadable(path, e, edits))
}

/// A file the loader accepted but the value tree could not hold (a value
/// JSON has no word for).
fn unreadable(path: &Path, e: impl std::fmt::Display, edits: &[Edit]) -> Error {
    Error::Invalid {
        what: edits.first().map_or("--vary", |e| e.origin),
        message: format!(
            "{}: the scene's keys cannot be set from outside the file: {e}",
            path.display()
        ),
    }
}

/// The loader's error `e` of the edited scene, told as the edits' fault.
fn blame(e: Error, path: &Path, edits: &[Edit]) -> Error {
    let with: Vec<String> = edits.iter().map(Edit::shown).collect();
    let why = match e {
        Error::Scene { message, .. } => message,
        other => other.to_string(),
    };
    Error::Invalid {
        what: edits.first().map_or("--vary", |e| e.origin),
        message: format!("{}: {}: {why}", with.join(", "), path.display()),
    }
}

/// Puts `e`'s value at its path in `root`; the path's tables are made
/// where missing. An error says which part of the path does not fit.
fn set(root: &mut Value, e: &Edit) -> std::result::Result<(), String> {
    let mut node = root;
    let mut walked = String::new();
    for (i, step) in e.steps.iter().enumerate() {
        let next = e.steps.get(i + 1);
        node = child(node, step, next, &walked)?;
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(&match step {
            Step::Key(k) => k.clone(),
            Step::Index(i) => i.to_string(),
        });
    }
    *node = e.value.clone();
    Ok(())
}

/// The child of `node` at `step` (made, as a table or a placeholder for the
/// value, when a table lacks the key and `next` is not a list index).
fn child<'a>(
    node: &'a mut Value,
    step: &Step,
    next: Option<&Step>,
    walked: &str,
) -> std::result::Result<&'a mut Value, String> {
    let at = if walked.is_empty() {
        "the scene"
    } else {
        walked
    };
    match (step, node) {
        (Step::Key(k), Value::Object(map)) => {
            if !map.contains_key(k) && matches!(next, Some(Step::Index(_))) {
                return Err(format!("{at} has no list '{k}'"));
            }
            Ok(map
                .entry(k.clone())
                .or_insert_with(|| Value::Object(Map::new())))
        }
        (Step::Index(i), Value::Array(items)) => {
            let n = items.len();
            items.get_mut(*i).ok_or_else(|| match n {
                0 => format!("{at} is an empty list"),
                _ => format!("{at} has {n} entries, {at}.0 to {at}.{}", n - 1),
            })
        }
        (Step::Key(name), Value::Array(items)) => {
            let named = |v: &Value| v.get("name").and_then(Value::as_str).map(str::to_string);
            let names: Vec<String> = items.iter().filter_map(named).collect();
            items
                .iter_mut()
                .find(|v| named(v).as_deref() == Some(name))
                .ok_or_else(|| match names.is_empty() {
                    true => {
                        format!("{at} is a list whose entries have no name: use an index, {at}.0")
                    }
                    false => format!(
                        "no entry of {at} is named '{name}' (names: {})",
                        names.join(", ")
                    ),
                })
        }
        (Step::Index(i), Value::Object(_)) => {
            Err(format!("{at} is a table, not a list: it has no entry {i}"))
        }
        (step, other) => {
            let kind = match other {
                Value::Null => "null",
                Value::Bool(_) => "a boolean",
                Value::Number(_) => "a number",
                Value::String(_) => "a string",
                Value::Array(_) | Value::Object(_) => "a value",
            };
            let step = match step {
                Step::Key(k) => k.clone(),
                Step::Index(i) => i.to_string(),
            };
            Err(format!("{at} is {kind}: it has no key '{step}'"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edited(text: &str, format: Format, key: &str, value: &str) -> Result<Value> {
        let e = Edit::new(key, value).map_err(|m| Error::Invalid {
            what: "--vary",
            message: m,
        })?;
        let json = edited_text(text, format, Path::new("s.toml"), &[e])?;
        Ok(serde_json::from_str(&json).unwrap())
    }

    const SCENE: &str = "[render]\nsamples = 4\n\n[[objects]]\nname = \"ball\"\n\
                         mesh = { shape = \"icosphere\" }\nmaterial = { kd = 0.5 }\n\n\
                         [[objects]]\nname = \"floor\"\nmesh = { shape = \"plane\" }\n";

    #[test]
    fn paths() {
        use Step::*;
        let k = |s: &str| Key(s.to_string());
        assert_eq!(
            parse_path("objects.0.material.kd"),
            Ok(vec![k("objects"), Index(0), k("material"), k("kd")])
        );
        assert_eq!(
            parse_path("objects[1].kd[2]"),
            Ok(vec![k("objects"), Index(1), k("kd"), Index(2)])
        );
        assert_eq!(
            parse_path("lights[0][1]"),
            Ok(vec![k("lights"), Index(0), Index(1)])
        );
        for bad in ["", "a..b", "0.kd", "objects[x]", "objects[0", "objects[0]x"] {
            let e = parse_path(bad).unwrap_err();
            assert!(e.contains(&format!("'{bad}'")), "{e}");
        }
    }

    #[test]
    fn values() {
        assert_eq!(parse_value("8"), Value::from(8));
        assert_eq!(parse_value("0.5"), Value::from(0.5));
        assert_eq!(parse_value("[1, 0, 0]"), serde_json::json!([1, 0, 0]));
        assert_eq!(
            parse_value("{ shape = \"cube\" }"),
            serde_json::json!({"shape": "cube"})
        );
        assert_eq!(parse_value("\"x y\""), Value::from("x y"));
        assert_eq!(parse_value("sphere"), Value::from("sphere"));
        assert_eq!(parse_value("true"), Value::from(true));
    }

    #[test]
    fn edits_reach_their_key_in_both_formats() {
        let v = edited(SCENE, Format::Toml, "objects.0.material.kd", "0.25").unwrap();
        assert_eq!(v["objects"][0]["material"]["kd"], Value::from(0.25));
        assert_eq!(v["render"]["samples"], Value::from(4), "the rest is kept");
        let v = edited(SCENE, Format::Toml, "objects.floor.material.ks", "0").unwrap();
        assert_eq!(
            v["objects"][1]["material"]["ks"],
            Value::from(0),
            "a table made on the way"
        );
        let json = r#"{"objects": [{"mesh": {"shape": "cube"}}]}"#;
        let v = edited(json, Format::Json, "objects[0].mesh.size", "2").unwrap();
        assert_eq!(
            v["objects"][0]["mesh"],
            serde_json::json!({"shape": "cube", "size": 2})
        );
    }

    #[test]
    fn a_path_that_does_not_fit_is_named() {
        let msg = |key: &str| {
            edited(SCENE, Format::Toml, key, "1")
                .unwrap_err()
                .to_string()
        };
        let m = msg("objects.2.material.kd");
        assert!(
            m.contains("objects.2.material.kd=1")
                && m.contains("objects has 2 entries, objects.0 to objects.1"),
            "{m}"
        );
        let m = msg("objects.wall.material.kd");
        assert!(
            m.contains("no entry of objects is named 'wall' (names: ball, floor)"),
            "{m}"
        );
        let m = msg("render.samples.x");
        assert!(
            m.contains("render.samples is a number: it has no key 'x'"),
            "{m}"
        );
        let m = msg("lights.0.intensity");
        assert!(m.contains("the scene has no list 'lights'"), "{m}");
        let m = msg("render.0");
        assert!(m.contains("render is a table, not a list"), "{m}");
    }

    #[test]
    fn the_files_own_mistake_keeps_its_line() {
        let bad = "[render]\nsamples = 4\nwidht = 3\n";
        let e = edited(bad, Format::Toml, "render.samples", "1")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:3:"), "{e}");
    }

    #[test]
    fn a_bad_value_is_the_loaders_message_naming_the_edit() {
        let e = Edit::new("objects.0.material.kd", "bright").unwrap();
        let parse = |t: &str, f| scene_file::parse(t, f, Path::new("s.toml")).map(drop);
        let err = load(SCENE, Format::Toml, Path::new("s.toml"), &[e], parse)
            .unwrap_err()
            .to_string();
        assert!(err.contains("objects.0.material.kd=bright"), "{err}");
        assert!(
            err.contains("objects[0].material.kd:"),
            "the loader's key path: {err}"
        );
        assert!(
            !err.contains("s.toml:1:"),
            "no line of the edited text: {err}"
        );
    }
}
