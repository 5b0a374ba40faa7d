//! The raster stage on its own (conventions §2, §11), through `raster::rasterize`:
//! the lecture's worked numbers, the top-left fill rule, watertightness,
//! perspective-correct interpolation and clipping.

use std::sync::Arc;

use crate::common::*;
use glam::{DVec3, Mat4, Vec3, Vec4};
use gloss::testing::raster::{rasterize, RasterOutput};
use gloss::Mesh;
use gloss::Renderer;
use gloss::{Camera, Cull, Interpolation, Light, Material, Object, Projection, Shading};

const NO_CULL_SCREEN: (Cull, Interpolation) = (Cull::None, Interpolation::Screen);

fn raster(w: u32, h: u32, m: (Cull, Interpolation), tris: &[[Vec4; 3]]) -> RasterOutput {
    rasterize(w, h, mode(m.0, m.1), tris).expect("rasterize")
}

/// I = Σ β_k I_k at pixel (x, y).
fn interpolate(out: &RasterOutput, x: u32, y: u32, values: [f64; 3]) -> f64 {
    let b = out.barycentrics[(y * out.width + x) as usize];
    (0..3).map(|k| b[k] as f64 * values[k]).sum()
}

// ------------------------------------------------------------ conventions §11

/// The lecture's edge formula at yp: (yp − y2)/(y1 − y2)·I1 + (y1 − yp)/(y1 − y2)·I2.
fn lecture_edge(yp: f64) -> f64 {
    let (i1, y1, i2, y2) = (50.0, 20.0, 211.0, 9.0);
    (yp - y2) / (y1 - y2) * i1 + (y1 - yp) / (y1 - y2) * i2
}

/// The lecture's row formula at xp.
fn lecture_row(xp: f64) -> f64 {
    let (il, xl, ir, xr) = (123.0, 10.0, 200.0, 18.0);
    (xr - xp) / (xr - xl) * il + (xp - xl) / (xr - xl) * ir
}

/// The lecture's coordinates are exact points; pixel (x, y) has its centre at
/// (x + 0.5, y + 0.5), so the triangles below put their vertices at lecture
/// coordinate + 0.5: then the centre of pixel (x, y) IS the lecture point (x, y).
#[test]
fn lecture_edge_and_row_numbers_from_screen_interpolation() {
    let (w, h) = (32, 32);
    // The lecture's printed values are rounded: 1355/11 = 123.1818… ("123.17")
    // and 3/8·123 + 5/8·200 = 171.125 ("171.1").
    assert!((lecture_edge(15.0) - 123.17).abs() < 0.015);
    assert!((lecture_row(15.0) - 171.1).abs() < 0.03);
    for wk in [[1.0, 1.0, 1.0], [0.5, 2.0, 3.0], [4.0, 0.25, 1.5]] {
        // Edge: a vertical left edge from (10, 20) [I1 = 50] to (10, 9) [I2 = 211],
        // third vertex to the right (I = 0: its weight is zero on the edge).
        let a = px_clip(10.5, 20.5, 0.0, wk[0], w, h);
        let b = px_clip(10.5, 9.5, 0.0, wk[1], w, h);
        let c = px_clip(22.5, 14.5, 0.0, wk[2], w, h);
        for tri in [[a, b, c], [b, a, c]] {
            let vals = if tri[0] == a {
                [50.0, 211.0, 0.0]
            } else {
                [211.0, 50.0, 0.0]
            };
            let out = raster(w, h, NO_CULL_SCREEN, &[tri]);
            // A vertical left edge through pixel centres: covered (top-left rule).
            let ip = interpolate(&out, 10, 15, vals);
            assert!(
                (ip - 1355.0 / 11.0).abs() < 1e-3,
                "edge example: Ip = {ip}, expected 123.1818 (w = {wk:?})"
            );
            // Every centre along the edge, bottom vertex row excluded (its
            // centre is the vertex itself, which the edge rule may drop).
            for yp in 10..=19 {
                let i = (yp * w + 10) as usize;
                assert_eq!(out.coverage[i], 1, "edge pixel (10, {yp}) not covered");
                let ip = interpolate(&out, 10, yp, vals);
                assert!(
                    (ip - lecture_edge(yp as f64)).abs() < 1e-3,
                    "edge at yp = {yp}: {ip}"
                );
            }
        }
        // Row: a horizontal top edge from (10, 5) [Ileft = 123] to (18, 5)
        // [Iright = 200], third vertex below.
        let l = px_clip(10.5, 5.5, 0.0, wk[0], w, h);
        let r = px_clip(18.5, 5.5, 0.0, wk[1], w, h);
        let c = px_clip(14.5, 13.5, 0.0, wk[2], w, h);
        for tri in [[l, r, c], [r, l, c]] {
            let vals = if tri[0] == l {
                [123.0, 200.0, 0.0]
            } else {
                [200.0, 123.0, 0.0]
            };
            let out = raster(w, h, NO_CULL_SCREEN, &[tri]);
            let ip = interpolate(&out, 15, 5, vals);
            assert!(
                (ip - 171.125).abs() < 1e-3,
                "row example: Ip = {ip}, expected 171.125 (w = {wk:?})"
            );
            for xp in 10..=17 {
                let i = (5 * w + xp) as usize;
                assert_eq!(out.coverage[i], 1, "row pixel ({xp}, 5) not covered");
                let ip = interpolate(&out, xp, 5, vals);
                assert!(
                    (ip - lecture_row(xp as f64)).abs() < 1e-3,
                    "row at xp = {xp}: {ip}"
                );
            }
        }
    }
}

