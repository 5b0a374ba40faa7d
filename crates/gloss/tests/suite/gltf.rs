//! glTF 2.0 loading (`geometry::gltf`) and MikkTSpace tangents
//! (`geometry::tangents`), on the Khronos and CesiumGS files of
//! `../shared/assets/gltf/` (or `$GLOSS_ASSETS/gltf`) — skipped, with a line
//! saying so, when that folder is missing — and on broken copies of them
//! built here in a temporary folder under `target/`.
//!
//! Goldens (`tests/golden/gltf_*.png`, 128×96): the tolerance of
//! `golden.rs` (every channel within 2/255, at most 0.1 % of the pixels
//! beyond 1/255); `GLOSS_BLESS=1` rewrites them, a mismatch writes
//! `<name>.actual.png` and `<name>.diff.png` into `target/test-output/`.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec2, Vec3, Vec4};
use gloss::gltf::{self, GltfScene, TextureTransform};
use gloss::testing::tangents;
use gloss::Mesh;
use gloss::{
    AlphaMode, Camera, Cull, Encoding, Light, LightingModel, Projection, RenderSettings, Scene,
};
use gloss::{Framebuffer, Renderer};
use gloss::{Limits, MagFilter, MinFilter, Wrap};

const W: u32 = 128;
const H: u32 = 96;

// ---------------------------------------------------------------- helpers

/// `../shared/assets/gltf` (or `$GLOSS_ASSETS/gltf`), `None` with a
/// SKIPPED line when it is missing.
fn assets(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets"))
        .join("gltf");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "SKIPPED: {test} because the glTF test assets ({}) are missing (set GLOSS_ASSETS)",
            dir.display()
        );
        None
    }
}

fn load(path: &Path) -> GltfScene {
    gltf::load(path, &Limits::default())
        .unwrap_or_else(|e| panic!("{}: does not load: {e}", path.display()))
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
        } else if p
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
        {
            out.push(p);
        }
    }
}

/// A fresh folder under `target/test-output/gltf/<name>`.
fn temp_dir(name: &str) -> PathBuf {
    let d = crate::common::test_output_dir().join("gltf").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A camera looking at the scene's bounds from `dir` (world space), the
/// bounding sphere filling the view.
pub fn framing_camera(scene: &GltfScene, dir: Vec3) -> Camera {
    let (lo, hi) = scene.bounds().expect("bounds");
    let c = (lo + hi) * 0.5;
    let r = ((hi - lo).length() * 0.5).max(1e-3);
    let fov = 40.0f32;
    let dist = r / (fov.to_radians() * 0.5).sin() * 1.05;
    Camera {
        eye: c + dir.normalize() * dist,
        target: c,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: fov },
        near: dist * 0.05,
        far: dist + r * 4.0,
    }
}

/// A scene of the file's objects under an ambient and a headlight-like
/// directional light, seen by `camera`.
pub fn scene_of(loaded: &GltfScene, camera: Camera, width: u32, height: u32) -> Scene {
    let to_light = (camera.eye - camera.target).normalize() + Vec3::new(0.3, 0.5, 0.0);
    Scene {
        settings: RenderSettings {
            width,
            height,
            background: [0.0, 0.0, 0.0, 0.0],
            threads: 2,
            encoding: Encoding::Srgb,
            ..RenderSettings::default()
        },
        camera,
        lights: vec![
            Light::Ambient {
                color: Vec3::splat(0.25),
            },
            Light::Directional {
                direction: -to_light,
                color: Vec3::splat(0.8),
                shadow: None,
            },
        ],
        objects: loaded.objects.clone(),
    }
}

fn render(scene: &Scene) -> Framebuffer {
    Renderer::new(2).unwrap().render(scene).expect("render")
}

/// Renders NormalTangentTest and NormalTangentMirrorTest (both plates face
/// +z), each seen straight on and framed by its bounds, under the same
/// lights (an ambient 0.1 and a white directional light travelling along
/// `light_dir`), for comparing their lighting: (plain, mirror). The spheres
/// of both are made by the normal maps alone; every one should look lit
/// from the same side. `None` when the assets are missing.
#[allow(dead_code)]
pub fn render_normal_tangent_pair(
    width: u32,
    height: u32,
    light_dir: Vec3,
) -> Option<(Framebuffer, Framebuffer)> {
    let dir = assets("render_normal_tangent_pair")?;
    let mut out = Vec::new();
    for f in [
        "NormalTangentTest/glTF-Binary/NormalTangentTest.glb",
        "NormalTangentMirrorTest/glTF-Binary/NormalTangentMirrorTest.glb",
    ] {
        let loaded = load(&dir.join(f));
        // Straight on (both plates face +z), framing each file's bounds.
        let camera = framing_camera(&loaded, Vec3::Z);
        let mut scene = scene_of(&loaded, camera, width, height);
        scene.lights = vec![
            Light::Ambient {
                color: Vec3::splat(0.1),
            },
            Light::Directional {
                direction: light_dir,
                color: Vec3::splat(1.0),
                shadow: None,
            },
        ];
        out.push(render(&scene));
    }
    let mirror = out.pop()?;
    let plain = out.pop()?;
    Some((plain, mirror))
}

fn assert_rendered(name: &str, frame: &Framebuffer) {
    let drawn = frame.color.iter().filter(|p| p[3] > 0.0).count();
    assert!(
        frame.color.iter().all(|p| p.iter().all(|v| v.is_finite())),
        "{name}: a non-finite pixel"
    );
    assert!(
        drawn >= (frame.width() * frame.height() / 20) as usize,
        "{name}: only {drawn} pixels drawn"
    );
    let lit = frame
        .color
        .iter()
        .filter(|p| p[3] > 0.0 && (p[0] + p[1] + p[2]) > 0.01)
        .count();
    assert!(
        lit > drawn / 4,
        "{name}: {lit} of {drawn} drawn pixels are lit"
    );
}

fn close(a: Vec2, b: Vec2) -> bool {
    (a - b).abs().max_element() < 1e-5
}

/// ∂P/∂u and ∂P/∂v of a triangle (None for degenerate uvs).
fn uv_frame(m: &Mesh, t: [u32; 3]) -> Option<(Vec3, Vec3)> {
    let p = t.map(|i| m.positions[i as usize]);
    let uv = t.map(|i| m.uvs[i as usize]);
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = d1.x * d2.y - d2.x * d1.y;
    if det.abs() < 1e-12 {
        return None;
    }
    Some(((d2.y * e1 - d1.y * e2) / det, (d1.x * e2 - d2.x * e1) / det))
}

// ---------------------------------------------------------------- every file

/// Issue 13: a glTF file with a UTF-8 byte-order mark was "invalid JSON".
#[test]
fn gltf_with_a_byte_order_mark_loads() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes");
    let d = temp_dir("bom");
    for f in std::fs::read_dir(&src).unwrap().flatten() {
        std::fs::copy(f.path(), d.join(f.file_name())).ok();
    }
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(std::fs::read(src.join("tri.gltf")).unwrap());
    std::fs::write(d.join("tri.gltf"), bytes).unwrap();
    let with = load(&d.join("tri.gltf"));
    let without = load(&src.join("tri.gltf"));
    assert_eq!(with.objects.len(), without.objects.len());
    assert_eq!(
        with.objects[0].mesh.triangles,
        without.objects[0].mesh.triangles
    );
}

