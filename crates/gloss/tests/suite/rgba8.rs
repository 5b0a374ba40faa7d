//! `Renderer::render_rgba8`, the tile pass's fused 8-bit encoding
//! (conventions §3, "Fused resolve"), gives the bytes of `render` followed
//! by `Framebuffer::to_rgba8`, bit for bit: on the built-in scene and on a
//! scene with every kind of run (textures, bump maps, a scene-made
//! reflection, shadows, a cut-out and blended layers), at 1 and 4 samples,
//! sRGB and linear, with exposure and every tone curve, at frame sizes that
//! cut tiles, on 1 and 2 threads and every instruction set; a supersampled
//! scene (the fallback through the float frame) too. `drawn` is the
//! framebuffer's "a depth below 1", on frames that draw and one that does not.

use gloss::scene_file::{from_str, Format};
use gloss::{DisplayTransform, Encoding, Progress, Renderer, Rgba8Image, Scene, ToneMap};

const SCENE: &str = r#"
[render]
width = 203
height = 131
background = [0.1, 0.1, 0.12, 0.5]
bounces = 1

[camera]
eye = [0, 2.5, 8]
target = [0, 0.6, 0]
fov = 40

[[lights]]
type = "ambient"
intensity = 0.2

[[lights]]
type = "directional"
direction = [-0.3, -1, -0.4]
intensity = 0.9
shadows = true
shadow_resolution = 256

[[lights]]
type = "point"
position = [-4, 5, 4]
intensity = 1.5

[[objects]]
name = "textured torus"
mesh = { shape = "torus", major = 0.8, minor = 0.3, segments_major = 48, segments_minor = 24 }
transform = { translate = [-2.2, 1.6, 0], rotate = [60, 0, 0] }
material = { kd = 0.9, ks = 0.5, shininess = 32 }
texture = { procedural = "uv_grid", size = [96, 40], scale = [3, 2] }

[[objects]]
name = "gouraud sphere"
mesh = { shape = "uv_sphere", segments = 32, rings = 16 }
transform = { translate = [0, 1.6, 0], scale = 0.8 }
shading = "gouraud"
material = { kd = 0.9, ks = 0.4, shininess = 16 }

[[objects]]
name = "constant cube"
mesh = { shape = "cube", size = 1.1 }
transform = { translate = [2.2, 1.6, 0], rotate = [20, 30, 0] }
shading = "constant"
material = { kd = 2.5 }

[[objects]]
name = "bumped sphere"
mesh = { shape = "uv_sphere", segments = 48, rings = 24 }
transform = { translate = [-2.2, -0.2, 0], scale = 0.9 }
material = { kd = [0.8, 0.6, 0.4], ks = 0.4, shininess = 32 }

[objects.bump]
procedural = "lecture_bump"
size = 128
strength = 2.0

[[objects]]
name = "mirror"
mesh = { shape = "uv_sphere", segments = 48, rings = 24 }
transform = { translate = [0, -0.2, 0], scale = 0.8 }
material = { kd = 0.2, ks = 0.8, shininess = 64 }
reflection = { environment = "scene", reflectivity = 0.7 }

[[objects]]
name = "glass"
mesh = { shape = "cube", size = 1.2 }
transform = { translate = [2.2, -0.2, 0.5], rotate = [10, 40, 0] }
alpha_mode = "blend"
material = { kd = [0.3, 0.5, 0.9], alpha = 0.4 }

[[objects]]
name = "cut-out"
mesh = { shape = "plane", size = 1.4 }
transform = { translate = [1.0, 0.5, 1.5], rotate = [80, 0, 0] }
alpha_mode = "mask"
material = { kd = 0.7 }
texture = { procedural = "checker", size = 32 }

[[objects]]
name = "floor"
mesh = { shape = "plane", size = 8 }
transform = { translate = [0, -1.2, 0] }
material = { kd = 0.8, ks = 0.2 }
"#;

fn scene() -> Scene {
    let loaded =
        from_str(SCENE, Format::Toml, std::path::Path::new("rgba8.toml")).expect("the scene reads");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    loaded.scene
}

