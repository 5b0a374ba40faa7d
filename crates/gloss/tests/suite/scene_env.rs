//! Bump, normal and environment mapping and glTF objects from the scene
//! file (docs/scene-format.md): every key parses to the documented
//! description (TOML and JSON alike) and builds to the expected material
//! data; environments load from six faces, a cross and a lat-long image
//! (written here into a temp folder), and from the shared Humus cube, once
//! per scene and shared; a reflection made from the scene renders and sees
//! its neighbour; glTF objects are placed under the scene's transform and
//! render there; MTL `bump -bm` and `norm` become bump and normal maps, and
//! what cannot be used is a warning. (The bad keys themselves are in
//! scene_file.rs's corpus, tests/data/bad_scenes/{bump,normal_map,
//! reflection,env,bounces,gltf}_*.toml.)

use crate::common::{fresh_dir, object_named, quad_with, scene_error};

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};
use gloss::procedural::Procedural;
use gloss::scene_file::{
    self, EnvKind, EnvSourceDescription, Format, MappingDescription, MeshSource, SceneDescription,
    TextureSource,
};
use gloss::Environment;
use gloss::{BumpSpace, Cull, EnvCombine, EnvSource, Scene, Shading, TexCoords};
use gloss::{ColorSpace, MinFilter};
use gloss::{Mesh, MtlMaterial};

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn parse_file(path: &Path) -> SceneDescription {
    let text = std::fs::read_to_string(path).expect("test file readable");
    scene_file::parse(&text, Format::from_path(path), path).unwrap_or_else(|e| panic!("{e}"))
}

fn build(text: &str, dir: &Path) -> gloss::Result<scene_file::LoadedScene> {
    scene_file::from_str(text, Format::Toml, &dir.join("scene.toml"))
}

/// An 8-bit RGB PNG of `w` × `h` with `f(x, y)` per pixel.
fn png(path: &Path, w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) {
    image::RgbImage::from_fn(w, h, |x, y| image::Rgb(f(x, y)))
        .save(path)
        .unwrap();
}

/// The pixel a world point projects to (x right, y down), for `scene`.
fn project(scene: &Scene, p: Vec3) -> (u32, u32) {
    let (w, h) = (scene.settings.width as f32, scene.settings.height as f32);
    let c = scene.camera.clip_from_view(w / h) * scene.camera.view_from_world() * p.extend(1.0);
    let ndc = c / c.w;
    (
        ((ndc.x + 1.0) * 0.5 * w) as u32,
        ((1.0 - ndc.y) * 0.5 * h) as u32,
    )
}

// ------------------------------------------------------------- the example

