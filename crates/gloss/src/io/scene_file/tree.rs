//! The spanned document tree that both scene-file formats parse into.
//!
//! Input: the text of a TOML or JSON document. Output: a [`Node`] tree whose
//! every value and key carries its byte span in that text, with tables in
//! document order, so that the schema reader ([`super::reader`]) can name the
//! line and column of any mistake for either format. Syntax errors (and
//! duplicate keys) are reported here, with their position.

use std::ops::Range;

use crate::error::{Error, Result};

use super::Format;

/// One value of the document with the byte range it was written at.
#[derive(Clone, Debug)]
pub(crate) struct Node {
    pub value: Value,
    pub span: Range<usize>,
}

/// A document value. Tables keep their entries in document order.
#[derive(Clone, Debug)]
pub(crate) enum Value {
    Str(String),
    Int(i64),
    /// Any float, including `inf` and `nan` (rejected later, with a position).
    Float(f64),
    Bool(bool),
    /// A TOML date or time: never valid in a scene, kept to say so.
    Datetime,
    /// JSON `null`: never valid in a scene, kept to say so.
    Null,
    Array(Vec<Node>),
    Table(Vec<Entry>),
}

/// One `key = value` of a table.
#[derive(Clone, Debug)]
pub(crate) struct Entry {
    pub key: String,
    pub key_span: Range<usize>,
    pub node: Node,
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = 1 + before.matches('\n').count();
    let column = 1 + text[line_start..offset].chars().count();
    (line, column)
}

/// A syntax error at byte `offset`.
fn syntax(file: &std::path::Path, text: &str, offset: usize, message: String) -> Error {
    let (line, column) = line_column(text, offset);
    Error::Scene {
        file: file.to_path_buf(),
        line,
        column,
        message,
    }
}

/// Parses `text` in `format` into a tree whose root is a table.
pub(crate) fn parse(text: &str, format: Format, file: &std::path::Path) -> Result<Node> {
    match format {
        Format::Toml => parse_toml(text, file),
        Format::Json => parse_json(text, file),
    }
}

// ---------------------------------------------------------------- TOML

fn parse_toml(text: &str, file: &std::path::Path) -> Result<Node> {
    let root = toml::de::DeTable::parse(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        let mut message = e.message().trim().to_string();
        if message == "duplicate key" {
            if let Some(key) = e.span().and_then(|s| text.get(s)) {
                message = format!("duplicate key \"{}\"", key.trim().trim_matches(['[', ']']));
            }
        }
        syntax(file, text, offset, format!("TOML syntax error: {message}"))
    })?;
    let span = root.span();
    let table = root.into_inner();
    Ok(Node {
        value: toml_table(text, file, table)?,
        span: span.start..span.start,
    })
}

fn toml_table(text: &str, file: &std::path::Path, table: toml::de::DeTable<'_>) -> Result<Value> {
    let mut entries = Vec::with_capacity(table.len());
    for (key, value) in table {
        let key_span = key.span();
        entries.push(Entry {
            key: key.into_inner().into_owned(),
            key_span,
            node: toml_node(text, file, value)?,
        });
    }
    // The toml crate keeps keys sorted; the schema reader wants document order.
    entries.sort_by_key(|e| e.key_span.start);
    Ok(Value::Table(entries))
}

fn toml_node(
    text: &str,
    file: &std::path::Path,
    node: toml::Spanned<toml::de::DeValue<'_>>,
) -> Result<Node> {
    use toml::de::DeValue;
    let span = node.span();
    let value = match node.into_inner() {
        DeValue::String(s) => Value::Str(s.into_owned()),
        DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(v) => Value::Int(v),
            Err(_) => {
                return Err(syntax(
                    file,
                    text,
                    span.start,
                    "TOML syntax error: integer out of the 64-bit range".into(),
                ))
            }
        },
        DeValue::Float(f) => match f.as_str().parse::<f64>() {
            Ok(v) => Value::Float(v),
            Err(_) => {
                return Err(syntax(
                    file,
                    text,
                    span.start,
                    "TOML syntax error: malformed float".into(),
                ))
            }
        },
        DeValue::Boolean(b) => Value::Bool(b),
        DeValue::Datetime(_) => Value::Datetime,
        DeValue::Array(a) => {
            let mut items = Vec::with_capacity(a.len());
            for item in a {
                items.push(toml_node(text, file, item)?);
            }
            Value::Array(items)
        }
        DeValue::Table(t) => toml_table(text, file, t)?,
    };
    Ok(Node { value, span })
}