/// The same two examples through the whole renderer with Gouraud shading and
/// screen-space interpolation: the vertex colours are made to be I/255 by
/// diffuse lighting alone (kd = 1, ka = ks = 0, a directional light along −z
/// of colour 1, vertex normals with N·L = I/255), seen through an
/// orthographic camera that maps world units to pixels.
#[test]
fn lecture_numbers_through_the_renderer_gouraud() {
    let (w, h) = (32u32, 32u32);
    // World (x, y, 0) ↔ pixel (x, h − y): eye above the centre, height = h.
    let camera = Camera {
        eye: Vec3::new(16.0, 16.0, 10.0),
        target: Vec3::new(16.0, 16.0, 0.0),
        up: Vec3::Y,
        projection: Projection::Orthographic { height: h as f32 },
        near: 0.1,
        far: 100.0,
    };
    let world = |px: f32, py: f32| Vec3::new(px, h as f32 - py, 0.0);
    // A unit normal whose N·L (L = +z) is c.
    let normal = |i: f32| {
        let c = i / 255.0;
        Vec3::new((1.0 - c * c).sqrt(), 0.0, c)
    };
    let material = Material {
        name: "lecture".into(),
        ka: Vec3::ZERO,
        kd: Vec3::ONE,
        ks: Vec3::ZERO,
        shininess: 1.0,
        emission: Vec3::ZERO,
        ..Material::default()
    };
    let lights = vec![Light::Directional {
        direction: Vec3::new(0.0, 0.0, -1.0),
        color: Vec3::ONE,
        shadow: None,
    }];
    // (pixel-space vertices, intensities, pixels to read, expected formula)
    type Case = ([(f32, f32); 3], [f32; 3], Vec<(u32, u32, f64)>);
    let cases: Vec<Case> = vec![
        (
            [(10.5, 20.5), (22.5, 14.5), (10.5, 9.5)],
            [50.0, 0.0, 211.0],
            (10..=19).map(|y| (10, y, lecture_edge(y as f64))).collect(),
        ),
        (
            [(10.5, 5.5), (14.5, 13.5), (18.5, 5.5)],
            [123.0, 0.0, 200.0],
            (10..=17).map(|x| (x, 5, lecture_row(x as f64))).collect(),
        ),
    ];
    for (verts, intens, reads) in cases {
        let positions: Vec<Vec3> = verts.iter().map(|&(x, y)| world(x, y)).collect();
        // Counter-clockwise as seen from +z (front face).
        let n = (positions[1] - positions[0]).cross(positions[2] - positions[0]);
        assert!(n.z > 0.0);
        let normals = intens.iter().map(|&i| normal(i)).collect();
        let mesh =
            Mesh::from_triangles("lecture", positions, normals, vec![], vec![[0, 1, 2]]).unwrap();
        let object = Object {
            name: "lecture".into(),
            mesh: Arc::new(mesh),
            world_from_object: Mat4::IDENTITY,
            materials: vec![material.clone()],
            shading: Shading::Gouraud,
            cull: Cull::Back,
            interpolation: Interpolation::Screen,
        };
        let s = scene(w, h, camera, lights.clone(), vec![object]);
        let frame = Renderer::new(1).unwrap().render(&s).unwrap();
        for (x, y, expect) in reads {
            let i = (y * w + x) as usize;
            assert!(frame.depth[i] < 1.0, "pixel ({x}, {y}) not drawn");
            let got = frame.color[i][0] as f64 * 255.0;
            assert!(
                (got - expect).abs() < 1e-3,
                "renderer at ({x}, {y}): {got}, expected {expect}"
            );
        }
        // The two printed numbers.
        let (x, y) = if intens[0] == 50.0 { (10, 15) } else { (15, 5) };
        let got = frame.color[(y * w + x) as usize][0] as f64 * 255.0;
        let expect = if intens[0] == 50.0 {
            1355.0 / 11.0
        } else {
            171.125
        };
        assert!((got - expect).abs() < 1e-3, "{got} vs {expect}");
    }
}