/// Issue 13 §1: a glTF file with meshes and no nodes is valid; it loads,
/// draws nothing (as the spec says) and the warning says why.
#[test]
fn gltf_without_nodes_loads_and_says_why_nothing_is_drawn() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes/tri.gltf");
    let text = std::fs::read_to_string(&src).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in ["nodes", "scenes", "scene"] {
        json.as_object_mut().unwrap().remove(k);
    }
    let d = temp_dir("no-nodes");
    let path = d.join("no_nodes.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    let loaded = load(&path);
    assert!(loaded.objects.is_empty());
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("1 mesh(es) but no nodes")),
        "{:?}",
        loaded.warnings
    );
}

/// Issue 13 §1: glTF POSITION is VEC3 FLOAT (without KHR_mesh_quantization,
/// which Gloss does not read); an integer POSITION was accepted.
#[test]
fn gltf_integer_positions_are_refused_by_the_specs_words() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes/tri.gltf");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&src).unwrap()).unwrap();
    let acc = json["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap();
    json["accessors"][acc as usize]["componentType"] = 5126u32.into(); // FLOAT: loads
    let d = temp_dir("int-position");
    let path = d.join("ints.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    load(&path);
    json["accessors"][acc as usize]["componentType"] = 5122u32.into(); // SHORT
    std::fs::write(&path, json.to_string()).unwrap();
    let e = gltf::load(&path, &Limits::default())
        .expect_err("SHORT positions")
        .to_string();
    assert!(
        e.contains("POSITION accessor") && e.contains("5122 (SHORT)") && e.contains("FLOAT (5126)"),
        "{e}"
    );
    assert!(!e.contains("I16"), "{e}");
}

#[test]
fn every_asset_file_loads_and_renders() {
    let Some(dir) = assets("every_asset_file_loads_and_renders") else {
        return;
    };
    let mut files = Vec::new();
    walk(&dir, &mut files);
    assert!(
        files.len() >= 9,
        "only {} glTF files under {}",
        files.len(),
        dir.display()
    );
    for f in &files {
        let loaded = load(f);
        assert!(!loaded.objects.is_empty(), "{}: no objects", f.display());
        for o in &loaded.objects {
            o.mesh.validate().unwrap();
            assert_eq!(
                o.mesh.normals.len(),
                o.mesh.positions.len(),
                "{}",
                f.display()
            );
            assert!(!o.materials.is_empty());
        }
        let camera = framing_camera(&loaded, Vec3::new(0.35, 0.45, 1.0));
        let frame = render(&scene_of(&loaded, camera, W, H));
        assert_rendered(&f.display().to_string(), &frame);
        println!(
            "{}: {} objects, warnings {:?}",
            f.display(),
            loaded.objects.len(),
            loaded.warnings
        );
    }
}

// ---------------------------------------------------------------- known facts

#[test]
fn box_textured_forms_agree_except_the_separate_copys_sampler() {
    let Some(dir) = assets("box_textured_forms_agree") else {
        return;
    };
    let forms = [
        "BoxTextured/glTF/BoxTextured.gltf",
        "BoxTextured/glTF-Binary/BoxTextured.glb",
        "BoxTextured/glTF-Embedded/BoxTextured.gltf",
        "gltf-pipeline-specs/box-textured-binary/box-textured-binary.glb",
        "gltf-pipeline-specs/box-textured-separate/box-textured-separate.gltf",
    ];
    let loaded: Vec<GltfScene> = forms.iter().map(|f| load(&dir.join(f))).collect();
    let first = &loaded[0].objects[0];
    // The node matrix turns +y into −z (COLLADA's z-up → glTF's y-up).
    let expect = Mat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ]);
    for (f, l) in forms.iter().zip(&loaded) {
        assert_eq!(l.objects.len(), 1, "{f}");
        let o = &l.objects[0];
        assert_eq!(o.mesh.positions.len(), 24, "{f}");
        assert_eq!(o.mesh.triangles.len(), 12, "{f}");
        assert_eq!(o.mesh.uvs.len(), 24, "{f}");
        assert_eq!(o.mesh.positions, first.mesh.positions, "{f}");
        assert_eq!(o.mesh.normals, first.mesh.normals, "{f}");
        assert_eq!(o.mesh.uvs, first.mesh.uvs, "{f}");
        assert_eq!(o.mesh.triangles, first.mesh.triangles, "{f}");
        assert!(
            o.mesh.tangents.is_empty(),
            "{f}: no normal map, no tangents"
        );
        assert_eq!(o.world_from_object, expect, "{f}");
        assert_eq!(o.cull, Cull::Back);
        assert!(l.cameras.is_empty());
        let m = &o.materials[0];
        // metallic 0, roughness 1: kd = base, ks = 0.04, n = 2/1 − 2 → 1.
        assert_eq!(m.kd, Vec3::ONE, "{f}");
        assert_eq!(m.ka, Vec3::ONE, "{f}");
        assert!((m.ks - Vec3::splat(0.04)).abs().max_element() < 1e-7, "{f}");
        assert_eq!(m.shininess, 1.0, "{f}");
        assert_eq!(m.model, LightingModel::Blinn);
        assert!(m.specular_map.is_none());
        let d = m.diffuse_map.as_ref().expect("base colour texture");
        // The Khronos copies share CesiumLogoFlat.png (211 wide), the
        // CesiumGS copies their own "cesium logo.png" (128 wide).
        let reference = if f.starts_with("BoxTextured") { 0 } else { 3 };
        let t0 = loaded[reference].objects[0].materials[0]
            .diffuse_map
            .as_ref()
            .unwrap();
        let width = if reference == 0 { 211 } else { 128 };
        assert_eq!(d.texture.width(), width, "{f}");
        assert_eq!(
            d.texture.level(0),
            t0.texture.level(0),
            "{f}: texels differ"
        );
        assert_eq!(
            (d.scale, d.offset, d.rotation),
            (Vec2::ONE, Vec2::ZERO, 0.0)
        );
        assert_eq!(d.sampler.mag, MagFilter::Linear);
        assert_eq!(d.sampler.min, MinFilter::NearestMipmapLinear, "{f}: 9986");
        let wraps = (d.sampler.wrap_u, d.sampler.wrap_v);
        if *f == "BoxTextured/glTF/BoxTextured.gltf" {
            assert_eq!(wraps, (Wrap::Mirror, Wrap::Clamp), "{f}");
        } else {
            assert_eq!(wraps, (Wrap::Repeat, Wrap::Repeat), "{f}");
        }
    }
    // uv = (u, 1 − v): accessor 3 is bufferView 2 (byte 576, stride 8) of
    // BoxTextured0.bin, read here by hand.
    let bin = std::fs::read(dir.join("BoxTextured/glTF/BoxTextured0.bin")).unwrap();
    let f32_at = |at: usize| f32::from_le_bytes(bin[at..at + 4].try_into().unwrap());
    for (k, uv) in first.mesh.uvs.iter().enumerate() {
        let (u, v) = (f32_at(576 + 8 * k), f32_at(576 + 8 * k + 4));
        assert_eq!(*uv, Vec2::new(u, 1.0 - v), "uv {k}");
    }
}