#[test]
fn mapped_example_parses_to_the_documented_fields() {
    let d = parse_file(&data("scenes/mapped.toml"));
    assert_eq!(d.settings.bounces, 2);
    let env = d.environment.as_ref().expect("[render] environment");
    assert_eq!(env.kind, EnvKind::Cube);
    assert_eq!(env.path, data("scenes/sky/"));
    assert_eq!(env.color_space, ColorSpace::Srgb);
    assert_eq!((env.location.line, env.location.column), (7, 24));
    assert_eq!(env.location.key, "render.environment.cube");
    assert_eq!(d.objects.len(), 5);

    let mirror = &d.objects[0];
    let r = mirror.reflection.as_ref().expect("mirror reflection");
    assert_eq!(r.source, EnvSourceDescription::Scene { face_size: 128 });
    assert_eq!(r.reflectivity, Vec3::splat(0.9));
    assert_eq!(r.combine, EnvCombine::Mix);
    assert_eq!(
        r.sampler.min,
        MinFilter::LinearMipmapLinear,
        "default trilinear"
    );
    assert!(mirror.bump.is_none() && mirror.normal_map.is_none());

    let bumpy = &d.objects[1];
    let b = bumpy.bump.as_ref().expect("bump");
    assert_eq!(b.strength, 0.05);
    assert_eq!(b.space, BumpSpace::Surface, "the default space");
    match &b.texture.source {
        TextureSource::Procedural {
            pattern,
            width,
            height,
        } => {
            assert_eq!(*pattern, Procedural::from_name("lecture_bump").unwrap());
            assert_eq!((*width, *height), (256, 256));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        b.texture.mapping,
        MappingDescription::TwoPart {
            surface: gloss::testing::mapping::Surface::Box,
            ..
        }
    ));
    assert_eq!(b.texture.location.key, "objects[1].bump");

    let plate = &d.objects[2];
    let n = plate.normal_map.as_ref().expect("normal map");
    assert_eq!(n.scale, 0.5);
    assert_eq!(n.texture.scale, Vec2::new(4.0, 4.0), "uv_scale");
    assert_eq!(n.texture.sampler.min, MinFilter::Anisotropic);
    assert_eq!(
        n.texture.source,
        TextureSource::Image {
            path: data("scenes/checker.png"),
            color_space: ColorSpace::Linear,
        },
        "a normal map is a data texture: linear by default"
    );
    let r = plate.reflection.as_ref().expect("plate reflection");
    match &r.source {
        EnvSourceDescription::Map(e) => {
            assert_eq!(e.kind, EnvKind::Sphere);
            assert_eq!(e.path, data("scenes/checker.png"));
            assert_eq!(e.color_space, ColorSpace::Linear);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(r.reflectivity, Vec3::new(0.2, 0.3, 0.4));
    assert_eq!(r.combine, EnvCombine::Add);
    assert_eq!(r.sampler.min, MinFilter::Linear);

    let chrome = &d.objects[3];
    let r = chrome.reflection.as_ref().expect("chrome reflection");
    assert_eq!(r.reflectivity, Vec3::splat(0.8), "default reflectivity");
    assert_eq!(r.combine, EnvCombine::Add, "default combine");
    assert!(matches!(&r.source, EnvSourceDescription::Map(e) if e.kind == EnvKind::Cube));

    let model = &d.objects[4];
    assert_eq!(model.mesh, MeshSource::Gltf(data("scenes/tri.gltf")));
    assert_eq!(model.shading, Shading::Gouraud);
    assert!(model.given.shading && !model.given.cull && !model.given.normals);
}

#[test]
fn mapped_json_is_the_toml() {
    let t = parse_file(&data("scenes/mapped.toml"));
    let j = parse_file(&data("scenes/mapped.json"));
    assert_eq!(t.settings.bounces, j.settings.bounces);
    assert_eq!(
        t.environment
            .as_ref()
            .map(|e| (e.kind, &e.path, e.color_space)),
        j.environment
            .as_ref()
            .map(|e| (e.kind, &e.path, e.color_space))
    );
    assert_eq!(t.objects.len(), j.objects.len());
    for (a, b) in t.objects.iter().zip(&j.objects) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.mesh, b.mesh);
        assert_eq!(a.given, b.given);
        assert_eq!(a.shading, b.shading);
        let strip = |mut r: scene_file::ReflectionDescription| {
            r.location = b.mesh_location.clone();
            if let EnvSourceDescription::Map(e) = &mut r.source {
                e.location = b.mesh_location.clone();
            }
            r
        };
        assert_eq!(
            a.reflection.clone().map(strip),
            b.reflection.clone().map(strip),
            "{}",
            a.name
        );
        let tex = |t: &gloss::scene_file::TextureDescription| {
            (t.source.clone(), t.sampler, t.mapping, t.scale, t.offset)
        };
        assert_eq!(
            a.bump
                .as_ref()
                .map(|b| (tex(&b.texture), b.strength, b.space)),
            b.bump
                .as_ref()
                .map(|b| (tex(&b.texture), b.strength, b.space))
        );
        assert_eq!(
            a.normal_map.as_ref().map(|n| (tex(&n.texture), n.scale)),
            b.normal_map.as_ref().map(|n| (tex(&n.texture), n.scale))
        );
    }
}

#[test]
fn the_documented_example_is_the_tested_one() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene-format.md"),
    )
    .unwrap();
    let example = std::fs::read_to_string(data("scenes/mapped.toml")).unwrap();
    assert!(
        doc.contains(example.trim_end()),
        "docs/scene-format.md must quote tests/data/scenes/mapped.toml verbatim"
    );
}

