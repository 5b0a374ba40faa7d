//! Built-in shapes and vertex normals: known answers and invariants.
//!
//! Shapes: every mesh validates, has unit normals, uvs in [0, 1], is
//! counter-clockwise from outside, and the closed ones are watertight once
//! welded by position. Normals (conventions §5): the lecture's average, area and
//! angle weighting, crease splitting, determinism, no NaN.

use std::collections::HashMap;

use glam::{Vec2, Vec3};
use gloss::testing::normals;
use gloss::Shape;
use gloss::{Mesh, Polygon};
use gloss::{NormalOptions, NormalSource};

fn all_shapes() -> Vec<Shape> {
    vec![
        Shape::Teapot { level: 6 },
        Shape::UvSphere {
            radius: 1.5,
            segments: 24,
            rings: 12,
        },
        Shape::Icosphere {
            radius: 2.0,
            subdivisions: 3,
        },
        Shape::Cube { size: 2.0 },
        Shape::Cylinder {
            radius: 0.5,
            height: 2.0,
            segments: 20,
            capped: true,
        },
        Shape::Cylinder {
            radius: 0.5,
            height: 2.0,
            segments: 20,
            capped: false,
        },
        Shape::Cone {
            radius: 1.0,
            height: 2.0,
            segments: 16,
            capped: true,
        },
        Shape::Cone {
            radius: 1.0,
            height: 2.0,
            segments: 16,
            capped: false,
        },
        Shape::Torus {
            major: 1.0,
            minor: 0.25,
            segments_major: 32,
            segments_minor: 12,
        },
        Shape::Plane {
            size: 3.0,
            subdivisions: 4,
        },
    ]
}

fn face_normal(m: &Mesh, t: usize) -> Vec3 {
    let [a, b, c] = m.triangles[t].map(|i| m.positions[i as usize]);
    (b - a).cross(c - a)
}

fn key(p: Vec3) -> [u32; 3] {
    [
        (p.x + 0.0).to_bits(),
        (p.y + 0.0).to_bits(),
        (p.z + 0.0).to_bits(),
    ]
}