#[test]
fn cube_has_its_tangents() {
    let Some(dir) = assets("cube_has_its_tangents") else {
        return;
    };
    let l = load(&dir.join("Cube/glTF/Cube.gltf"));
    assert_eq!(l.objects.len(), 1);
    let m = &l.objects[0].mesh;
    assert_eq!((m.positions.len(), m.triangles.len()), (36, 12));
    assert_eq!(m.tangents.len(), 36);
    let mikk = tangents::mikktspace(m).unwrap();
    for (k, t) in m.tangents.iter().enumerate() {
        assert!(t.w == 1.0 || t.w == -1.0);
        assert!((t.truncate().length() - 1.0).abs() < 1e-5);
        assert!(t.truncate().dot(m.normals[k]).abs() < 1e-3, "vertex {k}");
        // A cube's faces are planar: MikkTSpace gives the same tangent...
        assert!(
            t.truncate().dot(mikk[k].truncate()) > 0.999,
            "vertex {k}: {t} vs {}",
            mikk[k]
        );
        // ...but the VKTS exporter wrote the opposite handedness: its
        // bitangents w·(N × T) run along +v of glTF's uvs (image down), where
        // Khronos' NormalTangentMirrorTest (and MikkTSpace in Gloss's v-up
        // space) have them towards the image's top. The file's tangents are
        // kept as given (the cube has no normal map: nothing shows it).
        assert_eq!(t.w, -mikk[k].w, "vertex {k}");
    }
    // The tangent runs along ∂P/∂u; the file's bitangent against ∂P/∂v of
    // Gloss's v-up uvs (see above).
    for t in &m.triangles {
        let (pu, pv) = uv_frame(m, *t).unwrap();
        let tg = m.tangents[t[0] as usize];
        let n = m.normals[t[0] as usize];
        assert!(tg.truncate().dot(pu) > 0.0);
        assert!((tg.w * n.cross(tg.truncate())).dot(pv) < 0.0);
    }
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("metallicRoughnessTexture")),
        "{:?}",
        l.warnings
    );
}

#[test]
fn texture_transform_test_transforms_in_gloss_space() {
    let Some(dir) = assets("texture_transform_test") else {
        return;
    };
    let l = load(&dir.join("TextureTransformTest/glTF/TextureTransformTest.gltf"));
    assert_eq!(l.objects.len(), 12);
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let find = |name: &str| {
        l.objects
            .iter()
            .find(|o| o.name == name)
            .unwrap_or_else(|| panic!("no object {name}"))
    };
    // The file's rotation, 0.39269908169872414, is π/8.
    let (s, c) = std::f32::consts::FRAC_PI_8.sin_cos();
    let (s3, c3) = 0.3f32.sin_cos();
    for (name, offset, rotation, scale) in [
        ("Offset U", Vec2::new(0.5, 0.0), 0.0, 1.0),
        ("Offset V", Vec2::new(0.0, -0.5), 0.0, 1.0),
        ("Offset UV", Vec2::new(0.5, -0.5), 0.0, 1.0),
        (
            "Rotation",
            Vec2::new(s, 1.0 - c),
            std::f32::consts::FRAC_PI_8,
            1.0,
        ),
        ("Scale", Vec2::new(0.0, -0.5), 0.0, 1.5),
        (
            "All",
            Vec2::new(-0.2 + s3 * 1.5, 1.0 + 0.1 - c3 * 1.5),
            0.3,
            1.5,
        ),
        ("Correct Marker", Vec2::ZERO, 0.0, 1.0),
    ] {
        let o = find(if name == "Correct Marker" {
            "Rotation - Correct"
        } else {
            name
        });
        assert_eq!(
            (o.mesh.positions.len(), o.mesh.triangles.len()),
            (4, 2),
            "{name}"
        );
        let d = o.materials[0].diffuse_map.as_ref().unwrap();
        assert!(
            close(d.offset, offset),
            "{name}: offset {} expected {offset}",
            d.offset
        );
        assert!((d.rotation - rotation).abs() < 1e-6, "{name}");
        assert_eq!(d.scale, Vec2::splat(scale), "{name}");
        if name != "Correct Marker" {
            assert_eq!(
                (d.sampler.wrap_u, d.sampler.wrap_v),
                (Wrap::Clamp, Wrap::Clamp),
                "{name}"
            );
            assert_eq!(
                (d.sampler.mag, d.sampler.min),
                (MagFilter::Linear, MinFilter::Linear)
            );
        } else {
            // No sampler: repeat, bilinear / trilinear.
            assert_eq!(
                (d.sampler.wrap_u, d.sampler.min),
                (Wrap::Repeat, MinFilter::LinearMipmapLinear)
            );
        }
    }
    // Children are placed by the product of the node transforms.
    let rc = find("Rotation - Correct");
    let p = rc.world_from_object.transform_point3(Vec3::ZERO);
    assert!(
        (p - Vec3::new(-1.1 - 0.079_048, -0.55 - 0.516_267, 0.01)).length() < 1e-5,
        "{p}"
    );
    assert!((rc.world_from_object.transform_vector3(Vec3::X).x - 0.15).abs() < 1e-6);
}

/// The conversion reads, for every uv, the texel glTF reads: Gloss's lookup
/// of F(uv) is F of glTF's lookup of uv, the glTF matrix built as the
/// extension's specification writes it (T · R · S, R = [[c, s], [−s, c]]).
#[test]
fn texture_transform_conversion_matches_the_extension_formula() {
    let mut rng = crate::common::Rng::new(7);
    for _ in 0..200 {
        let t = TextureTransform {
            offset: Vec2::new(rng.rangef(-2.0, 2.0), rng.rangef(-2.0, 2.0)),
            rotation: rng.rangef(-4.0, 4.0),
            scale: Vec2::new(rng.rangef(-3.0, 3.0), rng.rangef(-3.0, 3.0)),
        };
        let (s, c) = t.rotation.sin_cos();
        let translation = glam::Mat3::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, t.offset.x, t.offset.y, 1.0,
        ]);
        // Row-major [[c, s, 0], [−s, c, 0], [0, 0, 1]] written column by column.
        let rotation = glam::Mat3::from_cols_array(&[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]);
        let scale = glam::Mat3::from_diagonal(Vec3::new(t.scale.x, t.scale.y, 1.0));
        let m = translation * rotation * scale;
        let g = t.to_gloss();
        let f = |uv: Vec2| Vec2::new(uv.x, 1.0 - uv.y);
        for _ in 0..10 {
            let uv_gltf = Vec2::new(rng.rangef(-1.0, 2.0), rng.rangef(-1.0, 2.0));
            let looked_gltf = (m * uv_gltf.extend(1.0)).truncate();
            let a = f(uv_gltf);
            let looked_gloss = Vec2::from_angle(g.rotation).rotate(a * g.scale) + g.offset;
            assert!(
                (looked_gloss - f(looked_gltf)).abs().max_element() < 1e-4,
                "{t:?}: {looked_gloss} vs {}",
                f(looked_gltf)
            );
        }
    }
}

#[test]
fn pipeline_specs_triangle_and_boxes() {
    let Some(dir) = assets("pipeline_specs") else {
        return;
    };
    let l = load(
        &dir.join("gltf-pipeline-specs/triangle-without-indices/triangle-without-indices.gltf"),
    );
    assert_eq!(l.objects.len(), 1);
    let m = &l.objects[0].mesh;
    assert_eq!((m.positions.len(), m.triangles.len()), (3, 1));
    assert!(m.uvs.is_empty());
    // Flat normals, made here: the face's.
    let face = (m.positions[1] - m.positions[0])
        .cross(m.positions[2] - m.positions[0])
        .normalize();
    for n in &m.normals {
        assert!((*n - face).length() < 1e-6, "{n} vs {face}");
    }
    // No material: glTF's default (white, metallic 1, roughness 1) → kd 0, ks 1.
    let mat = &l.objects[0].materials[0];
    assert_eq!(
        (mat.kd, mat.ks, mat.shininess),
        (Vec3::ZERO, Vec3::ONE, 1.0)
    );

    let l = load(&dir.join("gltf-pipeline-specs/multiple-boxes/multiple-boxes.gltf"));
    assert_eq!(l.objects.len(), 4);
    for o in &l.objects {
        assert_eq!(
            (o.mesh.positions.len(), o.mesh.triangles.len()),
            (24, 12),
            "{}",
            o.name
        );
        let k = o.materials[0].kd;
        assert!((k - Vec3::splat(0.8)).abs().max_element() < 1e-6);
    }
}

