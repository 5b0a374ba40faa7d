//! Hostile input through the library API (raster stage and renderer): NaN and
//! infinite vertices, zero-area and duplicate-vertex triangles, extreme and
//! special floating-point values, 0×0 and 1×1 sizes, huge counts of
//! degenerate triangles. Each gives a clear error or a correct render, and
//! never a panic.

use std::sync::Arc;

use crate::common::*;
use glam::{Mat4, Vec3, Vec4};
use gloss::limit::MAX_TRIANGLES;
use gloss::testing::raster::{self, rasterize, RasterOutput};
use gloss::Mesh;
use gloss::{Cull, Interpolation, Light, Material, Scene, Shading};
use gloss::{Error, Framebuffer, Renderer};

const SHADINGS: [Shading; 3] = [Shading::Constant, Shading::Gouraud, Shading::Phong];

fn rast(w: u32, h: u32, tris: &[[Vec4; 3]]) -> RasterOutput {
    rasterize(w, h, mode(Cull::None, Interpolation::Perspective), tris).expect("rasterize")
}

fn full_screen() -> [[Vec4; 3]; 2] {
    let v = |x: f32, y: f32| Vec4::new(x, y, 0.0, 1.0);
    [
        [v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0)],
        [v(-1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)],
    ]
}

fn lights() -> Vec<Light> {
    vec![
        Light::Ambient {
            color: Vec3::splat(0.2),
        },
        Light::Directional {
            direction: Vec3::new(-1.0, -1.0, -1.0),
            color: Vec3::ONE,
            shadow: None,
        },
    ]
}

fn sphere_scene(w: u32, h: u32, shading: Shading) -> Scene {
    let o = object(
        sphere_mesh(1.0, 2),
        Material::default(),
        shading,
        Cull::Back,
    );
    scene(
        w,
        h,
        perspective_camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0),
        lights(),
        vec![o],
    )
}

// ------------------------------------------------------------ sizes

#[test]
fn zero_and_oversized_images_are_errors() {
    for (w, h) in [
        (0, 0),
        (0, 5),
        (5, 0),
        (Framebuffer::MAX_SIDE + 1, 1),
        (1, u32::MAX),
    ] {
        assert!(rasterize(
            w,
            h,
            mode(Cull::None, Interpolation::Perspective),
            &full_screen()
        )
        .is_err());
        assert!(Framebuffer::new(w, h, [0.0; 4]).is_err(), "{w}x{h}");
        assert!(gloss::default_scene(w, h).is_err(), "{w}x{h}");
        let s = sphere_scene(w, h, Shading::Phong);
        match Renderer::new(1).unwrap().render(&s) {
            Err(Error::Invalid { .. }) | Err(Error::Limit(_)) => {}
            other => panic!("{w}x{h}: expected a size error, got {other:?}"),
        }
    }
    assert!(raster::check_triangle_count(MAX_TRIANGLES).is_ok());
    assert!(matches!(
        raster::check_triangle_count(MAX_TRIANGLES + 1),
        Err(Error::Limit(_))
    ));
}

#[test]
fn one_by_one_image() {
    let out = rast(1, 1, &full_screen());
    assert_eq!(out.coverage, vec![1]);
    // A triangle around the only pixel centre, and one beside it.
    let small = [
        Vec4::new(-0.5, -0.5, 0.0, 1.0),
        Vec4::new(0.5, -0.5, 0.0, 1.0),
        Vec4::new(0.0, 0.5, 0.0, 1.0),
    ];
    assert_eq!(rast(1, 1, &[small]).coverage, vec![1]);
    let beside = small.map(|v| v + Vec4::new(1.2, 0.0, 0.0, 0.0));
    assert_eq!(rast(1, 1, &[beside]).coverage, vec![0]);
    for shading in SHADINGS {
        let f = Renderer::new(1)
            .unwrap()
            .render(&sphere_scene(1, 1, shading))
            .unwrap();
        assert_eq!((f.width(), f.height()), (1, 1));
        assert!(
            f.depth[0] < 1.0,
            "{shading:?}: the sphere covers the only pixel"
        );
        assert!(f.color[0].iter().all(|c| c.is_finite()));
    }
}

// ------------------------------------------------------------ bad vertices

