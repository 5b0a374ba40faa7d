//! The gallery's `index.html`: one self-contained page (its style inline, no
//! script, nothing from the network) with each figure as a section — the
//! lecture's words, the pictures in a row or a table with their labels, the
//! caption, the notes, and the commands and scene files that made them,
//! shown as text and linked for download. Every text that is not the
//! gallery's own HTML is escaped.

use std::fmt::Write as _;
use std::path::Path;

use gloss::{Error, Result};

use super::figures::Grid;
use super::{Made, Picture};

const STYLE: &str = "
body { font: 16px/1.5 system-ui, sans-serif; margin: 0 auto; max-width: 70em; padding: 1em 2em;
       color: #1d1d20; background: #fbfbf8; }
h2 { margin-top: 2.5em; border-top: 1px solid #ccc; padding-top: 1em; }
blockquote { margin: 0 0 1em; padding: 0.2em 1em; border-left: 4px solid #c9b68a; color: #444;
             background: #f3efe4; }
.pictures { display: flex; flex-wrap: wrap; gap: 1em; align-items: flex-end; }
figure { margin: 0; }
figure.picture figcaption { font-size: 0.9em; }
figure.sheet > figcaption, figure.row > figcaption { margin-top: 0.8em; max-width: 50em; }
img { display: block; background: #222; outline: 1px solid #999; }
img.pixels { image-rendering: pixelated; }
table { border-collapse: collapse; }
th, td { padding: 0.3em; vertical-align: bottom; }
th { font-weight: 600; text-align: center; }
th[scope=row] { text-align: right; }
.note { padding: 0.4em 0.8em; background: #fff4d6; border: 1px solid #e3c77a; max-width: 50em; }
pre { background: #f0f0ec; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
code { font-size: 0.95em; }
";

/// `s` with `& < > " '` escaped, for text and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The page for `made`, whose files are in `dir` (the scene files shown on
/// the page are read back from there, so the page shows what a reader
/// downloads).
pub fn html(made: &[Made], dir: &Path) -> Result<String> {
    let mut h = String::new();
    let version = env!("CARGO_PKG_VERSION");
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>Gloss gallery: the lecture on shading and texturing, regenerated</title>\n\
         <style>{STYLE}</style>\n</head>\n<body>\n<header>\n\
         <h1>Shading and texturing: the lecture, regenerated</h1>\n\
         <p>Every picture on this page but the photographs was made by Gloss {version} \
         itself, not by separate illustration code: a rendered picture from the scene file \
         linked under it (a click downloads it) — run in this folder, <code>gloss render x.toml \
         -o x.png</code> gives <code>x.png</code> byte for byte — and a texture's levels by \
         <code>gloss mipmaps</code>. Each figure's <em>How these pictures were made</em> lists \
         the commands and shows the scene files. The page itself was written by <code>gloss \
         gallery -o DIR</code>.</p>\n<nav aria-label=\"Figures\">\n<ol>\n"
    );
    for m in made {
        let _ = writeln!(
            h,
            "<li><a href=\"#{}\">{}</a></li>",
            m.figure.id,
            escape(m.figure.title)
        );
    }
    h.push_str("</ol>\n</nav>\n</header>\n<main>\n");
    for (n, m) in made.iter().enumerate() {
        section(&mut h, n + 1, m, dir)?;
    }
    h.push_str("</main>\n</body>\n</html>\n");
    Ok(h)
}

fn section(h: &mut String, n: usize, m: &Made, dir: &Path) -> Result<()> {
    let f = m.figure;
    let _ = write!(
        h,
        "<section id=\"{id}\">\n<h2>{n}. {title}</h2>\n\
         <blockquote><p><strong>The lecture:</strong> {lecture}</p></blockquote>\n",
        id = f.id,
        title = escape(f.title),
        lecture = escape(f.lecture),
    );
    let class = if f.grid.is_some() { "sheet" } else { "row" };
    let _ = writeln!(h, "<figure class=\"{class}\">");
    match &f.grid {
        Some(grid) => table(h, grid, &m.pictures),
        None => {
            h.push_str("<div class=\"pictures\">\n");
            for p in &m.pictures {
                picture(h, p, false);
            }
            h.push_str("</div>\n");
        }
    }
    let _ = writeln!(h, "<figcaption>{}</figcaption>\n</figure>", f.caption);
    for note in &f.notes {
        let _ = writeln!(h, "<p class=\"note\">{note}</p>");
    }
    sources(h, &m.pictures, dir)?;
    h.push_str("</section>\n");
    Ok(())
}

/// One picture with its label and the links to the files that made it
/// (in a table cell, whose headers label it, a short link to its scene).
fn picture(h: &mut String, p: &Picture, in_table: bool) {
    let class = if p.pixelated { " class=\"pixels\"" } else { "" };
    let _ = write!(
        h,
        "<figure class=\"picture\"><a href=\"{src}\"><img src=\"{src}\" alt=\"{alt}\" \
         width=\"{w}\" height=\"{h}\"{class}></a>\n<figcaption>",
        src = escape(&p.file),
        alt = escape(&p.alt),
        w = p.shown.0,
        h = p.shown.1,
    );
    if !in_table {
        let _ = write!(h, "{}", escape(&p.label));
    }
    for (k, input) in p.inputs.iter().enumerate() {
        let text = if in_table { "scene file" } else { input };
        let _ = write!(
            h,
            "{br}<a href=\"{f}\" download>{}</a>",
            escape(text),
            br = if in_table && k == 0 { "" } else { "<br>" },
            f = escape(input)
        );
    }
    h.push_str("</figcaption></figure>\n");
}

/// The pictures as a table, row by row under the grid's headers.
fn table(h: &mut String, grid: &Grid, pictures: &[Picture]) {
    h.push_str("<table>\n<thead><tr>");
    let _ = write!(h, "<th scope=\"col\">{}</th>", escape(grid.corner));
    for c in &grid.columns {
        let _ = write!(h, "<th scope=\"col\">{}</th>", escape(c));
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    let cols = grid.columns.len().max(1);
    for (r, row) in pictures.chunks(cols).enumerate() {
        let name = grid.rows.get(r).copied().unwrap_or("");
        let _ = write!(h, "<tr><th scope=\"row\">{}</th>", escape(name));
        for p in row {
            h.push_str("<td>");
            picture(h, p, true);
            h.push_str("</td>");
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody>\n</table>\n");
}

/// The commands, and every text file they read (scene files, OBJ files),
/// each once, as the reader downloads it.
fn sources(h: &mut String, pictures: &[Picture], dir: &Path) -> Result<()> {
    h.push_str(
        "<details>\n<summary>How these pictures were made: the commands and the scene files</summary>\n<ul>\n",
    );
    let mut commands: Vec<&str> = Vec::new();
    for p in pictures {
        if !commands.contains(&p.command.as_str()) {
            commands.push(&p.command);
            let _ = writeln!(h, "<li><code>{}</code></li>", escape(&p.command));
        }
    }
    h.push_str("</ul>\n");
    let mut shown: Vec<&str> = Vec::new();
    for input in pictures.iter().flat_map(|p| &p.inputs) {
        let is_text = input.ends_with(".toml") || input.ends_with(".obj");
        if !is_text || shown.contains(&input.as_str()) {
            continue;
        }
        shown.push(input);
        let path = dir.join(input);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let _ = write!(
            h,
            "<h3><a href=\"{f}\" download>{f}</a></h3>\n<pre>{}</pre>\n",
            escape(&text),
            f = escape(input)
        );
    }
    h.push_str("</details>\n");
    Ok(())
}
