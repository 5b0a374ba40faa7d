//! `gloss profile` end to end: its numbers are the rendered frame's pixels
//! (linear against the EXR `gloss render` writes, 8-bit against its PNG),
//! its lines run where docs/profile.md says, its SVG has a polyline per
//! curve with the axes labelled, its PNG is drawn, and mistakes are errors.

mod common;

use common::{arg as s, assert_fails_naming, gloss, gloss_ok as ok, stderr};
use std::path::{Path, PathBuf};

fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("profile", test)
}

const SIZE: [&str; 4] = ["--size", "64x48", "--threads", "2"];

/// `gloss profile ARGS --csv -` (at [`SIZE`]): the header and the rows.
fn csv(args: &[&str]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut all = vec!["profile", "--csv", "-"];
    all.extend_from_slice(&SIZE);
    all.extend_from_slice(args);
    let text = ok(&all);
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>());
    (lines.next().unwrap(), lines.collect())
}

/// `gloss render ARGS` (at [`SIZE`]) to `name` in `dir`.
fn render(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut all = vec!["render", "-o", s(&out)];
    all.extend_from_slice(&SIZE);
    all.extend_from_slice(args);
    ok(&all);
    out
}

#[test]
fn the_numbers_are_the_frames_pixels_along_the_row() {
    let dir = temp_dir("row");
    let exr = image::open(render(&dir, "f.exr", &[]))
        .unwrap()
        .into_rgba32f();
    let png = image::open(render(&dir, "f.png", &[]))
        .unwrap()
        .into_rgba8();
    let (head, rows) = csv(&["--row", "30", "--channel", "rgb"]);
    assert_eq!(head, ["position", "x", "y", "R", "G", "B"]);
    assert_eq!(rows.len(), 64);
    let mut lit = 0;
    for (x, row) in rows.iter().enumerate() {
        assert_eq!(row[..3], [x.to_string(), x.to_string(), "30".to_string()]);
        let p = exr.get_pixel(x as u32, 30);
        for k in 0..3 {
            assert_eq!(
                row[3 + k].parse::<f32>().unwrap(),
                p[k],
                "x {x}, channel {k}: the EXR's value exactly"
            );
        }
        lit += usize::from(p[0] > 0.2);
    }
    assert!(lit > 5, "the row crosses the teapot");
    // The default: the linear luminance.
    let (head, rows) = csv(&["--row", "30"]);
    assert_eq!(head, ["position", "x", "y", "Y"]);
    for (x, row) in rows.iter().enumerate() {
        let p = exr.get_pixel(x as u32, 30);
        let y = 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
        assert!((row[3].parse::<f64>().unwrap() - y).abs() < 1e-6, "x {x}");
    }
    // --encoded: the PNG's bytes.
    let (_, rows) = csv(&["--row", "30", "--channel", "rgb", "--encoded"]);
    for (x, row) in rows.iter().enumerate() {
        let p = png.get_pixel(x as u32, 30);
        let got: Vec<u8> = row[3..].iter().map(|v| v.parse().unwrap()).collect();
        assert_eq!(got, p.0[..3], "x {x}");
    }
}

#[test]
fn each_varied_render_is_a_column_of_its_own_pixels() {
    let dir = temp_dir("vary");
    let (head, rows) = csv(&[
        "--row",
        "25",
        "--channel",
        "g",
        "--vary",
        "shading=constant,phong",
    ]);
    assert_eq!(
        head,
        ["position", "x", "y", "shading=constant", "shading=phong"]
    );
    for (k, mode) in ["constant", "phong"].into_iter().enumerate() {
        let exr = image::open(render(&dir, "v.exr", &["--shading", mode]))
            .unwrap()
            .into_rgba32f();
        for (x, row) in rows.iter().enumerate() {
            assert_eq!(
                row[3 + k].parse::<f32>().unwrap(),
                exr.get_pixel(x as u32, 25)[1],
                "{mode}, x {x}"
            );
        }
    }
    assert!(
        rows.iter().any(|r| r[3] != r[4]),
        "constant and Phong differ on the teapot"
    );
}

#[test]
fn columns_and_lines_run_through_the_pixels_they_name() {
    let (_, rows) = csv(&["--column", "10", "--channel", "r"]);
    assert_eq!(rows.len(), 48);
    assert_eq!(rows[47][..3], ["47", "10", "47"]);
    let (_, rows) = csv(&["--line", "63,0,0,47", "--channel", "r"]);
    assert_eq!(rows.len(), 64, "one pixel per step along the longer side");
    assert_eq!(rows[0][1..3], ["63", "0"]);
    assert_eq!(rows[63][1..3], ["0", "47"]);
    let length: f64 = rows[63][0].parse().unwrap();
    assert!(
        (length - (63f64.powi(2) + 47f64.powi(2)).sqrt()).abs() < 1e-9,
        "{length}"
    );
}