#[test]
fn normal_tangent_tests_loading_facts() {
    let Some(dir) = assets("normal_tangent_tests") else {
        return;
    };
    // No TANGENT in the file: MikkTSpace tangents, because of the normal map.
    let l = load(&dir.join("NormalTangentTest/glTF-Binary/NormalTangentTest.glb"));
    assert_eq!(l.objects.len(), 1);
    let o = &l.objects[0];
    assert_eq!(o.mesh.positions.len(), 3983);
    assert_eq!(o.mesh.triangles.len(), 23322 / 3);
    assert_eq!(o.cull, Cull::None, "doubleSided");
    let nm = o.materials[0].normal_map.as_ref().expect("normal map");
    assert_eq!(nm.scale, 1.0);
    assert_eq!(o.mesh.tangents.len(), 3983);
    assert_eq!(o.mesh.tangents, tangents::mikktspace(&o.mesh).unwrap());
    // The normal map is data: linear, unlike the base colour (sRGB): the
    // same 8-bit code gives a different value in the two spaces, so the two
    // textures differ.
    assert!(!std::sync::Arc::ptr_eq(
        &nm.map.texture,
        &o.materials[0].diffuse_map.as_ref().unwrap().texture
    ));

    // TANGENT in the file, mirrored uvs: w = −1 where the uvs are mirrored,
    // and every triangle's bitangent w·(N × T) runs along +v of Gloss's uvs.
    let l = load(&dir.join("NormalTangentMirrorTest/glTF-Binary/NormalTangentMirrorTest.glb"));
    let m = &l.objects[0].mesh;
    assert_eq!((m.positions.len(), m.triangles.len()), (2770, 15720 / 3));
    let minus = m.tangents.iter().filter(|t| t.w < 0.0).count();
    let plus = m.tangents.iter().filter(|t| t.w > 0.0).count();
    assert_eq!(minus + plus, 2770);
    assert!(minus > 0 && plus > 0, "w: {plus} × +1, {minus} × −1");
    let mut checked = 0;
    for t in &m.triangles {
        let Some((pu, pv)) = uv_frame(m, *t) else {
            continue;
        };
        for &i in t {
            let tg = m.tangents[i as usize];
            let b = tg.w * m.normals[i as usize].cross(tg.truncate());
            assert!(b.dot(pv) > 0.0, "triangle {t:?}: bitangent against +v");
            assert!(
                tg.truncate().dot(pu) > 0.0,
                "triangle {t:?}: tangent against +u"
            );
        }
        checked += 1;
    }
    assert!(checked > 5000);
    // Where the uvs are mirrored (negative uv area in Gloss's space, seen
    // from the normal's side) the file says w = −1: the same as MikkTSpace.
    let mikk = tangents::mikktspace(m).unwrap();
    let same = mikk
        .iter()
        .zip(&m.tangents)
        .filter(|(a, b)| a.w == b.w)
        .count();
    assert!(
        same as f64 >= 0.99 * 2770.0,
        "MikkTSpace agrees on w for {same} of 2770"
    );
}

// ---------------------------------------------------------------- cameras

fn box_copy(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> Option<PathBuf> {
    let dir = assets(name)?;
    let src = dir.join("BoxTextured/glTF");
    let out = temp_dir(name);
    for f in ["BoxTextured0.bin", "CesiumLogoFlat.png"] {
        std::fs::copy(src.join(f), out.join(f)).unwrap();
    }
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(src.join("BoxTextured.gltf")).unwrap()).unwrap();
    edit(&mut v);
    let path = out.join("BoxTextured.gltf");
    std::fs::write(&path, serde_json::to_vec_pretty(&v).unwrap()).unwrap();
    Some(path)
}

