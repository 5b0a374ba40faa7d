//! Textures from the scene file and from OBJ/MTL (docs/scene-format.md,
//! "Textures"): every key of `texture` / `specular_texture` parses to the
//! documented [`TextureDescription`] and builds to the expected
//! [`TextureMap`]; images are loaded once and shared; load-time mistakes
//! (a missing image, a decompression bomb, `uv` on a mesh without uvs) name
//! the file, line and key; MTL `map_Kd` / `map_Ks` are loaded relative to
//! the MTL's folder with `-s`, `-o` and `-clamp` honoured, and what cannot
//! be used is a warning. (The bad keys themselves are in scene_file.rs's
//! corpus, tests/data/bad_scenes/texture_*.toml.)

use crate::common::{fresh_dir, object_named, png_declaring, quad_with, scene_error};

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::{Vec2, Vec3};
use gloss::procedural::{Param, Procedural};
use gloss::scene_file::{
    self, filter_from_name, Format, MappingDescription, MeshSource, SceneDescription, TextureSource,
};
use gloss::testing::mapping::{Frame, OMapping, Surface};
use gloss::TexCoords;
use gloss::{ColorSpace, Limits, MagFilter, MinFilter, Sampler, Wrap};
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

// ------------------------------------------------------------- the example

#[test]
fn textured_example_parses_to_the_documented_fields() {
    let d = parse_file(&data("scenes/textured.toml"));
    assert_eq!(
        d.texture_limits,
        Limits {
            max_width: 4096,
            max_height: 4096,
            max_bytes: 268_435_456,
            headers_only: false,
            memory_left: None,
        }
    );
    let scenes = data("scenes");

    // globe: procedural checker with params, size, anisotropic, sphere mapping.
    let globe = &d.objects[0];
    assert_eq!(globe.material.as_ref().unwrap().miss_color, Vec3::Y);
    let t = globe.texture.as_ref().expect("globe texture");
    let mut checker = Procedural::from_name("checker").unwrap();
    checker.set("squares_u", Param::Number(16.0)).unwrap();
    checker.set("squares_v", Param::Number(8.0)).unwrap();
    checker
        .set("color_a", Param::Color([0.8, 0.1, 0.1]))
        .unwrap();
    assert_eq!(
        t.source,
        TextureSource::Procedural {
            pattern: checker,
            width: 1024,
            height: 512
        }
    );
    assert_eq!(
        t.sampler,
        Sampler {
            min: MinFilter::Anisotropic,
            max_anisotropy: 8.0,
            ..Sampler::default()
        }
    );
    assert_eq!(
        t.mapping,
        MappingDescription::TwoPart {
            surface: Surface::Sphere,
            via: OMapping::Centroid,
            centre: None,
            axes: None,
            size: [None; 3],
            blend: 0.0
        }
    );
    assert_eq!((t.scale, t.offset), (Vec2::ONE, Vec2::ZERO));
    assert_eq!(t.location.key, "objects[0].texture");
    assert_eq!(t.source_location.key, "objects[0].texture.procedural");
    assert_eq!(t.mapping_location.key, "objects[0].texture.mapping");
    assert!(globe.specular_texture.is_none());

    // floor: image with nearest (min and mag) and a scale; a specular perlin.
    let floor = &d.objects[1];
    let t = floor.texture.as_ref().expect("floor texture");
    assert_eq!(
        t.source,
        TextureSource::Image {
            path: scenes.join("checker.png"),
            color_space: ColorSpace::Srgb
        }
    );
    assert_eq!(
        t.sampler,
        Sampler {
            min: MinFilter::Nearest,
            mag: MagFilter::Nearest,
            ..Sampler::default()
        }
    );
    assert_eq!(t.mapping, MappingDescription::Uv);
    assert_eq!(t.scale, Vec2::new(5.0, 5.0));
    assert_eq!(t.mapping_location.key, "objects[1].texture");
    let s = floor.specular_texture.as_ref().expect("floor specular");
    let mut perlin = Procedural::from_name("perlin").unwrap();
    perlin.set("scale", Param::Number(4.0)).unwrap();
    assert_eq!(
        s.source,
        TextureSource::Procedural {
            pattern: perlin,
            width: 256,
            height: 256
        }
    );
    assert_eq!(s.sampler, Sampler::default());
    assert_eq!(s.location.key, "objects[1].specular_texture");

    // crate: per-axis wrap, offset, lod bias, box mapping with edges and blend.
    let t = d.objects[2].texture.as_ref().expect("crate texture");
    assert_eq!(
        t.sampler,
        Sampler {
            wrap_u: Wrap::Clamp,
            wrap_v: Wrap::Mirror,
            lod_bias: -0.5,
            ..Sampler::default()
        }
    );
    assert_eq!(t.offset, Vec2::new(0.25, 0.0));
    assert_eq!(
        t.mapping,
        MappingDescription::TwoPart {
            surface: Surface::Box,
            via: OMapping::SurfaceNormal,
            centre: None,
            axes: None,
            size: [Some(0.5); 3],
            blend: 0.2
        }
    );

    // poster: linear colour space, magnification only, a given plane frame.
    let t = d.objects[3].texture.as_ref().expect("poster texture");
    assert_eq!(
        t.source,
        TextureSource::Image {
            path: scenes.join("checker.png"),
            color_space: ColorSpace::Linear
        }
    );
    assert_eq!(
        t.sampler,
        Sampler {
            mag: MagFilter::Nearest,
            ..Sampler::default()
        }
    );
    assert_eq!(
        t.mapping,
        MappingDescription::TwoPart {
            surface: Surface::Plane,
            via: OMapping::SurfaceNormal,
            centre: Some(Vec3::ZERO),
            axes: Some([Vec3::X, Vec3::NEG_Z, Vec3::Y]),
            size: [Some(2.0), Some(2.0), None],
            blend: 0.0
        }
    );
}

