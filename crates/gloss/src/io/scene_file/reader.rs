//! A small typed reader over the spanned tree: the one place where unknown
//! keys, wrong types, non-finite numbers and "did you mean" are handled, for
//! both formats alike.
//!
//! Every error it makes is an [`Error::Scene`] at the line and column of the
//! offending key or value, and its message starts with the key path
//! (`objects[1].material.kd: …`).

use std::path::Path;

use glam::Vec3;

use crate::error::{did_you_mean, Error};

use super::tree::{Entry, Node, Value};
use super::Format;

pub(crate) type Result<T> = std::result::Result<T, Error>;

/// What every reader needs to make an error: the file, its text and
/// where its lines start.
pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
    pub text: &'a str,
    pub format: Format,
    /// The byte offset of each line's start, made once: every object's
    /// `mesh` location is found by a binary search, not by counting the
    /// lines before it, so a scene's load stays linear in its size
    /// (docs/robustness.md, "Load time").
    lines: Vec<usize>,
    /// (byte offset, characters before it) every [`MARK`] bytes or so:
    /// a column is counted from the nearest mark, not from its line's
    /// start, so a scene written on one line (JSON from a program) stays
    /// linear too.
    marks: Vec<(usize, usize)>,
}

/// Bytes between two character-count marks.
const MARK: usize = 4096;

impl<'a> Ctx<'a> {
    /// The reader's context for `text`, the scene file `file` in `format`.
    pub fn new(file: &'a Path, text: &'a str, format: Format) -> Ctx<'a> {
        let lines = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        let mut marks = vec![(0, 0)];
        let (mut at, mut chars) = (0, 0);
        while at + MARK < text.len() {
            let mut next = at + MARK;
            while !text.is_char_boundary(next) {
                next -= 1;
            }
            chars += text[at..next].chars().count();
            marks.push((next, chars));
            at = next;
        }
        Ctx {
            file,
            text,
            format,
            lines,
            marks,
        }
    }

    /// The characters before byte `offset` (a char boundary).
    fn chars_before(&self, offset: usize) -> usize {
        let (at, chars) = self.marks[self.marks.partition_point(|m| m.0 <= offset) - 1];
        chars + self.text[at..offset].chars().count()
    }

    /// An error at byte `offset` of the text.
    pub fn error_at(&self, offset: usize, message: String) -> Error {
        let (line, column) = self.position(offset);
        Error::Scene {
            file: self.file.to_path_buf(),
            line,
            column,
            message,
        }
    }

    /// 1-based (line, column) of byte `offset`, as
    /// [`line_column`](super::tree::line_column) counts them, in the time
    /// of two binary searches and at most twice [`MARK`] bytes.
    pub fn position(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        // The last line start at or before `offset` (lines[0] = 0).
        let line = self.lines.partition_point(|&start| start <= offset);
        let start = self.lines[line - 1];
        (
            line,
            1 + self.chars_before(offset) - self.chars_before(start),
        )
    }

    /// "a string", "an integer", … — what a value is, for "found …".
    fn describe(&self, node: &Node) -> String {
        let table = match self.format {
            Format::Toml => "a table",
            Format::Json => "an object",
        };
        match &node.value {
            Value::Str(_) => "a string".into(),
            Value::Int(_) => "an integer".into(),
            Value::Float(_) => "a float".into(),
            Value::Bool(_) => "a boolean".into(),
            Value::Datetime => "a date-time".into(),
            Value::Null => "null".into(),
            Value::Array(items) => match items.len() {
                0 => "an empty array".into(),
                1 => "an array of 1 value".into(),
                n => format!("an array of {n} values"),
            },
            Value::Table(_) => table.into(),
        }
    }
}

/// A key path: `objects[1].material`.
pub(crate) fn child_path(parent: &str, key: &str) -> String {
    let simple = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    let key = if simple {
        key.to_string()
    } else {
        format!("{key:?}")
    };
    if parent.is_empty() {
        key
    } else {
        format!("{parent}.{key}")
    }
}

/// How a table is named in messages ("the top-level table" for the root).
fn table_name(path: &str) -> String {
    if path.is_empty() {
        "the top-level table".into()
    } else {
        path.into()
    }
}

fn list(candidates: &[&str]) -> String {
    candidates.join(", ")
}

/// A value at a key path.
#[derive(Clone, Copy)]
pub(crate) struct Field<'a> {
    pub ctx: &'a Ctx<'a>,
    pub node: &'a Node,
    pub path: &'a str,
}

/// A field with an owned path (what tables and arrays hand out).
pub(crate) struct OwnedField<'a> {
    pub ctx: &'a Ctx<'a>,
    pub node: &'a Node,
    pub path: String,
    /// Where the key was written (the value's own span for array items).
    pub key_offset: usize,
}

impl<'a> OwnedField<'a> {
    pub fn field(&self) -> Field<'_> {
        Field {
            ctx: self.ctx,
            node: self.node,
            path: &self.path,
        }
    }
}