/// `text` is well-formed XML-ish text: every element closed, in order.
fn assert_balanced(text: &str) {
    let mut open: Vec<String> = Vec::new();
    for tag in text
        .split('<')
        .skip(1)
        .map(|t| t.split('>').next().unwrap())
    {
        if tag.starts_with('?') || tag.ends_with('/') {
            continue;
        }
        match tag.strip_prefix('/') {
            Some(name) => assert_eq!(
                open.pop().as_deref(),
                Some(name),
                "</{name}> closes nothing open"
            ),
            None => open.push(tag.split_whitespace().next().unwrap().to_string()),
        }
    }
    assert!(open.is_empty(), "left open: {open:?}");
    assert!(!text
        .replace("&amp;", "")
        .replace("&lt;", "")
        .replace("&gt;", "")
        .replace("&quot;", "")
        .contains('&'));
}

#[test]
fn the_svg_has_a_polyline_per_curve_and_labelled_axes() {
    let dir = temp_dir("svg");
    let svg = dir.join("p.svg");
    // A profile of row 30 of the built-in scene at 64x48 into p.svg, with `extra`.
    let plot = |extra: &[&str]| {
        let base = ["profile", "--row", "30", "-o", s(&svg), "--size", "64x48"];
        ok(&[&base[..], extra].concat())
    };
    let out = plot(&["--vary", "shading=constant,gouraud,phong"]);
    assert!(out.contains("3 curve(s) of 64 pixels"), "{out}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<?xml") && text.contains("<svg xmlns=\"http://www.w3.org/2000/svg\"")
    );
    assert_balanced(&text);
    assert_eq!(text.matches("<polyline class=\"curve\"").count(), 3);
    for label in [
        ">x along row 30 (pixels)</text>",
        ">linear luminance Y = 0.2126 R + 0.7152 G + 0.0722 B</text>",
        ">shading=gouraud</text>",
        ">the built-in scene, row 30</text>",
    ] {
        assert!(text.contains(label), "{label} not in the SVG");
    }
    // Each curve has a point per pixel.
    let first = text
        .split("<polyline class=\"curve\" points=\"")
        .nth(1)
        .unwrap();
    assert_eq!(first.split('"').next().unwrap().split(' ').count(), 64);
    // The three channels of one render, 8-bit: a fixed 0-255 axis.
    plot(&["--channel", "rgb", "--encoded"]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(text.matches("<polyline class=\"curve\"").count(), 3);
    assert!(text.contains(">250</text>") && text.contains(">8-bit R, G and B (0-255)</text>"));
}

#[test]
fn the_png_plot_is_drawn_at_its_size_with_its_curves() {
    let dir = temp_dir("png");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    let args = |out: &Path| {
        let o = [
            "profile",
            "--row",
            "30",
            "-o",
            s(out),
            "--size",
            "64x48",
            "--plot-size",
            "400x300",
        ];
        ok(&[&o[..], &["--vary", "shading=constant,phong"][..]].concat());
    };
    args(&a);
    args(&b);
    assert_eq!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        "deterministic"
    );
    let img = image::open(&a).unwrap().into_rgb8();
    assert_eq!(img.dimensions(), (400, 300));
    // The first two colours of the palette (plot.rs), each drawn.
    for colour in [[31, 119, 180], [255, 127, 14]] {
        let n = img.pixels().filter(|p| p.0 == colour).count();
        assert!(n > 50, "{colour:?}: {n} pixels");
    }
}

#[test]
fn mistakes_are_errors_naming_them() {
    let dir = temp_dir("errors");
    let out = dir.join("p.png");
    let fails = |args: &[&str], code, needle: &str| {
        let mut all = vec!["profile"];
        all.extend_from_slice(&SIZE);
        all.extend_from_slice(args);
        let o = gloss(&all);
        assert_fails_naming(&o, needle);
        assert_eq!(o.status.code(), Some(code), "{}", stderr(&o));
    };
    fails(
        &["--row", "48", "-o", s(&out)],
        1,
        "--row 48 is outside the 64x48 frame",
    );
    fails(&["--line", "0,0,64,3", "-o", s(&out)], 1, "--line 0,0,64,3");
    fails(&["--line", "0,0,6", "-o", s(&out)], 2, "--line");
    fails(
        &["--row", "1", "-o", s(&dir.join("p.jpg"))],
        1,
        "a plot is written as .png or .svg",
    );
    fails(&["-o", s(&out)], 2, "--row");
    fails(&["--row", "1"], 2, "--output <FILE>");
    fails(
        &["--row", "1", "-o", s(&out), "--vary", "size=64x48,32x24"],
        1,
        "a profile compares renders of one size",
    );
    fails(
        &[
            "--row",
            "1",
            "-o",
            s(&out),
            "--vary",
            "shading=phong,glossy",
        ],
        1,
        "shading=glossy",
    );
    assert!(!out.exists());
}
