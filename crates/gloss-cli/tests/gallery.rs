//! `gloss gallery -o DIR` (issue 14 §5): the page names only files that are
//! there; every rendered picture equals its golden; the pictures are what
//! `gloss render` makes of the scene files written beside them and what
//! `gloss mipmaps` writes, byte for byte; the lecture's numbers are in the
//! interpolation pictures; the photographs are the shared faces flipped, or
//! the page says plainly they were left out; bad input is an error.
//!
//! Goldens: `tests/golden/gallery/NAME.png`, one per rendered picture and
//! mip level (`a/b.png` is `a__b.png`). Regenerate with
//! `GLOSS_BLESS=1 cargo test -p gloss-cli --test gallery` and look at them
//! before committing. Tolerance, as the library's goldens: every channel
//! within 2/255 and at most 0.1 % of the pixels beyond 1/255 (a render is
//! deterministic on one machine; another machine's f32 rounding may move a
//! value across an 8-bit boundary). On a mismatch the test writes
//! `NAME.actual.png` and `NAME.diff.png` (|actual − golden| × 8) into
//! `target/test-output/gallery/` and names them. Two kinds of pictures have
//! no golden, being checked against their sources instead: the copies of
//! the photographs (against the shared JPEGs) and the 300² and 512² maps
//! the bump and cylinder figures read (against `gloss mipmaps`).

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{assert_fails_naming, gloss, stderr, stdout};

const MAX_DIFF: u8 = 2;
const MAX_FRACTION_ABOVE_1: f64 = 0.001;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn assets() -> PathBuf {
    std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest().join("../../../shared/assets"))
}

fn photos_dir() -> PathBuf {
    assets().join("envmaps/cube_humus_magnum_512")
}

/// The gallery, written once for every test of this file.
fn gallery() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = common::temp_dir("gallery", "page").join("gallery");
        let o = gloss(&["gallery", "-o", dir.to_str().unwrap()]);
        assert!(o.status.success(), "gloss gallery failed:\n{}", stderr(&o));
        assert!(stdout(&o).contains("index.html"), "{}", stdout(&o));
        dir
    })
}

fn page() -> String {
    std::fs::read_to_string(gallery().join("index.html")).unwrap()
}

/// The values of attribute `attr` of the page's tags `<tag …>`.
fn attributes(html: &str, tag: &str, attr: &str) -> Vec<String> {
    let open = format!("<{tag} ");
    let key = format!(" {attr}=\"");
    html.split(&open)
        .skip(1)
        .filter_map(|t| {
            let t = format!(" {}", &t[..t.find('>').unwrap_or(t.len())]);
            let v = &t[t.find(&key)? + key.len()..];
            Some(v[..v.find('"')?].replace("&amp;", "&"))
        })
        .collect()
}

fn pictures() -> Vec<String> {
    attributes(&page(), "img", "src")
}

#[test]
fn the_page_names_only_files_that_are_there() {
    let html = page();
    assert!(html.starts_with("<!DOCTYPE html>"));
    let pictures = pictures();
    assert!(pictures.len() >= 50, "only {} pictures", pictures.len());
    let alts = attributes(&html, "img", "alt");
    assert_eq!(alts.len(), pictures.len(), "an <img> without alt text");
    assert!(alts.iter().all(|a| a.len() > 10), "{alts:?}");
    let links = attributes(&html, "a", "href");
    for file in pictures
        .iter()
        .chain(links.iter().filter(|l| !l.starts_with('#')))
    {
        assert!(
            !file.contains("://") && !file.starts_with('/'),
            "{file}: the page must name its own files only"
        );
        assert!(
            gallery().join(file).is_file(),
            "the page names {file}, which is not there"
        );
    }
    // Every picture of a scene has its scene file linked and shown.
    for file in pictures.iter().filter(|f| !f.contains('/')) {
        let scene = file.replace(".png", ".toml");
        assert!(links.contains(&scene), "{file}: no link to {scene}");
        let text = std::fs::read_to_string(gallery().join(&scene)).unwrap();
        let first = text
            .lines()
            .next()
            .unwrap()
            .replace('\'', "&#39;")
            .replace('"', "&quot;");
        assert!(html.contains(&first), "{scene} is not shown on the page");
    }
    // The figures the issue asks for, by their anchors.
    for id in [
        "shading",
        "closeup",
        "mach-bands",
        "interpolation",
        "checker",
        "two-part",
        "magnification",
        "minification",
        "mip-chain",
        "filtering",
        "bump",
        "environment-photos",
        "environment-scene",
        "environment-cylinder",
    ] {
        assert!(
            html.contains(&format!("<section id=\"{id}\">")),
            "no figure {id}"
        );
    }
    // The 4 × 4 sheet: every surface with every O-mapping.
    let sheet = pictures
        .iter()
        .filter(|p| p.starts_with("two-part-"))
        .count();
    assert_eq!(sheet, 16);
}