impl<'a> Field<'a> {
    /// An error at this value: `path: message`.
    pub fn error(&self, message: impl std::fmt::Display) -> Error {
        self.ctx.error_at(
            self.node.span.start,
            format!("{}: {message}", table_name(self.path)),
        )
    }

    /// The value as written in the file (for "found 1e999").
    pub fn source(&self) -> &'a str {
        self.ctx.text.get(self.node.span.clone()).unwrap_or("?")
    }

    /// "expected X, found Y".
    pub fn type_error(&self, expected: &str) -> Error {
        self.error(format!(
            "expected {expected}, found {}",
            self.ctx.describe(self.node)
        ))
    }

    pub fn str(&self) -> Result<&'a str> {
        match &self.node.value {
            Value::Str(s) => Ok(s),
            _ => Err(self.type_error("a string")),
        }
    }

    pub fn bool(&self) -> Result<bool> {
        match self.node.value {
            Value::Bool(b) => Ok(b),
            _ => Err(self.type_error("a boolean (true or false)")),
        }
    }

    /// A finite number (integer or float) that fits an f32.
    pub fn f32(&self) -> Result<f32> {
        self.f32_as("a number")
    }

    fn f32_as(&self, expected: &str) -> Result<f32> {
        let v = match self.node.value {
            Value::Int(i) => i as f64,
            Value::Float(f) => f,
            _ => return Err(self.type_error(expected)),
        };
        let f = v as f32;
        if !f.is_finite() {
            return Err(self.error(format!("must be a finite number, found {}", self.source())));
        }
        Ok(f)
    }

    /// An integer in `lo..=hi` (a float with an integral value is accepted).
    pub fn int_in(&self, lo: i64, hi: i64) -> Result<i64> {
        let v = match self.node.value {
            Value::Int(i) => i,
            Value::Float(f) if f.fract() == 0.0 && f.abs() < 9.0e15 => f as i64,
            Value::Float(_) => {
                return Err(self.error(format!("expected an integer, found {}", self.source())))
            }
            _ => return Err(self.type_error("an integer")),
        };
        if v < lo || v > hi {
            return Err(self.error(format!("must be between {lo} and {hi}, found {v}")));
        }
        Ok(v)
    }

    pub fn u32_in(&self, lo: u32, hi: u32) -> Result<u32> {
        let v = self.int_in(lo.into(), hi.into())?;
        u32::try_from(v).map_err(|_| self.error("out of range"))
    }

    /// A number checked by `ok`; `what` says the allowed range ("must be > 0").
    pub fn f32_where(&self, ok: impl Fn(f32) -> bool, what: &str) -> Result<f32> {
        let v = self.f32()?;
        if ok(v) {
            Ok(v)
        } else {
            Err(self.error(format!("{what}, found {}", self.source())))
        }
    }

    /// The items of an array.
    pub fn array(&self, expected: &str) -> Result<Vec<OwnedField<'a>>> {
        match &self.node.value {
            Value::Array(items) => Ok(items
                .iter()
                .enumerate()
                .map(|(i, node)| OwnedField {
                    ctx: self.ctx,
                    node,
                    path: format!("{}[{i}]", self.path),
                    key_offset: node.span.start,
                })
                .collect()),
            _ => Err(self.type_error(expected)),
        }
    }

    /// An array of exactly `n` finite numbers.
    pub fn numbers(&self, n: usize, expected: &str) -> Result<Vec<f32>> {
        let items = self.array(expected)?;
        if items.len() != n {
            return Err(self.type_error(expected));
        }
        items.iter().map(|it| it.field().f32()).collect()
    }

    /// `[x, y, z]`.
    pub fn vec3(&self) -> Result<Vec3> {
        let v = self.numbers(3, "an array of 3 numbers")?;
        Ok(Vec3::new(v[0], v[1], v[2]))
    }

    /// A non-zero `[x, y, z]` (a direction).
    pub fn direction(&self) -> Result<Vec3> {
        let v = self.vec3()?;
        if !v.length_squared().is_finite() {
            return Err(self.error("is too long: its length overflows a 32-bit float"));
        }
        if v.length_squared() <= 1e-20 {
            return Err(self.error("must be a non-zero direction"));
        }
        Ok(v)
    }

    /// A colour: `[r, g, b]` or one number for grey, every channel ≥ 0.
    pub fn color(&self) -> Result<Vec3> {
        const EXPECTED: &str = "a number or an array of 3 numbers";
        let c = match &self.node.value {
            Value::Int(_) | Value::Float(_) => Vec3::splat(self.f32_as(EXPECTED)?),
            Value::Array(_) => {
                let v = self.numbers(3, EXPECTED)?;
                Vec3::new(v[0], v[1], v[2])
            }
            _ => return Err(self.type_error(EXPECTED)),
        };
        if c.min_element() < 0.0 {
            return Err(self.error(format!(
                "colour channels must be ≥ 0, found {}",
                self.source()
            )));
        }
        Ok(c)
    }

    /// One of a closed set of names.
    pub fn choice<T: Copy>(&self, choices: &[(&str, T)]) -> Result<T> {
        let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
        let s = match &self.node.value {
            Value::Str(s) => s.as_str(),
            _ => {
                return Err(self.type_error(&format!(
                    "one of {} (a string)",
                    names
                        .iter()
                        .map(|n| format!("\"{n}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                )))
            }
        };
        if let Some((_, v)) = choices.iter().find(|(n, _)| *n == s) {
            return Ok(*v);
        }
        Err(self.error(format!(
            "unknown value \"{s}\"{} (valid values: {})",
            did_you_mean(s, &names),
            list(&names)
        )))
    }

    /// This value as a table with only the keys in `allowed`.
    pub fn table(&self, allowed: &[&str]) -> Result<Table<'a>> {
        self.table_described(allowed, "")
    }

    /// As [`Field::table`]; `what` ("a point light") says what the table is
    /// in an unknown-key message.
    pub fn table_described(&self, allowed: &[&str], what: &str) -> Result<Table<'a>> {
        let entries = match &self.node.value {
            Value::Table(entries) => entries.as_slice(),
            _ => {
                let t = match self.ctx.format {
                    Format::Toml => "a table",
                    Format::Json => "an object",
                };
                return Err(self.type_error(t));
            }
        };
        for e in entries {
            if !allowed.contains(&e.key.as_str()) {
                let hint = did_you_mean(&e.key, allowed);
                let tail = match (hint.is_empty(), what.is_empty()) {
                    (true, true) => format!(" (valid keys: {})", list(allowed)),
                    (true, false) => format!(" ({what}; valid keys: {})", list(allowed)),
                    (false, true) => hint,
                    (false, false) => format!(" ({what}){hint}"),
                };
                return Err(self.ctx.error_at(
                    e.key_span.start,
                    format!(
                        "\"{}\": unknown key in {}{tail}",
                        e.key,
                        table_name(self.path)
                    ),
                ));
            }
        }
        Ok(Table {
            ctx: self.ctx,
            node: self.node,
            entries,
            path: self.path.to_string(),
        })
    }
}

/// A table whose keys have been checked against its schema.
pub(crate) struct Table<'a> {
    pub ctx: &'a Ctx<'a>,
    pub node: &'a Node,
    entries: &'a [Entry],
    pub path: String,
}

impl<'a> Table<'a> {
    fn entry(&self, key: &str) -> Option<&'a Entry> {
        self.entries.iter().find(|e| e.key == key)
    }

    /// The value at `key`, if present.
    pub fn get(&self, key: &str) -> Option<OwnedField<'a>> {
        self.entry(key).map(|e| OwnedField {
            ctx: self.ctx,
            node: &e.node,
            path: child_path(&self.path, key),
            key_offset: e.key_span.start,
        })
    }

    /// The value at `key`, or an error at the table when it is missing.
    pub fn require(&self, key: &str) -> Result<OwnedField<'a>> {
        self.get(key).ok_or_else(|| self.missing(key, ""))
    }

    /// `path: missing key "key"` at the start of the table.
    pub fn missing(&self, key: &str, why: &str) -> Error {
        self.error(format!("missing key \"{key}\"{why}"))
    }

    /// An error at the start of the table: `path: message`.
    pub fn error(&self, message: impl std::fmt::Display) -> Error {
        self.ctx.error_at(
            self.node.span.start,
            format!("{}: {message}", table_name(&self.path)),
        )
    }

    /// Reads `key` with `read` when present.
    pub fn opt<T>(
        &self,
        key: &str,
        read: impl FnOnce(Field<'_>) -> Result<T>,
    ) -> Result<Option<T>> {
        match self.get(key) {
            Some(f) => read(f.field()).map(Some),
            None => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_from_the_line_index_are_those_counted_from_the_start() {
        let text = "a = 1\n\nb = \"é→x\"\r\n  [t]\nlast";
        let ctx = Ctx::new(Path::new("t.toml"), text, Format::Toml);
        for offset in 0..=text.len() + 2 {
            assert_eq!(
                ctx.position(offset),
                super::super::tree::line_column(text, offset),
                "offset {offset}"
            );
        }
        let empty = Ctx::new(Path::new("e.toml"), "", Format::Toml);
        assert_eq!(empty.position(0), (1, 1));
        // Long lines of several-byte characters, across many marks.
        let long = format!("{}\n{}x", "é→ab".repeat(3000), "→é".repeat(2500));
        let ctx = Ctx::new(Path::new("l.json"), &long, Format::Json);
        for offset in (0..=long.len())
            .step_by(97)
            .chain([long.len() - 1, long.len()])
        {
            assert_eq!(
                ctx.position(offset),
                super::super::tree::line_column(&long, offset),
                "offset {offset}"
            );
        }
    }
}