#[test]
fn textured_example_builds_to_shared_texture_maps() {
    let scene = scene_file::load(&data("scenes/textured.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene;
    let globe = object_named(&scene, "globe");
    let map = globe.materials[0].diffuse_map.as_ref().expect("globe map");
    assert_eq!((map.texture.width(), map.texture.height()), (1024, 512));
    // The fitted frame is the one TexCoords::fit gives on the object's mesh.
    let fitted = TexCoords::fit(Surface::Sphere, OMapping::Centroid, &globe.mesh).unwrap();
    assert_eq!(map.coords, fitted);
    assert_eq!(globe.materials[0].miss_color, Vec3::Y);
    assert!(globe.materials[0].specular_map.is_none());

    let floor = object_named(&scene, "floor");
    let crate_ = object_named(&scene, "crate");
    let poster = object_named(&scene, "poster");
    let f = floor.materials[0].diffuse_map.as_ref().unwrap();
    let c = crate_.materials[0].diffuse_map.as_ref().unwrap();
    let p = poster.materials[0].diffuse_map.as_ref().unwrap();
    assert_eq!((f.texture.width(), f.texture.height()), (8, 8));
    assert_eq!(f.coords, TexCoords::Uv);
    assert_eq!(f.scale, Vec2::splat(5.0));
    // One file in one colour space is loaded once; in another it is another texture.
    assert!(Arc::ptr_eq(&f.texture, &c.texture));
    assert!(!Arc::ptr_eq(&f.texture, &p.texture));
    // sRGB decoding: the light squares (230) are 0.7913 linear, the linear
    // reading keeps 230/255.
    let srgb = f.texture.level(0).unwrap().texel(0, 0)[0];
    let linear = p.texture.level(0).unwrap().texel(0, 0)[0];
    assert!((srgb - 0.791_298).abs() < 1e-4, "{srgb}");
    assert!((linear - 230.0 / 255.0).abs() < 1e-6, "{linear}");
    let spec = floor.materials[0].specular_map.as_ref().unwrap();
    assert_eq!((spec.texture.width(), spec.texture.height()), (256, 256));

    // Box: fitted centre and axes, the given edges halved, the blend.
    let TexCoords::TwoPart { mapping, .. } = c.coords else {
        panic!("crate: {:?}", c.coords)
    };
    assert_eq!(mapping.surface, Surface::Box);
    assert_eq!(mapping.frame.size(), Vec3::splat(0.5));
    assert_eq!(mapping.frame.axes(), [Vec3::X, Vec3::Y, Vec3::Z]);
    assert!(mapping.frame.centre().length() < 1e-6);
    assert_eq!(mapping.box_blend, 0.2);

    // Plane: the given frame, its depth fitted (the plane shape is flat in y,
    // so the fitted depth is the padded 10⁻³ of the largest half extent).
    let TexCoords::TwoPart { mapping, .. } = p.coords else {
        panic!("poster: {:?}", p.coords)
    };
    let fit = match TexCoords::fit(Surface::Plane, OMapping::SurfaceNormal, &poster.mesh).unwrap() {
        TexCoords::TwoPart { mapping, .. } => mapping.frame,
        other => panic!("{other:?}"),
    };
    let want = Frame::new(
        Vec3::ZERO,
        Vec3::X,
        Vec3::NEG_Z,
        Vec3::Y,
        Vec3::new(2.0, 2.0, fit.size().z),
    )
    .unwrap();
    assert_eq!(mapping.frame, want);
}

#[test]
fn the_documented_texture_example_is_the_tested_one() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene-format.md"),
    )
    .expect("docs/scene-format.md");
    let section = doc.find("\n## Textures").expect("a Textures section");
    let start = section + doc[section..].find("```toml\n").expect("a toml block") + 8;
    let len = doc[start..].find("```").expect("closed");
    let example = std::fs::read_to_string(data("scenes/textured.toml")).expect("example");
    assert_eq!(
        &doc[start..start + len],
        example,
        "docs/scene-format.md (Textures) and tests/data/scenes/textured.toml differ"
    );
}

