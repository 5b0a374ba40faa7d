//! Paths of untrusted scenes (issue 18 §3, docs/robustness.md "Paths and
//! sandbox"): glTF URIs are relative paths inside the glTF's folder or
//! `data:` in every mode, and a sandboxed load reads only files inside the
//! scene's folder. Each escape (an absolute path, `..`, a symbolic link to
//! outside, a `file://` URI, /dev/zero as a mesh, a FIFO) is refused with a
//! message naming the file, the key or statement (with its line) and the
//! reference, and good relative references still load.

use std::path::{Path, PathBuf};

use crate::common::fresh_dir;
use gloss::resolve::{Disk, Memory, Resolver, Sandbox};
use gloss::scene_file;

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";

/// A folder `root/scene` holding a scene's good files, beside `root/outside`
/// holding the files an escape reaches for.
fn folders(test: &str) -> (PathBuf, PathBuf) {
    let root = fresh_dir("suite", test);
    let scene = root.join("scene");
    let outside = root.join("outside");
    std::fs::create_dir_all(scene.join("models")).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::write(scene.join("models/tri.obj"), TRIANGLE).unwrap();
    std::fs::write(outside.join("secret.obj"), TRIANGLE).unwrap();
    let png = outside.join("secret.png");
    gloss::output::save_rgba8(&png, 2, 2, &[200, 200, 200, 255].repeat(4)).unwrap();
    std::fs::copy(&png, scene.join("models/ok.png")).unwrap();
    (scene, outside)
}

fn scene_with(scene_dir: &Path, object: &str) -> PathBuf {
    let p = scene_dir.join("scene.toml");
    std::fs::write(
        &p,
        format!(
            "[render]\nwidth = 16\nheight = 16\n\n[[lights]]\ntype = \"ambient\"\n\n\
             [[objects]]\n{object}\n"
        ),
    )
    .unwrap();
    p
}

/// The sandboxed load's error, which must name every one of `words`.
fn refused(path: &Path, words: &[&str]) -> String {
    let e = match scene_file::load_sandboxed(path) {
        Ok(_) => panic!("{}: loaded in the sandbox", path.display()),
        Err(e) => e.to_string(),
    };
    for w in words {
        assert!(e.contains(w), "the error does not name {w:?}: {e}");
    }
    e
}