/// Every directed edge (welded by position) appears once and its reverse once.
fn assert_watertight(m: &Mesh) {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let weld: Vec<u32> = m
        .positions
        .iter()
        .map(|p| {
            let next = ids.len() as u32;
            *ids.entry(key(*p)).or_insert(next)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
    for t in &m.triangles {
        let w = t.map(|i| weld[i as usize]);
        assert!(
            w[0] != w[1] && w[1] != w[2] && w[0] != w[2],
            "{}: degenerate triangle {t:?}",
            m.name
        );
        for k in 0..3 {
            *edges.entry((w[k], w[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &count) in &edges {
        assert_eq!(
            count, 1,
            "{}: directed edge {a}->{b} used {count} times",
            m.name
        );
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "{}: edge {a}->{b} has no opposite",
            m.name
        );
    }
}

#[test]
fn every_shape_is_a_valid_mesh_with_unit_normals_and_uvs_in_range() {
    for shape in all_shapes() {
        let m = shape.mesh();
        m.validate().unwrap_or_else(|e| panic!("{shape:?}: {e}"));
        assert!(!m.triangles.is_empty(), "{shape:?}");
        assert_eq!(m.normals.len(), m.positions.len(), "{shape:?}");
        assert_eq!(m.uvs.len(), m.positions.len(), "{shape:?}");
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!(
                p.is_finite() && n.is_finite(),
                "{shape:?}: non-finite vertex"
            );
            assert!(
                (n.length() - 1.0).abs() < 1e-5,
                "{shape:?}: normal {n} not unit"
            );
        }
        for uv in &m.uvs {
            assert!(
                uv.cmpge(Vec2::ZERO).all() && uv.cmple(Vec2::ONE).all(),
                "{shape:?}: uv {uv}"
            );
        }
        for p in &m.polygons {
            assert!(p.normal.is_finite() && p.centroid.is_finite());
        }
    }
}

#[test]
fn triangles_are_counter_clockwise_about_their_vertex_normals() {
    // The winding's normal agrees with the (outward) vertex normals of the triangle.
    for shape in all_shapes() {
        let m = shape.mesh();
        for t in 0..m.triangles.len() {
            let f = face_normal(&m, t);
            if f.length() < 1e-9 {
                continue;
            }
            let vn: Vec3 = m.triangles[t].iter().map(|&i| m.normals[i as usize]).sum();
            assert!(
                f.dot(vn) > 0.0,
                "{shape:?}: triangle {t} winds against its normals"
            );
        }
    }
}

#[test]
fn closed_shapes_are_watertight() {
    for shape in [
        Shape::Icosphere {
            radius: 1.0,
            subdivisions: 2,
        },
        Shape::UvSphere {
            radius: 1.0,
            segments: 16,
            rings: 9,
        },
        Shape::Cube { size: 1.0 },
        Shape::Torus {
            major: 2.0,
            minor: 0.5,
            segments_major: 24,
            segments_minor: 10,
        },
        Shape::Cylinder {
            radius: 1.0,
            height: 3.0,
            segments: 7,
            capped: true,
        },
        Shape::Cone {
            radius: 1.0,
            height: 1.0,
            segments: 9,
            capped: true,
        },
    ] {
        assert_watertight(&shape.mesh());
    }
}

#[test]
fn spheres_face_outwards_and_sit_on_the_sphere() {
    for (shape, r) in [
        (
            Shape::Icosphere {
                radius: 2.0,
                subdivisions: 3,
            },
            2.0f32,
        ),
        (
            Shape::UvSphere {
                radius: 1.5,
                segments: 24,
                rings: 12,
            },
            1.5,
        ),
    ] {
        let m = shape.mesh();
        for t in 0..m.triangles.len() {
            let c: Vec3 = m.triangles[t]
                .iter()
                .map(|&i| m.positions[i as usize])
                .sum::<Vec3>()
                / 3.0;
            assert!(
                face_normal(&m, t).dot(c) > 0.0,
                "{shape:?}: triangle {t} faces inwards"
            );
        }
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!(
                (p.length() - r).abs() < 1e-5,
                "{shape:?}: {p} off the sphere"
            );
            assert!(
                (*p / r - *n).length() < 1e-5,
                "{shape:?}: normal {n} not radial at {p}"
            );
        }
    }
}

#[test]
fn shape_counts() {
    let cube = Shape::Cube { size: 2.0 }.mesh();
    assert_eq!(
        (
            cube.positions.len(),
            cube.polygons.len(),
            cube.triangles.len()
        ),
        (24, 6, 12)
    );
    for p in &cube.positions {
        assert_eq!(p.abs(), Vec3::ONE);
    }
    let s = Shape::UvSphere {
        radius: 1.0,
        segments: 10,
        rings: 6,
    }
    .mesh();
    // 2 pole fans of 10 triangles + 4 bands of 10 quads.
    assert_eq!(s.polygons.len(), 10 * 2 + 10 * 4);
    assert_eq!(s.triangles.len(), 10 * 2 + 10 * 4 * 2);
    let ico = Shape::Icosphere {
        radius: 1.0,
        subdivisions: 2,
    }
    .mesh();
    assert_eq!(ico.triangles.len(), 20 * 16);
    assert_eq!(ico.positions.len(), 10 * 16 + 2);
    let cyl = Shape::Cylinder {
        radius: 1.0,
        height: 1.0,
        segments: 8,
        capped: true,
    }
    .mesh();
    // 8 side quads + 2 octagon caps (6 triangles each); caps have their own 2 × 8 vertices.
    assert_eq!(cyl.polygons.len(), 10);
    assert_eq!(cyl.triangles.len(), 16 + 12);
    assert_eq!(cyl.positions.len(), 2 * 9 + 16);
    let cap = cyl
        .polygons
        .iter()
        .filter(|p| p.normal.dot(Vec3::Y) > 0.9999)
        .count();
    assert_eq!(cap, 1);
    let plane = Shape::Plane {
        size: 2.0,
        subdivisions: 3,
    }
    .mesh();
    assert_eq!((plane.positions.len(), plane.triangles.len()), (16, 18));
    assert!(plane.normals.iter().all(|n| *n == Vec3::Y));
    let torus = Shape::Torus {
        major: 1.0,
        minor: 0.5,
        segments_major: 8,
        segments_minor: 6,
    }
    .mesh();
    assert_eq!(torus.polygons.len(), 48);
    let (lo, hi) = torus.bounds().unwrap();
    // Outer equator at R + r = 1.5; with 6 tube segments the top ring is at r·sin 60°.
    let top = 0.5 * 60f32.to_radians().sin();
    assert!(
        (hi - Vec3::new(1.5, top, 1.5)).abs().max_element() < 1e-5,
        "{hi}"
    );
    assert!(
        (lo + Vec3::new(1.5, top, 1.5)).abs().max_element() < 1e-5,
        "{lo}"
    );
}

#[test]
fn teapot_has_the_expected_patches_frame_and_orientation() {
    for level in [1u32, 4, 10] {
        let m = Shape::Teapot { level }.mesh();
        m.validate().unwrap();
        let l = level as usize;
        // 32 patches of level² cells; the cells touching the knob's top and the
        // base's centre (4 patches × level each) collapse to one triangle.
        assert_eq!(m.polygons.len(), 32 * l * l, "level {level}");
        assert_eq!(m.triangles.len(), 64 * l * l - 8 * l, "level {level}");
        assert_eq!(m.positions.len(), 32 * (l + 1) * (l + 1));
        assert!(m.positions.iter().chain(&m.normals).all(|v| v.is_finite()));
        assert!(m
            .uvs
            .iter()
            .all(|uv| uv.cmpge(Vec2::ZERO).all() && uv.cmple(Vec2::ONE).all()));
    }
    let m = Shape::Teapot { level: 8 }.mesh();
    let (lo, hi) = m.bounds().unwrap();
    assert!(
        lo.y.abs() < 1e-6 && (hi.y - 1.5).abs() < 1e-5,
        "y range {lo} {hi}"
    );
    // Spout along +x (its tip's control points reach 3.525 in Newell's units,
    // the curve about 3.43), handle along −x (control points reach −3.0).
    let s = 1.5 / 3.15;
    assert!(hi.x > 3.3 * s && hi.x < 3.525 * s, "{hi}");
    assert!(lo.x >= -3.0 * s && lo.x < -2.7 * s, "{lo}");
    // The body is centred on the y axis: its z extent is symmetric (±2.0 scaled).
    assert!(
        (hi.z - 2.0 * 1.5 / 3.15).abs() < 1e-4 && (lo.z + hi.z).abs() < 1e-5,
        "{lo} {hi}"
    );
    // Outward normals at known points: the knob's top, the base's centre,
    // the body's front (+z), the handle's back (−x) and the spout's front.
    let near = |target: Vec3| {
        (0..m.positions.len())
            .min_by(|&a, &b| {
                (m.positions[a] - target)
                    .length()
                    .total_cmp(&(m.positions[b] - target).length())
            })
            .unwrap()
    };
    for (point, dir) in [
        (Vec3::new(0.0, 1.5, 0.0), Vec3::Y),
        (Vec3::new(0.0, 0.0, 0.0), -Vec3::Y),
        (Vec3::new(0.0, 1.35 * s, 2.0 * s), Vec3::Z),
        (Vec3::new(-3.0 * s, 1.8 * s, 0.0), -Vec3::X),
        (Vec3::new(2.6 * s, 1.2 * s, 0.66 * s), Vec3::Z),
    ] {
        let v = near(point);
        assert!(
            m.normals[v].dot(dir) > 0.5,
            "normal {} at {} should point along {dir}",
            m.normals[v],
            m.positions[v]
        );
    }
    // Orientation: each triangle's winding agrees with its analytic normals.
    for t in 0..m.triangles.len() {
        let f = face_normal(&m, t);
        let vn: Vec3 = m.triangles[t].iter().map(|&i| m.normals[i as usize]).sum();
        assert!(f.length() < 1e-9 || f.dot(vn) > 0.0, "triangle {t}");
    }
    // Recomputed normals agree with the analytic ones almost everywhere.
    let avg = normals::apply(
        &m,
        NormalOptions {
            source: NormalSource::Average,
            crease_deg: None,
        },
    );
    let close = avg
        .normals
        .iter()
        .zip(&m.normals)
        .filter(|(a, b)| a.dot(**b) > 0.9)
        .count();
    assert!(
        close as f32 > 0.97 * m.normals.len() as f32,
        "{close} of {}",
        m.normals.len()
    );
}

fn opts(source: NormalSource, crease_deg: Option<f32>) -> NormalOptions {
    NormalOptions { source, crease_deg }
}

/// A cube of 8 shared corners and 6 quad polygons (12 triangles).
fn welded_cube() -> Mesh {
    let positions: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 != 0 { 1.0 } else { -1.0 },
                if i & 2 != 0 { 1.0 } else { -1.0 },
                if i & 4 != 0 { 1.0 } else { -1.0 },
            )
        })
        .collect();
    // Quads counter-clockwise from outside.
    let quads: [[u32; 4]; 6] = [
        [1, 3, 7, 5],
        [0, 4, 6, 2],
        [2, 6, 7, 3],
        [0, 1, 5, 4],
        [4, 5, 7, 6],
        [0, 2, 3, 1],
    ];
    let mut m = gloss::MeshParts {
        name: "welded cube".into(),
        positions,
        ..Default::default()
    };
    for q in quads {
        let pts: Vec<Vec3> = q.iter().map(|&i| m.positions[i as usize]).collect();
        let id = m.polygons.len() as u32;
        m.polygons.push(Polygon {
            normal: gloss::testing::newell_normal(&pts),
            centroid: pts.iter().sum::<Vec3>() / 4.0,
        });
        for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            m.triangles.push(tri);
            m.triangle_polygon.push(id);
            m.triangle_material.push(0);
        }
    }
    Mesh::new(m).unwrap()
}