/// The transforms checked: both encodings plain, and exposure with every curve.
fn transforms() -> Vec<DisplayTransform> {
    let mut out: Vec<DisplayTransform> = vec![Encoding::Srgb.into(), Encoding::Linear.into()];
    for (k, tone_map) in [
        ToneMap::None,
        ToneMap::Reinhard,
        ToneMap::Aces,
        ToneMap::Agx,
    ]
    .into_iter()
    .enumerate()
    {
        for encoding in [Encoding::Srgb, Encoding::Linear] {
            out.push(DisplayTransform {
                exposure: [1.5, -0.75, 2.0, 0.5][k],
                tone_map,
                encoding,
                floats_too: false,
            });
        }
    }
    out
}

/// `render_rgba8` against `render` + `to_rgba8` for every transform, on
/// 1 and 2 threads; returns how many pixels differ from the background's
/// bytes (so a scene that draws nothing cannot pass unnoticed).
fn check(name: &str, scene: &Scene) -> usize {
    let frame = Renderer::new(1).unwrap().render(scene).expect("renders");
    let mut drawn_pixels = 0;
    for threads in [1, 2] {
        let r = Renderer::new(threads).unwrap();
        // One picture reused from call to call, as a caller would.
        let mut picture = Rgba8Image::default();
        for t in transforms() {
            r.render_rgba8_into(scene, t, &mut picture, &Progress::default())
                .expect("renders");
            let want = frame.to_rgba8(t);
            assert_eq!(
                (picture.width(), picture.height()),
                (frame.width(), frame.height())
            );
            let n = want
                .chunks(4)
                .zip(picture.rgba.chunks(4))
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                n, 0,
                "{name}, {threads} thread(s), {t:?}: {n} pixels differ"
            );
            assert_eq!(
                picture.drawn(),
                frame.depth.iter().any(|&d| d < 1.0),
                "{name}: drawn"
            );
            let bg = &want[..4];
            drawn_pixels = want.chunks(4).filter(|p| *p != bg).count();
        }
    }
    drawn_pixels
}

#[test]
fn every_branch_at_one_and_four_samples_on_every_isa() {
    crate::common::on_each_isa(|isa| {
        for samples in [1, 4] {
            let mut s = scene();
            s.settings.samples = samples;
            let n = check(&format!("{isa}, {samples} samples"), &s);
            assert!(n > 10_000, "{isa}: only {n} pixels drawn");
        }
    });
}

#[test]
fn the_built_in_scene_at_sizes_that_cut_tiles() {
    for (w, h, samples) in [
        (64, 48, 1),
        (1, 1, 1),
        (65, 129, 4),
        (301, 67, 1),
        (128, 64, 2),
    ] {
        let mut s = gloss::default_scene(w, h).unwrap();
        s.settings.samples = samples;
        check(&format!("default {w}x{h}, {samples} samples"), &s);
        let picture = Renderer::new(2)
            .unwrap()
            .render_rgba8(&s, s.settings.display())
            .unwrap();
        assert!(picture.drawn(), "{w}x{h}");
        assert_eq!(s.blank_picture_warning(&picture), None);
    }
}

#[test]
fn supersampled_scenes_take_the_float_frame() {
    let mut s = scene();
    (s.settings.width, s.settings.height) = (71, 45);
    s.settings.supersample = 2;
    assert!(check("supersample 2", &s) > 1000);
}

#[test]
fn a_blank_frame_is_not_drawn_and_warns_alike() {
    let mut s = gloss::default_scene(97, 70).unwrap();
    // Looking away from the teapot: nothing reaches the tiles.
    s.camera.target = s.camera.eye * 2.0;
    let r = Renderer::new(2).unwrap();
    let frame = r.render(&s).unwrap();
    let picture = r.render_rgba8(&s, Encoding::Srgb).unwrap();
    assert!(!picture.drawn());
    assert_eq!(picture.rgba, frame.to_rgba8(Encoding::Srgb));
    let warning = s.blank_picture_warning(&picture);
    assert!(warning.is_some());
    assert_eq!(warning, s.blank_frame_warning(&frame));
}

#[test]
fn bad_input_is_an_error() {
    let mut s = gloss::default_scene(64, 48).unwrap();
    s.settings.samples = 3;
    let r = Renderer::new(1).unwrap();
    assert!(r.render_rgba8(&s, Encoding::Srgb).is_err());
    let mut s = gloss::default_scene(64, 48).unwrap();
    s.settings.width = 0;
    assert!(r.render_rgba8(&s, Encoding::Srgb).is_err());
}
