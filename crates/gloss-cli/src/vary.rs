//! `--vary KEY=V1,V2,…` of `gloss compare` and `gloss profile`: one key
//! given several values, a render each. A key is either an option of
//! `gloss render` by its long name (`shading`, `samples`, `filter`,
//! `tone-map` or `tone_map`, …), parsed by that option's own parser — so
//! `--vary shading=constant` means exactly `--shading constant` — or a
//! scene file's key path (`objects.0.material.shininess`, `gloss::scene_file::edit`).
//! Values are separated by commas outside brackets, braces and quotes, so
//! `kd=[1,0,0],[0,0,1]` is two values.
//!
//! Every value is checked before anything is rendered: an option's by its
//! parser, a scene key's by the scene loader (without loading any mesh or
//! image); a mistake is an error naming the key and the value.

use std::path::Path;

use clap::{Args, FromArgMatches};
use gloss::{DisplayTransform, Error, Framebuffer, Renderer, Result, Scene};

use crate::scene_args::{self, Overrides, Untrusted, Warnings};
use gloss::scene_file::edit::{self as scene_edit, Edit};

/// One `--vary`: a key and its values.
#[derive(Clone, Debug)]
pub struct Vary {
    /// The key as written.
    key: String,
    /// The option's long name, or `None` for a scene key path.
    option: Option<String>,
    values: Vec<String>,
}

impl Vary {
    /// How many values the key takes.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// `KEY=VALUE` of value `k`, the label of its renders.
    pub fn label(&self, k: usize) -> String {
        format!("{}={}", self.key, self.values[k])
    }
}

/// One render of a comparison: what its `--vary` values make of the
/// command's options and of the scene file's keys.
#[derive(Clone, Debug)]
pub struct Variant {
    /// `KEY=VALUE` of each `--vary`, in the order given.
    pub labels: Vec<String>,
    pub overrides: Overrides,
    pub edits: Vec<Edit>,
}

/// `--vary`'s own error.
fn invalid(message: String) -> Error {
    Error::Invalid {
        what: "--vary",
        message,
    }
}

/// The `gloss render` options as a command of their own, to parse one at a time.
fn option_command() -> clap::Command {
    Overrides::augment_args(clap::Command::new("gloss").no_binary_name(true))
}

/// Parses `KEY=V1,V2,…`: the key must be an option or a key path, with at
/// least one value.
pub fn parse(spec: &str) -> Result<Vary> {
    let (key, list) = spec.split_once('=').ok_or_else(|| {
        invalid(format!(
            "'{spec}' is not KEY=V1,V2,… (e.g. shading=constant,phong)"
        ))
    })?;
    let key = key.trim().to_string();
    let values = split_values(list);
    if values.iter().any(String::is_empty) {
        return Err(invalid(format!("{key}: an empty value in '{list}'")));
    }
    let long = key.replace('_', "-");
    let command = option_command();
    let options: Vec<&str> = command
        .get_arguments()
        .filter(|a| a.get_action().takes_values())
        .filter_map(|a| a.get_long())
        .collect();
    let option = if options.contains(&long.as_str()) {
        Some(long)
    } else if key.contains(['.', '[']) {
        Edit::new(&key, &values[0]).map_err(|m| invalid(format!("{key}: {m}")))?;
        None
    } else {
        return Err(invalid(format!(
            "unknown key '{key}': neither an option of `gloss render` ({}) nor a scene key \
             path such as objects.0.material.kd",
            options.join(", ")
        )));
    };
    Ok(Vary {
        key,
        option,
        values,
    })
}

/// `a,[1,2],{ x = 1, y = 2 },"c,d"` → `a`, `[1,2]`, `{ x = 1, y = 2 }`, `"c,d"`.
fn split_values(list: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in list.chars() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

/// Every combination of the values of `varies` (the first key's values
/// change fastest), each as `base` with its values applied. The options'
/// values are parsed here.
pub fn variants(base: &Overrides, varies: &[Vary]) -> Result<Vec<Variant>> {
    let mut out = vec![Variant {
        labels: Vec::new(),
        overrides: base.clone(),
        edits: Vec::new(),
    }];
    for v in varies {
        // The combinations so far, once for each value of this key: the
        // keys before it change faster.
        let mut next = Vec::with_capacity(out.len() * v.len());
        for k in 0..v.len() {
            for done in &out {
                let mut made = done.clone();
                made.labels.push(v.label(k));
                let value = &v.values[k];
                match &v.option {
                    Some(long) => {
                        made.overrides = set_option(&made.overrides, long, value, &v.label(k))?
                    }
                    None => made.edits.push(Edit::new(&v.key, value).map_err(invalid)?),
                }
                next.push(made);
            }
        }
        out = next;
    }
    Ok(out)
}

/// `o` with `--LONG=VALUE` parsed by the option's own parser.
fn set_option(o: &Overrides, long: &str, value: &str, shown: &str) -> Result<Overrides> {
    let matches = option_command()
        .try_get_matches_from([format!("--{long}={value}")])
        .map_err(|e| invalid(format!("{shown}: {}", clap_message(&e))))?;
    let mut o = o.clone();
    o.update_from_arg_matches(&matches)
        .map_err(|e| invalid(format!("{shown}: {}", clap_message(&e))))?;
    Ok(o)
}

/// A clap error's text on one line, without its usage and help hints.
fn clap_message(e: &clap::Error) -> String {
    let text = e.to_string();
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("For more information") && !l.starts_with("Usage:")
        })
        .collect();
    let joined = lines.join(" ");
    joined
        .strip_prefix("error: ")
        .unwrap_or(&joined)
        .to_string()
}