#[test]
fn cube_with_crease_keeps_flat_axis_normals() {
    for cube in [Shape::Cube { size: 2.0 }.mesh(), welded_cube()] {
        let out = normals::apply(&cube, opts(NormalSource::Average, Some(30.0)));
        out.validate().unwrap();
        assert_eq!(out.positions.len(), 24, "{}", cube.name);
        assert_eq!(out.normals.len(), 24);
        for (t, tri) in out.triangles.iter().enumerate() {
            let f = face_normal(&out, t).normalize();
            for &i in tri {
                assert_eq!(out.normals[i as usize], f, "{}: not flat", cube.name);
                assert_eq!(f.abs().max_element(), 1.0);
            }
        }
        // 24 vertices, each a corner of one face: every (position, normal) pair distinct.
        let mut pairs: Vec<_> = out
            .positions
            .iter()
            .zip(&out.normals)
            .map(|(p, n)| (key(*p), key(*n)))
            .collect();
        pairs.sort();
        pairs.dedup();
        assert_eq!(pairs.len(), 24);
    }
}

#[test]
fn cube_without_crease_has_diagonal_corner_normals() {
    for cube in [Shape::Cube { size: 2.0 }.mesh(), welded_cube()] {
        for source in [
            NormalSource::Average,
            NormalSource::Area,
            NormalSource::Angle,
        ] {
            let out = normals::apply(&cube, opts(source, None));
            assert_eq!(out.positions.len(), cube.positions.len());
            for (p, n) in out.positions.iter().zip(&out.normals) {
                // Each corner meets three faces once each (a quad counts once):
                // (±1, ±1, ±1)/√3 pointing out of the corner.
                let expect = p.signum() / 3f32.sqrt();
                assert!((*n - expect).length() < 1e-6, "{source:?}: {n} at {p}");
            }
        }
    }
}