#[test]
fn cameras_are_placed_by_their_nodes() {
    let Some(path) = box_copy("cameras", |v| {
        v["cameras"] = serde_json::json!([
            {"type": "perspective", "name": "persp",
             "perspective": {"yfov": 0.7, "znear": 0.05, "zfar": 50.0, "aspectRatio": 1.5}},
            {"type": "orthographic",
             "orthographic": {"xmag": 2.0, "ymag": 1.5, "znear": 0.01, "zfar": 20.0}},
            {"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1}}
        ]);
        let nodes = v["nodes"].as_array_mut().unwrap();
        // A quarter turn about y (x → −z): the camera looks along −x.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        nodes.push(serde_json::json!({"camera": 0, "translation": [3.0, 0.5, 0.0], "rotation": [0.0, h, 0.0, h]}));
        nodes.push(serde_json::json!({"camera": 1, "translation": [0.0, 0.0, 4.0]}));
        nodes.push(serde_json::json!({"children": [5], "translation": [0.0, 0.0, 10.0]}));
        nodes.push(serde_json::json!({"camera": 2, "translation": [0.0, 0.0, -2.0]}));
        v["scenes"][0]["nodes"] = serde_json::json!([0, 2, 3, 4]);
    }) else {
        return;
    };
    let l = load(&path);
    assert_eq!(l.cameras.len(), 3);
    let (name, c) = &l.cameras[0];
    assert_eq!(name, "persp");
    assert!((c.eye - Vec3::new(3.0, 0.5, 0.0)).length() < 1e-6);
    assert!(
        ((c.target - c.eye).normalize() - Vec3::NEG_X).length() < 1e-6,
        "{}",
        c.target
    );
    assert!((c.up - Vec3::Y).length() < 1e-6);
    match c.projection {
        Projection::Perspective { fov_y_deg } => {
            assert!((fov_y_deg - 0.7f32.to_degrees()).abs() < 1e-4)
        }
        p => panic!("{p:?}"),
    }
    assert_eq!((c.near, c.far), (0.05, 50.0));
    let (_, o) = &l.cameras[1];
    assert_eq!(o.projection, Projection::Orthographic { height: 3.0 });
    assert!((o.eye - Vec3::new(0.0, 0.0, 4.0)).length() < 1e-6);
    assert!(((o.target - o.eye).normalize() - Vec3::NEG_Z).length() < 1e-6);
    assert_eq!((o.near, o.far), (0.01, 20.0));
    // Infinite zfar: far reaches past the objects; placed by the parent too.
    let (_, inf) = &l.cameras[2];
    assert!((inf.eye - Vec3::new(0.0, 0.0, 8.0)).length() < 1e-6);
    assert!(inf.far.is_finite() && inf.far > 8.0 && inf.far >= 1000.0 * inf.near);
    // The file's camera renders the box.
    let scene = scene_of(&l, *o, W, H);
    assert_rendered("ortho camera", &render(&scene));
}

// ---------------------------------------------------------------- goldens

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The comparison of `golden.rs`, for a `W`×`H` image.
fn check_golden(name: &str, actual: &[u8]) {
    const MAX_DIFF: u8 = 2;
    const MAX_FRACTION_ABOVE_1: f64 = 0.001;
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var_os("GLOSS_BLESS").is_some_and(|v| v == "1") {
        gloss::output::save_rgba8(&path, W, H, actual).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let (gw, gh, golden) = gloss::output::load_rgba8(&path).unwrap_or_else(|e| {
        panic!(
            "no golden image {} ({e}); run with GLOSS_BLESS=1 to create it",
            path.display()
        )
    });
    assert_eq!((gw, gh), (W, H), "{name}: golden image has another size");
    let mut worst = 0u8;
    let mut above_1 = 0usize;
    let mut diff = vec![0u8; actual.len()];
    for (i, (a, g)) in actual.iter().zip(&golden).enumerate() {
        let d = a.abs_diff(*g);
        diff[i] = if i % 4 == 3 { 255 } else { d.saturating_mul(8) };
        if i % 4 != 3 {
            worst = worst.max(d);
        }
    }
    for (a, g) in actual.chunks_exact(4).zip(golden.chunks_exact(4)) {
        if (0..3).any(|k| a[k].abs_diff(g[k]) > 1) {
            above_1 += 1;
        }
    }
    let fraction = above_1 as f64 / (W * H) as f64;
    if worst > MAX_DIFF || fraction > MAX_FRACTION_ABOVE_1 {
        let out = crate::common::test_output_dir();
        let actual_path = out.join(format!("{name}.actual.png"));
        let diff_path = out.join(format!("{name}.diff.png"));
        gloss::output::save_rgba8(&actual_path, W, H, actual).unwrap();
        gloss::output::save_rgba8(&diff_path, W, H, &diff).unwrap();
        panic!(
            "{name}: differs from {}: largest channel difference {worst}/255 (allowed {MAX_DIFF}), \
             {above_1} pixels ({:.3} %) beyond 1/255.\n  actual: {}\n  diff (×8): {}\n\
             If the change is intended, re-bless with GLOSS_BLESS=1.",
            path.display(),
            fraction * 100.0,
            actual_path.display(),
            diff_path.display()
        );
    }
}

#[test]
fn golden_box_textured() {
    let Some(dir) = assets("golden_box_textured") else {
        return;
    };
    let l = load(&dir.join("BoxTextured/glTF-Binary/BoxTextured.glb"));
    let camera = framing_camera(&l, Vec3::new(0.6, 0.5, 1.0));
    let frame = render(&scene_of(&l, camera, W, H));
    check_golden("gltf_box_textured", &frame.to_rgba8(Encoding::Srgb));
}

#[test]
fn golden_texture_transform_test() {
    let Some(dir) = assets("golden_texture_transform_test") else {
        return;
    };
    let l = load(&dir.join("TextureTransformTest/glTF/TextureTransformTest.gltf"));
    let camera = framing_camera(&l, Vec3::Z);
    let frame = render(&scene_of(&l, camera, W, H));
    check_golden("gltf_texture_transform", &frame.to_rgba8(Encoding::Srgb));
}

// ---------------------------------------------------------------- bad files

fn load_err(path: &Path) -> String {
    match gltf::load(path, &Limits::default()) {
        Ok(_) => panic!("{}: loaded, an error was expected", path.display()),
        Err(e) => {
            let s = e.to_string();
            let file = path.file_name().unwrap().to_string_lossy().to_string();
            assert!(s.contains(&file), "the error does not name {file}: {s}");
            s
        }
    }
}

#[test]
fn accessor_past_its_buffer_view_is_an_error() {
    let Some(p) = box_copy("bad_accessor", |v| {
        v["accessors"][2]["count"] = serde_json::json!(1000);
    }) else {
        return;
    };
    let e = load_err(&p);
    assert!(e.contains("runs past the end of bufferView"), "{e}");
}

#[test]
fn buffer_view_past_its_buffer_is_an_error() {
    let Some(p) = box_copy("bad_view", |v| {
        v["bufferViews"][0]["byteLength"] = serde_json::json!(4_000_000_000u64);
    }) else {
        return;
    };
    let e = load_err(&p);
    assert!(e.contains("runs past the end of buffer 0"), "{e}");
}

#[test]
fn huge_accessor_without_a_view_is_refused_before_allocating() {
    let Some(p) = box_copy("bad_huge", |v| {
        let a = &mut v["accessors"][2];
        a.as_object_mut().unwrap().remove("bufferView");
        a["count"] = serde_json::json!(2_000_000_000u64);
        // Allowed without a bufferView when sparse: zeros, then the sparse
        // values. Two billion zeros are not justified by the file's size.
        a["sparse"] = serde_json::json!({"count": 1,
            "indices": {"bufferView": 0, "componentType": 5123},
            "values": {"bufferView": 1}});
    }) else {
        return;
    };
    let e = load_err(&p);
    assert!(e.contains("no bufferView"), "{e}");
}

#[test]
fn buffer_longer_than_its_file_and_missing_bin_are_errors() {
    let Some(p) = box_copy("bad_length", |v| {
        v["buffers"][0]["byteLength"] = serde_json::json!(100_000_000_000u64);
    }) else {
        return;
    };
    let e = load_err(&p);
    assert!(
        e.contains("BoxTextured0.bin") && e.contains("fewer than"),
        "{e}"
    );
    let Some(p) = box_copy("missing_bin", |_| {}) else {
        return;
    };
    std::fs::remove_file(p.with_file_name("BoxTextured0.bin")).unwrap();
    let e = load_err(&p);
    assert!(
        e.contains("BoxTextured0.bin") && e.contains("buffer 0"),
        "{e}"
    );
}

#[test]
fn invalid_json_is_an_error() {
    let Some(p) = box_copy("bad_json", |_| {}) else {
        return;
    };
    let text = std::fs::read(&p).unwrap();
    std::fs::write(&p, &text[..text.len() / 2]).unwrap();
    let e = load_err(&p);
    assert!(e.contains("invalid JSON"), "{e}");
    std::fs::write(&p, b"{\"asset\": {\"version\": \"2.0\"}, \"meshes\": 7}").unwrap();
    let e = load_err(&p);
    assert!(e.contains("not a valid glTF"), "{e}");
    std::fs::write(&p, b"{\"asset\": {\"version\": \"1.0\"}}").unwrap();
    let e = load_err(&p);
    assert!(e.contains("version 1.0"), "{e}");
    // A reference to a node that does not exist (validation).
    let Some(p) = box_copy("bad_ref", |v| {
        v["scenes"][0]["nodes"] = serde_json::json!([0, 9]);
    }) else {
        return;
    };
    let e = load_err(&p);
    assert!(e.contains("invalid glTF"), "{e}");
}

#[test]
fn indices_out_of_range_and_nan_positions_are_errors() {
    let Some(p) = box_copy("bad_index", |_| {}) else {
        return;
    };
    // Accessor 0 (the indices, u16) is bufferView 0 at byte 768: 60000 is
    // past the 24 vertices.
    let bin = p.with_file_name("BoxTextured0.bin");
    let mut b = std::fs::read(&bin).unwrap();
    b[768..770].copy_from_slice(&60000u16.to_le_bytes());
    std::fs::write(&bin, &b).unwrap();
    let e = load_err(&p);
    assert!(
        e.contains("index 60000") && e.contains("out of range"),
        "{e}"
    );

    let Some(p) = box_copy("bad_nan", |_| {}) else {
        return;
    };
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
    let view = &v["bufferViews"][v["accessors"][2]["bufferView"].as_u64().unwrap() as usize];
    let at = view["byteOffset"].as_u64().unwrap_or(0) as usize
        + v["accessors"][2]["byteOffset"].as_u64().unwrap_or(0) as usize;
    let bin = p.with_file_name("BoxTextured0.bin");
    let mut b = std::fs::read(&bin).unwrap();
    b[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(&bin, &b).unwrap();
    let e = load_err(&p);
    assert!(e.contains("POSITION of vertex 0 is not finite"), "{e}");
}

#[test]
fn required_extensions_are_errors_used_ones_warnings() {
    let Some(p) = box_copy("ext_required", |v| {
        v["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
        v["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    }) else {
        return;
    };
    let e = load_err(&p);
    assert!(
        e.contains("requires the glTF extension 'KHR_draco_mesh_compression'"),
        "{e}"
    );
    let Some(p) = box_copy("ext_used", |v| {
        v["extensionsUsed"] = serde_json::json!(["KHR_materials_sheen", "KHR_texture_transform"]);
        v["extensionsRequired"] = serde_json::json!(["KHR_texture_transform"]);
    }) else {
        return;
    };
    let l = load(&p);
    assert_eq!(l.objects.len(), 1);
    assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
    assert!(l.warnings[0].contains("KHR_materials_sheen"));
}

#[test]
fn lines_are_skipped_with_a_warning_and_strips_drawn() {
    let Some(p) = box_copy("modes", |v| {
        let prim = v["meshes"][0]["primitives"][0].clone();
        let mut lines = prim.clone();
        lines["mode"] = serde_json::json!(1);
        let mut strip = prim.clone();
        strip["mode"] = serde_json::json!(5);
        v["meshes"][0]["primitives"] = serde_json::json!([lines, strip]);
    }) else {
        return;
    };
    let l = load(&p);
    assert_eq!(l.objects.len(), 1);
    assert_eq!(
        l.objects[0].mesh.triangles.len(),
        34,
        "36 strip indices → 34 triangles"
    );
    assert!(
        l.warnings.iter().any(|w| w.contains("Lines")),
        "{:?}",
        l.warnings
    );
}

fn glb_bytes() -> Option<Vec<u8>> {
    let dir = assets("glb")?;
    Some(std::fs::read(dir.join("BoxTextured/glTF-Binary/BoxTextured.glb")).unwrap())
}

#[test]
fn glb_chunk_length_overflow_is_an_error() {
    let Some(good) = glb_bytes() else {
        return;
    };
    let dir = temp_dir("bad_glb");
    let json_len = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "json_chunk.glb",
            {
                let mut b = good.clone();
                b[12..16].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
                b
            },
            "declares 4294967280 bytes",
        ),
        (
            "bin_chunk.glb",
            {
                let mut b = good.clone();
                let at = 20 + json_len;
                b[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
                b
            },
            "chunk 1 (BIN)",
        ),
        (
            "header_length.glb",
            {
                let mut b = good.clone();
                b[8..12].copy_from_slice(&(good.len() as u32 + 1).to_le_bytes());
                b
            },
            "GLB header declares",
        ),
        (
            "version.glb",
            {
                let mut b = good.clone();
                b[4..8].copy_from_slice(&1u32.to_le_bytes());
                b
            },
            "GLB version 1",
        ),
        ("short.glb", good[..10].to_vec(), "truncated GLB"),
    ];
    for (name, bytes, expect) in cases {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let e = load_err(&p);
        assert!(e.contains(expect), "{name}: {e}");
    }
}

/// Every truncation and many single-byte corruptions of a GLB: an error or
/// a scene, never a panic.
#[test]
fn corrupted_glbs_never_panic() {
    let Some(good) = glb_bytes() else {
        return;
    };
    let dir = temp_dir("corrupt_glb");
    let p = dir.join("c.glb");
    let mut rng = crate::common::Rng::new(11);
    let mut errors = 0;
    for k in 0..300 {
        let bytes = if k < 100 {
            let n = (good.len() * k / 100).max(1);
            let mut b = good[..n].to_vec();
            // Keep the header's length consistent so the chunks are reached.
            if b.len() >= 12 {
                let n = b.len() as u32;
                b[8..12].copy_from_slice(&n.to_le_bytes());
            }
            b
        } else {
            let mut b = good.clone();
            for _ in 0..4 {
                let i = rng.below(b.len() as u64) as usize;
                b[i] = rng.below(256) as u8;
            }
            b
        };
        std::fs::write(&p, &bytes).unwrap();
        if let Err(e) = gltf::load(&p, &Limits::default()) {
            // The loader's panic backstop must not be what answered.
            assert!(!e.to_string().contains("the reader failed"), "{e}");
            errors += 1;
        }
    }
    assert!(errors >= 90, "{errors} of 300 corrupted files refused");
}

/// The decode limits apply to GLB and `data:` images as to files; an image
/// that cannot be used (over the limits, missing, undecodable) is a
/// warning and its map is dropped, as for an MTL map.
#[test]
fn image_limits_apply_to_embedded_images() {
    let Some(dir) = assets("image_limits") else {
        return;
    };
    let small = Limits {
        max_width: 64,
        max_height: 64,
        max_bytes: 1 << 30,
        headers_only: false,
        memory_left: None,
    };
    for f in [
        "BoxTextured/glTF-Binary/BoxTextured.glb",
        "BoxTextured/glTF-Embedded/BoxTextured.gltf",
        "BoxTextured/glTF/BoxTextured.gltf",
    ] {
        let l = gltf::load(&dir.join(f), &small).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(l.objects[0].materials[0].diffuse_map.is_none(), "{f}");
        assert!(
            l.warnings
                .iter()
                .any(|w| w.contains("image 0 is not used") && w.contains("64x64")),
            "{f}: {:?}",
            l.warnings
        );
    }
    let Some(p) = box_copy("missing_image", |_| {}) else {
        return;
    };
    std::fs::remove_file(p.with_file_name("CesiumLogoFlat.png")).unwrap();
    let l = load(&p);
    assert!(l.objects[0].materials[0].diffuse_map.is_none());
    assert!(
        l.warnings.iter().any(|w| w.contains("CesiumLogoFlat.png")),
        "{:?}",
        l.warnings
    );
    let Some(p) = box_copy("bad_image", |_| {}) else {
        return;
    };
    std::fs::write(
        p.with_file_name("CesiumLogoFlat.png"),
        b"\x89PNG\r\n\x1a\nnot really",
    )
    .unwrap();
    let l = load(&p);
    assert!(l.objects[0].materials[0].diffuse_map.is_none());
    assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
}

#[test]
fn mirrored_instances_are_rewound() {
    let Some(p) = box_copy("mirrored", |v| {
        v["nodes"][1]["scale"] = serde_json::json!([-1.0, 1.0, 1.0]);
    }) else {
        return;
    };
    let dir = assets("mirrored").unwrap();
    let l = load(&p);
    let plain = load(&dir.join("BoxTextured/glTF/BoxTextured.gltf"));
    let (a, b) = (&l.objects[0].mesh, &plain.objects[0].mesh);
    assert!(l.objects[0].world_from_object.determinant() < 0.0);
    for (ta, tb) in a.triangles.iter().zip(&b.triangles) {
        assert_eq!([ta[0], ta[2], ta[1]], *tb);
    }
    assert_eq!(a.normals, b.normals);

    // Flat normals made for a mirrored triangle without normals.
    let src =
        dir.join("gltf-pipeline-specs/triangle-without-indices/triangle-without-indices.gltf");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&src).unwrap()).unwrap();
    v["nodes"][0]["scale"] = serde_json::json!([-1.0, 1.0, 1.0]);
    let p = temp_dir("mirrored_flat").join("triangle.gltf");
    std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
    for l in [load(&p), load(&src)] {
        let o = &l.objects[0];
        let m = &o.mesh;
        let w = o.world_from_object;
        let normal_matrix = glam::Mat3::from_mat4(w).inverse().transpose();
        let t = m.triangles[0];
        let p = t.map(|i| w.transform_point3(m.positions[i as usize]));
        let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        for &i in &t {
            let n = (normal_matrix * m.normals[i as usize]).normalize();
            assert!((n - face).length() < 1e-5, "{n} vs {face}");
        }
        let poly = (normal_matrix * m.polygons[0].normal).normalize();
        assert!((poly - face).length() < 1e-5, "polygon {poly} vs {face}");
    }
}

#[test]
fn shininess_from_roughness_is_the_beckmann_equivalent() {
    assert_eq!(gltf::shininess_from_roughness(1.0), 1.0);
    assert_eq!(gltf::shininess_from_roughness(0.0), 4096.0);
    // r = 0.5: α = 0.25, n = 2/0.0625 − 2 = 30.
    assert!((gltf::shininess_from_roughness(0.5) - 30.0).abs() < 1e-4);
    let _ = Vec4::ZERO;
}

/// A large render of TextureTransformTest to look at (run with
/// `--ignored`): each arrow must point at its green "correct" marker.
#[test]
#[ignore]
fn preview_texture_transform_test() {
    let Some(dir) = assets("preview_texture_transform_test") else {
        return;
    };
    let l = load(&dir.join("TextureTransformTest/glTF/TextureTransformTest.gltf"));
    let camera = framing_camera(&l, Vec3::Z);
    let frame = render(&scene_of(&l, camera, 640, 480));
    let path = crate::common::test_output_dir().join("gltf_texture_transform_large.png");
    gloss::output::save_rgba8(&path, 640, 480, &frame.to_rgba8(Encoding::Srgb)).unwrap();
    println!("wrote {}", path.display());
}

/// Every number of BoxTextured.gltf replaced in turn by −1, 0, 3, 2³² and
/// 10³⁰, and every key removed in turn: each copy loads or is refused with
/// an error naming the file — never a panic.
#[test]
fn mutated_json_never_panics() {
    let Some(p) = box_copy("mutated_json", |_| {}) else {
        return;
    };
    let all = [
        serde_json::json!(-1),
        serde_json::json!(0),
        serde_json::json!(3),
        serde_json::json!(4294967296u64),
        serde_json::json!(1e30),
    ];
    mutate_every_value(&p, "BoxTextured", &all);
    // TextureTransformTest: extensions, five images, a node hierarchy.
    let src = assets("mutated_json")
        .unwrap()
        .join("TextureTransformTest/glTF");
    let out = temp_dir("mutated_json_tt");
    for e in std::fs::read_dir(&src).unwrap().flatten() {
        std::fs::copy(e.path(), out.join(e.file_name())).unwrap();
    }
    mutate_every_value(
        &out.join("TextureTransformTest.gltf"),
        "TextureTransformTest",
        &all[3..4],
    );
}

/// Rewrites `p` with each mutation in turn and loads it (see above).
fn mutate_every_value(p: &Path, file_name: &str, values: &[serde_json::Value]) {
    let good: serde_json::Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
    // Paths to every leaf number and every object key.
    fn collect(
        v: &serde_json::Value,
        path: &mut Vec<String>,
        numbers: &mut Vec<Vec<String>>,
        keys: &mut Vec<Vec<String>>,
    ) {
        match v {
            serde_json::Value::Number(_) => numbers.push(path.clone()),
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    path.push(i.to_string());
                    collect(x, path, numbers, keys);
                    path.pop();
                }
            }
            serde_json::Value::Object(o) => {
                for (k, x) in o {
                    path.push(k.clone());
                    keys.push(path.clone());
                    collect(x, path, numbers, keys);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    fn at<'a>(v: &'a mut serde_json::Value, path: &[String]) -> &'a mut serde_json::Value {
        path.iter().fold(v, |v, k| match v {
            serde_json::Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
            other => &mut other[k.as_str()],
        })
    }
    let (mut numbers, mut keys) = (Vec::new(), Vec::new());
    collect(&good, &mut Vec::new(), &mut numbers, &mut keys);
    assert!(numbers.len() > 50 && keys.len() > 50);
    let mut variants = Vec::new();
    for n in &numbers {
        for value in values {
            let mut v = good.clone();
            *at(&mut v, n) = value.clone();
            variants.push(v);
        }
    }
    for k in &keys {
        let mut v = good.clone();
        let (last, parent) = k.split_last().unwrap();
        if let Some(o) = at(&mut v, parent).as_object_mut() {
            o.remove(last);
        }
        variants.push(v);
    }
    let mut refused = 0;
    for v in &variants {
        std::fs::write(p, serde_json::to_vec(v).unwrap()).unwrap();
        match gltf::load(p, &Limits::default()) {
            Ok(_) => {}
            Err(e) => {
                refused += 1;
                assert!(e.to_string().contains(file_name), "{e}");
                assert!(!e.to_string().contains("the reader failed"), "{e}");
            }
        }
    }
    println!(
        "{file_name}: {refused} of {} mutated files refused",
        variants.len()
    );
    assert!(refused > variants.len() / 4);
}

/// NormalTangentTest and NormalTangentMirrorTest side by side, lit from the
/// upper left (run with `--ignored`; writes target/test-output/).
#[test]
#[ignore]
fn preview_normal_tangent_pair() {
    let Some((plain, mirror)) = render_normal_tangent_pair(320, 320, Vec3::new(1.0, -1.0, -1.0))
    else {
        return;
    };
    for (name, f) in [("plain", plain), ("mirror", mirror)] {
        let path = crate::common::test_output_dir().join(format!("gltf_normal_tangent_{name}.png"));
        gloss::output::save_rgba8(&path, 320, 320, &f.to_rgba8(Encoding::Srgb)).unwrap();
        println!("wrote {}", path.display());
    }
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A sparse accessor (its indices and values in a second buffer, a base64
/// `data:` URI) replaces one position; the normal texture's own
/// KHR_texture_transform (read from the raw JSON) is converted like the
/// base colour's.
#[test]
fn sparse_positions_and_normal_texture_transform() {
    let mut extra = Vec::new();
    extra.extend_from_slice(&5u16.to_le_bytes());
    extra.extend_from_slice(&[0, 0]);
    for x in [7.0f32, 8.0, 9.0] {
        extra.extend_from_slice(&x.to_le_bytes());
    }
    let Some(p) = box_copy("sparse", |v| {
        v["buffers"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({
                "byteLength": extra.len(),
                "uri": format!("data:application/octet-stream;base64,{}", base64(&extra))
            }));
        let views = v["bufferViews"].as_array_mut().unwrap();
        views.push(serde_json::json!({"buffer": 1, "byteOffset": 0, "byteLength": 2}));
        views.push(serde_json::json!({"buffer": 1, "byteOffset": 4, "byteLength": 12}));
        v["accessors"][2]["sparse"] = serde_json::json!({"count": 1,
            "indices": {"bufferView": 3, "componentType": 5123},
            "values": {"bufferView": 4}});
        v["materials"][0]["normalTexture"] = serde_json::json!({"index": 0, "scale": 0.5,
            "extensions": {"KHR_texture_transform": {"offset": [0.25, 0.5], "scale": [2.0, 4.0]}}});
    }) else {
        return;
    };
    let l = load(&p);
    let plain = load(
        &assets("sparse")
            .unwrap()
            .join("BoxTextured/glTF/BoxTextured.gltf"),
    );
    let (a, b) = (&l.objects[0].mesh, &plain.objects[0].mesh);
    for k in 0..24 {
        if k == 5 {
            assert_eq!(a.positions[k], Vec3::new(7.0, 8.0, 9.0));
        } else {
            assert_eq!(a.positions[k], b.positions[k], "vertex {k}");
        }
    }
    let nm = l.objects[0].materials[0].normal_map.as_ref().unwrap();
    assert_eq!(nm.scale, 0.5);
    assert_eq!(nm.map.scale, Vec2::new(2.0, 4.0));
    // offset = (Oₓ + sin 0 · S_y, 1 − O_y − cos 0 · S_y) = (0.25, −3.5).
    assert!(
        close(nm.map.offset, Vec2::new(0.25, -3.5)),
        "{}",
        nm.map.offset
    );
    // A normal map: MikkTSpace tangents were made at load time.
    assert_eq!(a.tangents.len(), 24);
}

/// A texture reading a uv set the primitive does not have is dropped, with
/// a warning, rather than read at (0, 0).
#[test]
fn texture_without_its_uv_set_is_dropped_with_a_warning() {
    let Some(p) = box_copy("uv_set", |v| {
        v["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] =
            serde_json::json!(1);
    }) else {
        return;
    };
    let l = load(&p);
    let o = &l.objects[0];
    assert!(o.mesh.uvs.is_empty());
    assert!(o.materials[0].diffuse_map.is_none());
    assert!(
        l.warnings.iter().any(|w| w.contains("TEXCOORD_1")),
        "{:?}",
        l.warnings
    );
}

/// The pair helper works (the lighting comparison itself belongs with the
/// normal-mapping tests).
#[test]
fn normal_tangent_pair_renders() {
    let Some((plain, mirror)) = render_normal_tangent_pair(64, 64, Vec3::new(1.0, -1.0, -1.0))
    else {
        return;
    };
    assert_rendered("NormalTangentTest", &plain);
    assert_rendered("NormalTangentMirrorTest", &mirror);
}

/// The normal maps' own effect on one of the NormalTangent files lit by
/// `light_dir`: the frame with its normal maps minus the frame without them
/// (luma), so the plate's own shading cancels.
fn normal_map_effect(file: &str, light_dir: Vec3) -> Option<(u32, u32, Vec<Option<f32>>)> {
    let dir = assets("normal_map_effect")?;
    let loaded = load(&dir.join(file));
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, 3.6),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: 40.0 },
        near: 0.1,
        far: 20.0,
    };
    let (w, h) = (256, 256);
    let mut scene = scene_of(&loaded, camera, w, h);
    scene.lights = vec![Light::Directional {
        direction: light_dir,
        color: Vec3::ONE,
        shadow: None,
    }];
    let with = render(&scene);
    for o in &mut scene.objects {
        for m in &mut o.materials {
            m.normal_map = None;
        }
    }
    let without = render(&scene);
    let luma = |p: [f32; 4]| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    let d = with
        .color
        .iter()
        .zip(&without.color)
        .map(|(a, b)| (a[3] > 0.0).then(|| luma(*a) - luma(*b)))
        .collect();
    Some((w, h, d))
}

/// For each blob of `mask` (4-connected pixels where the normal maps have
/// an effect: one per normal-mapped sphere), the vertical moment of the
/// effect `d`, Σ e·(y − ȳ) (y down): negative where the sphere is brighter
/// at its top.
fn vertical_moments(
    (w, h, d): &(u32, u32, Vec<Option<f32>>),
    mask: &[&Vec<Option<f32>>],
) -> Vec<f32> {
    let (w, h) = (*w as usize, *h as usize);
    let strong = |i: usize| mask.iter().any(|m| m[i].is_some_and(|e| e.abs() > 0.02));
    let mut seen = vec![false; w * h];
    let mut out = Vec::new();
    for start in 0..w * h {
        if seen[start] || !strong(start) {
            continue;
        }
        let mut blob = Vec::new();
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(i) = stack.pop() {
            blob.push(i);
            let (x, y) = (i % w, i / w);
            let mut push = |j: usize| {
                if !seen[j] && strong(j) {
                    seen[j] = true;
                    stack.push(j);
                }
            };
            if x > 0 {
                push(i - 1);
            }
            if x + 1 < w {
                push(i + 1);
            }
            if y > 0 {
                push(i - w);
            }
            if y + 1 < h {
                push(i + w);
            }
        }
        if blob.len() < 12 {
            continue;
        }
        let yc = blob.iter().map(|i| (i / w) as f32).sum::<f32>() / blob.len() as f32;
        out.push(
            blob.iter()
                .map(|&i| d[i].unwrap() * ((i / w) as f32 - yc))
                .sum(),
        );
    }
    out
}

#[test]
fn normal_tangent_mirror_test_is_lit_like_the_plain_test() {
    // NormalTangentMirrorTest mirrors the uvs of one block of spheres
    // (tangent w = −1). Its bitangent must still point up the image, so
    // every normal-mapped sphere on its plate, mirrored or not, is brighter
    // on the side the light comes from — as on NormalTangentTest. With the
    // handedness ignored the mirrored spheres would be lit from below.
    let from_above = Vec3::new(0.0, -1.0, -0.6);
    let from_below = Vec3::new(0.0, 1.0, -0.6);
    for file in [
        "NormalTangentTest/glTF-Binary/NormalTangentTest.glb",
        "NormalTangentMirrorTest/glTF-Binary/NormalTangentMirrorTest.glb",
    ] {
        let Some(above) = normal_map_effect(file, from_above) else {
            return;
        };
        let below = normal_map_effect(file, from_below).unwrap();
        // Lit from the side the zero line of the effect runs vertically, so
        // with the vertical light's it masks whole spheres.
        let side = normal_map_effect(file, Vec3::new(1.0, 0.0, -0.6)).unwrap();
        let mask = [&above.2, &side.2];
        let (a, b) = (
            vertical_moments(&above, &mask),
            vertical_moments(&below, &mask),
        );
        let wrong_a = a.iter().filter(|m| **m >= 0.0).count();
        let wrong_b = b.iter().filter(|m| **m <= 0.0).count();
        println!(
            "{file}: {} spheres lit from above ({wrong_a} wrong), {} from below ({wrong_b} wrong)",
            a.len(),
            b.len()
        );
        assert!(a.len() >= 12 && b.len() >= 12, "too few spheres found");
        assert_eq!(
            wrong_a + wrong_b,
            0,
            "{file}: spheres lit from the wrong side"
        );
    }
}

#[test]
fn alpha_modes_and_the_base_colours_alpha() {
    // MASK with its cutoff, BLEND, and the base colour factor's alpha as
    // the material's alpha; no warning for any.
    for (mode, cutoff, want, warned) in [
        ("MASK", Some(0.7), AlphaMode::Mask { cutoff: 0.7 }, false),
        ("MASK", None, AlphaMode::Mask { cutoff: 0.5 }, false),
        ("BLEND", None, AlphaMode::Blend, false),
        ("OPAQUE", None, AlphaMode::Opaque, false),
    ] {
        let Some(path) = box_copy(&format!("alpha_{mode}_{cutoff:?}"), |v| {
            let m = &mut v["materials"][0];
            m["alphaMode"] = serde_json::json!(mode);
            if let Some(c) = cutoff {
                m["alphaCutoff"] = serde_json::json!(c);
            }
            m["pbrMetallicRoughness"]["baseColorFactor"] = serde_json::json!([1.0, 1.0, 1.0, 0.8]);
        }) else {
            return;
        };
        let l = load(&path);
        let m = &l.objects[0].materials[0];
        assert_eq!((m.alpha_mode, m.alpha), (want, 0.8), "{mode}");
        let said = l
            .warnings
            .iter()
            .any(|w| w.contains("alphaMode BLEND is drawn opaque"));
        assert_eq!(said, warned, "{mode}: {:?}", l.warnings);
    }
}
