//! The scene's memory budget (issue 18 §2, docs/robustness.md "Budgets"):
//! the `[render] memory_limit` key and its sizes, the caller's override,
//! and each estimate refusing, at its key, before anything is allocated
//! (the bomb corpus itself runs in crates/gloss-cli/tests/bombs.rs).

use std::path::Path;

use gloss::resolve::Memory;
use gloss::scene_file::{self, Format};
use gloss::Shape;

fn parse(text: &str) -> gloss::Result<scene_file::SceneDescription> {
    scene_file::parse(text, Format::Toml, Path::new("s.toml"))
}

fn load(text: &str) -> gloss::Result<scene_file::LoadedScene> {
    scene_file::from_str(text, Format::Toml, Path::new("s.toml"))
}

#[test]
fn memory_limit_reads_bytes_and_sizes_with_units() {
    let limit = |v: &str| parse(&format!("[render]\nmemory_limit = {v}\n")).map(|d| d.memory_limit);
    assert_eq!(limit("536870912").unwrap(), 512 << 20);
    assert_eq!(limit("\"512 MiB\"").unwrap(), 512 << 20);
    assert_eq!(limit("\"1.5 GiB\"").unwrap(), 3 << 29);
    assert_eq!(limit("\"2 GB\"").unwrap(), 2_000_000_000);
    assert_eq!(
        parse("").unwrap().memory_limit,
        gloss::limit::DEFAULT_MEMORY_LIMIT
    );
    for (bad, words) in [
        ("\"12 parsecs\"", "unknown unit"),
        ("0", "must be between"),
        ("-5", "must be between"),
        ("true", "a number of bytes"),
    ] {
        let e = limit(bad).unwrap_err().to_string();
        assert!(
            e.starts_with("s.toml:2:16: render.memory_limit"),
            "{bad}: {e}"
        );
        assert!(e.contains(words), "{bad}: {e}");
    }
}

#[test]
fn a_shape_over_the_budget_is_refused_at_its_key_before_it_is_built() {
    let text = "[render]\nmemory_limit = \"64 MiB\"\n\n[[objects]]\nmesh = { shape = \"plane\", subdivisions = 1024 }\n";
    let e = load(text).unwrap_err().to_string();
    assert!(e.starts_with("s.toml:5:8: objects[0].mesh: "), "{e}");
    assert!(e.contains("over the memory limit of 64.0 MiB"), "{e}");
    // The caller's limit overrides the scene's.
    let mut d = parse(text).unwrap();
    d.memory_limit = 4 << 30;
    assert_eq!(
        d.build().unwrap().scene.objects[0].mesh.triangles.len(),
        2 << 20
    );
}

#[test]
fn shape_counts_bound_the_meshes_made() {
    for s in [
        Shape::Teapot { level: 3 },
        Shape::UvSphere {
            radius: 1.0,
            segments: 9,
            rings: 4,
        },
        Shape::Icosphere {
            radius: 1.0,
            subdivisions: 2,
        },
        Shape::Cube { size: 1.0 },
        Shape::Cylinder {
            radius: 1.0,
            height: 1.0,
            segments: 5,
            capped: true,
        },
        Shape::Cone {
            radius: 1.0,
            height: 1.0,
            segments: 5,
            capped: true,
        },
        Shape::Torus {
            major: 1.0,
            minor: 0.2,
            segments_major: 7,
            segments_minor: 5,
        },
        Shape::Plane {
            size: 1.0,
            subdivisions: 6,
        },
    ] {
        let m = s.mesh();
        let (v, t, p) = s.counts();
        assert!(m.positions.len() as u64 <= v, "{s:?}");
        assert!(m.triangles.len() as u64 <= t, "{s:?}");
        assert!(m.polygons.len() as u64 <= p, "{s:?}");
    }
}

#[test]
fn the_text_is_refused_before_it_is_parsed() {
    // 4 MB of one array: 320 MB to parse as TOML, over a 100 MB limit.
    let text = format!("[render]\nbackground = [{}]\n", "1,".repeat(2_000_000));
    let e = scene_file::parse_within(&text, Format::Toml, Path::new("big.toml"), 100 << 20)
        .unwrap_err()
        .to_string();
    assert!(e.contains("big.toml: reading this scene"), "{e}");
    // JSON objects are counted by their tables inside the top-level arrays.
    let objects = format!(
        "{{\"objects\":[{}{{}}]}}",
        "{\"mesh\":\"a.obj\"},".repeat(30_000)
    );
    let e = scene_file::parse_within(&objects, Format::Json, Path::new("o.json"), 100 << 20)
        .unwrap_err()
        .to_string();
    assert!(e.contains("up to 30001 objects"), "{e}");
}

#[test]
fn files_images_and_maps_are_counted_before_they_are_read() {
    let mut files = Memory::new();
    files.insert("s/big.obj", vec![b'#'; 4 << 20]);
    let scene = |body: &str| format!("[render]\nmemory_limit = \"64 MiB\"\n{body}");
    let load_in = |text: &str| {
        scene_file::from_str_in(&files, text, Format::Toml, Path::new("s/s.toml"))
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    // 4 MiB of OBJ × 24 is over 64 MiB: refused from its size, unread.
    let e = load_in(&scene("[[objects]]\nmesh = \"big.obj\"\n"));
    assert!(e.contains("objects[0].mesh: reading the mesh file"), "{e}");
    // Three scene-made maps of 1024² faces (twice, for bounces).
    let maps = "bounces = 2\n".to_string()
        + &"[[objects]]\nmesh = { shape = \"cube\" }\nreflection = { environment = \"scene\", face_size = 1024 }\n"
            .repeat(3);
    let e = load_in(&scene(&maps));
    assert!(
        e.contains("reflection: a cube map made from the scene"),
        "{e}"
    );
    // A procedural texture of 4096² (1.4 GB while made).
    let tex = "[[objects]]\nmesh = { shape = \"cube\" }\ntexture = { procedural = \"checker\", size = [4096, 4096] }\n";
    let e = load_in(&scene(tex));
    assert!(e.contains("objects[0].texture.procedural"), "{e}");
    assert!(e.contains("over the memory limit"), "{e}");
    // A 4096² frame supersampled 2×: 1.7 GB, over 1 GiB.
    let e = load_in(
        "[render]\nwidth = 4096\nheight = 4096\nsupersample = 2\nmemory_limit = \"1 GiB\"\n",
    );
    assert!(
        e.starts_with("s/s.toml:1:1: render: the 4096x4096 frame"),
        "{e}"
    );
}
