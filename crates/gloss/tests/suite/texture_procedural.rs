//! Procedural textures: known answers at known positions,
//! orientation (conventions §6), determinism, range, tiling, the Perlin lattice
//! property, the lecture's bump map, render sizes and name lookup.

use gloss::procedural::{Param, Procedural, MAX_SIDE, MAX_SUN_COLOR, NAMES};

/// The range of a pattern's colours: [0, 1], but the sky's sun may be brighter.
fn brightest(t: &Procedural) -> f32 {
    if matches!(t, Procedural::Sky { .. }) {
        MAX_SUN_COLOR
    } else {
        1.0
    }
}
use gloss::Error;

fn rgb(c: [f32; 4]) -> [f32; 3] {
    [c[0], c[1], c[2]]
}

fn mean_std(img: &[[f32; 4]], channel: usize) -> (f64, f64) {
    let n = img.len() as f64;
    let mean = img.iter().map(|t| t[channel] as f64).sum::<f64>() / n;
    let var = img
        .iter()
        .map(|t| (t[channel] as f64 - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean, var.sqrt())
}

fn noises(seed: u32, octaves: u32) -> [Procedural; 2] {
    [
        Procedural::ValueNoise {
            scale: 8,
            octaves,
            seed,
        },
        Procedural::Perlin {
            scale: 8,
            octaves,
            seed,
        },
    ]
}

#[test]
fn checker_known_answers_at_cell_centres() {
    let (a, b) = ([1.0, 0.5, 0.25], [0.0, 0.125, 0.75]);
    let t = Procedural::Checker {
        squares_u: 4,
        squares_v: 2,
        color_a: a,
        color_b: b,
    };
    for i in 0..4 {
        for j in 0..2 {
            // Centre of square (i, j), counted from the bottom-left.
            let (u, v) = ((i as f32 + 0.5) / 4.0, (j as f32 + 0.5) / 2.0);
            let expect = if (i + j) % 2 == 0 { a } else { b };
            assert_eq!(
                t.eval(u, v),
                [expect[0], expect[1], expect[2], 1.0],
                "square ({i}, {j})"
            );
            // The neighbour to the right (wrapping) differs.
            let right = t.eval(((i + 1) % 4) as f32 / 4.0 + 0.125, v);
            assert_ne!(
                rgb(right),
                expect,
                "square ({i}, {j}) and its right neighbour"
            );
            let up = t.eval(u, ((j + 1) % 2) as f32 / 2.0 + 0.25);
            assert_ne!(rgb(up), expect, "square ({i}, {j}) and its upper neighbour");
        }
    }
    // A 4×2 render: the top-left texel is square (0, 1), colour b.
    let img = t.render(4, 2).unwrap();
    assert_eq!(rgb(img[0]), b);
    assert_eq!(rgb(img[4]), a); // bottom-left: square (0, 0)
}

#[test]
fn uv_grid_orientation() {
    let t = Procedural::from_name("uv_grid").unwrap();
    let (w, h) = (64u32, 64u32);
    let img = t.render(w, h).unwrap();
    // Texel centres well inside cells (8 cells of 8 texels: texel 4 is a centre).
    let top_left = img[4 * w as usize + 4];
    let bottom_left = img[(h as usize - 5) * w as usize + 4];
    let top_right = img[4 * w as usize + (w as usize - 5)];
    assert_ne!(top_left, bottom_left, "a flipped v must be visible");
    assert_ne!(top_left, top_right, "a flipped u must be visible");
    // The top row brightens: the top-left cell is brighter than the bottom-left.
    let lum = |c: [f32; 4]| c[0] + c[1] + c[2];
    assert!(
        lum(top_left) > 2.0 * lum(bottom_left),
        "{top_left:?} vs {bottom_left:?}"
    );
    // The texel at j = 0 is sampled at v near 1: it equals eval at v = 1 − 0.5/H.
    assert_eq!(img[4], t.eval(4.5 / w as f32, 1.0 - 0.5 / h as f32));
    assert_eq!(img[4], t.eval(4.5 / w as f32, 0.99));
    // Every cell centre has its own colour.
    let mut seen = Vec::new();
    for i in 0..8 {
        for j in 0..8 {
            let c = t.eval((i as f32 + 0.5) / 8.0, (j as f32 + 0.5) / 8.0);
            assert!(!seen.contains(&c), "cell ({i}, {j}) repeats a colour");
            seen.push(c);
        }
    }
    // A border is drawn in the line colour.
    assert_eq!(t.eval(0.25, 0.3), [0.01, 0.01, 0.01, 1.0]);
}

#[test]
fn noise_is_deterministic_per_seed() {
    for octaves in [1, 4] {
        let [v1, p1] = noises(7, octaves);
        let [v2, p2] = noises(8, octaves);
        for (a, b) in [(v1, v2), (p1, p2)] {
            let ia = a.render(64, 64).unwrap();
            let ib = a.render(64, 64).unwrap();
            let bits = |img: &[[f32; 4]]| img.iter().map(|t| t[0].to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&ia), bits(&ib), "{} same seed", a.name());
            let ic = b.render(64, 64).unwrap();
            let differing = ia.iter().zip(&ic).filter(|(x, y)| x != y).count();
            assert!(
                differing > 64 * 64 / 2,
                "{}: only {differing} texels differ between seeds",
                a.name()
            );
        }
    }
}