/// NaN and infinite vertices draw nothing, and do not disturb the valid
/// triangles around them (same coverage, depth and triangle ids).
#[test]
fn nan_and_infinite_vertices_draw_nothing() {
    let (w, h) = (48, 40);
    let mut rng = Rng::new(31);
    let valid: Vec<[Vec4; 3]> = (0..40)
        .map(|_| {
            std::array::from_fn(|_| {
                let wv = rng.rangef(0.2, 3.0);
                Vec4::new(
                    rng.rangef(-1.2, 1.2),
                    rng.rangef(-1.2, 1.2),
                    rng.rangef(-0.9, 0.9),
                    1.0,
                ) * wv
            })
        })
        .collect();
    let specials = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY];
    let mut bad = Vec::new();
    for &s in &specials {
        for k in 0..3 {
            for c in 0..4 {
                let mut t = valid[k];
                t[k][c] = s;
                bad.push(t);
            }
        }
        let v = Vec4::splat(s);
        bad.push([v, v, v]);
    }
    let reference = rast(w, h, &valid);
    let mut mixed = valid.clone();
    mixed.extend_from_slice(&bad);
    let out = rast(w, h, &mixed);
    assert_eq!(out.coverage, reference.coverage);
    assert_eq!(out.triangle, reference.triangle);
    assert!(out
        .depth
        .iter()
        .zip(&reference.depth)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(rast(w, h, &bad).coverage.iter().all(|&n| n == 0));
}

/// Special values everywhere (±0, ±tiny, ±huge, ±MAX, ±inf, NaN) in every
/// clip coordinate: no panic, no overflow, a single triangle never covers a
/// pixel twice, and whatever is reported is finite.
#[test]
fn special_float_values_never_panic() {
    let values = [
        0.0f32,
        -0.0,
        1.0,
        -1.0,
        0.5,
        1e-30,
        -1e-30,
        f32::MIN_POSITIVE,
        1e-45,
        1e5,
        -1e7,
        1e20,
        -1e30,
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
    ];
    let mut rng = Rng::new(32);
    for round in 0..6000 {
        let tri: [Vec4; 3] = std::array::from_fn(|_| {
            let mut pick = || {
                if rng.below(3) == 0 {
                    rng.rangef(-2.0, 2.0)
                } else {
                    values[rng.below(values.len() as u64) as usize]
                }
            };
            Vec4::new(pick(), pick(), pick(), pick())
        });
        let (w, h) = if round % 2 == 0 { (16, 16) } else { (7, 3) };
        let result = std::panic::catch_unwind(|| rast(w, h, &[tri]));
        let Ok(out) = result else {
            panic!(
                "round {round}: rasterize({w}, {h}, cull none, perspective, [{tri:?}]) panicked"
            );
        };
        assert!(
            out.coverage.iter().all(|&n| n <= 1),
            "round {round}: {tri:?}"
        );
        for i in 0..out.coverage.len() {
            if out.triangle[i] != NONE {
                assert!(out.depth[i].is_finite(), "round {round}: depth of {tri:?}");
            }
        }
    }
}

/// Vertices on the eye plane (w = 0, ±0) and at tiny or huge w: no panic,
/// the visible part is at most once per pixel.
#[test]
fn eye_plane_and_extreme_w() {
    let (w, h) = (32, 32);
    for wv in [0.0f32, -0.0, 1e-38, 1e-45, 1e-20, 1e20, 1e38, f32::MAX] {
        for pos in [
            Vec4::new(0.0, 0.0, 0.0, wv),
            Vec4::new(0.3, -0.2, 0.1, wv),
            Vec4::new(5.0, 5.0, -wv, wv),
        ] {
            let others = [
                Vec4::new(-0.5, -0.5, 0.0, 1.0),
                Vec4::new(0.5, -0.5, 0.0, 1.0),
            ];
            let out = rast(
                w,
                h,
                &[[pos, others[0], others[1]], [others[1], pos, others[0]]],
            );
            assert!(out.coverage.iter().all(|&n| n <= 2), "w = {wv}, {pos:?}");
        }
    }
}

// ------------------------------------------------------------ degenerate triangles

