//! The raster's fast paths against their references, bit for bit.

use super::*;
use crate::model::{Cull, Interpolation};
use glam::Vec4;

/// A small seeded generator (xorshift), so the test needs no dependency.
fn rng(state: &mut u64) -> f32 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 40) as f32 / (1u64 << 24) as f32
}

/// A random triangle in clip space around a random centre of the view,
/// `scale` across, at w from 0.5 to 2.5 and depths inside the clip volume.
fn clip_triangle(s: &mut u64, scale: f32) -> [Vec4; 3] {
    let c = (rng(s) * 2.0 - 1.0, rng(s) * 2.0 - 1.0);
    [0, 1, 2].map(|_| {
        let w = 0.5 + rng(s) * 2.0;
        let z = rng(s) * 2.0 - 1.0;
        Vec4::new(
            (c.0 + (rng(s) - 0.5) * scale) * w,
            (c.1 + (rng(s) - 0.5) * scale) * w,
            z * w,
            w,
        )
    })
}

/// The SIMD traversal visits exactly the pixels of the scalar reference,
/// in the same order, for small, large and sliver triangles.
#[test]
fn simd_traversal_equals_reference() {
    let vp = Viewport::new(97, 61);
    let mode = SetupMode {
        cull: Cull::None,
        interpolation: Interpolation::Perspective,
    };
    let mut s = 0x9e3779b97f4a7c15u64;
    let mut checked = 0;
    for i in 0..3000 {
        let scale = [0.05, 0.5, 3.0, 40.0][i % 4];
        let c = (rng(&mut s) * 2.0 - 1.0, rng(&mut s) * 2.0 - 1.0);
        let v = [0, 1, 2].map(|_| {
            let w = 0.2 + rng(&mut s) * 3.0;
            Vec4::new(
                (c.0 + (rng(&mut s) - 0.5) * scale) * w,
                (c.1 + (rng(&mut s) - 0.5) * scale) * w,
                0.0,
                w,
            )
        });
        let mut tris = Vec::new();
        setup_triangle(&vp, mode, v, 0, 0, &mut |t| tris.push(t));
        for t in &tris {
            for (rx0, ry0, rx1, ry1) in [(0, 0, 97, 61), (5, 3, 38, 20), (64, 0, 97, 61)] {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                traverse(t, rx0, ry0, rx1, ry1, |x, y| a.push((x, y)));
                traverse_reference(t, rx0, ry0, rx1, ry1, |x, y| b.push((x, y)));
                assert_eq!(
                    a,
                    b,
                    "triangle {i}: {t:?} in rect {:?}",
                    (rx0, ry0, rx1, ry1)
                );
                checked += a.len();
            }
        }
    }
    assert!(checked > 100_000, "only {checked} pixels compared");
}

/// The depth test of every instruction set this CPU runs (four-wide SSE2,
/// eight-wide AVX2) leaves exactly the buffers of the reference, over
/// sequences of overlapping triangles in full and partial tiles, tiles
/// whose left edge is not a multiple of eight columns from the frame's,
/// and boxes that start anywhere in a group of eight (the sample positions
/// go through the fused test below).
#[test]
fn simd_depth_test_equals_reference() {
    let vp = Viewport::new(150, 90);
    let mode = SetupMode {
        cull: Cull::None,
        interpolation: Interpolation::Perspective,
    };
    let n = (TILE * TILE) as usize + TILE_SLACK;
    for isa in crate::simd::isa::Supported::available() {
        let mut s = 0x853c49e6748fea9bu64;
        let rects = [
            (0, 0, 64, 64),
            (64, 0, 128, 64),
            (128, 64, 150, 90),
            (3, 5, 60, 50),
            (85, 26, 149, 90),
        ];
        for rect in rects {
            let (mut da, mut ia) = (vec![1.0f32; n], vec![NO_TRIANGLE; n]);
            let (mut db, mut ib) = (da.clone(), ia.clone());
            for i in 0..2000u32 {
                let scale = [0.05, 0.3, 2.0, 0.01][i as usize % 4];
                let v = clip_triangle(&mut s, scale);
                setup_triangle(&vp, mode, v, 0, i, &mut |t| {
                    depth_test_on(isa, &t, rect, &mut da, &mut ia, i);
                    depth_test_reference(&t, rect, &mut db, &mut ib, i);
                });
            }
            assert_eq!(ia, ib, "{isa}: ids differ in tile {rect:?}");
            assert!(
                da.iter().zip(&db).all(|(a, b)| a.to_bits() == b.to_bits()),
                "{isa}: depths differ in tile {rect:?}"
            );
            assert!(
                ia.iter().filter(|&&i| i != NO_TRIANGLE).count() > 500,
                "{isa}: too few pixels drawn in {rect:?}"
            );
        }
    }
    if !Isa::Avx2.supported() {
        eprintln!("skipped: no AVX2");
    }
}

