//! Anti-aliasing (conventions §2, "Multisampling" and "Supersampling").
//! `supersample = k` renders k×k times larger and box-averages in linear
//! light: a white half-plane edge at 64 angles covers each pixel with its
//! analytic area within 1/k. `samples = N` tests coverage at N standard
//! positions and shades once per pixel and triangle: each edge pixel is a
//! whole number of samples, the errors against the area are the measured
//! ones, the bytes do not depend on the threads or the four-wide paths,
//! and more samples come closer to the supersampled picture, and no
//! fragment is shaded outside its triangle (the centroid rule; the test
//! fails when every fragment is shaded at the pixel centre). (Watertight
//! per sample: raster.rs.)

use std::sync::Arc;

use glam::{Mat4, Vec3};
use gloss::{
    Camera, Cull, Encoding, ErrorKind, Interpolation, Material, Mesh, Object, Projection, Renderer,
    Scene, Shading,
};

const W: u32 = 24;
const H: u32 = 24;

/// World (x, y) ↔ pixel (x, H − y): an orthographic camera of H world units.
fn pixel_camera() -> Camera {
    Camera {
        eye: Vec3::new(W as f32 / 2.0, H as f32 / 2.0, 10.0),
        target: Vec3::new(W as f32 / 2.0, H as f32 / 2.0, 0.0),
        up: Vec3::Y,
        projection: Projection::Orthographic { height: H as f32 },
        near: 0.1,
        far: 100.0,
    }
}

/// A white (emissive, unlit) triangle on black, in pixel coordinates (y down).
fn white_triangle(verts: [(f64, f64); 3]) -> Scene {
    let mut p: Vec<Vec3> = verts
        .iter()
        .map(|&(x, y)| Vec3::new(x as f32, H as f32 - y as f32, 0.0))
        .collect();
    if (p[1] - p[0]).cross(p[2] - p[0]).z < 0.0 {
        p.swap(1, 2);
    }
    let mesh = Mesh::from_triangles("edge", p, vec![Vec3::Z; 3], vec![], vec![[0, 1, 2]]).unwrap();
    let white = Material {
        name: "white".into(),
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        emission: Vec3::ONE,
        ..Material::default()
    };
    let mut scene = Scene {
        camera: pixel_camera(),
        lights: vec![],
        objects: vec![Object {
            name: "edge".into(),
            mesh: Arc::new(mesh),
            world_from_object: Mat4::IDENTITY,
            materials: vec![white],
            shading: Shading::Constant,
            cull: Cull::None,
            interpolation: Interpolation::Perspective,
        }],
        ..Scene::default()
    };
    scene.settings.width = W;
    scene.settings.height = H;
    scene.settings.background = [0.0, 0.0, 0.0, 1.0];
    scene.settings.encoding = Encoding::Linear;
    scene.settings.environment = None;
    scene
}

/// Area of the unit pixel square [x, x+1] × [y, y+1] on the side of the
/// line through `a` with direction `d` where cross(d, p − a) ≥ 0.
fn area_inside(x: f64, y: f64, a: (f64, f64), d: (f64, f64)) -> f64 {
    let side = |p: (f64, f64)| d.0 * (p.1 - a.1) - d.1 * (p.0 - a.0);
    let square = [(x, y), (x + 1.0, y), (x + 1.0, y + 1.0), (x, y + 1.0)];
    // Sutherland–Hodgman against one half-plane, then the shoelace formula.
    let mut poly = Vec::new();
    for k in 0..4 {
        let (p, q) = (square[k], square[(k + 1) % 4]);
        let (sp, sq) = (side(p), side(q));
        if sp >= 0.0 {
            poly.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            let t = sp / (sp - sq);
            poly.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
        }
    }
    let n = poly.len();
    (0..n)
        .map(|k| {
            let (p, q) = (poly[k], poly[(k + 1) % n]);
            p.0 * q.1 - q.0 * p.1
        })
        .sum::<f64>()
        .abs()
        / 2.0
}