/// Checks every variant's scene keys against the scene file (parsed, no
/// file it names is opened), before anything is rendered.
pub fn check_scene_keys(scene: Option<&Path>, variants: &[Variant]) -> Result<()> {
    for v in variants.iter().filter(|v| !v.edits.is_empty()) {
        scene_edit::check_has_keys(scene, &v.edits[0])?;
        if let Some(path) = scene {
            scene_edit::check(path, &v.edits)?;
        }
    }
    Ok(())
}

/// Renders every variant of the scene at `scene` in turn and keeps what
/// `keep` takes of each frame (given with how it becomes 8-bit values), so
/// that only one frame is held at a time; `before` sees each prepared
/// scene before it is rendered (to refuse a zoom or a line that is not in
/// the frame). With `strict`, any warning is an error; with `--sandbox`
/// the scene reads only files inside its folder.
pub fn render_all<T>(
    scene: Option<&Path>,
    variants: &[Variant],
    (strict, untrusted): (bool, Untrusted),
    before: impl Fn(&Scene) -> Result<()>,
    mut keep: impl FnMut(&Framebuffer, DisplayTransform) -> Result<T>,
) -> Result<Vec<T>> {
    use std::io::IsTerminal;
    let show = std::io::stderr().is_terminal();
    let mut warn = Warnings::new(strict);
    let mut out = Vec::with_capacity(variants.len());
    for v in variants {
        let scene = scene_args::prepare(
            scene,
            &v.overrides,
            &v.edits,
            &mut warn,
            show,
            untrusted.sandbox,
        )?;
        warn.check("before rendering")?;
        before(&scene)?;
        let renderer = Renderer::new(scene.settings.threads)?;
        let frame = scene_args::render(&renderer, &scene, &mut warn, show)?;
        out.push(keep(&frame, scene.settings.display())?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::ShadingArg;

    #[test]
    fn values_split_outside_brackets_and_quotes() {
        assert_eq!(split_values("a, b ,c"), ["a", "b", "c"]);
        assert_eq!(
            split_values("[1,0,0],[0, 0, 1],{ x = 1, y = 2 },\"c,d\""),
            ["[1,0,0]", "[0, 0, 1]", "{ x = 1, y = 2 }", "\"c,d\""]
        );
        assert_eq!(split_values(""), [""]);
    }

    #[test]
    fn an_option_is_parsed_by_its_own_parser_and_leaves_the_others() {
        let base = Overrides {
            samples: Some(2),
            ..Default::default()
        };
        let v = parse("shading=constant,flat,phong").unwrap();
        let all = variants(&base, &[v]).unwrap();
        let modes: Vec<_> = all.iter().map(|v| v.overrides.shading).collect();
        use ShadingArg::*;
        assert_eq!(modes, [Some(Constant), Some(Constant), Some(Phong)]);
        assert!(all.iter().all(|v| v.overrides.samples == Some(2)));
        assert_eq!(all[1].labels, ["shading=flat"]);
        let v = parse("exposure=-1").unwrap();
        assert_eq!(
            variants(&base, &[v]).unwrap()[0].overrides.exposure,
            Some(-1.0)
        );
        let v = parse("tone_map=aces").unwrap();
        assert!(variants(&base, &[v]).unwrap()[0]
            .overrides
            .tone_map
            .is_some());
    }

    #[test]
    fn two_keys_make_a_grid_first_key_fastest() {
        let a = parse("shading=constant,phong").unwrap();
        let b = parse("samples=1,4,16").unwrap();
        let all = variants(&Overrides::default(), &[a, b]).unwrap();
        let labels: Vec<String> = all.iter().map(|v| v.labels.join(" ")).collect();
        assert_eq!(
            labels,
            [
                "shading=constant samples=1",
                "shading=phong samples=1",
                "shading=constant samples=4",
                "shading=phong samples=4",
                "shading=constant samples=16",
                "shading=phong samples=16"
            ]
        );
    }

    #[test]
    fn mistakes_name_the_key_and_value() {
        let e = parse("shadng=phong").unwrap_err().to_string();
        assert!(
            e.contains("unknown key 'shadng'") && e.contains("shading"),
            "{e}"
        );
        let e = parse("shading").unwrap_err().to_string();
        assert!(e.contains("'shading' is not KEY=V1,V2"), "{e}");
        let e = parse("shading=phong,,constant").unwrap_err().to_string();
        assert!(e.contains("shading: an empty value"), "{e}");
        let v = parse("samples=4,3").unwrap();
        let e = variants(&Overrides::default(), &[v])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("samples=3") && e.contains("1, 2, 4, 8 or 16"),
            "{e}"
        );
        let v = parse("shading=phong,shiny").unwrap();
        let e = variants(&Overrides::default(), &[v])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("shading=shiny") && e.contains("possible values"),
            "{e}"
        );
        assert!(!e.contains("For more information"), "{e}");
        let e = parse("objects[x].kd=1").unwrap_err().to_string();
        assert!(e.contains("objects[x].kd"), "{e}");
    }
}