#[test]
fn zero_area_and_duplicate_vertex_triangles_draw_nothing() {
    let (w, h) = (32, 32);
    let a = Vec4::new(-0.5, -0.5, 0.0, 1.0);
    let b = Vec4::new(0.5, 0.25, 0.0, 1.0);
    let mid = (a + b) * 0.5;
    let far = a + (b - a) * 3.0;
    let tris = [
        [a, a, a],
        [a, a, b],
        [a, b, a],
        [a, b, mid],
        [a, mid, far],
        [mid, far, a],
        // Differently scaled copies of the same point (same screen position).
        [a, a * 2.0, a * 0.5],
    ];
    for t in tris {
        let out = rast(w, h, &[t]);
        assert!(out.coverage.iter().all(|&n| n == 0), "{t:?} covers pixels");
    }
    // A quad made of two triangles with duplicated (bit-identical but
    // distinct) vertices still covers its pixels exactly once.
    let q = [
        Vec4::new(-0.6, -0.6, 0.0, 1.0),
        Vec4::new(0.6, -0.6, 0.0, 1.0),
        Vec4::new(0.6, 0.6, 0.0, 1.0),
        Vec4::new(-0.6, 0.6, 0.0, 1.0),
    ];
    let out = rast(
        w,
        h,
        &[[q[0], q[1], q[2]], [q[0], q[2], q[3]], [q[0], q[0], q[2]]],
    );
    assert!(out.coverage.iter().all(|&n| n <= 1));
    assert_eq!(out.coverage.iter().sum::<u32>(), 20 * 20);
}

/// A million degenerate triangles through the raster stage and the renderer:
/// accepted, fast, nothing drawn; in a mesh beside a real object they do not
/// change its picture.
#[test]
fn huge_counts_of_degenerate_triangles() {
    let n = 1_000_000;
    let p = Vec4::new(0.1, 0.2, 0.3, 1.0);
    let tris = vec![[p, p, p * 2.0]; n];
    let out = rast(64, 64, &tris);
    assert!(out.coverage.iter().all(|&c| c == 0));

    // Collinear vertices spread over the screen, as one mesh.
    let positions = vec![
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
    ];
    let normals = vec![Vec3::Z; 3];
    let mut triangles = vec![[0u32, 1, 2]; n / 2];
    triangles.extend(std::iter::repeat_n([1u32, 1, 1], n / 2));
    let degenerate =
        Mesh::from_triangles("degenerate", positions, normals, vec![], triangles).unwrap();
    for shading in SHADINGS {
        let mut s = sphere_scene(64, 64, shading);
        let alone = Renderer::new(2).unwrap().render(&s).unwrap();
        s.objects.push(object(
            degenerate.clone(),
            Material::default(),
            shading,
            Cull::None,
        ));
        let with = Renderer::new(2).unwrap().render(&s).unwrap();
        assert!(with
            .depth
            .iter()
            .zip(&alone.depth)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(
            with.color == alone.color,
            "{shading:?}: degenerate triangles changed the picture"
        );
    }
}

// ------------------------------------------------------------ bad meshes and scenes

/// A mesh with NaN and infinite positions and NaN normals renders (in every
/// shading mode) without a panic; the triangles that touch a bad position
/// draw nothing, and every drawn pixel is finite.
#[test]
fn meshes_with_nan_positions_and_normals() {
    let mut mesh = sphere_mesh(1.0, 2).into_parts();
    let n = mesh.positions.len();
    for k in (0..n).step_by(7) {
        mesh.positions[k] = Vec3::new(f32::NAN, 0.0, 0.0);
    }
    for k in (3..n).step_by(11) {
        mesh.positions[k] = Vec3::new(0.0, f32::INFINITY, 0.0);
    }
    for k in (1..n).step_by(5) {
        mesh.normals[k] = Vec3::splat(f32::NAN);
    }
    for k in (2..n).step_by(13) {
        mesh.normals[k] = Vec3::ZERO;
    }
    let mesh =
        Mesh::from_triangles("bad", mesh.positions, mesh.normals, vec![], mesh.triangles).unwrap();
    for shading in SHADINGS {
        for cull in [Cull::Back, Cull::None] {
            let o = object(mesh.clone(), Material::default(), shading, cull);
            let s = scene(
                48,
                48,
                perspective_camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0),
                lights(),
                vec![o],
            );
            let f = Renderer::new(2).unwrap().render(&s).unwrap();
            let drawn: Vec<usize> = (0..f.depth.len()).filter(|&i| f.depth[i] < 1.0).collect();
            assert!(!drawn.is_empty());
            for i in drawn {
                assert!(
                    f.color[i].iter().all(|c| c.is_finite()),
                    "{shading:?} {cull:?}: pixel {i} is {:?}",
                    f.color[i]
                );
            }
        }
    }
}