#[test]
fn noise_range_and_mean() {
    // Tolerance: |mean − 0.5| < 0.05 over a 256² render (the base octave has
    // 64 random lattice cells, so the sample mean wanders by about ±0.02).
    for seed in [1, 2, 3] {
        for t in noises(seed, 4) {
            let img = t.render(256, 256).unwrap();
            assert!(img
                .iter()
                .all(|c| c.iter().all(|x| (0.0..=1.0).contains(x))));
            let (mean, std) = mean_std(&img, 0);
            assert!(
                (mean - 0.5).abs() < 0.05,
                "{} seed {seed}: mean {mean}",
                t.name()
            );
            assert!(std > 0.03, "{} seed {seed}: std {std}", t.name());
        }
    }
}

#[test]
fn noise_tiles_in_u_and_v_for_every_octave_count() {
    for octaves in 1..=12 {
        for t in noises(5, octaves).into_iter().chain([
            Procedural::Wood {
                rings: 8.0,
                turbulence: 0.2,
                scale: 4,
                octaves,
                seed: 3,
                light: [0.8, 0.5, 0.2],
                dark: [0.2, 0.1, 0.0],
            },
            Procedural::Marble {
                veins: 3,
                turbulence: 1.5,
                scale: 4,
                octaves,
                seed: 3,
                base: [0.9; 3],
                vein_color: [0.1; 3],
            },
        ]) {
            for k in 0..=64 {
                let s = k as f32 / 64.0 + 0.003;
                let d = |a: [f32; 4], b: [f32; 4]| {
                    a.iter()
                        .zip(&b)
                        .map(|(x, y)| (x - y).abs())
                        .fold(0.0, f32::max)
                };
                let du = d(t.eval(0.0, s), t.eval(1.0, s));
                let dv = d(t.eval(s, 0.0), t.eval(s, 1.0));
                assert!(
                    du <= 1e-6 && dv <= 1e-6,
                    "{} octaves {octaves} at {s}: {du} {dv}",
                    t.name()
                );
            }
        }
    }
}

#[test]
fn perlin_is_one_half_at_lattice_points() {
    // Gradient noise is 0 at every lattice point; all octaves share the base
    // lattice, so the mapped sum is exactly 0.5 there (scale 8: k/8 is exact).
    for octaves in [1, 3, 6] {
        let t = Procedural::Perlin {
            scale: 8,
            octaves,
            seed: 11,
        };
        for i in 0..=8 {
            for j in 0..=8 {
                let c = t.eval(i as f32 / 8.0, j as f32 / 8.0);
                assert!(
                    (c[0] - 0.5).abs() < 1e-6,
                    "octaves {octaves} at ({i}, {j}): {}",
                    c[0]
                );
            }
        }
        // Away from the lattice it is not constant.
        assert!(
            (t.eval(0.3, 0.41)[0] - 0.5).abs() > 1e-3 || (t.eval(0.77, 0.13)[0] - 0.5).abs() > 1e-3
        );
    }
}

#[test]
fn bricks_mortar_at_known_positions() {
    let (brick, mortar) = ([0.5, 0.1, 0.05], [0.7, 0.7, 0.6]);
    let t = Procedural::Bricks {
        rows: 4,
        bricks_per_row: 2,
        mortar: 0.2,
        offset: 0.5,
        brick_color: brick,
        mortar_color: mortar,
    };
    let at = |u: f32, v: f32| rgb(t.eval(u, v));
    // Courses are 0.25 high; joints 0.05 (0.2 course) wide.
    // Horizontal joints at v = 0, 0.25, 0.5, …
    for v in [0.0, 0.01, 0.24, 0.25, 0.26, 0.5, 0.99] {
        assert_eq!(at(0.3, v), mortar, "horizontal joint at v = {v}");
    }
    // Course 0: vertical joints at u = 0 and 0.5 (half-width 0.025 in u).
    assert_eq!(at(0.0, 0.125), mortar);
    assert_eq!(at(0.51, 0.125), mortar);
    assert_eq!(at(0.25, 0.125), brick);
    assert_eq!(at(0.75, 0.125), brick);
    // Course 1 is shifted by half a brick: joints at u = 0.25 and 0.75.
    assert_eq!(at(0.25, 0.375), mortar);
    assert_eq!(at(0.74, 0.375), mortar);
    assert_eq!(at(0.0, 0.375), brick);
    assert_eq!(at(0.5, 0.375), brick);
    // Just outside a joint is brick.
    assert_eq!(at(0.03, 0.125), brick);
    assert_eq!(at(0.3, 0.03), brick);
}