#[test]
fn sandboxed_scene_refuses_each_escape_and_loads_what_is_inside() {
    let (dir, outside) = folders("sandbox_scene");
    let scene = dir.join("scene.toml");
    let s = |object: &str| scene_with(&dir, object);

    // Good relative references load, sandboxed or not.
    s("mesh = \"models/tri.obj\"\ntexture = { image = \"models/./ok.png\" }");
    let loaded = scene_file::load_sandboxed(&scene).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.objects.len(), 1);
    assert!(loaded.scene.objects[0].materials[0].diffuse_map.is_some());
    // `..` that stays inside is fine.
    s("mesh = \"models/../models/tri.obj\"");
    scene_file::load_sandboxed(&scene).unwrap_or_else(|e| panic!("{e}"));

    // An absolute path: the scene file, the line, the key and the path.
    let abs = outside.join("secret.obj");
    s(&format!("mesh = {:?}", abs.to_str().unwrap()));
    refused(
        &scene,
        &[
            "scene.toml:9:",
            "objects[0].mesh",
            "secret.obj",
            "an absolute path",
            "outside the sandbox folder",
        ],
    );
    // …which the command line's own load (no sandbox) still reads.
    scene_file::load(&scene).unwrap_or_else(|e| panic!("{e}"));

    // `..` out of the folder.
    s("mesh = \"../outside/secret.obj\"");
    refused(
        &scene,
        &[
            "scene.toml:9:",
            "objects[0].mesh",
            "../outside/secret.obj",
            "'..'",
        ],
    );
    s("mesh = \"models/../../outside/secret.obj\"");
    refused(&scene, &["objects[0].mesh", "climbs out"]);

    // A texture, a bump map and an environment that leave.
    s("mesh = \"models/tri.obj\"\ntexture = { image = \"../outside/secret.png\" }");
    refused(
        &scene,
        &[
            "scene.toml:10:",
            "objects[0].texture",
            "secret.png",
            "sandbox",
        ],
    );
    s("mesh = \"models/tri.obj\"\nbump = { image = \"/etc/hostname\" }");
    refused(&scene, &["objects[0].bump", "/etc/hostname", "absolute"]);
    s("mesh = \"models/tri.obj\"\n\
         reflection = { environment = { sphere = \"../outside/secret.png\" } }");
    refused(&scene, &["objects[0].reflection", "secret.png", "sandbox"]);

    // /dev/zero as a mesh: outside the sandbox, and not a regular file in
    // every mode (the disk never reads a device).
    s("mesh = \"/dev/zero\"");
    refused(&scene, &["objects[0].mesh", "/dev/zero", "absolute"]);
    let e = scene_file::load(&scene).unwrap_err().to_string();
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn sandboxed_scene_refuses_links_out_and_special_files() {
    let (dir, outside) = folders("sandbox_links");
    let scene = dir.join("scene.toml");
    let s = |object: &str| scene_with(&dir, object);
    // A link to a file outside, a link to a folder outside, a link to a
    // device: each leads out.
    std::os::unix::fs::symlink(outside.join("secret.obj"), dir.join("link.obj")).unwrap();
    std::os::unix::fs::symlink(&outside, dir.join("out")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.obj")).unwrap();
    // A link that stays inside is fine.
    std::os::unix::fs::symlink(dir.join("models/tri.obj"), dir.join("inside.obj")).unwrap();

    s("mesh = \"inside.obj\"");
    scene_file::load_sandboxed(&scene).unwrap_or_else(|e| panic!("{e}"));
    s("mesh = \"link.obj\"");
    refused(
        &scene,
        &[
            "scene.toml:9:",
            "objects[0].mesh",
            "link.obj",
            "symbolic link",
        ],
    );
    s("mesh = \"out/secret.obj\"");
    refused(
        &scene,
        &["objects[0].mesh", "out/secret.obj", "symbolic link"],
    );
    s("mesh = \"zero.obj\"");
    refused(&scene, &["objects[0].mesh", "zero.obj", "symbolic link"]);

    // A FIFO inside the folder: opened without blocking and refused,
    // sandboxed or not (this test would hang if the open waited for a writer).
    let fifo = dir.join("pipe.obj");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        s("mesh = \"pipe.obj\"");
        refused(
            &scene,
            &["objects[0].mesh", "pipe.obj", "not a regular file"],
        );
        let e = scene_file::load(&scene).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
}

#[test]
fn sandboxed_obj_refuses_an_mtl_or_a_map_outside_at_its_line() {
    let (dir, outside) = folders("sandbox_mtl");
    let scene = scene_with(&dir, "mesh = \"models/box.obj\"");
    std::fs::write(outside.join("evil.mtl"), "newmtl m\nKd 1 0 0\n").unwrap();
    let obj = |mtllib: &str| {
        std::fs::write(
            dir.join("models/box.obj"),
            format!("mtllib {mtllib}\nusemtl m\n{TRIANGLE}"),
        )
        .unwrap()
    };
    // An MTL library outside: the OBJ's error at its mtllib line.
    obj("../../outside/evil.mtl");
    refused(
        &scene,
        &[
            "objects[0].mesh",
            "box.obj:1",
            "mtllib '../../outside/evil.mtl'",
            "sandbox",
        ],
    );
    // A map of a good MTL that points outside: the MTL's error at its line.
    std::fs::write(
        dir.join("models/good.mtl"),
        "newmtl m\nKd 1 1 1\nmap_Kd ../../outside/secret.png\n",
    )
    .unwrap();
    obj("good.mtl");
    refused(
        &scene,
        &[
            "objects[0].mesh",
            "good.mtl:3",
            "map_Kd '../../outside/secret.png'",
            "sandbox",
        ],
    );
    // Not sandboxed, the same files load (the user's own files).
    scene_file::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    // A good map inside loads in the sandbox.
    std::fs::write(
        dir.join("models/good.mtl"),
        "newmtl m\nKd 1 1 1\nmap_Kd ok.png\n",
    )
    .unwrap();
    let loaded = scene_file::load_sandboxed(&scene).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.scene.objects[0].materials[0].diffuse_map.is_some());
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

/// A glTF of one triangle whose buffer is `buffer_uri`, with a base colour
/// texture of `image_uri` when given.
fn gltf(buffer_uri: &str, image_uri: Option<&str>) -> String {
    let image = match image_uri {
        Some(u) => format!(
            r#","materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}}],
               "textures": [{{"source": 0}}], "images": [{{"uri": "{u}"}}]"#
        ),
        None => String::new(),
    };
    let material = if image_uri.is_some() {
        r#", "material": 0"#
    } else {
        ""
    };
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}{material}}}]}}],
  "buffers": [{{"uri": "{buffer_uri}", "byteLength": 60}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 24}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
    {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}}]{image}}}"#
    )
}

fn triangle_bin() -> Vec<u8> {
    let floats: [f32; 15] = [
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
    ];
    floats.iter().flat_map(|f| f.to_le_bytes()).collect()
}