#[test]
fn json_texture_keys_are_the_toml_ones() {
    let toml = r#"
[[objects]]
mesh = { shape = "cube" }
texture = { image = "a.png", wrap = ["mirror", "clamp"], filter = "ewa", mapping = { surface = "cylinder", via = "normal", size = [1, 3] } }
"#;
    let json = r#"{"objects": [{"mesh": {"shape": "cube"},
      "texture": {"image": "a.png", "wrap": ["mirror", "clamp"], "filter": "ewa",
                  "mapping": {"surface": "cylinder", "via": "normal", "size": [1, 3]}}}]}"#;
    let t = scene_file::parse(toml, Format::Toml, Path::new("/s/a.toml")).unwrap();
    let j = scene_file::parse(json, Format::Json, Path::new("/s/a.json")).unwrap();
    let (t, j) = (
        t.objects[0].texture.clone().unwrap(),
        j.objects[0].texture.clone().unwrap(),
    );
    assert_eq!(
        (t.source.clone(), t.sampler, t.mapping),
        (j.source, j.sampler, j.mapping)
    );
    assert_eq!(
        t.mapping,
        MappingDescription::TwoPart {
            surface: Surface::Cylinder,
            via: OMapping::Normal,
            centre: None,
            axes: None,
            size: [Some(1.0), Some(3.0), Some(1.0)],
            blend: 0.0
        }
    );
    assert_eq!(t.sampler.min, MinFilter::Ewa);
    assert_eq!(
        (t.sampler.wrap_u, t.sampler.wrap_v),
        (Wrap::Mirror, Wrap::Clamp)
    );
    assert_eq!(
        t.source,
        TextureSource::Image {
            path: PathBuf::from("/s/a.png"),
            color_space: ColorSpace::Srgb
        }
    );
}

#[test]
fn every_filter_name_and_its_sampler() {
    let expect = [
        ("nearest", MinFilter::Nearest, MagFilter::Nearest),
        ("linear", MinFilter::Linear, MagFilter::Linear),
        ("bilinear", MinFilter::Linear, MagFilter::Linear),
        (
            "nearest_mipmap_nearest",
            MinFilter::NearestMipmapNearest,
            MagFilter::Linear,
        ),
        (
            "linear_mipmap_nearest",
            MinFilter::LinearMipmapNearest,
            MagFilter::Linear,
        ),
        (
            "nearest_mipmap_linear",
            MinFilter::NearestMipmapLinear,
            MagFilter::Linear,
        ),
        (
            "linear_mipmap_linear",
            MinFilter::LinearMipmapLinear,
            MagFilter::Linear,
        ),
        (
            "trilinear",
            MinFilter::LinearMipmapLinear,
            MagFilter::Linear,
        ),
        ("anisotropic", MinFilter::Anisotropic, MagFilter::Linear),
        ("ewa", MinFilter::Ewa, MagFilter::Linear),
    ];
    assert_eq!(scene_file::FILTERS.len(), expect.len());
    for (name, min, mag) in expect {
        let text = format!(
            "[[objects]]\nmesh = {{ shape = \"cube\" }}\ntexture = {{ procedural = \"wood\", filter = \"{name}\" }}\n"
        );
        let d = scene_file::parse(&text, Format::Toml, Path::new("/s.toml")).unwrap();
        let s = d.objects[0].texture.as_ref().unwrap().sampler;
        assert_eq!((s.min, s.mag), (min, mag), "{name}");
        let (m, g) = filter_from_name(name).unwrap();
        assert_eq!((m, g.unwrap_or(MagFilter::Linear)), (min, mag), "{name}");
    }
    // mag_filter wins over what filter implies.
    let d = scene_file::parse(
        "[[objects]]\nmesh = { shape = \"cube\" }\ntexture = { procedural = \"wood\", mag_filter = \"linear\", filter = \"nearest\" }\n",
        Format::Toml,
        Path::new("/s.toml"),
    )
    .unwrap();
    let s = d.objects[0].texture.as_ref().unwrap().sampler;
    assert_eq!((s.min, s.mag), (MinFilter::Nearest, MagFilter::Linear));
    let e = filter_from_name("anisotropc").unwrap_err().to_string();
    assert!(e.contains("did you mean \"anisotropic\""), "{e}");
    assert!(filter_from_name("blurry")
        .unwrap_err()
        .to_string()
        .contains("valid filters: nearest"));
}

