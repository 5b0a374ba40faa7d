//! Loaders read through a resolver: a scene held wholly in memory (scene
//! file, OBJ, MTL, texture, cube faces, glTF with its buffer and image)
//! loads and renders to exactly the frame of the same files on disk, and a
//! file the memory does not hold is an error naming it.

use std::path::{Path, PathBuf};

use crate::common::fresh_dir;
use gloss::resolve::Memory;
use gloss::scene_file::{self, Format};
use gloss::{Framebuffer, Renderer};

const OBJ: &str = "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl checker\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
const MTL: &str = "newmtl checker\nKd 1 1 1\nKs 0.2 0.2 0.2\nNs 20\nmap_Kd tex/check.png\n";

fn scene_toml(with_gltf: bool) -> String {
    let mut s = String::from(
        "[render]\nwidth = 96\nheight = 64\nenvironment = { cube = \"sky/\" }\n\
         [camera]\neye = [0, 0, 4]\ntarget = [0, 0, 0]\nfov = 50\n\
         [[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\n\
         [[objects]]\nname = \"quad\"\nmesh = \"models/quad.obj\"\nshading = \"phong\"\n\
         reflection = { environment = { cube = \"sky/\" }, reflectivity = 0.3 }\n",
    );
    if with_gltf {
        s.push_str(
            "[[objects]]\nname = \"box\"\nmesh = \"box/BoxTextured.gltf\"\n\
             transform = { translate = [1.2, 0.6, 0.5], scale = 0.6 }\n",
        );
    }
    s
}

/// The files of the test scene: (path relative to the scene's folder, bytes).
fn files(dir: &Path, with_gltf: Option<&Path>) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = vec![
        (
            PathBuf::from("scene.toml"),
            scene_toml(with_gltf.is_some()).into_bytes(),
        ),
        (PathBuf::from("models/quad.obj"), OBJ.as_bytes().to_vec()),
        (PathBuf::from("models/quad.mtl"), MTL.as_bytes().to_vec()),
    ];
    // PNGs made by the library's own writer, in a scratch folder.
    let png = |name: &str, w: u32, h: u32, f: &dyn Fn(u32, u32) -> [u8; 4]| -> Vec<u8> {
        let mut rgba = Vec::new();
        for y in 0..h {
            for x in 0..w {
                rgba.extend_from_slice(&f(x, y));
            }
        }
        let p = dir.join(format!("scratch-{name}.png"));
        gloss::output::save_rgba8(&p, w, h, &rgba).unwrap();
        std::fs::read(&p).unwrap()
    };
    let check = png("check", 8, 8, &|x, y| {
        if (x + y) % 2 == 0 {
            [230, 40, 40, 255]
        } else {
            [40, 40, 230, 255]
        }
    });
    out.push((PathBuf::from("models/tex/check.png"), check));
    for (k, face) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
        let c = [40 * k as u8, 255 - 30 * k as u8, 90, 255];
        out.push((
            PathBuf::from(format!("sky/{face}.png")),
            png(face, 4, 4, &|_, _| c),
        ));
    }
    if let Some(gltf) = with_gltf {
        for name in ["BoxTextured.gltf", "BoxTextured0.bin", "CesiumLogoFlat.png"] {
            out.push((
                PathBuf::from("box").join(name),
                std::fs::read(gltf.join(name)).unwrap(),
            ));
        }
    }
    out
}

fn render(scene: &gloss::Scene) -> Framebuffer {
    Renderer::new(2).unwrap().render(scene).unwrap()
}

fn same_bits(a: &Framebuffer, b: &Framebuffer) -> bool {
    a.color
        .iter()
        .flatten()
        .map(|v| v.to_bits())
        .eq(b.color.iter().flatten().map(|v| v.to_bits()))
        && a.depth
            .iter()
            .map(|v| v.to_bits())
            .eq(b.depth.iter().map(|v| v.to_bits()))
}

fn check_memory_equals_disk(test: &str, gltf: Option<&Path>) {
    let dir = fresh_dir("suite", test);
    let disk_root = dir.join("disk");
    let mut memory = Memory::new();
    for (rel, bytes) in files(&dir, gltf) {
        let p = disk_root.join(&rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, &bytes).unwrap();
        memory.insert(Path::new("mem").join(&rel), bytes);
    }
    let on_disk = scene_file::load(&disk_root.join("scene.toml")).unwrap_or_else(|e| panic!("{e}"));
    let in_memory =
        scene_file::load_in(&memory, Path::new("mem/scene.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(on_disk.warnings, Vec::<String>::new());
    assert_eq!(in_memory.warnings, Vec::<String>::new());
    let s = &in_memory.scene;
    assert_eq!(s.objects.len(), on_disk.scene.objects.len());
    let m = &s.objects[0].materials[0];
    assert!(
        m.diffuse_map.is_some(),
        "the MTL's map_Kd came through the resolver"
    );
    assert!(m.reflection.is_some() && s.settings.environment.is_some());
    let (a, b) = (render(&on_disk.scene), render(s));
    let drawn = a.depth.iter().filter(|&&d| d < 1.0).count();
    assert!(drawn > 1000, "only {drawn} pixels drawn");
    assert!(
        same_bits(&a, &b),
        "the frame from memory differs from the frame from disk"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_scene_in_memory_renders_as_the_same_files_on_disk() {
    check_memory_equals_disk("memory-scene", None);
}

#[test]
fn a_scene_with_a_gltf_in_memory_renders_as_on_disk() {
    let assets = assets_or_skip!("a_scene_with_a_gltf_in_memory_renders_as_on_disk");
    check_memory_equals_disk("memory-gltf", Some(&assets.join("gltf/BoxTextured/glTF")));
}

#[test]
fn a_file_missing_from_memory_is_an_error_naming_it() {
    let mut memory = Memory::new();
    memory.insert("s/scene.toml", scene_toml(false).into_bytes());
    memory.insert("s/models/quad.obj", OBJ.as_bytes().to_vec());
    let e = scene_file::load_in(&memory, Path::new("s/scene.toml")).unwrap_err();
    let msg = e.to_string();
    // The first file missing is the background's cube faces.
    assert!(msg.contains("s/scene.toml") && msg.contains("sky"), "{msg}");
    // Without the environment, the OBJ loads and its MTL is a warning.
    let text = scene_toml(false).replace("environment = { cube = \"sky/\" }\n", "");
    let text = text.replace(
        "reflection = { environment = { cube = \"sky/\" }, reflectivity = 0.3 }\n",
        "",
    );
    let loaded = scene_file::from_str_in(&memory, &text, Format::Toml, Path::new("s/scene.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("quad.mtl") && w.contains("not found")),
        "{:?}",
        loaded.warnings
    );
}