// ------------------------------------------------------------ fill rule

/// A 4×4 grid of quads (two triangles each) of side `cell` pixels centred on
/// (cx, cy), rotated by `angle`; `w` per grid vertex; `flip` reverses every
/// triangle's vertex order, `diag` picks the diagonal.
#[allow(clippy::too_many_arguments)]
fn quad_grid(
    size: (u32, u32),
    centre: (f64, f64),
    cell: f64,
    angle: f64,
    ws: &[f64; 25],
    flip: bool,
    diag: bool,
) -> Vec<[Vec4; 3]> {
    let (s, c) = angle.sin_cos();
    let v = |i: usize, j: usize| {
        let (u, t) = ((i as f64 - 2.0) * cell, (j as f64 - 2.0) * cell);
        let (px, py) = (centre.0 + c * u - s * t, centre.1 + s * u + c * t);
        px_clip(px, py, 0.0, ws[j * 5 + i], size.0, size.1)
    };
    let mut out = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            let (a, b, cc, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            let pair = if diag {
                [[a, b, cc], [a, cc, d]]
            } else {
                [[a, b, d], [b, cc, d]]
            };
            for mut t in pair {
                if flip {
                    t.swap(1, 2);
                }
                out.push(t);
            }
        }
    }
    out
}

/// Signed distance (pixels) of (x, y) inside the rotated square of half side
/// `half` centred on `centre` (positive inside).
fn inside_rotated_square(x: f64, y: f64, centre: (f64, f64), half: f64, angle: f64) -> f64 {
    let (s, c) = angle.sin_cos();
    let (dx, dy) = (x - centre.0, y - centre.1);
    let (u, t) = (c * dx + s * dy, -s * dx + c * dy);
    half - u.abs().max(t.abs())
}