#[test]
fn defaults_of_a_bare_texture() {
    let d = scene_file::parse(
        "[[objects]]\nmesh = { shape = \"cube\" }\ntexture = { procedural = \"bricks\" }\n",
        Format::Toml,
        Path::new("/s.toml"),
    )
    .unwrap();
    assert_eq!(d.texture_limits, Limits::default());
    let t = d.objects[0].texture.as_ref().unwrap();
    assert_eq!(
        t.source,
        TextureSource::Procedural {
            pattern: Procedural::from_name("bricks").unwrap(),
            width: 512,
            height: 512
        }
    );
    assert_eq!(t.sampler, Sampler::default());
    assert_eq!(t.mapping, MappingDescription::Uv);
    assert_eq!((t.scale, t.offset), (Vec2::ONE, Vec2::ZERO));
    assert!(d.objects[0].material.is_none());
    // Built: every material slot of the cube gets it; miss colour is magenta.
    let scene = d.build().unwrap().scene;
    for m in &scene.objects[0].materials {
        assert!(m.diffuse_map.is_some());
        assert_eq!(m.miss_color, Vec3::new(1.0, 0.0, 1.0));
    }
}

// ------------------------------------------------------------- load-time errors

#[test]
fn a_missing_image_is_an_error_naming_it_and_the_key() {
    let path = data("bad_scenes/texture_missing_image.toml");
    let (f, line, column, message) = scene_error(scene_file::load(&path).unwrap_err());
    assert_eq!((f, line, column), (path, 3, 21));
    assert!(
        message.starts_with("objects[0].texture.image: cannot load the texture"),
        "{message}"
    );
    assert!(message.contains("no_such_wood.png"), "{message}");
}

#[test]
fn an_image_that_is_not_a_file_is_refused() {
    for image in ["/dev/null", "."] {
        let text = format!(
            "[[objects]]\nmesh = {{ shape = \"cube\" }}\ntexture = {{ image = {image:?} }}\n"
        );
        let (_, line, _, message) = scene_error(
            scene_file::from_str(&text, Format::Toml, &data("scenes/inline.toml")).unwrap_err(),
        );
        assert_eq!(line, 3, "{image}");
        assert!(message.contains("not a regular file"), "{image}: {message}");
    }
}

#[test]
fn uv_mapping_on_a_mesh_without_uvs_asks_for_a_mapping() {
    let path = data("bad_scenes/texture_uv_without_uvs.toml");
    let (f, line, column, message) = scene_error(scene_file::load(&path).unwrap_err());
    assert_eq!((f, line, column), (path, 4, 1));
    assert!(message.starts_with("objects[0].texture:"), "{message}");
    assert!(message.contains("no texture coordinates"), "{message}");
    assert!(message.contains("mapping = { surface"), "{message}");
    // With a mapping the same mesh is fine; the error then names `mapping`
    // only when the mapping itself is at fault.
    let text = "[[objects]]\nmesh = \"../scenes/tri.obj\"\ntexture = { procedural = \"checker\", size = 8, mapping = { surface = \"plane\" } }\n";
    let loaded = scene_file::from_str(text, Format::Toml, &data("bad_scenes/inline.toml")).unwrap();
    let map = loaded.scene.objects[0].materials[0]
        .diffuse_map
        .as_ref()
        .unwrap();
    assert!(matches!(map.coords, TexCoords::TwoPart { .. }));
    let text = "[[objects]]\nmesh = \"../scenes/tri.obj\"\ntexture = { procedural = \"checker\", size = 8, mapping = \"uv\" }\n";
    let (_, line, column, message) = scene_error(
        scene_file::from_str(text, Format::Toml, &data("bad_scenes/inline.toml")).unwrap_err(),
    );
    assert_eq!((line, column), (3, 57));
    assert!(
        message.starts_with("objects[0].texture.mapping:"),
        "{message}"
    );
}