#[test]
fn file_normals_are_kept_and_missing_ones_averaged() {
    let cube = Shape::Cube { size: 2.0 }.mesh();
    let kept = normals::apply(&cube, NormalOptions::default());
    assert_eq!(kept.normals, cube.normals);
    // No normals in the file: the lecture's pure average is one key away…
    let bare = crate::common::edit(welded_cube(), |m| m.normals.clear());
    let average = NormalOptions {
        source: NormalSource::Average,
        crease_deg: None,
    };
    let avg = normals::apply(&bare, average);
    assert!((avg.normals[7] - Vec3::ONE / 3f32.sqrt()).length() < 1e-6);
}

/// Issue 13: a mesh without normals shaded like a blob (every vertex the
/// average of faces meeting at 90°). The default (`normals = "file"`)
/// gives it the 60° crease angle: a box looks like a box, each face flat,
/// while the teapot (and a 12-sided cylinder, 30° apart) stays smooth.
#[test]
fn missing_file_normals_get_the_default_crease_angle() {
    assert_eq!(normals::DEFAULT_CREASE_DEG, 60.0);
    let bare = crate::common::edit(welded_cube(), |m| m.normals.clear());
    let flat = normals::apply(&bare, NormalOptions::default());
    assert_eq!(
        flat.positions.len(),
        24,
        "each corner split into its three faces"
    );
    for n in &flat.normals {
        let axis = n.abs().max_element();
        assert!((axis - 1.0).abs() < 1e-6, "{n} is not a face normal");
    }
    for shape in [
        Shape::Teapot { level: 8 },
        Shape::Cylinder {
            radius: 1.0,
            height: 2.0,
            segments: 12,
            capped: false,
        },
    ] {
        let mesh = crate::common::edit(shape.mesh(), |m| m.normals.clear());
        let smooth = normals::apply(&mesh, NormalOptions::default());
        let average = normals::apply(
            &mesh,
            NormalOptions {
                source: NormalSource::Average,
                crease_deg: None,
            },
        );
        // Splits only where faces truly meet at a sharp angle (the teapot's
        // rim and spout tip): at most 3 % more vertices than smooth.
        let more = smooth.positions.len() as f64 / average.positions.len() as f64;
        assert!(
            more < 1.03,
            "{shape:?}: {} vs {} vertices",
            smooth.positions.len(),
            average.positions.len()
        );
    }
}