/// dEQP FillRuleCase: rotated quad grids with a coverage counter. No pixel is
/// ever hit twice; every centre well inside the grid is hit exactly once and
/// every centre well outside never (margin 0.01 px > the 1/512 px snapping).
#[test]
fn fill_rule_rotated_quad_grids_never_double_hit() {
    let size = (64, 64);
    // Grid edges pass through pixel centres at angle 0 (centre 32.5, cell 10).
    let centre = (32.5, 32.5);
    let cell = 10.0;
    let mut rng = Rng::new(1);
    let mut checked_inside = 0usize;
    for k in 0..32 {
        let angle = k as f64 * std::f64::consts::FRAC_PI_2 / 32.0;
        for random_w in [false, true] {
            let mut ws = [1.0; 25];
            if random_w {
                for w in ws.iter_mut() {
                    *w = rng.range(0.1, 4.0);
                }
            }
            for flip in [false, true] {
                for diag in [false, true] {
                    let tris = quad_grid(size, centre, cell, angle, &ws, flip, diag);
                    let out = raster(
                        size.0,
                        size.1,
                        (Cull::None, Interpolation::Perspective),
                        &tris,
                    );
                    for y in 0..size.1 {
                        for x in 0..size.0 {
                            let n = out.coverage[(y * size.0 + x) as usize];
                            assert!(
                                n <= 1,
                                "pixel ({x}, {y}) covered {n} times (angle {angle}, w random {random_w}, flip {flip}, diag {diag})"
                            );
                            let d = inside_rotated_square(
                                x as f64 + 0.5,
                                y as f64 + 0.5,
                                centre,
                                2.0 * cell,
                                angle,
                            );
                            if d > 0.01 {
                                checked_inside += 1;
                                assert_eq!(
                                    n, 1,
                                    "hole at ({x}, {y}) (angle {angle}, flip {flip}, diag {diag})"
                                );
                            } else if d < -0.01 {
                                assert_eq!(n, 0, "pixel ({x}, {y}) outside the grid covered");
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(checked_inside > 32 * 8 * 1000);
}

/// Two triangles filling the whole viewport: every pixel exactly once, for
/// both diagonals and orders, odd sizes and random w.
#[test]
fn fill_rule_full_screen_quad_covers_every_pixel_once() {
    let mut rng = Rng::new(2);
    for &(w, h) in &[(64u32, 64u32), (37, 23), (1, 1), (130, 7)] {
        for random_w in [false, true] {
            let mut ws = [1.0f64; 4];
            if random_w {
                for v in ws.iter_mut() {
                    *v = rng.range(0.1, 4.0);
                }
            }
            let c = [
                (0.0, 0.0),
                (w as f64, 0.0),
                (w as f64, h as f64),
                (0.0, h as f64),
            ];
            let v: Vec<Vec4> = (0..4)
                .map(|k| px_clip(c[k].0, c[k].1, 0.0, ws[k], w, h))
                .collect();
            for tris in [
                [[v[0], v[1], v[2]], [v[0], v[2], v[3]]],
                [[v[0], v[2], v[1]], [v[0], v[3], v[2]]],
                [[v[0], v[1], v[3]], [v[1], v[2], v[3]]],
                [[v[3], v[1], v[0]], [v[3], v[2], v[1]]],
            ] {
                let out = raster(w, h, (Cull::None, Interpolation::Perspective), &tris);
                assert!(
                    out.coverage.iter().all(|&n| n == 1),
                    "{w}x{h}: full-screen quad coverage not 1 everywhere: {} holes, {} doubles",
                    out.coverage.iter().filter(|&&n| n == 0).count(),
                    out.coverage.iter().filter(|&&n| n > 1).count()
                );
            }
        }
    }
}

/// A 5×5-pixel square with corners on pixel corners, split on a diagonal.
/// The diagonal passes through 5 pixel centres; each goes to the triangle
/// for which it is a LEFT edge (the interior lies to its right, +x), since a
/// diagonal is never a top edge. Main diagonal (top-left → bottom-right, y
/// down): the upper-right triangle has the diagonal as its left edge → 15,
/// the lower-left one → 10. Anti-diagonal (top-right → bottom-left): the
/// lower-right triangle → 15, the upper-left → 10.
#[test]
fn fill_rule_5x5_square_split_on_diagonal_covers_15_and_10() {
    let (w, h) = (32, 32);
    let mut rng = Rng::new(3);
    for &(x0, y0) in &[(3.0, 4.0), (10.0, 20.0), (0.0, 0.0), (27.0, 27.0)] {
        for random_w in [false, true] {
            let mut wk = [1.0f64; 4];
            if random_w {
                for v in wk.iter_mut() {
                    *v = rng.range(0.1, 4.0);
                }
            }
            let tl = px_clip(x0, y0, 0.0, wk[0], w, h);
            let tr = px_clip(x0 + 5.0, y0, 0.0, wk[1], w, h);
            let br = px_clip(x0 + 5.0, y0 + 5.0, 0.0, wk[2], w, h);
            let bl = px_clip(x0, y0 + 5.0, 0.0, wk[3], w, h);
            // (first triangle, second triangle, expected counts)
            let cases = [
                ([tl, tr, br], [tl, br, bl], (15, 10)), // main diagonal: upper-right, lower-left
                ([tl, bl, br], [tl, br, tr], (10, 15)), // same, other order / winding
                ([tl, tr, bl], [tr, br, bl], (10, 15)), // anti-diagonal: upper-left, lower-right
                ([tr, bl, br], [tr, tl, bl], (15, 10)), // same, other order / winding
            ];
            for (a, b, (na, nb)) in cases {
                for (ta, tb) in [(a, b), ([a[0], a[2], a[1]], [b[0], b[2], b[1]])] {
                    let out = raster(w, h, (Cull::None, Interpolation::Perspective), &[ta, tb]);
                    let count = |id: u32| out.triangle.iter().filter(|&&t| t == id).count();
                    assert!(out.coverage.iter().all(|&n| n <= 1));
                    assert_eq!(
                        out.coverage.iter().sum::<u32>(),
                        25,
                        "square at ({x0}, {y0})"
                    );
                    assert_eq!(
                        (count(0), count(1)),
                        (na, nb),
                        "square at ({x0}, {y0}), w {wk:?}"
                    );
                    // Exactly the 25 pixels of the square.
                    for y in 0..h {
                        for x in 0..w {
                            let inside = (x as f64) >= x0
                                && (x as f64) < x0 + 5.0
                                && (y as f64) >= y0
                                && (y as f64) < y0 + 5.0;
                            assert_eq!(out.coverage[(y * w + x) as usize], inside as u32);
                        }
                    }
                }
            }
        }
    }
}

/// Edges exactly through pixel centres: a square with corners on centres
/// (x0 + 0.5, y0 + 0.5)–(x0 + 5.5, y0 + 5.5) has 6×6 centres on or in it; the
/// top-left rule keeps its top row and left column and drops its bottom row
/// and right column: columns x0..x0+4, rows y0..y0+4.
#[test]
fn fill_rule_top_left_on_axis_aligned_edges() {
    let (w, h) = (24, 24);
    let (x0, y0) = (6.0, 9.0);
    let p = |x: f64, y: f64| px_clip(x + 0.5, y + 0.5, 0.0, 1.0, w, h);
    let (tl, tr, br, bl) = (
        p(x0, y0),
        p(x0 + 5.0, y0),
        p(x0 + 5.0, y0 + 5.0),
        p(x0, y0 + 5.0),
    );
    for tris in [
        [[tl, tr, br], [tl, br, bl]],
        [[tl, bl, tr], [tr, bl, br]],
        [[br, tr, tl], [bl, br, tl]],
    ] {
        let out = raster(w, h, (Cull::None, Interpolation::Perspective), &tris);
        for y in 0..h {
            for x in 0..w {
                let inside = (x as f64) >= x0
                    && (x as f64) < x0 + 5.0
                    && (y as f64) >= y0
                    && (y as f64) < y0 + 5.0;
                assert_eq!(
                    out.coverage[(y * w + x) as usize],
                    inside as u32,
                    "pixel ({x}, {y})"
                );
            }
        }
    }
}

// ------------------------------------------------------------ watertightness

/// The clip-space triangles of a level-3 icosphere whose vertices are moved
/// randomly along their radius (8–12), seen from its centre by a random
/// perspective camera.
fn perturbed_icosphere_from_inside(rng: &mut Rng, w: u32, h: u32) -> Vec<[Vec4; 3]> {
    let (unit, tris) = icosphere(3);
    let positions: Vec<Vec3> = unit.iter().map(|p| *p * rng.rangef(8.0, 12.0)).collect();
    let camera = Camera {
        eye: Vec3::ZERO,
        target: rng.unit(),
        up: rng.unit(),
        projection: Projection::Perspective {
            fov_y_deg: rng.rangef(30.0, 120.0),
        },
        near: 0.1,
        far: 100.0,
    };
    let m = clip_from_world(&camera, w, h);
    let clip: Vec<Vec4> = positions.iter().map(|p| m * p.extend(1.0)).collect();
    tris.iter().map(|t| t.map(|i| clip[i as usize])).collect()
}

/// A closed icosphere with every vertex moved randomly along its radius,
/// seen from its centre with culling off: each pixel's ray leaves the
/// star-shaped surface exactly once, so every pixel is covered exactly once,
/// whatever the orientation. (Radius 8–12 ≫ near = 0.1.)
#[test]
fn watertight_perturbed_icosphere_from_inside() {
    let (w, h) = (96, 72);
    let mut rng = Rng::new(4);
    for round in 0..24 {
        let tri_clip = perturbed_icosphere_from_inside(&mut rng, w, h);
        let out = raster(w, h, (Cull::None, Interpolation::Perspective), &tri_clip);
        let holes = out.coverage.iter().filter(|&&n| n == 0).count();
        let doubles = out.coverage.iter().filter(|&&n| n > 1).count();
        assert!(
            holes == 0 && doubles == 0,
            "round {round}: {holes} uncovered and {doubles} doubly covered pixels"
        );
    }
}

/// The same closed surfaces, per sample: with 4 and 16 samples every sample
/// of every pixel is covered exactly once (the top-left rule at each sample
/// position, on bounding boxes that reach the samples off the centres).
#[test]
fn watertight_per_sample() {
    let (w, h) = (64, 48);
    let mut rng = Rng::new(9);
    for round in 0..8 {
        let tri_clip = perturbed_icosphere_from_inside(&mut rng, w, h);
        let mode = gloss::testing::raster::SetupMode {
            cull: Cull::None,
            interpolation: Interpolation::Perspective,
        };
        for samples in [4, 16] {
            let counts = gloss::testing::raster::sample_coverage(w, h, mode, &tri_clip, samples)
                .unwrap()
                .expect("a standard pattern");
            assert_eq!(counts.len(), samples as usize);
            for (k, c) in counts.iter().enumerate() {
                let holes = c.iter().filter(|&&n| n == 0).count();
                let doubles = c.iter().filter(|&&n| n > 1).count();
                assert!(
                    holes == 0 && doubles == 0,
                    "round {round}, {samples} samples, sample {k}: {holes} uncovered, {doubles} doubly covered"
                );
            }
        }
    }
    let none = gloss::testing::raster::sample_coverage(
        8,
        8,
        gloss::testing::raster::SetupMode {
            cull: Cull::None,
            interpolation: Interpolation::Perspective,
        },
        &[],
        3,
    )
    .unwrap();
    assert!(none.is_none(), "3 samples have no pattern");
}

// ------------------------------------------------------------ interpolation

/// dEQP tcuRasterizationVerifier style: for random triangles with random w,
/// every barycentric the rasteriser reports lies within the range of the
/// exact f64 value over a 1/128-pixel square around the pixel centre,
/// computed from the SNAPPED vertices (perspective-correct: β_j = (b_j/w_j) /
/// Σ b_k/w_k, b the screen-space barycentrics). A linear-fractional function
/// takes its extremes over a square at the corners. Slack: 1e-5 absolute
/// (f32 plane evaluation over ≤ 64 px). Depth (screen-linear) likewise.
/// Coverage is checked too: centres certainly inside (±0.01 px) are covered,
/// certainly outside are not.
#[test]
fn interpolation_within_exact_range_random_triangles() {
    let (w, h) = (64u32, 64u32);
    let mut rng = Rng::new(5);
    let slack = 1e-5;
    let mut checked = 0usize;
    for round in 0..400 {
        let interp = if round % 4 == 3 {
            Interpolation::Screen
        } else {
            Interpolation::Perspective
        };
        let scale = if round % 2 == 0 { 1.3 } else { 0.4 };
        let tri: [Vec4; 3] = std::array::from_fn(|_| {
            let wv = rng.range(0.1, 4.0);
            let c = (rng.range(-0.2, 0.2), rng.range(-0.2, 0.2));
            Vec4::new(
                ((c.0 + rng.range(-scale, scale)) * wv) as f32,
                ((c.1 + rng.range(-scale, scale)) * wv) as f32,
                (rng.range(-0.95, 0.95) * wv) as f32,
                wv as f32,
            )
        });
        let out = raster(w, h, (Cull::None, interp), &[tri]);
        let s = tri.map(|c| snapped(c, w, h));
        let inv_w = tri.map(|c| 1.0 / c.w as f64);
        let zw = tri.map(|c| c.z as f64 / c.w as f64 * 0.5 + 0.5);
        let exact = |x: f64, y: f64| {
            let b = screen_bary(s, x, y);
            let q: [f64; 3] = match interp {
                Interpolation::Perspective => std::array::from_fn(|k| b[k] * inv_w[k]),
                Interpolation::Screen => b,
            };
            let sum = q[0] + q[1] + q[2];
            let depth = b[0] * zw[0] + b[1] * zw[1] + b[2] * zw[2];
            ([q[0] / sum, q[1] / sum, q[2] / sum], depth)
        };
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                let expect = certain_coverage(&tri, x, y, w, h, 0.01);
                if let Some(e) = expect {
                    assert_eq!(
                        out.coverage[i] == 1,
                        e,
                        "round {round}: coverage of ({x}, {y}), tri {tri:?}"
                    );
                }
                if out.triangle[i] == NONE {
                    continue;
                }
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let d = 1.0 / 256.0;
                let corners = [
                    (cx - d, cy - d),
                    (cx + d, cy - d),
                    (cx - d, cy + d),
                    (cx + d, cy + d),
                ];
                let vals: Vec<([f64; 3], f64)> =
                    corners.iter().map(|&(px, py)| exact(px, py)).collect();
                let got = out.barycentrics[i];
                for j in 0..3 {
                    let lo = vals.iter().map(|v| v.0[j]).fold(f64::INFINITY, f64::min);
                    let hi = vals
                        .iter()
                        .map(|v| v.0[j])
                        .fold(f64::NEG_INFINITY, f64::max);
                    let g = got[j] as f64;
                    assert!(
                        g >= lo - slack && g <= hi + slack,
                        "round {round} ({interp:?}): β{j} at ({x}, {y}) = {g}, exact range [{lo}, {hi}]"
                    );
                }
                let lo = vals.iter().map(|v| v.1).fold(f64::INFINITY, f64::min);
                let hi = vals.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max);
                let g = out.depth[i] as f64;
                assert!(
                    g >= lo - 2e-6 && g <= hi + 2e-6,
                    "round {round}: depth at ({x}, {y}) = {g}, exact range [{lo}, {hi}]"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 50_000, "only {checked} pixels checked");
}

// ------------------------------------------------------------ clipping

/// A huge triangle around the whole screen, with vertices at ±1e5 and ±1e7
/// (NDC, and in clip space with w ≠ 1): every pixel covered once (no
/// overflow, nothing lost to the guard-band clip).
#[test]
fn clip_huge_triangles_cover_the_screen_once() {
    let (w, h) = (64, 48);
    for big in [1e3f32, 1e5, 1e7, 3e7] {
        for wv in [1.0f32, 0.5, 8.0] {
            let v = [
                Vec4::new(-big, -big, 0.0, 1.0) * wv,
                Vec4::new(3.0 * big, -big, 0.0, 1.0) * wv,
                Vec4::new(-big, 3.0 * big, 0.0, 1.0) * wv,
            ];
            for tri in [v, [v[0], v[2], v[1]]] {
                let out = raster(w, h, (Cull::None, Interpolation::Perspective), &[tri]);
                assert!(
                    out.coverage.iter().all(|&n| n == 1),
                    "big = {big}, w = {wv}: {} pixels not covered exactly once",
                    out.coverage.iter().filter(|&&n| n != 1).count()
                );
                // Barycentrics stay finite and sum to one.
                for b in &out.barycentrics {
                    assert!(b.iter().all(|v| v.is_finite()));
                    assert!((b[0] + b[1] + b[2] - 1.0).abs() < 1e-3);
                }
            }
        }
    }
    // Two huge triangles sharing the diagonal: still every pixel exactly once.
    for big in [1e5f32, 1e7] {
        let (a, b, c, d) = (
            Vec4::new(-big, -big, 0.0, 1.0),
            Vec4::new(big, -big, 0.0, 1.0),
            Vec4::new(big, big, 0.0, 1.0),
            Vec4::new(-big, big, 0.0, 1.0),
        );
        let out = raster(
            w,
            h,
            (Cull::None, Interpolation::Perspective),
            &[[a, b, c], [a, c, d]],
        );
        assert!(out.coverage.iter().all(|&n| n == 1), "big quad {big}");
    }
}

/// Triangles wholly behind the eye (every w < 0), also ones whose naive
/// projection x/w, y/w would land on screen, draw nothing.
#[test]
fn clip_triangle_behind_the_eye_draws_nothing() {
    let (w, h) = (64, 64);
    let mut rng = Rng::new(6);
    for _ in 0..200 {
        let tri: [Vec4; 3] = std::array::from_fn(|_| {
            let wv = -rng.range(0.01, 5.0);
            Vec4::new(
                (rng.range(-1.0, 1.0) * wv) as f32,
                (rng.range(-1.0, 1.0) * wv) as f32,
                (rng.range(-1.0, 1.0) * wv) as f32,
                wv as f32,
            )
        });
        let out = raster(w, h, (Cull::None, Interpolation::Perspective), &[tri]);
        assert!(
            out.coverage.iter().all(|&n| n == 0),
            "behind the eye: {tri:?}"
        );
    }
}

/// A floor triangle (view-space plane y = −1) with a vertex BEHIND the eye
/// (w < 0) and two far ahead, wide enough to hold every visible floor point.
/// Its visible part is exactly the floor below the far plane's horizon:
/// NDC y < −t/far (t = cot(fov/2)), i.e. the pixel rows whose centre lies
/// below that line — and nothing above it (no wrap-around: the vertex behind
/// the eye projects naively into the UPPER half). A ceiling (y = +1) gives
/// the mirror image.
#[test]
fn clip_triangle_crossing_the_eye_plane_shows_exactly_its_visible_part() {
    // A tall image resolves the horizon finely: at 1024 rows an error of
    // 0.001 in NDC y moves it by half a pixel.
    let mut wrong = Vec::new();
    for (w, h) in [(64u32, 64u32), (8, 1024)] {
        let cam = Camera {
            eye: Vec3::ZERO,
            target: Vec3::new(0.0, 0.0, -1.0),
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 90.0 },
            near: 0.1,
            far: 100.0,
        };
        let m = clip_from_world(&cam, w, h);
        let t = 1.0 / (45f64.to_radians()).tan();
        for ahead in [1e3f32, 1e5, 1e6, 1e7] {
            for side in [-1.0f32, 1.0] {
                let behind = Vec3::new(0.0, side, 10.0);
                let left = Vec3::new(-ahead, side, -ahead);
                let right = Vec3::new(ahead, side, -ahead);
                let clip = [behind, left, right].map(|p| m * p.extend(1.0));
                assert!(clip[0].w < 0.0);
                for tri in [clip, [clip[0], clip[2], clip[1]]] {
                    let out = raster(w, h, (Cull::None, Interpolation::Perspective), &[tri]);
                    let mut bad = 0;
                    for y in 0..h {
                        let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
                        // Floor (side −1): visible where ndc_y < −t/far; ceiling: > t/far.
                        let visible = if side < 0.0 {
                            ndc_y < -t / 100.0
                        } else {
                            ndc_y > t / 100.0
                        };
                        for x in 0..w {
                            bad += (out.coverage[(y * w + x) as usize] != visible as u32) as usize;
                        }
                    }
                    if bad > 0 {
                        let covered = out.coverage.iter().sum::<u32>();
                        wrong.push(format!(
                            "{w}x{h}, vertices ahead at {ahead}, {}: {bad} pixels wrong ({covered} covered); clip {tri:?}",
                            if side < 0.0 { "floor" } else { "ceiling" }
                        ));
                    }
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "visible part wrong:\n{}",
        wrong.join("\n")
    );
}

/// Random clip-space triangles mixing on-screen vertices with ones at ±1e5,
/// ±1e7, behind the eye and beyond near/far: the covered pixels are exactly
/// the exact f64 homogeneous answer (ray through the centre meets the
/// triangle in front of the eye, between near and far), wherever that answer
/// is the same over ±0.01 px.
#[test]
fn clip_random_triangles_match_exact_homogeneous_coverage() {
    let (w, h) = (48u32, 40u32);
    let mut rng = Rng::new(7);
    let mut certain = 0usize;
    let mut covered = 0usize;
    for round in 0..600 {
        let tri: [Vec4; 3] = std::array::from_fn(|_| {
            let kind = rng.below(5);
            let (mag, wv) = match kind {
                0 => (1.5, rng.range(0.2, 3.0)),
                1 => (1e5, rng.range(0.2, 3.0)),
                2 => (1e7, rng.range(0.2, 3.0)),
                3 => (2.0, -rng.range(0.01, 3.0)),
                _ => (1.5, rng.range(-1.0, 3.0)),
            };
            let z = rng.range(-1.3, 1.3);
            Vec4::new(
                (rng.range(-mag, mag) * wv.abs()) as f32,
                (rng.range(-mag, mag) * wv.abs()) as f32,
                (z * wv.abs()) as f32,
                wv as f32,
            )
        });
        let out = raster(w, h, (Cull::None, Interpolation::Perspective), &[tri]);
        for y in 0..h {
            for x in 0..w {
                let n = out.coverage[(y * w + x) as usize];
                assert!(n <= 1);
                if let Some(e) = certain_coverage(&tri, x, y, w, h, 0.01) {
                    certain += 1;
                    covered += e as usize;
                    assert_eq!(
                        n == 1,
                        e,
                        "round {round}: pixel ({x}, {y}) covered = {}, exact = {e}; triangle {tri:?}",
                        n == 1
                    );
                }
            }
        }
    }
    assert!(
        certain > 500_000 && covered > 50_000,
        "{certain} certain, {covered} covered"
    );
}

/// A triangle partly off screen renders exactly like its on-screen part:
/// one vertex on screen, two far off it (up to ±1e7, so the guard-band clip
/// cuts them), and the covered pixels are the exact f64 ones.
#[test]
fn clip_offscreen_vertices_do_not_change_onscreen_coverage() {
    let (w, h) = (64u32, 64u32);
    let mut rng = Rng::new(8);
    for _ in 0..100 {
        let mag = [1e2, 1e4, 1e5, 1e7][rng.below(4) as usize];
        let a = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0);
        let b = DVec3::new(rng.range(-mag, mag), rng.range(-mag, mag), 0.0);
        let c = DVec3::new(rng.range(-mag, mag), rng.range(-mag, mag), 0.0);
        let to = |p: DVec3| Vec4::new(p.x as f32, p.y as f32, 0.0, 1.0);
        let tri = [to(a), to(b), to(c)];
        let out = raster(w, h, (Cull::None, Interpolation::Perspective), &[tri]);
        for y in 0..h {
            for x in 0..w {
                if let Some(e) = certain_coverage(&tri, x, y, w, h, 0.01) {
                    assert_eq!(
                        out.coverage[(y * w + x) as usize] == 1,
                        e,
                        "({x}, {y}) of {tri:?}"
                    );
                }
            }
        }
    }
}
