//! `gloss compare` end to end: the sheet's layout (docs/compare.md), each
//! picture byte for byte what `gloss render` writes with the same option,
//! the labels drawn, the zoom inset, scene keys set by path, and errors
//! that name the key, value or rectangle.

mod common;

use common::{arg as s, assert_fails_naming, gloss, gloss_ok as ok, rgba, stderr, BALL_SCENE};
use image::{Rgba, RgbaImage};
use std::path::{Path, PathBuf};

/// The layout of docs/compare.md.
const PAD: u32 = 10;
const HEADER: u32 = 30;
const WHITE: Rgba<u8> = Rgba([255, 255, 255, 255]);

fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("compare", test)
}

fn open(p: &Path) -> RgbaImage {
    image::open(p).unwrap().into_rgba8()
}

/// The `w`×`h` pixels of `img` from (`x`, `y`).
fn crop(img: &RgbaImage, (x, y): (u32, u32), (w, h): (u32, u32)) -> RgbaImage {
    image::imageops::crop_imm(img, x, y, w, h).to_image()
}

/// `gloss render` with `args`, as RGBA bytes.
fn render(dir: &Path, args: &[&str]) -> RgbaImage {
    let out = dir.join("render.png");
    let mut all = vec!["render", "-o", s(&out)];
    all.extend_from_slice(args);
    ok(&all);
    let img = open(&out);
    assert_eq!(rgba(&out), img.as_raw().clone());
    img
}

/// The picture origins stdout reports, in order: "  LABEL: WxH at X,Y".
fn origins(out: &str) -> Vec<(u32, u32)> {
    out.lines()
        .filter_map(|l| l.rsplit_once(" at "))
        .map(|(_, xy)| {
            let (x, y) = xy.split_once(',').unwrap();
            (x.trim().parse().unwrap(), y.trim().parse().unwrap())
        })
        .collect()
}