#[test]
fn a_png_declaring_100000_squared_is_refused_through_the_scene() {
    let dir = fresh_dir("scene-texture", "bomb");
    png_declaring(&dir.join("bomb.png"), 100_000, 100_000);
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        "[[objects]]\nmesh = { shape = \"plane\" }\ntexture = { image = \"bomb.png\" }\n",
    )
    .unwrap();
    let start = Instant::now();
    let (f, line, column, message) = scene_error(scene_file::load(&scene).unwrap_err());
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
    assert_eq!((f, line, column), (scene.clone(), 3, 21));
    assert!(message.contains("objects[0].texture.image"), "{message}");
    assert!(message.contains("bomb.png"), "{message}");
    assert!(message.contains("limit"), "{message}");

    // The scene's own limits apply: an 8×8 image is refused under max 4×4,
    // and under a byte limit smaller than its mip chain.
    for limits in ["max_width = 4", "max_height = 4", "max_bytes = 1000"] {
        std::fs::copy(data("scenes/checker.png"), dir.join("checker.png")).unwrap();
        std::fs::write(
            &scene,
            format!("[render]\ntexture_limits = {{ {limits} }}\n[[objects]]\nmesh = {{ shape = \"plane\" }}\ntexture = {{ image = \"checker.png\" }}\n"),
        )
        .unwrap();
        let (_, line, _, message) = scene_error(scene_file::load(&scene).unwrap_err());
        assert_eq!(line, 5, "{limits}");
        assert!(
            message.contains("checker.png") && message.contains("limit"),
            "{limits}: {message}"
        );
        // The image's actual size is stated (issue 13 §3: image-rs's
        // "Image size exceeds limit" said neither size).
        assert!(message.contains("8x8"), "{limits}: {message}");
        if limits != "max_bytes = 1000" {
            assert!(message.contains("exceeds the limit"), "{limits}: {message}");
        }
    }
    std::fs::write(
        &scene,
        "[render]\ntexture_limits = { max_width = 8, max_height = 8 }\n[[objects]]\nmesh = { shape = \"plane\" }\ntexture = { image = \"checker.png\" }\n",
    )
    .unwrap();
    scene_file::load(&scene).unwrap_or_else(|e| panic!("8x8 within 8x8: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn procedural_textures_obey_the_scene_limits_too() {
    let text = "[render]\ntexture_limits = { max_bytes = 100000 }\n[[objects]]\nmesh = { shape = \"cube\" }\n\
                texture = { procedural = \"marble\", size = 128 }\n";
    let (_, line, column, message) = scene_error(
        scene_file::from_str(text, Format::Toml, Path::new("/s/limits.toml")).unwrap_err(),
    );
    assert_eq!((line, column), (5, 26));
    assert!(
        message.starts_with("objects[0].texture.procedural: cannot make the texture"),
        "{message}"
    );
    assert!(
        message.contains("128x128 marble") && message.contains("100000 bytes"),
        "{message}"
    );
    let text = text.replace("size = 128", "size = 64");
    scene_file::from_str(&text, Format::Toml, Path::new("/s/limits.toml")).unwrap();
}

#[test]
fn one_file_under_two_spellings_is_loaded_once() {
    let text = "[[objects]]\nmesh = { shape = \"cube\" }\ntexture = { image = \"checker.png\" }\n\
                [[objects]]\nmesh = { shape = \"plane\" }\ntexture = { image = \"./checker.png\" }\n\
                specular_texture = { image = \"../scenes/checker.png\" }\n";
    let scene = scene_file::from_str(text, Format::Toml, &data("scenes/inline.toml"))
        .unwrap()
        .scene;
    let a = &scene.objects[0].materials[0]
        .diffuse_map
        .as_ref()
        .unwrap()
        .texture;
    let b = &scene.objects[1].materials[0]
        .diffuse_map
        .as_ref()
        .unwrap()
        .texture;
    let c = &scene.objects[1].materials[0]
        .specular_map
        .as_ref()
        .unwrap()
        .texture;
    assert!(Arc::ptr_eq(a, b) && Arc::ptr_eq(a, c));
}

// ------------------------------------------------------------- MTL maps

fn build_one(text: &str, mesh: Mesh) -> gloss::Result<scene_file::LoadedScene> {
    scene_file::parse(text, Format::Toml, &data("scenes/inline.toml"))?
        .build_with(|_: &MeshSource| Ok((mesh.clone(), Vec::new())))
}

#[test]
fn mtl_maps_load_with_their_options_relative_to_the_mtl_folder() {
    let mtl = MtlMaterial {
        name: "painted".into(),
        dir: data("scenes"),
        map_kd: Some("checker.png".into()),
        map_kd_options: "-s 2 3 1 -o 0.5 -0.25 -clamp on -bm 0.2 -mm 0 1".into(),
        map_ks: Some("checker.png".into()),
        map_ks_options: "-o 0.1 -clamp wobbly".into(),
        ..Default::default()
    };
    let loaded = build_one("[[objects]]\nmesh = \"q.obj\"\n", quad_with(mtl, true)).unwrap();
    let m = &loaded.scene.objects[0].materials[0];
    let kd = m.diffuse_map.as_ref().expect("map_Kd");
    assert_eq!(kd.scale, Vec2::new(2.0, 3.0));
    assert_eq!(kd.offset, Vec2::new(0.5, -0.25));
    assert_eq!(
        (kd.sampler.wrap_u, kd.sampler.wrap_v),
        (Wrap::Clamp, Wrap::Clamp)
    );
    assert_eq!(kd.sampler.min, MinFilter::LinearMipmapLinear);
    assert_eq!(kd.coords, TexCoords::Uv);
    let ks = m.specular_map.as_ref().expect("map_Ks");
    assert_eq!((ks.scale, ks.offset), (Vec2::ONE, Vec2::new(0.1, 0.0)));
    assert_eq!(ks.sampler.wrap_u, Wrap::Repeat);
    // Both are sRGB colour textures of the same file: one texture.
    assert!(Arc::ptr_eq(&kd.texture, &ks.texture));
    let w = loaded.warnings.join("\n");
    for needle in [
        "option -bm is not supported",
        "option -mm is not supported",
        "-clamp wobbly is malformed",
    ] {
        assert!(w.contains(needle), "no '{needle}' in:\n{w}");
    }
    assert!(w.contains("material \"painted\""), "{w}");
}

#[test]
fn scene_textures_override_mtl_maps() {
    let mtl = MtlMaterial {
        name: "painted".into(),
        dir: data("scenes"),
        map_kd: Some("checker.png".into()),
        map_ks: Some("checker.png".into()),
        ..Default::default()
    };
    let text = "[[objects]]\nmesh = \"q.obj\"\ntexture = { procedural = \"uv_grid\", size = 16 }\n";
    let loaded = build_one(text, quad_with(mtl.clone(), true)).unwrap();
    let m = &loaded.scene.objects[0].materials[0];
    assert_eq!(m.diffuse_map.as_ref().unwrap().texture.width(), 16);
    assert_eq!(
        m.specular_map.as_ref().unwrap().texture.width(),
        8,
        "map_Ks kept"
    );
    let text = "[[objects]]\nmesh = \"q.obj\"\nspecular_texture = { procedural = \"uv_grid\", size = 16 }\n";
    let m = build_one(text, quad_with(mtl.clone(), true))
        .unwrap()
        .scene
        .objects[0]
        .materials[0]
        .clone();
    assert_eq!(
        m.diffuse_map.as_ref().unwrap().texture.width(),
        8,
        "map_Kd kept"
    );
    assert_eq!(m.specular_map.as_ref().unwrap().texture.width(), 16);
    // A `material` key replaces the MTL material, maps included.
    let text = "[[objects]]\nmesh = \"q.obj\"\nmaterial = { kd = 0.5 }\n";
    let m = &build_one(text, quad_with(mtl, true)).unwrap().scene.objects[0].materials[0];
    assert!(m.diffuse_map.is_none() && m.specular_map.is_none());
}

#[test]
fn unusable_mtl_maps_are_warnings_and_dropped() {
    let dir = fresh_dir("scene-texture", "unusable");
    std::fs::write(dir.join("broken.png"), b"not a png at all").unwrap();
    let mtl = MtlMaterial {
        name: "m".into(),
        dir: dir.clone(),
        map_kd: Some("missing.png".into()),
        map_ks: Some("broken.png".into()),
        ..Default::default()
    };
    let loaded = build_one(
        "[[objects]]\nmesh = \"q.obj\"\n",
        quad_with(mtl.clone(), true),
    )
    .unwrap();
    let m = &loaded.scene.objects[0].materials[0];
    assert!(m.diffuse_map.is_none() && m.specular_map.is_none());
    let w = loaded.warnings.join("\n");
    assert!(w.contains("map_Kd 'missing.png' not found"), "{w}");
    assert!(
        w.contains("map_Ks 'broken.png': cannot load the texture"),
        "{w}"
    );
    // No uvs: the map cannot be used.
    let mtl = MtlMaterial {
        map_kd: Some("checker.png".into()),
        map_ks: None,
        dir: data("scenes"),
        ..mtl
    };
    let loaded = build_one("[[objects]]\nmesh = \"q.obj\"\n", quad_with(mtl, false)).unwrap();
    assert!(loaded.scene.objects[0].materials[0].diffuse_map.is_none());
    let w = loaded.warnings.join("\n");
    assert!(w.contains("objects[0].mesh: material \"m\": map_Kd 'checker.png': the mesh has no texture coordinates"), "{w}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mtl_texture_limits_come_from_the_scene() {
    let mtl = MtlMaterial {
        name: "m".into(),
        dir: data("scenes"),
        map_kd: Some("checker.png".into()),
        ..Default::default()
    };
    let text = "[render]\ntexture_limits = { max_width = 4 }\n[[objects]]\nmesh = \"q.obj\"\n";
    let loaded = build_one(text, quad_with(mtl, true)).unwrap();
    assert!(loaded.scene.objects[0].materials[0].diffuse_map.is_none());
    let w = loaded.warnings.join("\n");
    assert!(w.contains("checker.png") && w.contains("limit"), "{w}");
}

// ------------------------------------------------------------- shared assets

/// Loads `obj` (relative to the assets) through a generated scene file.
fn load_obj_scene(dir: &Path, obj: &str) -> scene_file::LoadedScene {
    let text = format!(
        "[[objects]]\nmesh = {:?}\n",
        dir.join(obj).display().to_string()
    );
    scene_file::from_str(&text, Format::Toml, &dir.join("generated.toml"))
        .unwrap_or_else(|e| panic!("{obj}: {e}"))
}

#[test]
fn obj2gltf_texture_options_give_scale_offset_and_wrap() {
    let dir = assets_or_skip!("obj2gltf_texture_options_give_scale_offset_and_wrap");
    let loaded = load_obj_scene(
        &dir,
        "obj2gltf-specs/box-texture-options/box-texture-options.obj",
    );
    let m = &loaded.scene.objects[0].materials[0];
    // map_Kd -s 1.0 1.0 1.0 -o 0.0 0.0 0.0 diffuse.png
    let kd = m.diffuse_map.as_ref().expect("map_Kd");
    assert_eq!((kd.scale, kd.offset), (Vec2::ONE, Vec2::ZERO));
    assert_eq!(
        (kd.sampler.wrap_u, kd.sampler.wrap_v),
        (Wrap::Repeat, Wrap::Repeat)
    );
    let ks = m.specular_map.as_ref().expect("map_Ks specular.jpeg");
    assert_eq!((ks.scale, ks.offset), (Vec2::ONE, Vec2::ZERO));
    assert!(!Arc::ptr_eq(&kd.texture, &ks.texture));
    let w = loaded.warnings.join("\n");
    assert!(!w.contains("not supported"), "-s and -o are honoured:\n{w}");
}

#[test]
fn obj2gltf_sub_folders_and_windows_paths_resolve() {
    let dir = assets_or_skip!("obj2gltf_sub_folders_and_windows_paths_resolve");
    for obj in [
        "obj2gltf-specs/box-textured/box-textured.obj",
        "obj2gltf-specs/box-subdirectories/box-textured.obj",
        "obj2gltf-specs/box-windows-paths/box-windows-paths.obj",
    ] {
        let loaded = load_obj_scene(&dir, obj);
        let kd = loaded.scene.objects[0].materials[0]
            .diffuse_map
            .as_ref()
            .unwrap_or_else(|| panic!("{obj}: no map_Kd; warnings: {:?}", loaded.warnings));
        assert!(kd.texture.width() > 1 && kd.texture.height() > 1, "{obj}");
        assert!(
            loaded.warnings.iter().all(|w| !w.contains("map_Kd")),
            "{obj}: {:?}",
            loaded.warnings
        );
    }
}

#[test]
fn obj2gltf_missing_texture_is_a_warning() {
    let dir = assets_or_skip!("obj2gltf_missing_texture_is_a_warning");
    let loaded = load_obj_scene(
        &dir,
        "obj2gltf-specs/box-missing-texture/box-missing-texture.obj",
    );
    assert!(loaded.scene.objects[0].materials[0].diffuse_map.is_none());
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("cesium.png") && w.contains("not found")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn spider_gets_its_five_jpeg_textures() {
    let dir = assets_or_skip!("spider_gets_its_five_jpeg_textures");
    let loaded = load_obj_scene(&dir, "assimp-obj/spider.obj");
    let o = &loaded.scene.objects[0];
    let mut distinct: Vec<&Arc<gloss::Texture>> = Vec::new();
    for m in &o.materials {
        if m.name.is_empty() {
            continue;
        }
        let kd = m
            .diffuse_map
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no map_Kd; warnings {:?}", m.name, loaded.warnings));
        if !distinct.iter().any(|t| Arc::ptr_eq(t, &kd.texture)) {
            distinct.push(&kd.texture);
        }
    }
    assert_eq!(distinct.len(), 5, "{:?}", loaded.warnings);
}

#[test]
fn spot_gets_its_diffuse_map_from_the_scene() {
    let dir = assets_or_skip!("spot_gets_its_diffuse_map_from_the_scene");
    let text = "[[objects]]\nmesh = \"spot_triangulated.obj\"\ntexture = { image = \"spot_texture.png\" }\n";
    let loaded = scene_file::from_str(text, Format::Toml, &dir.join("spot/generated.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let o = &loaded.scene.objects[0];
    assert!(!o.mesh.uvs.is_empty());
    let kd = o.materials[0].diffuse_map.as_ref().expect("diffuse map");
    assert_eq!((kd.texture.width(), kd.texture.height()), (1024, 1024));
    assert_eq!(kd.coords, TexCoords::Uv);
    assert_eq!(kd.sampler, Sampler::default());
}

// ------------------------------------------------------------- the docs example

#[test]
fn the_globe_example_loads_and_renders() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/globe.toml");
    let mut scene = scene_file::load(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene;
    let globe = object_named(&scene, "globe");
    let map = globe.materials[0].diffuse_map.as_ref().expect("globe map");
    let TexCoords::TwoPart { mapping, centroid } = map.coords else {
        panic!("{:?}", map.coords)
    };
    assert_eq!(
        (mapping.surface, mapping.via),
        (Surface::Sphere, OMapping::Centroid)
    );
    // The fitted sphere passes through the corners of the unit sphere's box.
    assert!((mapping.frame.size().x - 3f32.sqrt()).abs() < 1e-3);
    assert!(centroid.length() < 1e-3 && mapping.frame.centre().length() < 1e-3);
    let floor = object_named(&scene, "floor");
    let f = floor.materials[0].diffuse_map.as_ref().unwrap();
    assert_eq!(f.sampler.min, MinFilter::Ewa);
    // Rendered small, every pixel is finite, the objects cover the middle,
    // and no pixel shows the magenta of a mapping miss.
    scene.settings.width = 96;
    scene.settings.height = 60;
    let frame = gloss::Renderer::new(2).unwrap().render(&scene).unwrap();
    assert!(frame.color.iter().all(|p| p.iter().all(|v| v.is_finite())));
    let magenta = frame
        .color
        .iter()
        .filter(|p| p[0] > 0.5 && p[2] > 0.5 && p[1] < 0.1)
        .count();
    assert_eq!(magenta, 0);
    let centre = frame.pixel(48, 30);
    assert!(centre[3] > 0.0);
}