/// Invalid meshes and objects are errors, not panics.
#[test]
fn invalid_meshes_and_objects_are_errors() {
    let r = Renderer::new(1).unwrap();
    // An index out of range: no such mesh can be made (so none reaches
    // the renderer), and the error names the triangle.
    let mut mesh = sphere_mesh(1.0, 1).into_parts();
    mesh.triangles[3] = [0, 1, 10_000];
    let e = Mesh::new(mesh).unwrap_err();
    assert!(matches!(e, Error::InvalidMesh { .. }), "{e}");
    assert!(e.to_string().contains("triangle 3"), "{e}");
    // Per-vertex arrays of the wrong length.
    let mut mesh = sphere_mesh(1.0, 1).into_parts();
    mesh.normals.pop();
    assert!(matches!(Mesh::new(mesh), Err(Error::InvalidMesh { .. })));
    // No material.
    let mut s = sphere_scene(32, 32, Shading::Gouraud);
    s.objects[0].materials.clear();
    assert!(r.render(&s).is_err());
    // A material slot beyond the object's materials: still renders.
    let mesh = crate::common::edit(sphere_mesh(1.0, 1), |m| {
        m.triangle_material = vec![7; m.triangles.len()]
    });
    let mut s = sphere_scene(32, 32, Shading::Constant);
    s.objects[0].mesh = Arc::new(mesh);
    assert!(r.render(&s).is_ok());
    // An empty mesh and an empty scene.
    let mut s = sphere_scene(16, 16, Shading::Phong);
    s.objects[0].mesh =
        Arc::new(Mesh::from_triangles("empty", vec![], vec![], vec![], vec![]).unwrap());
    assert!(r.render(&s).unwrap().depth.iter().all(|&d| d == 1.0));
    s.objects.clear();
    assert!(r.render(&s).is_ok());
}

/// Degenerate cameras and transforms (eye = target, up parallel to the view,
/// non-finite or singular matrices, near = 0, fov 0 or 180): no panic.
#[test]
fn degenerate_cameras_and_transforms_do_not_panic() {
    let r = Renderer::new(2).unwrap();
    let base = sphere_scene(24, 24, Shading::Phong);
    let mut cases: Vec<Scene> = Vec::new();
    let mut s = base.clone();
    s.camera.target = s.camera.eye;
    cases.push(s);
    let mut s = base.clone();
    s.camera.up = Vec3::new(0.0, 0.0, -1.0);
    cases.push(s);
    let mut s = base.clone();
    s.camera.near = 0.0;
    cases.push(s);
    for fov in [0.0f32, 180.0, -30.0, f32::NAN] {
        let mut s = base.clone();
        s.camera.projection = gloss::Projection::Perspective { fov_y_deg: fov };
        cases.push(s);
    }
    for m in [
        Mat4::ZERO,
        Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)),
        Mat4::from_cols_array(&[f32::NAN; 16]),
        Mat4::from_scale(Vec3::splat(f32::INFINITY)),
    ] {
        let mut s = base.clone();
        s.objects[0].world_from_object = m;
        cases.push(s);
    }
    for (k, s) in cases.iter().enumerate() {
        for shading in SHADINGS {
            let mut s = s.clone();
            s.objects[0].shading = shading;
            // Either outcome is acceptable; a panic is not.
            let _ = r
                .render(&s)
                .map(|f| f.width())
                .map_err(|e| format!("case {k}: {e}"));
        }
    }
}

/// Sides within MAX_SIDE whose product exceeds MAX_PIXELS are refused before
/// any allocation (16384² would be 5.4 GB of colour and depth).
#[test]
fn pixel_count_limit_is_an_error() {
    assert!(Framebuffer::new(16384, 16384, [0.0; 4]).is_err());
    assert!(Framebuffer::check_size(16384, 4096).is_ok());
    let err = gloss::default_scene(16384, 8192)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(err.contains("67108864 pixels"), "unexpected: {err}");
}