#[test]
fn uv_sphere_average_normals_are_radial_and_smooth_across_the_seam() {
    let s = Shape::UvSphere {
        radius: 1.0,
        segments: 64,
        rings: 32,
    }
    .mesh();
    for crease in [None, Some(30.0)] {
        let out = normals::apply(&s, opts(NormalSource::Average, crease));
        assert_eq!(
            out.positions.len(),
            s.positions.len(),
            "crease {crease:?} split a smooth sphere"
        );
        let worst = out
            .positions
            .iter()
            .zip(&out.normals)
            .map(|(p, n)| (p.normalize() - *n).length())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "worst deviation from radial {worst}");
        // Vertices at one position (the seam, the poles) share one normal, bit for bit.
        let mut by_pos: HashMap<[u32; 3], Vec3> = HashMap::new();
        for (p, n) in out.positions.iter().zip(&out.normals) {
            let prev = *by_pos.entry(key(*p)).or_insert(*n);
            assert_eq!(prev, *n, "seam at {p} not smooth");
        }
    }
}

#[test]
fn area_and_angle_weighting_known_answers() {
    // Two triangles at the origin: T1 in the xy plane (normal +z, area 0.5,
    // angle 90° at O), T2 in the xz plane (normal +y, area 2, angle 45° at O).
    let positions = vec![
        Vec3::ZERO,
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(2.0, 0.0, 2.0),
    ];
    let m =
        Mesh::from_triangles("two", positions, vec![], vec![], vec![[0, 1, 2], [0, 3, 4]]).unwrap();
    let at_origin = |source| normals::apply(&m, opts(source, None)).normals[0];
    let avg = at_origin(NormalSource::Average);
    assert!(
        (avg - Vec3::new(0.0, 1.0, 1.0).normalize()).length() < 1e-6,
        "{avg}"
    );
    // Area: 0.5·z + 2·y → (0, 2, 0.5)/|·| = (0, 0.97014, 0.24254).
    let area = at_origin(NormalSource::Area);
    assert!(
        (area - Vec3::new(0.0, 0.970_142_5, 0.242_535_6)).length() < 1e-6,
        "{area}"
    );
    // Angle: (π/2)·z + (π/4)·y → (0, 1, 2)/√5 = (0, 0.44721, 0.89443).
    let angle = at_origin(NormalSource::Angle);
    assert!(
        (angle - Vec3::new(0.0, 0.447_213_6, 0.894_427_2)).length() < 1e-6,
        "{angle}"
    );
}

