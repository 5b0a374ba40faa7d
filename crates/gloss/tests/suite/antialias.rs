//! Anti-aliasing (conventions §2, "Supersampling"): `supersample = k`
//! renders k×k times larger and box-averages in linear light. A white
//! half-plane edge at 64 angles covers each pixel with its analytic area
//! within 1/k; k = 1 is the plain frame; the bytes do not depend on the
//! thread count; a frame too large once multiplied is a limit error.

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

/// The largest |pixel value − analytic area| over the pixels near a
/// half-plane edge through the frame's centre at `angle`, the half-plane
/// being a triangle far larger than the frame.
fn worst_error(angle: f64, supersample: u32) -> f64 {
    let (cx, cy) = (W as f64 / 2.0 + 0.3, H as f64 / 2.0 - 0.2);
    let d = (angle.cos(), angle.sin());
    let nrm = (-d.1, d.0); // the inside is along +nrm
    let far = 1000.0;
    let a = (cx - d.0 * far, cy - d.1 * far);
    let b = (cx + d.0 * far, cy + d.1 * far);
    let c = (cx + nrm.0 * far, cy + nrm.1 * far);
    let mut scene = white_triangle([a, b, c]);
    scene.settings.supersample = supersample;
    let frame = Renderer::new(1).unwrap().render(&scene).unwrap();
    let mut worst: f64 = 0.0;
    for y in 0..H {
        for x in 0..W {
            // The triangle is 1000 px across: its other edges are far outside.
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
}