// ---------------------------------------------------------------- JSON

/// serde_json checks the syntax (its messages and positions are the familiar
/// ones); a small parser of our own then builds the spanned tree, which
/// serde_json's `Value` cannot give.
fn parse_json(text: &str, file: &std::path::Path) -> Result<Node> {
    // A UTF-8 byte-order mark (as TOML allows): three blanks in its place,
    // so every byte offset still points into the file as written.
    let blanked;
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => {
            blanked = format!("   {rest}");
            blanked.as_str()
        }
        None => text,
    };
    if let Err(e) = serde_json::from_str::<serde_json::Value>(text) {
        let offset = json_error_offset(text, e.line(), e.column());
        let full = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        let message = full.strip_suffix(&suffix).unwrap_or(&full);
        return Err(syntax(
            file,
            text,
            offset,
            format!("JSON syntax error: {message}"),
        ));
    }
    let mut p = JsonParser {
        text,
        bytes: text.as_bytes(),
        pos: 0,
        file,
    };
    p.ws();
    let node = p.value(0)?;
    p.ws();
    if p.pos != p.bytes.len() {
        return Err(p.err("trailing characters after the document"));
    }
    Ok(node)
}

/// serde_json's (line, byte column of the last byte read) → byte offset.
fn json_error_offset(text: &str, line: usize, column: usize) -> usize {
    let mut start = 0;
    for _ in 1..line {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => break,
        }
    }
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    (start + column.saturating_sub(1)).min(end)
}

/// Nesting deeper than this is refused (serde_json's own limit).
const MAX_DEPTH: usize = 128;

struct JsonParser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
    file: &'a std::path::Path,
}