/// A white half-plane whose edge runs through a point near the frame's
/// centre at `angle` (a triangle 1000 px across: its other edges are far
/// outside), with that point and the edge's unit direction (the inside is
/// to its left, along (−d.y, d.x)).
fn half_plane(angle: f64) -> (Scene, (f64, f64), (f64, f64)) {
    let (cx, cy) = (W as f64 / 2.0 + 0.3, H as f64 / 2.0 - 0.2);
    let d = (angle.cos(), angle.sin());
    let nrm = (-d.1, d.0);
    let far = 1000.0;
    let a = (cx - d.0 * far, cy - d.1 * far);
    let b = (cx + d.0 * far, cy + d.1 * far);
    let c = (cx + nrm.0 * far, cy + nrm.1 * far);
    (white_triangle([a, b, c]), (cx, cy), d)
}

/// The largest |pixel value − analytic area| over the pixels near a
/// half-plane edge through the frame's centre at `angle`, the half-plane
/// being a triangle far larger than the frame.
fn worst_error(angle: f64, supersample: u32) -> f64 {
    let (mut scene, (cx, cy), d) = half_plane(angle);
    scene.settings.supersample = supersample;
    let frame = Renderer::new(1).unwrap().render(&scene).unwrap();
    let mut worst: f64 = 0.0;
    for y in 0..H {
        for x in 0..W {
            let got = frame.pixel(x, y)[0] as f64;
            let want = area_inside(x as f64, y as f64, (cx, cy), d);
            worst = worst.max((got - want).abs());
        }
    }
    worst
}

#[test]
fn supersampled_edges_cover_pixels_with_their_area() {
    for k in [2u32, 4, 8] {
        let mut worst: f64 = 0.0;
        for step in 0..64 {
            let angle = step as f64 * std::f64::consts::TAU / 64.0 + 0.01;
            worst = worst.max(worst_error(angle, k));
        }
        // Each of the k sample rows crossing the edge is off by at most one
        // sample of weight 1/k², so a pixel by at most 1/k (plus rounding).
        assert!(
            worst <= 1.0 / k as f64 + 1e-4,
            "supersample {k}: worst error {worst}"
        );
        println!(
            "supersample {k}: worst |coverage − area| = {worst:.4} (bound {:.4})",
            1.0 / k as f64
        );
    }
    // Without anti-aliasing the error is a whole pixel's worth somewhere.
    let plain = (0..64)
        .map(|s| worst_error(s as f64 * std::f64::consts::TAU / 64.0 + 0.01, 1))
        .fold(0.0, f64::max);
    assert!(plain > 0.4, "single-sampled edges are staircases: {plain}");
}

#[test]
fn supersample_one_is_the_plain_frame_and_threads_do_not_matter() {
    let mut scene = gloss::default_scene(96, 72).unwrap();
    let plain = Renderer::new(1).unwrap().render(&scene).unwrap();
    scene.settings.supersample = 1;
    assert_eq!(
        Renderer::new(1).unwrap().render(&scene).unwrap().color,
        plain.color
    );
    scene.settings.supersample = 3;
    let one = Renderer::new(1).unwrap().render(&scene).unwrap();
    let two = Renderer::new(2).unwrap().render(&scene).unwrap();
    assert_eq!(one.color, two.color);
    assert_eq!(one.depth, two.depth);
    assert_ne!(one.color, plain.color);
    assert_eq!((one.width(), one.height()), (96, 72));
}