/// Compares `actual` (`w`×`h` RGBA) with the golden `name`, or blesses it.
fn check_golden(name: &str, (w, h): (u32, u32), actual: &[u8]) -> Result<(), String> {
    let golden_dir = manifest().join("tests/golden/gallery");
    let path = golden_dir.join(format!("{name}.png"));
    if std::env::var_os("GLOSS_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(&golden_dir).unwrap();
        gloss::output::save_rgba8(&path, w, h, actual).unwrap();
        eprintln!("blessed {}", path.display());
        return Ok(());
    }
    let (gw, gh, golden) = gloss::output::load_rgba8(&path).map_err(|e| {
        format!(
            "{name}: no golden {} ({e}); bless with GLOSS_BLESS=1",
            path.display()
        )
    })?;
    if (gw, gh) != (w, h) {
        return Err(format!("{name}: {w}x{h}, its golden {gw}x{gh}"));
    }
    let mut diff = vec![255u8; actual.len()];
    let (mut worst, mut above_1) = (0u8, 0usize);
    for (i, (a, g)) in actual
        .chunks_exact(4)
        .zip(golden.chunks_exact(4))
        .enumerate()
    {
        let d = (0..3).map(|k| a[k].abs_diff(g[k])).max().unwrap();
        worst = worst.max(d);
        above_1 += usize::from(d > 1);
        for k in 0..3 {
            diff[i * 4 + k] = a[k].abs_diff(g[k]).saturating_mul(8);
        }
    }
    let fraction = above_1 as f64 / (w * h) as f64;
    if worst <= MAX_DIFF && fraction <= MAX_FRACTION_ABOVE_1 {
        return Ok(());
    }
    let out = manifest().join("../../target/test-output/gallery");
    std::fs::create_dir_all(&out).unwrap();
    let out = out.canonicalize().unwrap_or(out);
    let (actual_path, diff_path) = (
        out.join(format!("{name}.actual.png")),
        out.join(format!("{name}.diff.png")),
    );
    gloss::output::save_rgba8(&actual_path, w, h, actual).unwrap();
    gloss::output::save_rgba8(&diff_path, w, h, &diff).unwrap();
    Err(format!(
        "{name}: differs from {}: largest difference {worst}/255 (allowed {MAX_DIFF}), {:.3} % \
         of the pixels beyond 1/255 (allowed {:.1} %); actual {}, difference (x8) {}; if the \
         change is intended, re-bless with GLOSS_BLESS=1",
        path.display(),
        fraction * 100.0,
        MAX_FRACTION_ABOVE_1 * 100.0,
        actual_path.display(),
        diff_path.display()
    ))
}

/// The pictures checked against their sources instead of a golden.
fn has_no_golden(file: &str) -> bool {
    ["photos/", "bump-map/", "cylinder-map/"]
        .iter()
        .any(|d| file.starts_with(d))
}

#[test]
fn every_rendered_picture_equals_its_golden() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for file in pictures().iter().filter(|f| !has_no_golden(f)) {
        let (w, h, rgba) = gloss::output::load_rgba8(&gallery().join(file)).unwrap();
        let name = file.trim_end_matches(".png").replace('/', "__");
        if let Err(e) = check_golden(&name, (w, h), &rgba) {
            failures.push(e);
        }
        checked += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(checked >= 45, "only {checked} goldens checked");
    // A golden for every picture there is, and no stale one for a picture
    // the gallery no longer makes (the photographs' picture aside, which
    // is made only where the photographs are).
    let named: Vec<String> = pictures()
        .iter()
        .map(|f| f.trim_end_matches(".png").replace('/', "__"))
        .collect();
    for e in std::fs::read_dir(manifest().join("tests/golden/gallery"))
        .unwrap()
        .flatten()
    {
        let stem = e.path().file_stem().unwrap().to_string_lossy().into_owned();
        assert!(
            named.contains(&stem) || stem == "environment-photos",
            "tests/golden/gallery/{stem}.png is for no picture of the gallery"
        );
    }
}