#[test]
fn lecture_bump_is_mostly_white_with_noise() {
    let t = Procedural::from_name("lecture_bump").unwrap();
    // The lecture's bitmap is 300×300: one noise value per texel.
    let img = t.render(300, 300).unwrap();
    let (mean, std) = mean_std(&img, 0);
    assert!(mean > 0.8, "mean {mean}");
    assert!(std > 0.01, "std {std}");
    // Uniform noise of amount 0.3 clipped at white: mean 1 − 0.3/4 = 0.925.
    assert!((mean - 0.925).abs() < 0.005, "mean {mean}");
    // About half the texels stay exactly white; grey (a height map).
    let white = img.iter().filter(|c| c[0] == 1.0).count() as f64 / img.len() as f64;
    assert!((white - 0.5).abs() < 0.02, "white fraction {white}");
    assert!(img
        .iter()
        .all(|c| c[0] == c[1] && c[1] == c[2] && c[0] >= 0.7));
}

#[test]
fn render_sizes() {
    let t = Procedural::from_name("checker").unwrap();
    assert!(matches!(t.render(0, 0), Err(Error::Invalid { .. })));
    assert!(matches!(t.render(0, 5), Err(Error::Invalid { .. })));
    assert!(matches!(t.render(MAX_SIDE + 1, 1), Err(Error::Limit(_))));
    assert!(matches!(t.render(MAX_SIDE, MAX_SIDE), Err(Error::Limit(_))));
    assert_eq!(t.render(MAX_SIDE, 1).unwrap().len(), MAX_SIDE as usize);
    let one = t.render(1, 1).unwrap();
    assert_eq!(one, vec![t.eval(0.5, 0.5)]);
    // Invalid parameters are refused by render.
    let bad = Procedural::Checker {
        squares_u: 0,
        squares_v: 2,
        color_a: [1.0; 3],
        color_b: [0.0; 3],
    };
    assert!(matches!(bad.render(4, 4), Err(Error::Invalid { .. })));
    // ... but eval still gives a finite colour in range.
    assert!(bad.eval(0.3, 0.3).iter().all(|x| (0.0..=1.0).contains(x)));
}

#[test]
fn render_equals_eval_at_texel_centres() {
    for name in NAMES {
        let t = Procedural::from_name(name).unwrap();
        t.validate().unwrap();
        let (w, h) = (37u32, 23u32);
        let img = t.render(w, h).unwrap();
        for j in 0..h {
            for i in 0..w {
                let u = (i as f32 + 0.5) / w as f32;
                let v = 1.0 - (j as f32 + 0.5) / h as f32;
                let got = img[(j * w + i) as usize];
                assert_eq!(got, t.eval(u, v), "{name} texel ({i}, {j})");
                assert_eq!(got, t.eval_solid([u, v, 0.0]), "{name} texel ({i}, {j})");
                assert!(
                    got.iter().all(|x| (0.0..=brightest(&t)).contains(x)),
                    "{name} {got:?}"
                );
                assert_eq!(got[3], 1.0);
            }
        }
    }
}

#[test]
fn every_pattern_varies() {
    for name in NAMES {
        let img = Procedural::from_name(name)
            .unwrap()
            .render(256, 256)
            .unwrap();
        let (_, std) = mean_std(&img, 0);
        assert!(std > 0.01, "{name}: std {std}");
    }
}

#[test]
fn solid_textures_vary_in_depth() {
    for name in ["wood", "marble", "perlin", "value_noise"] {
        let t = Procedural::from_name(name).unwrap();
        let differ = (0..32)
            .filter(|&k| {
                let p = [k as f32 / 32.0 + 0.01, 0.37, 0.0];
                t.eval_solid(p) != t.eval_solid([p[0], p[1], 0.29])
            })
            .count();
        assert!(differ > 16, "{name}: {differ}");
    }
}