/// The fused multisample depth test leaves exactly the planes of one
/// reference depth test per sample, for 2, 4, 8 and 16 samples, over
/// overlapping small, medium, large and sliver triangles in full and
/// partial tiles; every stored id is flagged OFF_CENTRE just where its
/// triangle misses the pixel centre.
#[test]
fn fused_sample_depth_test_equals_reference() {
    for n in [2u32, 4, 8, 16] {
        let samples: Vec<Sample> = samples::pattern(n)
            .unwrap()
            .iter()
            .map(|&o| Sample::sixteenths(o))
            .collect();
        let vp = Viewport::new(150, 90).with_samples(n);
        let mode = SetupMode {
            cull: Cull::None,
            interpolation: Interpolation::Perspective,
        };
        let mut s = 0x2545f4914f6cdd1du64 ^ n as u64;
        let len = PLANE * n as usize;
        let (mut on, mut off) = (0, 0);
        for rect in [(0, 0, 64, 64), (64, 0, 128, 64), (128, 64, 150, 90)] {
            let (mut da, mut ia) = (vec![1.0f32; len], vec![NO_TRIANGLE; len]);
            let (mut db, mut ib) = (da.clone(), ia.clone());
            let mut pieces: Vec<Vec<RasterTri>> = vec![Vec::new(); 1500];
            for i in 0..1500u32 {
                let scale = [0.02, 0.1, 0.4, 2.0, 40.0][i as usize % 5];
                // Every seventh a sliver: its third vertex near the first edge.
                let mut v = clip_triangle(&mut s, scale);
                if i % 7 == 0 {
                    let t = rng(&mut s);
                    v[2] = v[0].lerp(v[1], t) + Vec4::new(1e-3, -1e-3, 0.0, 0.0);
                }
                setup_triangle(&vp, mode, v, 0, i, &mut |t| {
                    depth_test_samples(&t, rect, &samples, &mut da, &mut ia, i);
                    depth_test_samples_reference(&t, rect, &samples, &mut db, &mut ib, i);
                    pieces[i as usize].push(t);
                });
            }
            assert_eq!(ia, ib, "ids differ in tile {rect:?} with {n} samples");
            // A stored id carries OFF_CENTRE exactly where its triangle
            // misses the pixel centre (for triangles set up as one piece).
            for (j, &stored) in ib.iter().enumerate() {
                let p = j % PLANE;
                if stored == NO_TRIANGLE || p >= (TILE * TILE) as usize {
                    continue;
                }
                let [t] = &pieces[(stored & !OFF_CENTRE) as usize][..] else {
                    continue;
                };
                let (x, y) = (
                    rect.0 + (p as u32 % TILE) as i32,
                    rect.1 + (p as u32 / TILE) as i32,
                );
                let centre = covers(t, x, y, Sample::CENTRE);
                assert_eq!(
                    stored & OFF_CENTRE == 0,
                    centre,
                    "pixel ({x}, {y}), {n} samples"
                );
                if centre {
                    on += 1
                } else {
                    off += 1
                }
            }
            assert!(
                da.iter().zip(&db).all(|(a, b)| a.to_bits() == b.to_bits()),
                "depths differ in tile {rect:?} with {n} samples"
            );
            for k in 0..n as usize {
                let drawn = ib[k * PLANE..(k + 1) * PLANE]
                    .iter()
                    .filter(|&&i| i != NO_TRIANGLE)
                    .count();
                assert!(drawn > 500, "too few samples drawn in {rect:?}, plane {k}");
            }
        }
        assert!(
            on > 500 && off > 20,
            "{n} samples: {on} centred, {off} off-centre"
        );
    }
}