#[test]
fn a_row_has_the_documented_layout_and_each_picture_is_the_render() {
    let dir = temp_dir("row");
    let sheet = dir.join("sheet.png");
    let base = ["--size", "64x48", "--threads", "2", "--shadows", "off"];
    let mut args = vec![
        "compare",
        "-o",
        s(&sheet),
        "--vary",
        "shading=constant,gouraud,phong",
    ];
    args.extend_from_slice(&base);
    let out = ok(&args);
    let img = open(&sheet);
    assert_eq!(img.dimensions(), (PAD + 3 * (64 + PAD), HEADER + 48 + PAD));
    let at = origins(&out);
    assert_eq!(at, [(10, 30), (84, 30), (158, 30)], "{out}");
    let mut headers = Vec::new();
    for (k, mode) in ["constant", "gouraud", "phong"].into_iter().enumerate() {
        let mut r = base.to_vec();
        r.extend_from_slice(&["--shading", mode]);
        let picture = render(&dir, &r);
        assert!(
            crop(&img, at[k], (64, 48)) == picture,
            "the {mode} picture is not what gloss render --shading {mode} writes"
        );
        // Its label: ink in the band above it, and a different label each.
        let band = crop(&img, (at[k].0, 0), (64, HEADER));
        assert!(
            band.pixels().filter(|p| **p != WHITE).count() > 40,
            "no label above {mode}"
        );
        headers.push(band);
    }
    assert!(headers[0] != headers[1] && headers[1] != headers[2]);
    // The margins are paper.
    for (x, y) in [(5, 40), (79, 60), (231, 87), (100, 80)] {
        assert_eq!(*img.get_pixel(x, y), WHITE, "{x},{y}");
    }
    // The same command, the same bytes.
    let again = dir.join("again.png");
    args[2] = s(&again);
    ok(&args);
    assert_eq!(
        std::fs::read(&sheet).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

#[test]
fn a_grid_puts_the_first_key_across_and_the_second_down() {
    let dir = temp_dir("grid");
    let sheet = dir.join("grid.png");
    let out = ok(&[
        "compare",
        "-o",
        s(&sheet),
        "--size",
        "48x36",
        "--threads",
        "2",
        "--vary",
        "shading=constant,phong",
        "--vary",
        "samples=1,4",
    ]);
    let at = origins(&out);
    assert_eq!(at.len(), 4, "{out}");
    let left = at[0].0 - PAD;
    assert!(left > 40, "a band for the row labels: {left}");
    assert_eq!(at[1], (left + PAD + 48 + PAD, HEADER));
    assert_eq!(at[2], (left + PAD, HEADER + 36 + PAD));
    let img = open(&sheet);
    assert_eq!(
        img.dimensions(),
        (left + PAD + 2 * (48 + PAD), HEADER + 2 * (36 + PAD))
    );
    let want = [
        ("constant", "1"),
        ("phong", "1"),
        ("constant", "4"),
        ("phong", "4"),
    ];
    for (k, (mode, n)) in want.into_iter().enumerate() {
        let picture = render(
            &dir,
            &["--size", "48x36", "--shading", mode, "--samples", n],
        );
        assert!(
            crop(&img, at[k], (48, 36)) == picture,
            "{mode}, {n} samples"
        );
    }
    // Row labels: ink left of each row, a different text each.
    let row = |y| crop(&img, (0, y), (left, 36));
    let (r0, r1) = (row(at[0].1), row(at[2].1));
    assert!(r0.pixels().any(|p| *p != WHITE) && r0 != r1);
}

#[test]
fn a_scene_key_set_by_path_is_the_scene_file_saying_so() {
    let dir = temp_dir("scene-key");
    let scene = dir.join("ball.toml");
    std::fs::write(&scene, BALL_SCENE).unwrap();
    let sheet = dir.join("kd.png");
    // The ball has no material table: the path makes it.
    let out = ok(&[
        "compare",
        s(&scene),
        "-o",
        s(&sheet),
        "--vary",
        "objects.ball.material.kd=[1, 0, 0],[0,0,1]",
    ]);
    assert!(
        out.contains("objects.ball.material.kd=[1, 0, 0]: 64x48 at 10,30"),
        "{out}"
    );
    let img = open(&sheet);
    for (k, kd) in ["[1, 0, 0]", "[0, 0, 1]"].into_iter().enumerate() {
        let changed = dir.join(format!("kd{k}.toml"));
        let text = format!("{BALL_SCENE}material = {{ kd = {kd} }}\n");
        std::fs::write(&changed, text).unwrap();
        let picture = render(&dir, &[s(&changed)]);
        let cell = crop(&img, (PAD + k as u32 * (64 + PAD), HEADER), (64, 48));
        assert!(
            cell == picture,
            "kd = {kd}: not the picture of the file with that key"
        );
        let centre = cell.get_pixel(32, 24);
        assert!(
            centre[2 * k] > 100 && centre[2 - 2 * k] < 60,
            "{kd}: {centre:?}"
        );
    }
}

#[test]
fn a_zoom_inset_magnifies_the_rectangle_outlined_in_the_picture() {
    let dir = temp_dir("zoom");
    let sheet = dir.join("zoom.png");
    let (x, y, w, h) = (20u32, 10u32, 16u32, 12u32);
    ok(&[
        "compare",
        "-o",
        s(&sheet),
        "--size",
        "64x48",
        "--vary",
        "shading=constant,phong",
        "--zoom",
        "20,10,16,12",
    ]);
    let img = open(&sheet);
    // k = min(64 / 16, 48 / 12) = 4: insets of 64x48 under the pictures.
    let k = 4;
    assert_eq!(
        img.dimensions(),
        (PAD + 2 * (64 + PAD), HEADER + 48 + PAD + h * k + PAD)
    );
    for (i, mode) in ["constant", "phong"].into_iter().enumerate() {
        let picture = render(&dir, &["--size", "64x48", "--shading", mode]);
        let (cx, cy) = (PAD + i as u32 * (64 + PAD), HEADER);
        let ring = |px: u32, py: u32| {
            let (inx, iny) = ((x - 1..=x + w).contains(&px), (y - 1..=y + h).contains(&py));
            inx && iny && !((x..x + w).contains(&px) && (y..y + h).contains(&py))
        };
        let mut outlined = 0;
        for (px, py, p) in picture.enumerate_pixels() {
            let on_sheet = img.get_pixel(cx + px, cy + py);
            match ring(px, py) {
                true => outlined += usize::from(on_sheet.0 == [255, 128, 0, 255]),
                false => assert_eq!(on_sheet, p, "{mode} at {px},{py}"),
            }
        }
        assert_eq!(
            outlined,
            2 * (w + 2 + h) as usize,
            "the outline around the rectangle"
        );
        let inset = crop(&img, (cx + (64 - w * k) / 2, cy + 48 + PAD), (w * k, h * k));
        for (ix, iy, p) in inset.enumerate_pixels() {
            assert_eq!(
                p,
                picture.get_pixel(x + ix / k, y + iy / k),
                "inset {ix},{iy}"
            );
        }
    }
}

/// `gloss compare ARGS` fails with exit code `code`, naming `needle`.
fn fails(args: &[&str], code: i32, needle: &str) {
    let o = gloss(args);
    assert_fails_naming(&o, needle);
    assert_eq!(
        o.status.code(),
        Some(code),
        "gloss {}: {}",
        args.join(" "),
        stderr(&o)
    );
}

#[test]
fn a_bad_key_value_or_zoom_is_an_error_naming_it() {
    let dir = temp_dir("errors");
    let out = dir.join("x.png");
    let scene = dir.join("ball.toml");
    std::fs::write(&scene, BALL_SCENE).unwrap();
    let (o, sc) = (s(&out), s(&scene));
    let small = ["--size", "32x24"];
    let run = |extra: &[&str], code, needle| {
        let mut args = vec!["compare", "-o", o];
        args.extend_from_slice(&small);
        args.extend_from_slice(extra);
        fails(&args, code, needle);
    };
    run(&["--vary", "shadng=phong"], 1, "unknown key 'shadng'");
    run(&["--vary", "samples=4,3"], 1, "samples=3");
    run(&["--vary", "shading=phong,shiny"], 1, "shading=shiny");
    run(&["--vary", "shading"], 1, "'shading' is not KEY=V1,V2");
    run(
        &["--vary", "objects.0.material.kd=1"],
        1,
        "the built-in scene",
    );
    run(
        &[sc, "--vary", "objects.3.material.kd=1"],
        1,
        "objects has 1 entries",
    );
    run(
        &[sc, "--vary", "objects.0.material.kd=bright"],
        1,
        "objects[0].material.kd",
    );
    run(
        &[sc, "--vary", "objects.0.materal.kd=1"],
        1,
        "did you mean \"material\"",
    );
    run(
        &["--vary", "shading=phong", "--zoom", "30,20,4,8"],
        1,
        "--zoom: 30,20,4,8 reaches outside the 32x24 picture",
    );
    run(&["--vary", "shading=phong", "--zoom", "1,2,3"], 2, "--zoom");
    run(
        &[
            "--vary",
            "shading=phong",
            "--vary",
            "samples=1",
            "--vary",
            "cull=none",
        ],
        1,
        "one (a row) or two (a grid)",
    );
    let wide = [
        "compare",
        "-o",
        o,
        "--size",
        "9000x100",
        "--vary",
        "shading=constant,phong",
    ];
    fails(&wide, 1, "a contact sheet of 18030x140 pixels");
    let jpg = dir.join("x.jpg");
    fails(
        &["compare", "-o", s(&jpg), "--vary", "shading=phong"],
        1,
        "a contact sheet is a PNG",
    );
    assert!(!out.exists(), "nothing written");
}