#[test]
fn names_round_trip_and_misspellings_suggest() {
    for name in NAMES {
        assert_eq!(Procedural::from_name(name).unwrap().name(), name);
    }
    assert_eq!(Procedural::from_name("UV-Grid").unwrap().name(), "uv_grid");
    let msg = Procedural::from_name("chekcer").unwrap_err().to_string();
    assert!(msg.contains("did you mean \"checker\""), "{msg}");
    assert!(
        msg.contains("lecture_bump") && msg.contains("perlin"),
        "{msg}"
    );
    let msg = Procedural::from_name("marbel").unwrap_err().to_string();
    assert!(msg.contains("did you mean \"marble\""), "{msg}");
    let msg = Procedural::from_name("perlinn").unwrap_err().to_string();
    assert!(msg.contains("did you mean \"perlin\""), "{msg}");
    let msg = Procedural::from_name("zebra").unwrap_err().to_string();
    assert!(!msg.contains("did you mean"), "{msg}");
    assert!(msg.contains("valid names: checker, uv_grid"), "{msg}");
}

#[test]
fn validate_refuses_out_of_range_parameters() {
    let bad = [
        Procedural::Perlin {
            scale: 0,
            octaves: 4,
            seed: 0,
        },
        Procedural::ValueNoise {
            scale: 4096,
            octaves: 12,
            seed: 0,
        },
        Procedural::UvGrid {
            cells: 1,
            line_width: 0.05,
            line_color: [0.0; 3],
        },
        Procedural::LectureBump {
            noise_amount: f32::NAN,
            resolution: 300,
            seed: 0,
        },
        Procedural::Bricks {
            rows: 4,
            bricks_per_row: 2,
            mortar: 0.1,
            offset: 0.5,
            brick_color: [1.5, 0.0, 0.0],
            mortar_color: [0.5; 3],
        },
    ];
    for t in bad {
        assert!(matches!(t.validate(), Err(Error::Invalid { .. })), "{t:?}");
        // eval never panics and stays in range even so.
        for c in [t.eval(0.3, 0.7), t.eval(f32::NAN, 1e30)] {
            assert!(c.iter().all(|x| (0.0..=1.0).contains(x)), "{t:?}: {c:?}");
        }
    }
}

#[test]
fn parameters_by_name() {
    let t = Procedural::with_params(
        "checker",
        &[
            ("squares_u", Param::Number(2.0)),
            ("color_b", Param::Color([0.0, 0.0, 1.0])),
        ],
    )
    .unwrap();
    assert_eq!(
        t,
        Procedural::Checker {
            squares_u: 2,
            squares_v: 8,
            color_a: [0.9; 3],
            color_b: [0.0, 0.0, 1.0],
        }
    );
    // Every pattern accepts each of its keys with a value of the right kind.
    for name in NAMES {
        let mut t = Procedural::from_name(name).unwrap();
        for key in t.keys() {
            let ok = t
                .set(key, Param::Number(2.0))
                .or_else(|_| t.set(key, Param::Color([0.5; 3])));
            assert!(ok.is_ok(), "{name}.{key}");
        }
    }
    let mut t = Procedural::from_name("bricks").unwrap();
    let msg = t.set("morter", Param::Number(0.1)).unwrap_err().to_string();
    assert!(msg.contains("did you mean \"mortar\""), "{msg}");
    let msg = t.set("rows", Param::Number(2.5)).unwrap_err().to_string();
    assert!(msg.contains("whole number"), "{msg}");
    let msg = t.set("rows", Param::Number(-3.0)).unwrap_err().to_string();
    assert!(msg.contains("whole number"), "{msg}");
    // The value as a scene file writes it, not Rust's `Number(-3.0)` (issue 13 §3).
    assert!(
        msg.contains("rows = -3:") && !msg.contains("Number("),
        "{msg}"
    );
    let msg = t
        .set("rows", Param::Color([0.5, 0.25, 1.0]))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("rows = [0.5, 0.25, 1]") && !msg.contains("Color("),
        "{msg}"
    );
    let msg = t
        .set("brick_color", Param::Number(0.5))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("colour"), "{msg}");
    let msg = t
        .set("mortar", Param::Number(f64::INFINITY))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("finite"), "{msg}");
    // Ranges are checked when the whole set is known.
    assert!(Procedural::with_params("perlin", &[("octaves", Param::Number(40.0))]).is_err());
}

