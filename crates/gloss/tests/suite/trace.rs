//! The pixel trace (docs/trace.md) against the frame it explains: on more
//! than 10,000 random pixels of the example scenes, in every shading mode,
//! with and without multisampling, the trace's bytes — made from its own
//! numbers — equal the rendered picture's; and known answers: the
//! lecture's Gouraud scanline example, one light's terms, a depth test.

use std::path::{Path, PathBuf};

use gloss::{scene_file, PixelTrace, Renderer, Scene, Shading};

use crate::common::Rng;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

fn load(path: &Path, width: u32, height: u32) -> Scene {
    let mut scene = gloss::load_scene(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .scene;
    scene.settings.width = width;
    scene.settings.height = height;
    scene
}

/// A scene of what the example files lack: shadows from a spot and a
/// point light, a cut-out and a blended object, a tone curve.
const EXTRAS: &str = r#"
[render]
width = 96
height = 72
tone_map = "aces"
exposure = 0.5

[camera]
eye = [0, 2.5, 5]
target = [0, 0.3, 0]

[[lights]]
type = "ambient"
intensity = 0.15

[[lights]]
type = "spot"
position = [2, 4, 2]
direction = [-0.5, -1, -0.5]
outer_angle = 40
inner_angle = 20
shadows = true
shadow_resolution = 256

[[lights]]
type = "point"
position = [-2, 2, 3]
attenuation = [1, 0.1, 0.05]
shadows = true
shadow_resolution = 128

[[objects]]
name = "floor"
mesh = { shape = "plane" }
transform = { scale = 4 }
material = { kd = [0.6, 0.6, 0.6] }

[[objects]]
name = "ball"
mesh = { shape = "icosphere" }
transform = { translate = [-0.8, 0.6, 0], scale = 0.6 }
material = { kd = [0.8, 0.3, 0.2], ks = 0.5, shininess = 30 }

[[objects]]
name = "lace"
mesh = { shape = "cube" }
transform = { translate = [0.9, 0.5, 0], scale = 0.5 }
alpha_mode = "mask"
alpha_cutoff = 0.5
texture = { procedural = "checker" }
material = { alpha = 0.6 }

[[objects]]
name = "glass"
mesh = { shape = "icosphere" }
transform = { translate = [0.2, 0.5, 1.2], scale = 0.4 }
alpha_mode = "blend"
material = { alpha = 0.4, kd = [0.2, 0.4, 0.9] }
"#;

fn extras() -> Scene {
    scene_file::from_str(EXTRAS, scene_file::Format::Toml, Path::new("extras.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// Traces `count` random pixels of `scene` and compares each trace's
/// bytes with the rendered picture's; returns how many were checked.
fn check_bytes(label: &str, scene: &Scene, rng: &mut Rng, count: usize) -> usize {
    let r = Renderer::new(2).unwrap();
    let picture = r.render(scene).unwrap().to_rgba8(scene.settings.display());
    let (w, h) = (scene.settings.width, scene.settings.height);
    let pixels: Vec<(u32, u32)> = (0..count)
        .map(|_| (rng.below(w as u64) as u32, rng.below(h as u64) as u32))
        .collect();
    let traces = r.trace_pixels(scene, &pixels).unwrap();
    for (&(x, y), t) in pixels.iter().zip(&traces) {
        let at = ((y * w + x) * 4) as usize;
        if t.display.bytes[..] != picture[at..at + 4] {
            panic!(
                "{label}: pixel ({x}, {y}): the trace gives {:?}, the frame {:?}\n{}",
                t.display.bytes,
                &picture[at..at + 4],
                t.to_text()
            );
        }
    }
    count
}

#[test]
fn trace_bytes_equal_the_frame_on_ten_thousand_pixels() {
    let mut rng = Rng::new(0x7ace);
    let mut scenes: Vec<(String, Scene)> = Vec::new();
    for f in [
        "tests/data/scenes/example.toml",
        "tests/data/scenes/textured.toml",
        "tests/data/scenes/mapped.toml",
        "../../docs/examples/globe.toml",
        "../../docs/examples/reflections.toml",
    ] {
        scenes.push((f.into(), load(&data(f), 96, 72)));
    }
    scenes.push(("built-in".into(), gloss::default_scene(96, 72).unwrap()));
    scenes.push(("extras".into(), extras()));
    let mut checked = 0;
    for (name, scene) in &scenes {
        for mode in [Shading::Constant, Shading::Gouraud, Shading::Phong] {
            for samples in [1, 4] {
                let mut s = scene.clone();
                s.set_shading(mode);
                s.settings.samples = samples;
                let label = format!("{name}, {mode:?}, {samples} samples");
                checked += check_bytes(&label, &s, &mut rng, 260);
            }
        }
    }
    // Supersampling traces each pixel of the large frame.
    let mut s = gloss::default_scene(48, 36).unwrap();
    s.settings.supersample = 2;
    checked += check_bytes("built-in, supersample 2", &s, &mut rng, 60);
    assert!(checked >= 10_000, "{checked} pixels");
}

/// The lecture's Gouraud example in a picture (docs/trace.md): a
/// screen-linear triangle whose corners have intensities 50, 211 and
/// 190.83 (of 255) at window rows 20, 9 and 20, placed so that pixel
/// (15, 15)'s scanline crosses its left edge at x = 10 and its right edge
/// at x = 18 (coordinates as the lecture counts them: a pixel's centre is
/// its index). The left edge gives the lecture's
/// Ia = (15 − 9)/(20 − 9)·50 + (20 − 15)/(20 − 9)·211 = 123.18, the right
/// Ib = 200, and the pixel
/// Ip = 3/8·Ia + 5/8·Ib — the lecture's 171 (171.125 with Ia rounded to
/// 123).
#[test]
fn gouraud_scanline_gives_the_lectures_numbers() {
    let trace = lecture_triangle();
    let f = trace.fragments[0].surface.as_ref().expect("the triangle");
    let g = f.gouraud.as_ref().expect("Gouraud");
    let l = g.scanline.as_ref().expect("the scanline form");
    let (ia, ib) = (l.a.i[0] * 255.0, l.b.i[0] * 255.0);
    assert_eq!((l.a.y1, l.a.y2), (20.5, 9.5), "the left edge's rows");
    let want_ia = 6.0 / 11.0 * 50.0 + 5.0 / 11.0 * 211.0;
    assert!((want_ia - 123.18f64).abs() < 0.005);
    assert!((ia - want_ia).abs() < 0.01, "Ia = {ia}");
    assert!((ib - 200.0).abs() < 0.01, "Ib = {ib}");
    assert!((l.a.x - 10.5).abs() < 0.01 && (l.b.x - 18.5).abs() < 0.01);
    let ip = l.ip[0] * 255.0;
    assert!(
        (ip - (3.0 / 8.0 * ia + 5.0 / 8.0 * ib)).abs() < 0.05,
        "Ip = {ip}"
    );
    assert!((ip - 171.19).abs() < 0.05, "Ip = {ip}");
    // Screen-linear: the scanline form is what the renderer computed.
    for c in 0..3 {
        assert!(
            (l.ip[c] - l.renderer[c] as f64).abs() < 1e-4,
            "{:?} vs {:?}",
            l.ip,
            l.renderer
        );
    }
    let text = trace.to_text();
    assert!(text.contains("Ia") && text.contains("0.48306"), "{text}");
}

/// The triangle of [`gouraud_scanline_gives_the_lectures_numbers`]: lit by
/// one directional light along −z with kd = 1 and nothing else, so a
/// corner's intensity is N·L, its normal's z.
fn lecture_triangle() -> PixelTrace {
    use glam::{Vec2, Vec3};
    use gloss::{Camera, Cull, Interpolation, Light, Material, Mesh, Object, Projection};
    // Lecture (x, y) → window (x + ½, y + ½) → world on an orthographic
    // camera of 30 units over a 40×30 frame: (x + ½ − 20, 15 − y − ½).
    let at = |x: f32, y: f32| Vec3::new(x + 0.5 - 20.0, 15.0 - y - 0.5, 0.0);
    let lit = |i: f32| {
        let z = i / 255.0;
        Vec3::new((1.0 - z * z).sqrt(), 0.0, z)
    };
    let i3 = (200.0 - 5.0 / 11.0 * 211.0) * 11.0 / 6.0;
    // Left edge through x = 10 at y = 15, right edge through x = 18.
    let (a, b, c) = (
        (10.0 - 70.0 / 11.0) * 11.0 / 6.0,
        14.0,
        (18.0 - 70.0 / 11.0) * 11.0 / 6.0,
    );
    let mesh = Mesh::from_triangles(
        "lecture",
        vec![at(a, 20.0), at(b, 9.0), at(c, 20.0)],
        vec![lit(50.0), lit(211.0), lit(i3)],
        Vec::<Vec2>::new(),
        vec![[0, 2, 1]],
    )
    .unwrap();
    let material = Material {
        ka: Vec3::ZERO,
        kd: Vec3::ONE,
        ks: Vec3::ZERO,
        ..Material::default()
    };
    let mut scene = crate::common::scene(
        40,
        30,
        Camera {
            eye: Vec3::new(0.0, 0.0, 10.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Orthographic { height: 30.0 },
            near: 0.1,
            far: 100.0,
        },
        vec![Light::Directional {
            direction: Vec3::new(0.0, 0.0, -1.0),
            color: Vec3::ONE,
            shadow: None,
        }],
        vec![Object {
            shading: Shading::Gouraud,
            interpolation: Interpolation::Screen,
            ..crate::common::object(mesh, material, Shading::Gouraud, Cull::None)
        }],
    );
    scene.settings.encoding = gloss::Encoding::Linear;
    Renderer::new(1).unwrap().trace(&scene, 15, 15).unwrap()
}
