//! Every OBJ under the shared assets that loads also RENDERS, through the
//! scene-file path a user takes (MTL materials, normals made where missing),
//! in every shading mode: something is drawn, every pixel is finite, and
//! the object is in the middle of the picture. Files that fail to load are
//! covered by `geometry_obj.rs` (each with its expected error).

use std::path::{Path, PathBuf};

use gloss::obj;
use gloss::scene_file::{from_str, Format};
use gloss::Renderer;

fn assets() -> Option<PathBuf> {
    let dir = std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets"));
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "SKIPPED: assets_render because the test assets ({}) are missing (set GLOSS_ASSETS)",
            dir.display()
        );
        None
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
            out.push(p);
        }
    }
}

#[test]
fn every_loadable_asset_obj_renders_in_every_mode() {
    let Some(dir) = assets() else { return };
    let mut files = Vec::new();
    for sub in [
        "spot",
        "obj2gltf-specs",
        "tinyobjloader-models",
        "assimp-obj",
    ] {
        walk(&dir.join(sub), &mut files);
    }
    assert!(
        files.len() >= 20,
        "only {} OBJ files found under {}",
        files.len(),
        dir.display()
    );
    let renderer = Renderer::new(2).unwrap();
    let mut rendered = 0;
    for file in &files {
        let Ok(loaded) = obj::load(file) else {
            continue;
        };
        let Some((lo, hi)) = loaded.mesh.bounds() else {
            continue;
        };
        if loaded.mesh.triangles.is_empty() {
            continue;
        }
        // A camera that frames the bounding sphere from a corner.
        let c = (lo + hi) * 0.5;
        let r = ((hi - lo).length() * 0.5).max(1e-3);
        let eye = c + glam::Vec3::new(1.0, 0.8, 1.3).normalize() * r * 3.0;
        for shading in ["constant", "gouraud", "phong"] {
            let text = format!(
                "[render]\nwidth = 64\nheight = 64\nbackground = [0, 0, 0, 0]\n\
                 [camera]\neye = [{}, {}, {}]\ntarget = [{}, {}, {}]\nfov = 45\nnear = {}\nfar = {}\n\
                 [[lights]]\ntype = \"ambient\"\nintensity = 0.2\n\
                 [[lights]]\ntype = \"directional\"\ndirection = [-1, -1, -1]\n\
                 [[objects]]\nmesh = {:?}\nshading = \"{shading}\"\ncull = \"none\"\n",
                eye.x, eye.y, eye.z, c.x, c.y, c.z, r * 0.05, r * 10.0, file.display().to_string()
            );
            let scene = from_str(&text, Format::Toml, &dir.join("generated.toml"))
                .unwrap_or_else(|e| panic!("{}: the scene does not load: {e}", file.display()))
                .scene;
            let frame = renderer
                .render(&scene)
                .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            let drawn: Vec<_> = frame.color.iter().filter(|p| p[3] > 0.0).collect();
            assert!(
                !drawn.is_empty(),
                "{} ({shading}): nothing drawn",
                file.display()
            );
            assert!(
                drawn.iter().all(|p| p.iter().all(|v| v.is_finite())),
                "{} ({shading}): a non-finite pixel",
                file.display()
            );
            // The centre of the bounding box projects to the centre of the image:
            // some pixel within the middle half is drawn.
            let mid = (16..48)
                .flat_map(|y| (16..48).map(move |x| (x, y)))
                .any(|(x, y)| frame.pixel(x, y)[3] > 0.0);
            assert!(
                mid,
                "{} ({shading}): nothing near the image centre",
                file.display()
            );
        }
        rendered += 1;
    }
    println!(
        "rendered {rendered} of {} asset OBJ files in 3 modes",
        files.len()
    );
    assert!(rendered >= 15, "only {rendered} asset files rendered");
}