#[test]
fn gltf_uris_stay_in_the_gltf_folder_in_every_mode() {
    let (dir, outside) = folders("sandbox_gltf");
    std::fs::write(dir.join("models/tri.bin"), triangle_bin()).unwrap();
    std::fs::write(outside.join("tri.bin"), triangle_bin()).unwrap();
    let g = dir.join("models/tri.gltf");
    let limits = gloss::Limits::default();

    // Good: a relative buffer, a percent-encoded name, a `..` that stays
    // inside, an image beside it.
    std::fs::write(dir.join("models/tri two.bin"), triangle_bin()).unwrap();
    std::fs::create_dir_all(dir.join("models/sub")).unwrap();
    for (buffer, image) in [
        ("tri.bin", None),
        ("tri%20two.bin", None),
        ("sub/../tri.bin", Some("ok.png")),
        ("./tri.bin", Some("./ok.png")),
    ] {
        std::fs::write(&g, gltf(buffer, image)).unwrap();
        let s = gloss::gltf::load(&g, &limits).unwrap_or_else(|e| panic!("{buffer}: {e}"));
        assert_eq!(s.objects.len(), 1);
        assert!(s.warnings.is_empty(), "{buffer}: {:?}", s.warnings);
    }

    // Refused in every mode: the file, the buffer or image index, the uri.
    let abs = outside.join("tri.bin");
    let abs = abs.to_str().unwrap();
    let file_uri = format!("file://{abs}");
    let cases: Vec<(String, Option<&str>, &str, &str)> = vec![
        (abs.to_string(), None, "buffer 0", "absolute path"),
        ("/etc/passwd".into(), None, "buffer 0", "absolute path"),
        (
            "../../../../../etc/passwd".into(),
            None,
            "buffer 0",
            "climbs out",
        ),
        (
            "..%2F..%2Foutside%2Ftri.bin".into(),
            None,
            "buffer 0",
            "climbs out",
        ),
        ("sub/../../tri.bin".into(), None, "buffer 0", "climbs out"),
        (file_uri.clone(), None, "buffer 0", "scheme"),
        ("file:tri.bin".into(), None, "buffer 0", "scheme"),
        (
            "https://example.com/tri.bin".into(),
            None,
            "buffer 0",
            "scheme",
        ),
        (
            "tri.bin".into(),
            Some("/etc/passwd"),
            "image 0",
            "absolute path",
        ),
        (
            "tri.bin".into(),
            Some("../../outside/secret.png"),
            "image 0",
            "climbs out",
        ),
        (
            "tri.bin".into(),
            Some("file:///etc/passwd"),
            "image 0",
            "scheme",
        ),
    ];
    for (buffer, image, what, why) in &cases {
        std::fs::write(&g, gltf(buffer, *image)).unwrap();
        let uri = image.unwrap_or(buffer);
        for (mode, e) in [
            ("disk", gloss::gltf::load(&g, &limits).err()),
            (
                "sandbox",
                gloss::gltf::load_in(&Sandbox::new(Disk, &dir), &g, &limits).err(),
            ),
        ] {
            let e = e
                .unwrap_or_else(|| panic!("{mode}: {uri} was read"))
                .to_string();
            for w in ["tri.gltf", what, uri, why] {
                assert!(e.contains(w), "{mode}: {uri}: no {w:?} in: {e}");
            }
        }
    }

    // In a sandboxed scene, a link beside the glTF that leads out is
    // refused too (the URI itself is a good relative path).
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(outside.join("tri.bin"), dir.join("models/link.bin")).unwrap();
        std::fs::write(&g, gltf("link.bin", None)).unwrap();
        gloss::gltf::load(&g, &limits).unwrap_or_else(|e| panic!("{e}"));
        let scene = scene_with(&dir, "mesh = \"models/tri.gltf\"");
        refused(
            &scene,
            &[
                "scene.toml:9:",
                "objects[0].mesh",
                "buffer 0",
                "link.bin",
                "symbolic link",
            ],
        );
        std::fs::write(&g, gltf("tri.bin", Some("img.png"))).unwrap();
        std::os::unix::fs::symlink(outside.join("secret.png"), dir.join("models/img.png")).unwrap();
        refused(
            &scene,
            &["objects[0].mesh", "image 0", "img.png", "symbolic link"],
        );
    }
}

#[test]
fn a_sandbox_over_memory_is_lexical() {
    let mut m = Memory::new();
    m.insert("s/a.obj", TRIANGLE.as_bytes().to_vec());
    m.insert("s/sub/b.obj", TRIANGLE.as_bytes().to_vec());
    m.insert("t/c.obj", TRIANGLE.as_bytes().to_vec());
    let sb = Sandbox::new(&m, "s");
    assert!(sb.read(Path::new("s/a.obj"), 1 << 20).is_ok());
    assert!(sb.read(Path::new("s/sub/../a.obj"), 1 << 20).is_ok());
    assert!(sb.is_file(Path::new("s/sub/b.obj")) && sb.is_dir(Path::new("s/sub")));
    for bad in ["s/../t/c.obj", "t/c.obj", "/s/a.obj", "../s/a.obj"] {
        let e = sb.read(Path::new(bad), 1 << 20).unwrap_err();
        assert_eq!(e.kind(), gloss::ErrorKind::Io);
        assert!(e.to_string().contains(bad), "{e}");
        assert!(sb.check(Path::new(bad)).is_err() && !sb.is_file(Path::new(bad)));
    }
    assert_eq!(sb.list(Path::new("s")).unwrap(), [PathBuf::from("s/a.obj")]);
    // The current folder as the root: relative paths that stay in it.
    let here = Sandbox::new(&m, "");
    assert!(here.read(Path::new("t/c.obj"), 1 << 20).is_ok());
    assert!(here.read(Path::new("../t/c.obj"), 1 << 20).is_err());
    assert!(here.read(Path::new("/t/c.obj"), 1 << 20).is_err());
}