/// `gloss render SCENE -o OUT` from another folder gives the gallery's
/// picture byte for byte, for scenes that read no file, an OBJ file and a
/// map beside them.
#[test]
fn a_picture_is_what_gloss_render_makes_of_the_scene_file_beside_it() {
    let out = common::temp_dir("gallery", "render");
    for stem in [
        "shading-phong",
        "interpolation-edge",
        "environment-cylinder",
        "two-part-box-reflection",
    ] {
        let made = out.join(format!("{stem}.png"));
        let scene = gallery().join(format!("{stem}.toml"));
        let o = gloss(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            made.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{stem}: {}", stderr(&o));
        let a = std::fs::read(&made).unwrap();
        let b = std::fs::read(gallery().join(format!("{stem}.png"))).unwrap();
        assert!(
            a == b,
            "{stem}.png is not what gloss render makes of {stem}.toml"
        );
    }
}

/// The mip chains and maps are `gloss mipmaps`' files, byte for byte.
#[test]
fn the_maps_are_what_gloss_mipmaps_writes() {
    let out = common::temp_dir("gallery", "mipmaps");
    for (dir, procedural, size) in [
        ("mip-chain", "checker", "256"),
        ("bump-map", "lecture_bump", "300"),
        ("cylinder-map", "uv_grid", "512"),
    ] {
        let to = out.join(dir);
        let o = gloss(&[
            "mipmaps",
            "--procedural",
            procedural,
            "--size",
            size,
            "-o",
            to.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{dir}: {}", stderr(&o));
        let mut files = 0;
        for e in std::fs::read_dir(&to).unwrap().flatten() {
            let name = e.file_name();
            let a = std::fs::read(e.path()).unwrap();
            let b = std::fs::read(gallery().join(dir).join(&name)).unwrap();
            assert!(
                a == b,
                "{dir}/{}: not what gloss mipmaps writes",
                name.to_string_lossy()
            );
            files += 1;
        }
        assert!(files >= 10, "{dir}: {files} files");
    }
    // The chain down to 1 × 1, every level on the page.
    let chain: Vec<String> = pictures()
        .into_iter()
        .filter(|p| p.starts_with("mip-chain/"))
        .collect();
    assert_eq!(chain.len(), 9, "{chain:?}");
    assert!(chain[8].ends_with("level_08_1x1.png"), "{chain:?}");
}

/// The lecture's worked examples: Ip = 1355/11 = 123.18 at (10, 15) of the
/// edge example and 171.125 at (15, 5) of the row example, as linear bytes,
/// quoted by the page from the pictures.
#[test]
fn the_interpolation_pictures_hold_the_lectures_numbers() {
    for (stem, (x, y), byte) in [
        ("interpolation-edge", (10, 15), 123u8),
        ("interpolation-row", (15, 5), 171),
    ] {
        let (w, _, rgba) =
            gloss::output::load_rgba8(&gallery().join(format!("{stem}.png"))).unwrap();
        let i = ((y * w + x) * 4) as usize;
        assert_eq!(&rgba[i..i + 3], &[byte; 3], "{stem} ({x}, {y})");
        assert!(
            page().contains(&format!("pixel ({x}, {y}) = {byte}")),
            "{stem}"
        );
    }
}

/// With the shared photographs: their six faces, flipped top to bottom,
/// and the teapot that reflects them. Without: SKIPPED.
#[test]
fn the_photographs_are_the_shared_faces_flipped() {
    if !photos_dir().is_dir() {
        println!(
            "SKIPPED: the_photographs_are_the_shared_faces_flipped because the shared photographs \
             ({}) are missing (set GLOSS_ASSETS)",
            photos_dir().display()
        );
        return;
    }
    let pictures = pictures();
    assert!(pictures.contains(&"environment-photos.png".to_string()));
    for (name, file) in [
        ("px", "+x"),
        ("nx", "-x"),
        ("py", "+y"),
        ("ny", "-y"),
        ("pz", "+z"),
        ("nz", "-z"),
    ] {
        let copy = format!("photos/{name}.png");
        assert!(pictures.contains(&copy), "{copy} is not on the page");
        let source = image::open(photos_dir().join(format!("{file}.jpg")))
            .unwrap()
            .flipv()
            .to_rgba8();
        let (w, h, rgba) = gloss::output::load_rgba8(&gallery().join(&copy)).unwrap();
        assert_eq!((w, h), source.dimensions());
        let worst = rgba
            .iter()
            .zip(source.as_raw())
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap();
        // The same JPEG decoder, the pixels through linear f32 and back.
        assert!(
            worst <= 1,
            "{copy}: up to {worst}/255 from {file}.jpg flipped"
        );
    }
    assert!(
        page().contains("CC BY 3.0"),
        "the photographs' licence is not named"
    );
}

/// Without photographs the gallery is still made, and the figure says what
/// it left out and why; a folder given by --photos that holds no cube map
/// is an error naming it.
#[test]
fn without_photographs_the_page_says_so() {
    let dir = common::temp_dir("gallery", "no-photos");
    let out = dir.join("g");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gloss"))
        .args(["gallery", "-o", out.to_str().unwrap()])
        .env("GLOSS_ASSETS", dir.join("nothing-here"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        html.contains("Left out:"),
        "the page does not say what it left out"
    );
    assert!(
        html.contains("nothing-here"),
        "the page does not say where it looked"
    );
    assert!(!html.contains("environment-photos.png"));
    assert!(!out.join("photos").exists());

    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = gloss(&[
        "gallery",
        "-o",
        out.to_str().unwrap(),
        "--photos",
        empty.to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "empty");
    let (missing, elsewhere) = (dir.join("missing"), dir.join("elsewhere"));
    let o = gloss(&[
        "gallery",
        "-o",
        elsewhere.to_str().unwrap(),
        "--photos",
        missing.to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "missing: no such folder");
    assert!(
        !elsewhere.exists(),
        "a failed gallery left its folder behind"
    );
}

#[test]
fn an_output_that_is_a_file_is_an_error() {
    let dir = common::temp_dir("gallery", "file");
    let file = dir.join("taken");
    std::fs::write(&file, "x").unwrap();
    let o = gloss(&["gallery", "-o", file.to_str().unwrap()]);
    assert_fails_naming(&o, "taken");
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
}