impl JsonParser<'_> {
    fn err(&self, message: &str) -> Error {
        syntax(
            self.file,
            self.text,
            self.pos,
            format!("JSON syntax error: {message}"),
        )
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.pos += 1;
        }
    }

    fn expect(&mut self, b: u8) -> Result<()> {
        if self.peek() == Some(b) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(&format!("expected `{}`", b as char)))
        }
    }

    fn value(&mut self, depth: usize) -> Result<Node> {
        if depth > MAX_DEPTH {
            return Err(self.err("recursion limit exceeded"));
        }
        let start = self.pos;
        let value = match self.peek() {
            Some(b'{') => {
                self.pos += 1;
                let mut entries: Vec<Entry> = Vec::new();
                // Past a few keys, duplicates are found by hash, so that a
                // table of n keys is read in time linear in n.
                let mut seen: std::collections::HashSet<String> = Default::default();
                self.ws();
                if self.peek() == Some(b'}') {
                    self.pos += 1;
                } else {
                    loop {
                        self.ws();
                        let key_start = self.pos;
                        let key = self.string()?;
                        let key_span = key_start..self.pos;
                        let duplicate = if entries.len() < 16 {
                            entries.iter().any(|e| e.key == key)
                        } else {
                            if seen.is_empty() {
                                seen.extend(entries.iter().map(|e| e.key.clone()));
                            }
                            !seen.insert(key.clone())
                        };
                        if duplicate {
                            self.pos = key_start;
                            return Err(self.err(&format!("duplicate key \"{key}\"")));
                        }
                        self.ws();
                        self.expect(b':')?;
                        self.ws();
                        let node = self.value(depth + 1)?;
                        entries.push(Entry {
                            key,
                            key_span,
                            node,
                        });
                        self.ws();
                        match self.peek() {
                            Some(b',') => self.pos += 1,
                            Some(b'}') => {
                                self.pos += 1;
                                break;
                            }
                            _ => return Err(self.err("expected `,` or `}`")),
                        }
                    }
                }
                Value::Table(entries)
            }
            Some(b'[') => {
                self.pos += 1;
                let mut items = Vec::new();
                self.ws();
                if self.peek() == Some(b']') {
                    self.pos += 1;
                } else {
                    loop {
                        self.ws();
                        items.push(self.value(depth + 1)?);
                        self.ws();
                        match self.peek() {
                            Some(b',') => self.pos += 1,
                            Some(b']') => {
                                self.pos += 1;
                                break;
                            }
                            _ => return Err(self.err("expected `,` or `]`")),
                        }
                    }
                }
                Value::Array(items)
            }
            Some(b'"') => Value::Str(self.string()?),
            Some(b't') => self.literal("true", Value::Bool(true))?,
            Some(b'f') => self.literal("false", Value::Bool(false))?,
            Some(b'n') => self.literal("null", Value::Null)?,
            Some(b'-' | b'0'..=b'9') => self.number()?,
            _ => return Err(self.err("expected a value")),
        };
        Ok(Node {
            value,
            span: start..self.pos,
        })
    }

    fn literal(&mut self, word: &str, value: Value) -> Result<Value> {
        if self.bytes[self.pos..].starts_with(word.as_bytes()) {
            self.pos += word.len();
            Ok(value)
        } else {
            Err(self.err("expected a value"))
        }
    }

    fn number(&mut self) -> Result<Value> {
        let start = self.pos;
        let mut float = false;
        while let Some(b) = self.peek() {
            match b {
                b'0'..=b'9' | b'-' | b'+' => {}
                b'.' | b'e' | b'E' => float = true,
                _ => break,
            }
            self.pos += 1;
        }
        let s = &self.text[start..self.pos];
        if !float {
            if let Ok(i) = s.parse::<i64>() {
                return Ok(Value::Int(i));
            }
        }
        match s.parse::<f64>() {
            Ok(f) => Ok(Value::Float(f)),
            Err(_) => {
                self.pos = start;
                Err(self.err("malformed number"))
            }
        }
    }

    fn hex4(&mut self) -> Result<u32> {
        let digits = self
            .text
            .get(self.pos..self.pos + 4)
            .ok_or_else(|| self.err("bad \\u escape"))?;
        let v = u32::from_str_radix(digits, 16).map_err(|_| self.err("bad \\u escape"))?;
        self.pos += 4;
        Ok(v)
    }

    fn string(&mut self) -> Result<String> {
        self.expect(b'"')?;
        let mut out = String::new();
        loop {
            let run = self.pos;
            while let Some(b) = self.peek() {
                if b == b'"' || b == b'\\' || b < 0x20 {
                    break;
                }
                self.pos += 1;
            }
            out.push_str(&self.text[run..self.pos]);
            match self.peek() {
                Some(b'"') => {
                    self.pos += 1;
                    return Ok(out);
                }
                Some(b'\\') => {
                    self.pos += 1;
                    let c = self.peek().ok_or_else(|| self.err("unterminated string"))?;
                    self.pos += 1;
                    match c {
                        b'"' => out.push('"'),
                        b'\\' => out.push('\\'),
                        b'/' => out.push('/'),
                        b'b' => out.push('\u{8}'),
                        b'f' => out.push('\u{c}'),
                        b'n' => out.push('\n'),
                        b'r' => out.push('\r'),
                        b't' => out.push('\t'),
                        b'u' => {
                            let mut cp = self.hex4()?;
                            if (0xD800..0xDC00).contains(&cp)
                                && self.bytes[self.pos..].starts_with(b"\\u")
                            {
                                self.pos += 2;
                                let lo = self.hex4()?;
                                if (0xDC00..0xE000).contains(&lo) {
                                    cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                                }
                            }
                            out.push(char::from_u32(cp).unwrap_or('\u{FFFD}'));
                        }
                        _ => return Err(self.err("bad escape")),
                    }
                }
                _ => return Err(self.err("unterminated string")),
            }
        }
    }
}