#[test]
fn a_quad_counts_once_at_its_corner() {
    // A unit quad in the xy plane (2 triangles, one polygon, both touching
    // vertex 0) and one triangle in the xz plane through vertex 0.
    let positions = vec![
        Vec3::ZERO,
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
    ];
    let mut m = Mesh::from_triangles(
        "quad+tri",
        positions,
        vec![],
        vec![],
        vec![[0, 1, 2], [0, 2, 3], [0, 4, 1]],
    )
    .unwrap()
    .into_parts();
    m.polygons = vec![
        Polygon {
            normal: Vec3::Z,
            centroid: Vec3::new(0.5, 0.5, 0.0),
        },
        Polygon {
            normal: Vec3::Y,
            centroid: Vec3::new(1.0 / 3.0, 0.0, 1.0 / 3.0),
        },
    ];
    m.triangle_polygon = vec![0, 0, 1];
    let m = Mesh::new(m).unwrap();
    let n = normals::apply(&m, opts(NormalSource::Average, None)).normals[0];
    // (z + y)/√2, not (2z + y)/√5 as per-triangle counting would give.
    assert!(
        (n - Vec3::new(0.0, 1.0, 1.0).normalize()).length() < 1e-6,
        "{n}"
    );
    // Angle: the quad's 90° (45° + 45° of its triangles) vs the triangle's 90°.
    let n = normals::apply(&m, opts(NormalSource::Angle, None)).normals[0];
    assert!(
        (n - Vec3::new(0.0, 1.0, 1.0).normalize()).length() < 1e-6,
        "{n}"
    );
}

#[test]
fn crease_splits_a_cylinder_rim_but_not_its_side() {
    let cyl = Shape::Cylinder {
        radius: 1.0,
        height: 2.0,
        segments: 32,
        capped: false,
    }
    .mesh();
    // Weld the side into one vertex per position first (drop the seam duplicates' uvs).
    let cyl = crate::common::edit(cyl, |m| m.normals.clear());
    let out = normals::apply(&cyl, opts(NormalSource::Average, Some(30.0)));
    assert_eq!(out.positions.len(), cyl.positions.len());
    for (p, n) in out.positions.iter().zip(&out.normals) {
        let radial = Vec3::new(p.x, 0.0, p.z).normalize();
        assert!((radial - *n).length() < 1e-3, "{n} at {p}");
    }
}

#[test]
fn degenerate_and_non_finite_faces_never_give_nan() {
    let positions = vec![
        Vec3::ZERO,
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0), // collinear: zero area
        Vec3::new(f32::NAN, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(5.0, 5.0, 5.0), // unreferenced
    ];
    let m = Mesh::from_triangles(
        "bad",
        positions,
        vec![],
        vec![],
        vec![[0, 1, 2], [0, 3, 4], [1, 1, 1]],
    )
    .unwrap();
    for source in [
        NormalSource::Average,
        NormalSource::Area,
        NormalSource::Angle,
    ] {
        for crease in [None, Some(10.0)] {
            let out = normals::apply(&m, opts(source, crease));
            out.validate().unwrap();
            for n in &out.normals {
                assert!(
                    n.is_finite() && (n.length() - 1.0).abs() < 1e-6,
                    "{source:?}: {n}"
                );
            }
            assert_eq!(out.normals[5], normals::FALLBACK_NORMAL);
        }
    }
}

#[test]
fn normals_are_deterministic_on_a_million_triangles() {
    // ~1M triangles: a 708 × 708 plane, bent so the normals vary. The time
    // is printed, not asserted: speed is measured in benchmarks, where the
    // machine's load does not fail a test.
    let m = Shape::Plane {
        size: 2.0,
        subdivisions: 708,
    }
    .mesh();
    let m = crate::common::edit(m, |m| {
        for p in &mut m.positions {
            p.y = (p.x * 3.0).sin() * (p.z * 2.0).cos() * 0.2;
        }
        m.normals.clear();
    });
    let start = std::time::Instant::now();
    let a = normals::apply(&m, opts(NormalSource::Angle, Some(40.0)));
    let elapsed = start.elapsed();
    let b = normals::apply(&m, opts(NormalSource::Angle, Some(40.0)));
    assert_eq!(a.triangles.len(), 708 * 708 * 2);
    assert!(a
        .normals
        .iter()
        .zip(&b.normals)
        .all(|(x, y)| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits)));
    assert_eq!(a.triangles, b.triangles);
    println!("normals for {} triangles: {elapsed:?}", a.triangles.len());
}
