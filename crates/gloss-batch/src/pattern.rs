//! Output names (docs/batch.md, "Output names"): a pattern such as
//! `{model}/{view:03}_{pass}.png` with the placeholders `{model}` (the
//! input's file name without its extension), `{path}` (the input's path
//! from the job's folder, without its extension), `{view}`, `{variant}`
//! and `{pass}` (`color` for the picture), each number optionally padded
//! with zeros to a width (`{view:03}`). The extension chooses the format.

use std::path::{Component, Path, PathBuf};

use gloss::output::Format;

/// A checked output pattern.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    text: String,
    parts: Vec<Part>,
    /// The files' format, by the pattern's extension.
    pub format: Format,
}

#[derive(Clone, Debug, PartialEq)]
enum Part {
    Text(String),
    Model,
    Path,
    Number { which: Number, width: usize },
    Pass,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Number {
    View,
    Variant,
}

/// What one output name is made of.
pub struct Fill<'a> {
    /// The input's path from the job's folder.
    pub input: &'a Path,
    /// The view's index, from 0.
    pub view: usize,
    /// The variant's index, from 0.
    pub variant: usize,
    /// The pass's name, `color` for the picture.
    pub pass: &'a str,
}

impl Pattern {
    /// Parses `text`; an unknown placeholder, an unclosed brace or an
    /// extension that is not .png, .exr or .hdr is an error saying so.
    pub fn parse(text: &str) -> Result<Pattern, String> {
        let mut parts = Vec::new();
        let mut rest = text;
        while let Some(open) = rest.find(['{', '}']) {
            if rest[open..].starts_with('}') {
                return Err(format!("'{text}': a }} without {{"));
            }
            if open > 0 {
                parts.push(Part::Text(rest[..open].to_string()));
            }
            let after = &rest[open + 1..];
            let close = after
                .find('}')
                .ok_or_else(|| format!("'{text}': a {{ without }}"))?;
            let inner = &after[..close];
            let (name, spec) = inner.split_once(':').unwrap_or((inner, ""));
            let width = match spec {
                "" => 0,
                s if s.starts_with('0') && s.len() > 1 => s[1..]
                    .parse::<usize>()
                    .ok()
                    .filter(|w| *w <= 12)
                    .ok_or_else(|| format!("'{{{inner}}}': the width is 0N, N at most 12"))?,
                _ => {
                    return Err(format!(
                        "'{{{inner}}}': the width is written 0N, e.g. {{view:03}}"
                    ))
                }
            };
            let number = |which| Part::Number { which, width };
            parts.push(match name {
                "model" | "path" | "pass" if width > 0 => {
                    return Err(format!("'{{{inner}}}': only {{view}} and {{variant}} take a width"))
                }
                "model" => Part::Model,
                "path" => Part::Path,
                "pass" => Part::Pass,
                "view" => number(Number::View),
                "variant" => number(Number::Variant),
                _ => {
                    return Err(format!(
                        "unknown placeholder {{{name}}} (use {{model}}, {{path}}, {{view}}, {{variant}}, {{pass}})"
                    ))
                }
            });
            rest = &after[close + 1..];
        }
        if !rest.is_empty() {
            parts.push(Part::Text(rest.to_string()));
        }
        let format = Format::from_path(Path::new(text)).map_err(|_| {
            format!("'{text}': the name must end in .png, .exr or .hdr (the format)")
        })?;
        let p = Path::new(text);
        if p.is_absolute() || p.components().any(|c| matches!(c, Component::ParentDir)) {
            return Err(format!(
                "'{text}': names are relative to the output folder and stay in it (no leading / and no ..)"
            ));
        }
        Ok(Pattern {
            text: text.to_string(),
            parts,
            format,
        })
    }

    /// The pattern as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Whether the pattern names the pass (needed when there are passes).
    pub fn has_pass(&self) -> bool {
        self.parts.contains(&Part::Pass)
    }

    /// The output path for `fill`, relative to the output folder; an error
    /// when it would leave the folder (an input outside the job's folder
    /// named by `{path}`).
    pub fn fill(&self, fill: &Fill) -> Result<PathBuf, String> {
        let stem = |p: &Path| p.with_extension("").to_string_lossy().into_owned();
        let mut out = String::new();
        for part in &self.parts {
            match part {
                Part::Text(t) => out.push_str(t),
                Part::Model => out.push_str(
                    &fill
                        .input
                        .file_stem()
                        .map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned()),
                ),
                Part::Path => out.push_str(&stem(fill.input)),
                Part::Pass => out.push_str(fill.pass),
                Part::Number { which, width } => {
                    let n = match which {
                        Number::View => fill.view,
                        Number::Variant => fill.variant,
                    };
                    out.push_str(&format!("{n:0width$}"));
                }
            }
        }
        let path = PathBuf::from(&out);
        let escapes = path.is_absolute()
            || path
                .components()
                .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir));
        if escapes || out.is_empty() {
            return Err(format!(
                "'{}' makes '{out}' for {}, which is not inside the output folder (use {{model}} for inputs outside the job's folder)",
                self.text,
                fill.input.display()
            ));
        }
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_fill_in() {
        let p = Pattern::parse("{path}/{variant:02}/{view:03}_{pass}.png").unwrap();
        let f = Fill {
            input: Path::new("models/teapot.obj"),
            view: 7,
            variant: 1,
            pass: "depth",
        };
        assert_eq!(
            p.fill(&f).unwrap(),
            Path::new("models/teapot/01/007_depth.png")
        );
        let p = Pattern::parse("{model}-{view}.exr").unwrap();
        assert_eq!(p.fill(&f).unwrap(), Path::new("teapot-7.exr"));
        assert_eq!(p.format, Format::Exr);
        assert!(!p.has_pass());
    }

    #[test]
    fn bad_patterns_say_why() {
        for (text, says) in [
            ("{model}.jpg", "must end in .png, .exr or .hdr"),
            ("{model.png", "a { without }"),
            ("{view:3}.png", "the width is written 0N"),
            ("{model:02}.png", "only {view} and {variant} take a width"),
            ("../{model}.png", "stay in it"),
            ("/tmp/{model}.png", "stay in it"),
            ("{name}.png", "unknown placeholder {name}"),
        ] {
            let e = Pattern::parse(text).unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
        let p = Pattern::parse("{path}.png").unwrap();
        let f = Fill {
            input: Path::new("../elsewhere/a.obj"),
            view: 0,
            variant: 0,
            pass: "color",
        };
        assert!(p
            .fill(&f)
            .unwrap_err()
            .contains("not inside the output folder"));
    }
}