#[test]
fn mapped_example_builds_to_shared_maps_and_renders() {
    let loaded = scene_file::load(&data("scenes/mapped.toml")).unwrap_or_else(|e| panic!("{e}"));
    let s = &loaded.scene;
    let background = s.settings.environment.clone().expect("background");
    assert!(matches!(&*background, Environment::Cube(c) if c.size() == 4));
    assert_eq!(s.settings.bounces, 2);

    let mirror = object_named(s, "mirror");
    let r = mirror.materials[0].reflection.as_ref().unwrap();
    assert_eq!(r.source, EnvSource::Scene { face_size: 128 });

    let bumpy = object_named(s, "bumpy");
    let b = bumpy.materials[0].bump.as_ref().expect("bump map");
    assert_eq!((b.strength, b.space), (0.05, BumpSpace::Surface));
    assert_eq!(b.map.texture.width(), 256);
    assert!(matches!(b.map.coords, TexCoords::TwoPart { .. }));

    let plate = object_named(s, "plate");
    let n = plate.materials[0].normal_map.as_ref().expect("normal map");
    assert_eq!(n.scale, 0.5);
    assert_eq!(n.map.scale, Vec2::new(4.0, 4.0));
    assert_eq!(n.map.coords, TexCoords::Uv);
    let r = plate.materials[0].reflection.as_ref().unwrap();
    assert!(matches!(&r.source, EnvSource::Map(e) if matches!(**e, Environment::Sphere(_))));

    // The chrome torus reflects the background's cube: loaded once, shared.
    let chrome = object_named(s, "chrome");
    match &chrome.materials[0].reflection.as_ref().unwrap().source {
        EnvSource::Map(e) => assert!(Arc::ptr_eq(e, &background)),
        other => panic!("{other:?}"),
    }

    // The glTF triangle: its node's translation under the scene's transform.
    let model = object_named(s, "model/tri");
    let scene_t =
        Mat4::from_translation(Vec3::new(0.0, 1.5, -2.0)) * Mat4::from_scale(Vec3::splat(0.5));
    let node_t = Mat4::from_translation(Vec3::X);
    assert!(model.world_from_object.abs_diff_eq(scene_t * node_t, 1e-6));
    assert_eq!(model.shading, Shading::Gouraud, "the scene's override");
    assert_eq!(model.cull, Cull::None, "the file's doubleSided is kept");
    assert!((model.materials[0].kd - Vec3::new(0.8, 0.1, 0.1)).length() < 1e-6);
    assert_eq!(loaded.sources, vec![0, 1, 2, 3, 4]);

    let mut scene = loaded.scene.clone();
    scene.settings.width = 64;
    scene.settings.height = 48;
    let frame = gloss::Renderer::new(2).unwrap().render(&scene).unwrap();
    assert!(frame.color.iter().all(|p| p.iter().all(|v| v.is_finite())));
    // The background is the sky cube (one flat colour per face, none of
    // them the flat background), opaque.
    let corner = frame.pixel(0, 0);
    assert_eq!(corner[3], 1.0);
    assert_ne!(&corner[..3], &scene.settings.background[..3]);
    let faces: Vec<f32> = (0..3).map(|c| corner[c]).collect();
    assert!(
        faces.iter().all(|v| *v < 0.01 || *v > 0.99),
        "a face's pure colour: {corner:?}"
    );
}

// ------------------------------------------------------------- environments