/// The direct coverage test answers as the traversal's set-up does, for
/// every pixel around random triangles at the centre and every sample
/// position of the 16 pattern.
#[test]
fn covers_equals_reference() {
    let vp = Viewport::new(40, 30).with_samples(16);
    let mode = SetupMode {
        cull: Cull::None,
        interpolation: Interpolation::Perspective,
    };
    let mut at = vec![Sample::CENTRE];
    at.extend(
        samples::pattern(16)
            .unwrap()
            .iter()
            .map(|&o| Sample::sixteenths(o)),
    );
    let mut s = 0x1234_5678_9abc_def1u64;
    let (mut inside, mut outside) = (0, 0);
    for i in 0..400u32 {
        let scale = [0.05, 0.3, 2.0][i as usize % 3];
        let c = (rng(&mut s) * 2.0 - 1.0, rng(&mut s) * 2.0 - 1.0);
        let v = [0, 1, 2].map(|_| {
            let w = 0.5 + rng(&mut s) * 2.0;
            Vec4::new(
                (c.0 + (rng(&mut s) - 0.5) * scale) * w,
                (c.1 + (rng(&mut s) - 0.5) * scale) * w,
                0.0,
                w,
            )
        });
        setup_triangle(&vp, mode, v, 0, i, &mut |t| {
            for y in t.y0 - 2..=t.y1 + 2 {
                for x in t.x0 - 2..=t.x1 + 2 {
                    for &a in &at {
                        let want = covers_reference(&t, x, y, a);
                        assert_eq!(covers(&t, x, y, a), want, "{t:?} at ({x}, {y}) {a:?}");
                        if want {
                            inside += 1
                        } else {
                            outside += 1
                        }
                    }
                }
            }
        });
    }
    assert!(
        inside > 10_000 && outside > 10_000,
        "{inside} in, {outside} out"
    );
}

/// Each lane of the four-point barycentrics has the bits of the first
/// pixel of a run started at that lane's point (`for_run_planes`), for
/// random triangles and points at the centre, at sample centroids and
/// at −0.
#[test]
fn point_barycentrics_equal_a_runs_first_pixel() {
    let vp = Viewport::new(64, 64).with_samples(4);
    let mode = SetupMode {
        cull: Cull::None,
        interpolation: Interpolation::Perspective,
    };
    let mut s = 0x0ddc_0ffe_e15e_a5e5u64;
    let mut checked = 0;
    for i in 0..300u32 {
        let c = (rng(&mut s) * 2.0 - 1.0, rng(&mut s) * 2.0 - 1.0);
        let v = [0, 1, 2].map(|_| {
            let w = 0.3 + rng(&mut s) * 3.0;
            Vec4::new(
                (c.0 + (rng(&mut s) - 0.5) * 0.5) * w,
                (c.1 + (rng(&mut s) - 0.5) * 0.5) * w,
                0.0,
                w,
            )
        });
        setup_triangle(&vp, mode, v, 0, i, &mut |t| {
            let point = |l: u32| {
                let (dx, dy) =
                    [(0.0, 0.0), (-0.375, 0.25), (0.1875, -0.0625), (-0.0, -0.0)][l as usize % 4];
                let x = (rng(&mut s) * (t.x1 - t.x0 + 1) as f32).floor();
                let y = (rng(&mut s) * (t.y1 - t.y0 + 1) as f32).floor();
                if l == 3 {
                    (-0.0f32, -0.0f32)
                } else {
                    (x + dx, y + dy)
                }
            };
            let pts = [0, 1, 2, 3].map(point);
            let b = point_barycentrics(&t, pts.map(|p| p.0), pts.map(|p| p.1));
            for (l, &(fx, fy)) in pts.iter().enumerate() {
                for_run_planes(&t, fx, fy, 1, |_, q, s| {
                    for j in 0..3 {
                        let want = (q[j] * s).to_array()[0];
                        assert_eq!(
                            b[j].to_array()[l].to_bits(),
                            want.to_bits(),
                            "{t:?} lane {l}"
                        );
                    }
                });
                checked += 1;
            }
        });
    }
    assert!(checked > 1000, "only {checked} points");
}
