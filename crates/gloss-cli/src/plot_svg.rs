//! A plot's shapes (plot.rs) as an SVG document: rectangles, polylines
//! (with their class: curve, axis, grid, tick, legend) and text in DejaVu
//! Sans, the font the PNG is drawn with, where the viewer has it.

use std::fmt::Write as _;

use crate::plot::{Align, Shape};

/// A number of pixels, to two decimals, without trailing zeros.
fn n(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" => "0".to_string(),
        _ => s.to_string(),
    }
}

fn rgb(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// `t` with XML's special characters escaped.
fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The SVG document of `shapes` on a `w`×`h` canvas.
pub fn render(shapes: &[Shape], (w, h): (u32, u32)) -> String {
    let mut out = String::new();
    let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Verdana, sans-serif">"#
    );
    for s in shapes {
        let _ = match s {
            Shape::Rect { at, size, fill } => writeln!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
                n(at.0),
                n(at.1),
                n(size.0),
                n(size.1),
                rgb(*fill)
            ),
            Shape::Polyline {
                class,
                points,
                colour,
                width,
            } => {
                let pts: Vec<String> = points
                    .iter()
                    .map(|p| format!("{},{}", n(p.0), n(p.1)))
                    .collect();
                writeln!(
                    out,
                    r#"<polyline class="{class}" points="{}" fill="none" stroke="{}" stroke-width="{}" stroke-linejoin="round"/>"#,
                    pts.join(" "),
                    rgb(*colour),
                    n(*width)
                )
            }
            Shape::Text {
                text,
                at,
                size,
                colour,
                align,
                upright,
            } => {
                let anchor = match align {
                    Align::Start => "start",
                    Align::Middle => "middle",
                    Align::End => "end",
                };
                let turn = match upright {
                    true => format!(r#" transform="rotate(-90 {} {})""#, n(at.0), n(at.1)),
                    false => String::new(),
                };
                writeln!(
                    out,
                    r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{anchor}"{turn}>{}</text>"#,
                    n(at.0),
                    n(at.1),
                    n(*size as f64),
                    rgb(*colour),
                    escape(text)
                )
            }
        };
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_become_elements() {
        let shapes = [
            Shape::Polyline {
                class: "curve",
                points: vec![(0.0, 1.5), (2.25, -0.0)],
                colour: [255, 0, 16],
                width: 1.5,
            },
            Shape::Text {
                text: "a < b & \"c\"".into(),
                at: (3.0, 4.0),
                size: 12.0,
                colour: [0, 0, 0],
                align: Align::End,
                upright: true,
            },
        ];
        let svg = render(&shapes, (10, 20));
        assert!(svg.contains(r#"width="10" height="20""#), "{svg}");
        assert!(svg.contains(r##"<polyline class="curve" points="0,1.5 2.25,0" fill="none" stroke="#ff0010" stroke-width="1.5""##), "{svg}");
        assert!(svg.contains(r#"text-anchor="end" transform="rotate(-90 3 4)">a &lt; b &amp; &quot;c&quot;</text>"#), "{svg}");
        assert!(svg.trim_end().ends_with("</svg>"));
    }
}