#[test]
fn a_supersampled_frame_over_the_limits_is_refused_before_rendering() {
    let mut scene = gloss::default_scene(4096, 4096).unwrap();
    scene.settings.supersample = 4;
    let e = Renderer::new(1).unwrap().render(&scene).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Limit, "{e}");
    assert!(e.to_string().contains("16384x16384"), "{e}");
    let d = gloss::scene_file::parse(
        "[render]\nsupersample = 9\n",
        gloss::scene_file::Format::Toml,
        std::path::Path::new("s.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        d.contains("render.supersample: must be between 1 and 8"),
        "{d}"
    );
    for (text, part) in [
        (
            "[render]\nsamples = 3\n",
            "render.samples: must be 1, 2, 4, 8 or 16, found 3",
        ),
        (
            "[render]\nsamples = 32\n",
            "render.samples: must be between 1 and 16",
        ),
    ] {
        let e = gloss::scene_file::parse(
            text,
            gloss::scene_file::Format::Toml,
            std::path::Path::new("s.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(part), "{e}");
    }
    let ok = gloss::scene_file::parse(
        "[render]\nsamples = 8\n",
        gloss::scene_file::Format::Toml,
        std::path::Path::new("s.toml"),
    )
    .unwrap();
    assert_eq!(ok.settings.samples, 8);
    // A sample count the API was given without the scene file's check.
    let mut scene = gloss::default_scene(16, 16).unwrap();
    scene.settings.samples = 5;
    let e = Renderer::new(1).unwrap().render(&scene).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Invalid, "{e}");
}

// ------------------------------------------------------------ multisampling

/// The largest and the mean |pixel value − analytic area| over the edge
/// pixels (0 < area < 1) of half-planes at 64 angles, multisampled.
fn msaa_errors(samples: u32) -> (f64, f64) {
    let (mut worst, mut sum, mut n): (f64, f64, usize) = (0.0, 0.0, 0);
    for step in 0..64 {
        let angle = step as f64 * std::f64::consts::TAU / 64.0 + 0.01;
        let (mut scene, (cx, cy), d) = half_plane(angle);
        scene.settings.samples = samples;
        let frame = Renderer::new(1).unwrap().render(&scene).unwrap();
        for y in 0..H {
            for x in 0..W {
                let got = frame.pixel(x, y)[0] as f64;
                let want = area_inside(x as f64, y as f64, (cx, cy), d);
                // Coverage is a whole number of samples.
                let k = got * samples as f64;
                assert!(
                    (k - k.round()).abs() < 1e-5,
                    "{samples} samples: pixel value {got}"
                );
                if want > 1e-9 && want < 1.0 - 1e-9 {
                    worst = worst.max((got - want).abs());
                    sum += (got - want).abs();
                    n += 1;
                } else {
                    assert_eq!(got, want.round(), "a pixel the edge misses is not touched");
                }
            }
        }
    }
    (worst, sum / n as f64)
}

#[test]
fn multisampled_edges_cover_pixels_with_their_sample_count() {
    // N point samples cannot hold every straight edge to 1/N of the area
    // (an edge can pass just beside a sample): the "within 1/N"
    // holds for the mean, not the worst pixel. Measured at 64 angles
    // (docs/conventions.md §2): worst 0.455, 0.300, 0.213, 0.141 and mean
    // below 1/N for 2, 4, 8, 16 samples.
    for (samples, worst_bound) in [(2u32, 0.46), (4, 0.31), (8, 0.22), (16, 0.15)] {
        let (worst, mean) = msaa_errors(samples);
        println!("{samples} samples: |coverage − area| worst {worst:.4}, mean {mean:.4}");
        assert!(
            worst <= worst_bound,
            "{samples} samples: worst error {worst} > {worst_bound}"
        );
        assert!(
            mean <= 1.0 / samples as f64,
            "{samples} samples: mean error {mean}"
        );
    }
}

#[test]
fn multisampling_is_deterministic_and_the_scalar_path_agrees() {
    let mut scene = gloss::default_scene(128, 96).unwrap();
    scene.settings.samples = 4;
    let one = Renderer::new(1).unwrap().render(&scene).unwrap();
    let two = Renderer::new(2).unwrap().render(&scene).unwrap();
    assert_eq!(one.color, two.color);
    assert_eq!(one.depth, two.depth);
    let scalar = Renderer::new(2)
        .unwrap()
        .with_four_wide(false)
        .render(&scene)
        .unwrap();
    assert!(
        one.color
            .iter()
            .zip(&scalar.color)
            .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits)),
        "the four-wide paths and the scalar reference differ under multisampling"
    );
    // Pixels inside a surface are the single-sample ones' (shaded once, at the centre).
    let mut plain_scene = scene.clone();
    plain_scene.settings.samples = 1;
    let plain = Renderer::new(1).unwrap().render(&plain_scene).unwrap();
    // (Within rounding: the planes of a multisampled triangle start from a
    // bounding box one pixel larger.)
    let close = |a: &[f32; 4], b: &[f32; 4]| (0..4).all(|k| (a[k] - b[k]).abs() <= 1e-5);
    let same = one
        .color
        .iter()
        .zip(&plain.color)
        .filter(|(a, b)| close(a, b))
        .count();
    assert!(
        same * 10 > one.color.len() * 8,
        "only {same} pixels unchanged"
    );
    assert_ne!(one.color, plain.color, "edges are anti-aliased");
}