#[test]
fn to_texture_holds_the_render_as_level_0() {
    let t = Procedural::from_name("uv_grid").unwrap();
    let tex = t.to_texture(16, 8).unwrap();
    assert_eq!((tex.width(), tex.height()), (16, 8));
    assert_eq!(
        tex.level(0).unwrap().texels(),
        &t.render(16, 8).unwrap()[..]
    );
    assert!(t.to_texture(0, 8).is_err());
}

#[test]
fn render_does_not_depend_on_the_thread_count() {
    let t = Procedural::from_name("marble").unwrap();
    let many = t.render(128, 96).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| t.render(128, 96).unwrap());
    assert_eq!(many, one);
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn any_real() -> impl Strategy<Value = f32> {
        prop_oneof![
            -4.0f32..4.0,
            any::<f32>(),
            Just(f32::NAN),
            Just(f32::INFINITY),
            Just(0.0),
            Just(1.0),
        ]
    }

    /// Every pattern with arbitrary parameters, valid or not.
    fn any_texture() -> impl Strategy<Value = Procedural> {
        let n = || prop_oneof![0u32..20, any::<u32>()];
        let c = || prop_oneof![Just([0.2f32, 0.5, 0.9]), any::<[f32; 3]>()];
        prop_oneof![
            (n(), n(), c(), c()).prop_map(|(a, b, x, y)| Procedural::Checker {
                squares_u: a,
                squares_v: b,
                color_a: x,
                color_b: y,
            }),
            (n(), any_real(), c()).prop_map(|(a, w, x)| Procedural::UvGrid {
                cells: a,
                line_width: w,
                line_color: x,
            }),
            (any_real(), any_real(), n(), n(), any::<u32>(), c(), c()).prop_map(
                |(r, t, s, o, seed, x, y)| Procedural::Wood {
                    rings: r,
                    turbulence: t,
                    scale: s,
                    octaves: o,
                    seed,
                    light: x,
                    dark: y,
                }
            ),
            (n(), any_real(), n(), n(), any::<u32>(), c(), c()).prop_map(
                |(v, t, s, o, seed, x, y)| Procedural::Marble {
                    veins: v,
                    turbulence: t,
                    scale: s,
                    octaves: o,
                    seed,
                    base: x,
                    vein_color: y,
                }
            ),
            (n(), n(), any_real(), any_real(), c(), c()).prop_map(|(r, b, m, o, x, y)| {
                Procedural::Bricks {
                    rows: r,
                    bricks_per_row: b,
                    mortar: m,
                    offset: o,
                    brick_color: x,
                    mortar_color: y,
                }
            }),
            (n(), n(), any::<u32>()).prop_map(|(s, o, seed)| Procedural::ValueNoise {
                scale: s,
                octaves: o,
                seed,
            }),
            (n(), n(), any::<u32>()).prop_map(|(s, o, seed)| Procedural::Perlin {
                scale: s,
                octaves: o,
                seed,
            }),
            (any_real(), n(), any::<u32>()).prop_map(|(a, r, seed)| Procedural::LectureBump {
                noise_amount: a,
                resolution: r,
                seed,
            }),
            (c(), c(), c(), c(), any_real(), any_real(), any_real()).prop_map(
                |(z, h, g, sun, a, e, size)| Procedural::Sky {
                    zenith: z,
                    horizon: h,
                    ground: g,
                    sun_color: sun,
                    sun_azimuth: a,
                    sun_elevation: e,
                    sun_size: size,
                }
            ),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

        /// eval never panics and is always in [0, 1] (the sky in [0,
        /// MAX_SUN_COLOR]), alpha 1, whatever the parameters and coordinates
        /// (validate refuses the bad parameters; eval must still be safe with them).
        #[test]
        fn eval_is_total_and_in_range(t in any_texture(), u in any_real(), v in any_real(), z in any_real()) {
            for c in [t.eval(u, v), t.eval_solid([u, v, z])] {
                prop_assert!(c.iter().all(|x| (0.0..=brightest(&t)).contains(x)), "{:?} at ({}, {}, {}): {:?}", t, u, v, z, c);
                prop_assert_eq!(c[3], 1.0);
            }
        }

        /// Valid noise tiles: a whole-period shift of an exactly representable
        /// coordinate gives the same bits.
        #[test]
        fn valid_noise_is_periodic(scale in 1u32..64, octaves in 1u32..6, seed in any::<u32>(), i in 0u32..256, j in 0u32..256, k in -2i32..3) {
            for t in [Procedural::Perlin { scale, octaves, seed }, Procedural::ValueNoise { scale, octaves, seed }] {
                let (u, v) = (i as f32 / 256.0, j as f32 / 256.0);
                prop_assert_eq!(t.eval(u, v), t.eval(u + k as f32, v - k as f32));
            }
        }
    }
}