#[test]
fn environments_from_faces_a_cross_and_a_lat_long_image() {
    let dir = fresh_dir("scene-env", "kinds");
    std::fs::create_dir_all(dir.join("sky")).unwrap();
    let faces = ["px", "nx", "py", "ny", "pz", "nz"];
    for (k, f) in faces.iter().enumerate() {
        let v = 40 * k as u8;
        png(&dir.join(format!("sky/{f}.png")), 8, 8, |_, _| {
            [v, 255 - v, 7]
        });
        // The same faces with a file-name prefix.
        png(&dir.join(format!("town_{f}.png")), 2, 2, |_, _| [v, v, v]);
    }
    png(&dir.join("cross.png"), 16, 12, |x, y| {
        [(x * 15) as u8, (y * 20) as u8, 0]
    });
    png(&dir.join("latlong.png"), 32, 16, |x, _| {
        [(x * 8) as u8, 0, 0]
    });
    png(&dir.join("pano.png"), 32, 8, |_, y| [0, (y * 30) as u8, 0]);
    let text = r#"
[render]
environment = { cube = "sky/" }

[[objects]]
name = "a"
mesh = { shape = "uv_sphere" }
reflection = { environment = { cube = "sky" } }

[[objects]]
name = "b"
mesh = { shape = "uv_sphere" }
reflection = { environment = { cube = "town_" } }

[[objects]]
name = "c"
mesh = { shape = "uv_sphere" }
reflection = { environment = { cross = "cross.png" } }

[[objects]]
name = "d"
mesh = { shape = "uv_sphere" }
reflection = { environment = { sphere = "latlong.png" } }

[[objects]]
name = "e"
mesh = { shape = "uv_sphere" }
reflection = { environment = { cylinder = "pano.png", color_space = "linear" } }

[[objects]]
name = "f"
mesh = { shape = "uv_sphere" }
reflection = { environment = { sphere = "latlong.png", color_space = "linear" } }
"#;
    let loaded = build(text, &dir).unwrap_or_else(|e| panic!("{e}"));
    let s = &loaded.scene;
    let env = |name: &str| match &object_named(s, name).materials[0]
        .reflection
        .as_ref()
        .unwrap()
        .source
    {
        EnvSource::Map(e) => e.clone(),
        other => panic!("{other:?}"),
    };
    let bg = s.settings.environment.clone().unwrap();
    // "sky/" and "sky" are one folder: one load, shared with the background.
    assert!(Arc::ptr_eq(&env("a"), &bg));
    let Environment::Cube(c) = &*bg else { panic!() };
    assert_eq!(c.size(), 8);
    // Face order +x, −x, …: face k has red 40·k (sRGB-decoded).
    for k in 0..6 {
        let t = c.face(k).level(0).unwrap().texel(3, 3);
        let want = gloss::testing::srgb8_to_linear(40 * k as u8);
        assert!((t[0] - want).abs() < 1e-6, "face {k}: {t:?}");
    }
    assert!(matches!(&*env("b"), Environment::Cube(c) if c.size() == 2));
    assert!(matches!(&*env("c"), Environment::Cube(c) if c.size() == 4));
    match &*env("d") {
        Environment::Sphere(t) => assert_eq!((t.width(), t.height()), (32, 16)),
        other => panic!("{other:?}"),
    }
    match &*env("e") {
        Environment::Cylinder(t) => {
            assert_eq!((t.width(), t.height()), (32, 8));
            // Linear: the stored value 30/255 as it is.
            let v = t.level(0).unwrap().texel(0, 1)[1];
            assert!((v - 30.0 / 255.0).abs() < 1e-6, "{v}");
        }
        other => panic!("{other:?}"),
    }
    // The same file in another colour space is another texture.
    assert!(!Arc::ptr_eq(&env("d"), &env("f")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn environment_load_errors_name_the_key() {
    let dir = fresh_dir("scene-env", "errors");
    png(&dir.join("square.png"), 8, 8, |_, _| [1, 2, 3]);
    // Not a cross layout.
    let text = "[[objects]]\nmesh = { shape = \"cube\" }\nreflection = { environment = { cross = \"square.png\" } }\n";
    let (f, line, column, m) = scene_error(build(text, &dir).unwrap_err());
    assert_eq!((f, line, column), (dir.join("scene.toml"), 3, 40));
    assert!(
        m.starts_with("objects[0].reflection.environment.cross: cannot load the environment"),
        "{m}"
    );
    assert!(m.contains("not a cross layout"), "{m}");
    // A folder with no faces.
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let text = "[render]\nenvironment = { cube = \"empty/\" }\n";
    let (_, line, column, m) = scene_error(build(text, &dir).unwrap_err());
    assert_eq!((line, column), (2, 24));
    assert!(
        m.contains("render.environment.cube") && m.contains("no cube face 'px'"),
        "{m}"
    );
    // Over the scene's texture limits.
    let text =
        "[render]\ntexture_limits = { max_width = 4 }\nenvironment = { sphere = \"square.png\" }\n";
    let (_, line, _, m) = scene_error(build(text, &dir).unwrap_err());
    assert_eq!(line, 3);
    assert!(
        m.contains("render.environment.sphere") && m.contains("limit"),
        "{m}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn load_time_mistakes_are_at_their_keys() {
    for (name, line, column, needle) in [
        (
            "env_missing_file.toml",
            4,
            26,
            "render.environment.sphere: cannot load the environment",
        ),
        (
            "gltf_missing_file.toml",
            3,
            8,
            "objects[0].mesh: cannot load the glTF file",
        ),
        (
            "normal_map_without_uvs.toml",
            3,
            14,
            "objects[0].normal_map: mesh 'tri' has no texture coordinates",
        ),
    ] {
        let path = data("bad_scenes").join(name);
        let (f, l, c, m) = scene_error(scene_file::load(&path).unwrap_err());
        assert_eq!((f, l, c), (path.clone(), line, column), "{name}: {m}");
        assert!(m.contains(needle), "{name}: {m}");
    }
}

#[test]
fn the_humus_cube_loads_through_a_scene_and_is_shared() {
    let dir = assets_or_skip!("the_humus_cube_loads_through_a_scene_and_is_shared");
    let cube = dir.join("envmaps/cube_humus_magnum_512");
    let text = format!(
        "[render]\nwidth = 48\nheight = 32\nenvironment = {{ cube = {0:?} }}\n\
         [[objects]]\nmesh = {{ shape = \"uv_sphere\" }}\nmaterial = {{ kd = 0, ks = 0 }}\n\
         reflection = {{ environment = {{ cube = {0:?} }}, reflectivity = 1, combine = \"mix\" }}\n",
        format!("{}/", cube.display())
    );
    let loaded = build(&text, &dir).unwrap_or_else(|e| panic!("{e}"));
    let s = &loaded.scene;
    let bg = s.settings.environment.clone().unwrap();
    let Environment::Cube(c) = &*bg else { panic!() };
    assert_eq!(c.size(), 512);
    assert_eq!(c.face(0).levels(), 10);
    match &s.objects[0].materials[0]
        .reflection
        .as_ref()
        .unwrap()
        .source
    {
        EnvSource::Map(e) => assert!(Arc::ptr_eq(e, &bg)),
        other => panic!("{other:?}"),
    }
    let frame = gloss::Renderer::new(2).unwrap().render(s).unwrap();
    // The background is the sky, not the flat colour, in every corner.
    let flat = s.settings.background;
    for (x, y) in [(0, 0), (47, 0), (0, 31), (47, 31)] {
        let p = frame.pixel(x, y);
        assert!(p.iter().all(|v| v.is_finite()));
        assert_ne!(&p[..3], &flat[..3], "({x}, {y})");
    }
}

// ------------------------------------------------------------- rendering

/// A mirror sphere at the origin beside an emissive red cube at +x, seen
/// from +z; `reflection` is the sphere's reflection key (or none).
fn mirror_scene(reflection: &str) -> Scene {
    let text = format!(
        r#"
[render]
width = 96
height = 64
background = 0

[camera]
eye = [0, 0, 6]
target = [0, 0, 0]
fov = 30

[[lights]]
type = "ambient"
intensity = 0.1

[[objects]]
name = "mirror"
mesh = {{ shape = "uv_sphere", segments = 48, rings = 24 }}
material = {{ kd = 0.05, ks = 0, ka = 0 }}
{reflection}

[[objects]]
name = "red"
mesh = {{ shape = "cube", size = 1.5 }}
transform = {{ translate = [2.5, 0, 0] }}
material = {{ kd = 0, ks = 0, ka = 0, emission = [1, 0, 0] }}
"#
    );
    build(&text, Path::new("/nowhere"))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

#[test]
fn a_reflection_made_from_the_scene_renders_and_sees_its_neighbour() {
    let plain = mirror_scene("");
    let mirror = mirror_scene(
        "reflection = { environment = \"scene\", face_size = 32, reflectivity = 1, combine = \"mix\" }",
    );
    assert_eq!(
        mirror.objects[0].materials[0]
            .reflection
            .as_ref()
            .unwrap()
            .source,
        EnvSource::Scene { face_size: 32 }
    );
    let r = gloss::Renderer::new(2).unwrap();
    let a = r.render(&plain).unwrap();
    let b = r.render(&mirror).unwrap();
    assert!(b.color.iter().all(|p| p.iter().all(|v| v.is_finite())));
    // The sphere's right side (facing the cube) reflects red; its left
    // side, which faces away from the cube, does not.
    let (cx, cy) = project(&mirror, Vec3::ZERO);
    let (rx, _) = project(&mirror, Vec3::new(0.85, 0.0, 0.0));
    let (lx, _) = project(&mirror, Vec3::new(-0.85, 0.0, 0.0));
    let right = b.pixel(rx, cy);
    let left = b.pixel(lx, cy);
    assert!(
        right[0] > 0.3 && right[1] < 0.1,
        "right of the mirror: {right:?}"
    );
    assert!(left[0] < 0.05, "left of the mirror: {left:?}");
    assert!(a.pixel(rx, cy)[0] < 0.05, "without the reflection, no red");
    assert!(b.pixel(cx, cy)[3] > 0.0);
}

#[test]
fn gltf_objects_render_where_the_scene_puts_them() {
    let dir = assets_or_skip!("gltf_objects_render_where_the_scene_puts_them");
    let glb = dir.join("gltf/BoxTextured/glTF-Binary/BoxTextured.glb");
    let text = format!(
        r#"
[render]
width = 96
height = 64

[camera]
eye = [0, 0, 8]
target = [0, 0, 0]

[[lights]]
type = "ambient"
intensity = 1

[[objects]]
name = "box"
mesh = {:?}
transform = {{ translate = [2, 0, 0], rotate = [0, 30, 0] }}
cull = "none"
"#,
        glb.display().to_string()
    );
    let loaded = build(&text, &dir).unwrap_or_else(|e| panic!("{e}"));
    let s = &loaded.scene;
    assert_eq!(s.objects.len(), 1);
    let o = &s.objects[0];
    assert!(o.name.starts_with("box/"), "{}", o.name);
    assert_eq!(o.cull, Cull::None);
    assert!(o.materials[0].diffuse_map.is_some(), "the file's texture");
    // The file's own node transform, under the scene's.
    let g = gloss::gltf::load(&glb, &Default::default()).unwrap();
    let want = Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0))
        * Mat4::from_rotation_y(30f32.to_radians())
        * g.objects[0].world_from_object;
    assert!(o.world_from_object.abs_diff_eq(want, 1e-5));
    let centre = o.world_from_object * Vec4::new(0.0, 0.0, 0.0, 1.0);
    assert!((centre.truncate() - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5);
    let frame = gloss::Renderer::new(2).unwrap().render(s).unwrap();
    let (x, y) = project(s, Vec3::new(2.0, 0.0, 0.0));
    assert!(frame.pixel(x, y)[3] > 0.0, "the box is drawn at x = 2");
    let (x0, y0) = project(s, Vec3::ZERO);
    assert_eq!(frame.pixel(x0, y0)[3], s.settings.background[3]);
    assert_eq!(
        &frame.pixel(x0, y0)[..3],
        &s.settings.background[..3],
        "nothing at the origin"
    );
}

#[test]
fn gltf_objects_take_the_scene_material_and_maps() {
    let text = r#"
[[objects]]
name = "m"
mesh = "tri.gltf"
material = { kd = [0, 0.5, 0] }
normals = "average"
bump = { procedural = "perlin", size = 16, space = "texel", strength = 2 }
normal_map = { procedural = "checker", size = 8, scale = 0.25 }
"#;
    let loaded = scene_file::from_str(text, Format::Toml, &data("scenes/gen.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let o = &loaded.scene.objects[0];
    assert_eq!(o.name, "m/tri");
    assert_eq!(o.materials[0].kd, Vec3::new(0.0, 0.5, 0.0));
    assert!(o.materials[0].diffuse_map.is_none());
    let b = o.materials[0].bump.as_ref().unwrap();
    assert_eq!((b.strength, b.space), (2.0, BumpSpace::Texel));
    assert_eq!(o.materials[0].normal_map.as_ref().unwrap().scale, 0.25);
    assert_eq!(o.mesh.normals.len(), o.mesh.positions.len());
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn maps_outside_phong_shading_are_a_warning() {
    let text = r#"
[[objects]]
name = "flat"
mesh = { shape = "cube" }
shading = "constant"
bump = { procedural = "lecture_bump", size = 32 }

[[objects]]
name = "smooth"
mesh = { shape = "cube" }
shading = "gouraud"
normal_map = { procedural = "checker", size = 8 }

[[objects]]
name = "fine"
mesh = { shape = "cube" }
bump = { procedural = "lecture_bump", size = 32 }
"#;
    let loaded = build(text, Path::new("/nowhere")).unwrap();
    let w = &loaded.warnings;
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].starts_with("objects[0].bump: the bump map of 'flat' has no effect"),
        "{}",
        w[0]
    );
    assert!(w[0].contains("shaded constant"), "{}", w[0]);
    assert!(
        w[1].starts_with("objects[1].normal_map: the normal map of 'smooth'"),
        "{}",
        w[1]
    );
    // The maps are still there (a later --shading phong uses them).
    assert!(loaded.scene.objects[0].materials[0].bump.is_some());
}

#[test]
fn bump_and_normal_map_defaults_and_colour_space() {
    let text = r#"
[[objects]]
mesh = { shape = "plane" }
bump = { image = "checker.png" }
normal_map = { image = "checker.png", color_space = "srgb" }
"#;
    let loaded = scene_file::from_str(text, Format::Toml, &data("scenes/gen.toml")).unwrap();
    let m = &loaded.scene.objects[0].materials[0];
    let b = m.bump.as_ref().unwrap();
    assert_eq!((b.strength, b.space), (1.0, BumpSpace::Surface));
    let n = m.normal_map.as_ref().unwrap();
    assert_eq!(n.scale, 1.0);
    // Linear and sRGB reads of one file are two textures.
    assert!(!Arc::ptr_eq(&b.map.texture, &n.map.texture));
    // A normal map through a two-part mapping needs no uvs.
    let text = "[[objects]]\nmesh = \"tri.obj\"\nnormal_map = { procedural = \"checker\", size = 8, mapping = { surface = \"plane\" } }\n";
    let loaded = scene_file::from_str(text, Format::Toml, &data("scenes/gen.toml")).unwrap();
    assert!(loaded.scene.objects[0].materials[0].normal_map.is_some());
}

// ------------------------------------------------------------- MTL

fn build_one(text: &str, mesh: Mesh) -> gloss::Result<scene_file::LoadedScene> {
    let d = scene_file::parse(text, Format::Toml, &data("scenes/gen.toml"))?;
    d.build_with(move |_| Ok((mesh.clone(), Vec::new())))
}

#[test]
fn mtl_bump_with_bm_and_norm_load() {
    let mtl = MtlMaterial {
        name: "rough".into(),
        dir: data("scenes"),
        map_bump: Some("checker.png".into()),
        map_bump_options: "-bm 0.25 -s 2 2 -clamp on".into(),
        map_norm: Some("checker.png".into()),
        map_norm_options: "-o 0.5 0".into(),
        ..Default::default()
    };
    let loaded = build_one(
        "[[objects]]\nmesh = \"q.obj\"\n",
        quad_with(mtl.clone(), true),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let m = &loaded.scene.objects[0].materials[0];
    let b = m.bump.as_ref().expect("bump");
    assert_eq!((b.strength, b.space), (0.25, BumpSpace::Surface));
    assert_eq!(b.map.scale, Vec2::splat(2.0));
    assert_eq!(b.map.sampler.wrap_u, gloss::Wrap::Clamp);
    assert_eq!(b.map.coords, TexCoords::Uv);
    // A height map is data: read linearly (the 8x8 checker's stored values).
    let direct = gloss::image::load(
        data("scenes/checker.png"),
        ColorSpace::Linear,
        &Default::default(),
    )
    .unwrap();
    assert_eq!(
        b.map.texture.level(0).unwrap().texels(),
        direct.level(0).unwrap().texels()
    );
    let n = m.normal_map.as_ref().expect("norm");
    assert_eq!((n.scale, n.map.offset), (1.0, Vec2::new(0.5, 0.0)));
    // One linear file: one texture for both.
    assert!(Arc::ptr_eq(&b.map.texture, &n.map.texture));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);

    // Without -bm the strength is 1; a malformed -bm is a warning.
    let mtl2 = MtlMaterial {
        map_bump_options: "-bm lots".into(),
        ..mtl.clone()
    };
    let loaded = build_one("[[objects]]\nmesh = \"q.obj\"\n", quad_with(mtl2, true)).unwrap();
    assert_eq!(
        loaded.scene.objects[0].materials[0]
            .bump
            .as_ref()
            .unwrap()
            .strength,
        1.0
    );
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("-bm lots is malformed")),
        "{:?}",
        loaded.warnings
    );

    // The scene's keys replace the MTL's maps.
    let text = "[[objects]]\nmesh = \"q.obj\"\nbump = { procedural = \"perlin\", size = 16, strength = 3 }\n";
    let loaded = build_one(text, quad_with(mtl.clone(), true)).unwrap();
    let m = &loaded.scene.objects[0].materials[0];
    assert_eq!(m.bump.as_ref().unwrap().strength, 3.0);
    assert_eq!(
        m.normal_map.as_ref().unwrap().map.texture.width(),
        8,
        "norm kept"
    );

    // No uvs, or a missing file: warnings, the maps dropped.
    let loaded = build_one(
        "[[objects]]\nmesh = \"q.obj\"\n",
        quad_with(mtl.clone(), false),
    )
    .unwrap();
    let m = &loaded.scene.objects[0].materials[0];
    assert!(m.bump.is_none() && m.normal_map.is_none());
    let w = loaded.warnings.join("\n");
    assert!(
        w.contains("bump 'checker.png': the mesh has no texture coordinates"),
        "{w}"
    );
    assert!(
        w.contains("norm 'checker.png': the mesh has no texture coordinates"),
        "{w}"
    );
    let gone = MtlMaterial {
        map_bump: Some("nothing_here.png".into()),
        ..mtl
    };
    let loaded = build_one("[[objects]]\nmesh = \"q.obj\"\n", quad_with(gone, true)).unwrap();
    assert!(loaded.scene.objects[0].materials[0].bump.is_none());
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("bump 'nothing_here.png' not found")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn an_obj_file_with_bump_and_norm_statements_loads_them() {
    let dir = fresh_dir("scene-env", "obj");
    png(&dir.join("h.png"), 4, 4, |x, _| [(x * 60) as u8; 3]);
    std::fs::write(
        dir.join("q.mtl"),
        "newmtl q\nKd 1 1 1\nmap_Bump -bm 0.5 h.png\nmap_norm h.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("q.obj"),
        "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl q\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let loaded = build("[[objects]]\nmesh = \"q.obj\"\n", &dir).unwrap_or_else(|e| panic!("{e}"));
    let m = &loaded.scene.objects[0].materials[0];
    assert_eq!(m.bump.as_ref().expect("map_Bump").strength, 0.5);
    assert!(m.normal_map.is_some(), "map_norm");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let _ = std::fs::remove_dir_all(&dir);
}

// ------------------------------------------------------------- the docs example

#[test]
fn the_reflections_example_loads_and_renders() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/reflections.toml");
    let loaded = scene_file::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let mut scene = loaded.scene;
    assert_eq!(scene.settings.bounces, 2);
    let mirror = object_named(&scene, "mirror");
    assert_eq!(
        mirror.materials[0].reflection.as_ref().unwrap().source,
        EnvSource::Scene { face_size: 256 }
    );
    let block = object_named(&scene, "bumpy block");
    let b = block.materials[0].bump.as_ref().expect("bump");
    assert!(matches!(b.map.texture.width(), 320));
    // Rendered small (and with small faces), every pixel is finite and the
    // mirror's centre is drawn.
    scene.settings.width = 80;
    scene.settings.height = 50;
    for o in &mut scene.objects {
        for m in &mut o.materials {
            if let Some(r) = &mut m.reflection {
                r.source = EnvSource::Scene { face_size: 16 };
            }
        }
    }
    let frame = gloss::Renderer::new(2).unwrap().render(&scene).unwrap();
    assert!(frame.color.iter().all(|p| p.iter().all(|v| v.is_finite())));
    let (x, y) = project(&scene, Vec3::new(0.0, 1.0, 0.0));
    assert!(frame.pixel(x, y)[3] > 0.0);
}

#[test]
fn a_float_lat_long_image_is_linear_whatever_the_colour_space() {
    let dir = fresh_dir("scene-env", "hdr");
    let img = image::Rgb32FImage::from_fn(16, 8, |x, _| image::Rgb([2.5, x as f32 * 0.1, 0.0]));
    image::DynamicImage::ImageRgb32F(img)
        .save(dir.join("sky.hdr"))
        .unwrap();
    let text = "[render]\nenvironment = { sphere = \"sky.hdr\", color_space = \"srgb\" }\n";
    let loaded = build(text, &dir).unwrap_or_else(|e| panic!("{e}"));
    let env = loaded.scene.settings.environment.unwrap();
    let Environment::Sphere(t) = &*env else {
        panic!("{env:?}")
    };
    let texel = t.level(0).unwrap().texel(5, 3);
    // Radiance HDR stores 8-bit mantissas: 2.5 and 0.5 are exact.
    assert_eq!((texel[0], texel[1]), (2.5, 0.5), "{texel:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A caller-made environment (`EnvDescription::given`, how the Python
/// package passes arrays) is used as it is, for the background and for a
/// reflection, and the path its table names is never read.
#[test]
fn a_caller_made_environment_replaces_the_file_its_table_names() {
    let dir = fresh_dir("scene-env", "given");
    let text = r#"
[render]
width = 16
height = 16
environment = { sphere = "nowhere.png" }

[[objects]]
mesh = { shape = "uv_sphere" }
reflection = { environment = { cylinder = "nowhere-either.png" } }
"#;
    let texel = |v: f32| {
        let t = gloss::Texture::from_rgba_f32(2, 2, &[v; 16]).expect("2x2 texture");
        Arc::new(Environment::Sphere(t))
    };
    let (background, reflected) = (texel(0.25), texel(0.75));
    // Without the environments, the missing files are the error.
    let e = build(text, &dir).expect_err("no such files");
    assert!(e.to_string().contains("nowhere.png"), "{e}");
    let mut desc = scene_file::parse(text, Format::Toml, &dir.join("given.toml")).expect("parses");
    desc.environment.as_mut().expect("a background").given =
        Some(scene_file::GivenEnvironment(background.clone()));
    match &mut desc.objects[0]
        .reflection
        .as_mut()
        .expect("a reflection")
        .source
    {
        EnvSourceDescription::Map(m) => {
            m.given = Some(scene_file::GivenEnvironment(reflected.clone()))
        }
        other => panic!("{other:?}"),
    }
    let scene = desc.build().expect("builds with no file read").scene;
    assert!(Arc::ptr_eq(
        scene.settings.environment.as_ref().expect("background"),
        &background
    ));
    let r = scene.objects[0].materials[0]
        .reflection
        .as_ref()
        .expect("reflection");
    assert!(matches!(&r.source, EnvSource::Map(m) if Arc::ptr_eq(m, &reflected)));
    // Two descriptions with one given environment are equal; with two equal copies, not.
    let a = scene_file::GivenEnvironment(background.clone());
    assert_eq!(a, scene_file::GivenEnvironment(background.clone()));
    assert_ne!(a, scene_file::GivenEnvironment(texel(0.25)));
}

/// `cube = { px = …, … }` names six files one by one: the same cube as the
/// folder of the same faces; a missing face and a stray key are errors at
/// their place.
#[test]
fn a_cube_table_names_its_six_faces() {
    let dir = fresh_dir("scene-env", "cube-table");
    std::fs::create_dir_all(dir.join("sky")).unwrap();
    let odd = ["east", "west", "up", "down", "north", "south"];
    for (k, f) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
        let v = 40 * k as u8;
        png(&dir.join(format!("sky/{f}.png")), 4, 4, |_, _| {
            [v, 255 - v, 7]
        });
        png(&dir.join(format!("{}.png", odd[k])), 4, 4, |_, _| {
            [v, 255 - v, 7]
        });
    }
    let from_folder = build("[render]\nenvironment = { cube = \"sky/\" }\n", &dir).unwrap();
    let table = r#"[render]
environment = { cube = { px = "east.png", nx = "west.png", py = "up.png", ny = "down.png", pz = "north.png", nz = "south.png" } }
"#;
    let from_table = build(table, &dir).unwrap();
    assert_eq!(
        from_folder.scene.settings.environment,
        from_table.scene.settings.environment
    );
    let desc = scene_file::parse(table, Format::Toml, &dir.join("t.toml")).unwrap();
    let faces = desc.environment.unwrap().faces.expect("six named faces");
    assert_eq!(faces[4], dir.join("north.png"));

    let missing = "[render]\nenvironment = { cube = { px = \"east.png\" } }\n";
    let (_, line, _, m) = scene_error(build(missing, &dir).unwrap_err());
    assert_eq!(line, 2);
    assert!(
        m.contains("missing key \"nx\"") && m.contains("px nx py ny pz nz"),
        "{m}"
    );
    let stray = "[render]\nenvironment = { cube = { px = \"a\", east = \"b\" } }\n";
    let (_, _, _, m) = scene_error(build(stray, &dir).unwrap_err());
    assert!(m.contains("\"east\": unknown key"), "{m}");
    let not_cube = "[render]\nenvironment = { sphere = { px = \"a\" } }\n";
    let (_, _, _, m) = scene_error(build(not_cube, &dir).unwrap_err());
    assert!(m.contains("expected an image file path"), "{m}");
}