fn psnr(a: &[u8], b: &[u8]) -> f64 {
    let mse: f64 = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .flat_map(|(p, q)| (0..3).map(move |k| (p[k] as f64 - q[k] as f64).powi(2)))
        .sum::<f64>()
        / (a.len() / 4 * 3) as f64;
    10.0 * (255.0f64 * 255.0 / mse).log10()
}

#[test]
fn multisampling_approaches_the_supersampled_reference() {
    let mut scene = gloss::default_scene(320, 240).unwrap();
    let render = |scene: &Scene| {
        Renderer::new(2)
            .unwrap()
            .render(scene)
            .unwrap()
            .to_rgba8(Encoding::Srgb)
    };
    scene.settings.supersample = 8;
    let reference = render(&scene);
    scene.settings.supersample = 1;
    let mut last = 0.0;
    for (samples, at_least) in [(1u32, 38.0), (4, 46.0), (16, 50.0)] {
        scene.settings.samples = samples;
        let p = psnr(&render(&scene), &reference);
        println!("{samples} samples: {p:.2} dB against supersample 8");
        assert!(p >= at_least, "{samples} samples: {p:.2} dB < {at_least}");
        assert!(p > last, "more samples, closer to the reference");
        last = p;
    }
}

/// Why fragments off the pixel centre are shaded at the centroid of their
/// samples: a Gouraud sliver 1.5 px high whose colour is 0.8 along its long
/// edge and 0.2 at its apex, over a background of 0.8. Shaded inside the
/// triangle, every fragment is at most 0.8, so no resolved pixel exceeds
/// 0.8; interpolated at a pixel centre beyond the long edge, the steep
/// gradient would be extrapolated above 0.8 and show as a bright fringe.
#[test]
fn fragments_are_never_shaded_outside_their_triangle() {
    use gloss::Light;
    let normal = |c: f32| Vec3::new((1.0 - c * c).sqrt(), 0.0, c); // N·L = c for L = +z
    let mut checked = 0;
    for step in 0..16 {
        let angle = step as f64 * 0.39 + 0.05;
        let (s, c) = angle.sin_cos();
        let at = |u: f64, v: f64| {
            let (x, y) = (12.3 + u * c - v * s, 11.8 + u * s + v * c);
            Vec3::new(x as f32, (H as f64 - y) as f32, 0.0)
        };
        let mut positions = vec![at(-9.0, 0.0), at(9.0, 0.0), at(0.0, 1.5)];
        let mut normals = vec![normal(0.8), normal(0.8), normal(0.2)];
        if (positions[1] - positions[0])
            .cross(positions[2] - positions[0])
            .z
            < 0.0
        {
            positions.swap(1, 2);
            normals.swap(1, 2);
        }
        let mesh =
            Mesh::from_triangles("sliver", positions, normals, vec![], vec![[0, 1, 2]]).unwrap();
        let mut scene = white_triangle([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]);
        scene.objects[0].mesh = Arc::new(mesh);
        scene.objects[0].shading = Shading::Gouraud;
        scene.objects[0].materials[0] = Material {
            name: "grey".into(),
            ka: Vec3::ZERO,
            kd: Vec3::ONE,
            ks: Vec3::ZERO,
            emission: Vec3::ZERO,
            ..Material::default()
        };
        scene.lights = vec![Light::Directional {
            direction: Vec3::new(0.0, 0.0, -1.0),
            color: Vec3::ONE,
            shadow: None,
        }];
        scene.settings.background = [0.8, 0.8, 0.8, 1.0];
        for samples in [4u32, 8, 16] {
            scene.settings.samples = samples;
            let frame = Renderer::new(1).unwrap().render(&scene).unwrap();
            for (i, p) in frame.color.iter().enumerate() {
                assert!(
                    p[0] <= 0.8 + 1e-5,
                    "angle {angle:.2}, {samples} samples: pixel {i} is {} (a fragment shaded outside its triangle)",
                    p[0]
                );
                checked += (p[0] < 0.79) as usize;
            }
        }
    }
    assert!(
        checked > 300,
        "the sliver is drawn: {checked} darker pixels"
    );
}
