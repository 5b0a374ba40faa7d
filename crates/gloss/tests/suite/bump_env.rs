//! Bump mapping and environment mapping through the renderer (conventions §9, §10).
//!
//! Known answers: a zero height map changes no bit; a linear ramp tilts the
//! normal by the analytic angle in both strength conventions; far away a
//! bump map adds no more high-frequency error (against a supersampled
//! reference) than the same map used as a colour texture. Cube maps: the face
//! table with its ties, the orientation of every face, seamless corners,
//! 1×1 maps. A mirror sphere reflects the eye's direction at its centre and
//! follows the reflected ray as the eye moves; a map made from the scene
//! shows a red cube on the side where it stands; the background shows the
//! environment along each view ray.

use std::sync::Arc;

use crate::common::*;
use glam::{DVec3, Mat4, Vec2, Vec3};
use gloss::testing::mapping::{self, Surface};
use gloss::Mesh;
use gloss::{
    BumpMap, BumpSpace, Cull, EnvCombine, EnvSource, Light, Material, Object, Reflection, Scene,
    Shading, TextureMap,
};
use gloss::{CubeMap, Environment};
use gloss::{Framebuffer, Renderer};
use gloss::{Sampler, Texture, Wrap};

fn render(scene: &Scene, threads: usize) -> Framebuffer {
    Renderer::new(threads).unwrap().render(scene).unwrap()
}

fn rgb(p: [f32; 4]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

fn grey(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Texture {
    let data: Vec<f32> = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .flat_map(|(i, j)| {
            let v = f(i, j);
            [v, v, v, 1.0]
        })
        .collect();
    Texture::from_rgba_f32(w, h, &data).unwrap()
}

/// Lit straight on by a white directional light: pixel = kd · max(N'·z, 0).
fn head_on(material: Material, mesh: Mesh, w: u32, h: u32, view: f32) -> Scene {
    let o = object(mesh, material, Shading::Phong, Cull::Back);
    scene(
        w,
        h,
        ortho_camera(view),
        vec![Light::Directional {
            direction: -Vec3::Z,
            color: Vec3::ONE,
            shadow: None,
        }],
        vec![o],
    )
}

fn diffuse_only() -> Material {
    Material {
        ka: Vec3::ZERO,
        kd: Vec3::ONE,
        ks: Vec3::ZERO,
        ..Material::default()
    }
}

#[test]
fn a_zero_height_map_changes_no_bit() {
    // A constant height has zero differences everywhere: the normal is the
    // interpolated one, bit for bit, in both conventions and every thread count.
    let flat = Arc::new(grey(16, 16, |_, _| 0.5));
    let sphere = sphere_mesh(1.0, 3);
    let with_uv = crate::common::edit(sphere.clone(), |m| {
        m.uvs = m
            .positions
            .iter()
            .map(|p| Vec2::new(0.5 + p.x * 0.5, 0.5 + p.y * 0.5))
            .collect()
    });
    let lights = vec![
        Light::Ambient {
            color: Vec3::splat(0.1),
        },
        Light::Point {
            position: Vec3::new(2.0, 3.0, 4.0),
            color: Vec3::ONE,
            attenuation: [1.0, 0.0, 0.0],
            shadow: None,
        },
    ];
    let cam = perspective_camera(Vec3::new(0.3, 0.4, 4.0), Vec3::ZERO, 40.0);
    let plain = Material {
        ks: Vec3::splat(0.5),
        ..Material::default()
    };
    let reference = render(
        &scene(
            96,
            80,
            cam,
            lights.clone(),
            vec![object(
                with_uv.clone(),
                plain.clone(),
                Shading::Phong,
                Cull::Back,
            )],
        ),
        2,
    );
    for space in [BumpSpace::Surface, BumpSpace::Texel] {
        let m = Material {
            bump: Some(BumpMap {
                map: TextureMap::uv(flat.clone(), Sampler::default()),
                strength: 3.0,
                space,
            }),
            ..plain.clone()
        };
        let s = scene(
            96,
            80,
            cam,
            lights.clone(),
            vec![object(with_uv.clone(), m, Shading::Phong, Cull::Back)],
        );
        for threads in [1, 3] {
            let f = render(&s, threads);
            let same = f
                .color
                .iter()
                .flatten()
                .zip(reference.color.iter().flatten())
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{space:?}, {threads} threads: the image changed");
        }
    }
}

#[test]
fn a_linear_ramp_tilts_the_normal_by_the_analytic_angle() {
    // h = u on a W-texel ramp, a quad w world units wide seen 1:1 (no
    // minification), lit head on. Blinn (conventions §9): N' = z − (k·h_u/|P_u|)·x,
    // h_u = 1, |P_u| = w, so N'·z = 1/√(1 + (k/w)²). Texel: N' = z − k·Δh·x,
    // Δh = 1/W per texel, so N'·z = 1/√(1 + (k/W)²).
    let (tw, w) = (64u32, 64.0f32);
    let ramp = Arc::new(grey(tw, 4, |i, _| (i as f32 + 0.5) / tw as f32));
    let clamp = Sampler {
        wrap_u: Wrap::Clamp,
        wrap_v: Wrap::Clamp,
        ..Sampler::default()
    };
    for (space, k, want) in [
        (BumpSpace::Surface, 64.0f32, 1.0 / 2f32.sqrt()),
        (BumpSpace::Surface, 32.0, 1.0 / 1.25f32.sqrt()),
        (BumpSpace::Texel, 64.0, 1.0 / 2f32.sqrt()),
        (BumpSpace::Texel, 128.0, 1.0 / 5f32.sqrt()),
    ] {
        let m = Material {
            bump: Some(BumpMap {
                map: TextureMap::uv(ramp.clone(), clamp),
                strength: k,
                space,
            }),
            ..diffuse_only()
        };
        let f = render(&head_on(m, uv_quad(w, 16.0), 64, 16, 16.0), 1);
        // Away from the right edge, where the tap beyond the last texel is clamped.
        for x in [4u32, 20, 40, 58] {
            let got = f.pixel(x, 8)[0];
            assert!(
                (got - want).abs() < 1e-4,
                "{space:?} k = {k} at x = {x}: N'·z = {got}, want {want}"
            );
        }
    }
}

/// Mean |e − blur₃ₓ₃(e)| over the rows `rows` of the error image e = a − b
/// (the high-frequency part of the error, summed over RGB).
fn high_frequency_error(a: &Framebuffer, b: &[Vec3], rows: std::ops::Range<u32>) -> f32 {
    let w = a.width();
    let e = |x: u32, y: u32| rgb(a.pixel(x, y)) - b[(y * w + x) as usize];
    let (mut sum, mut n) = (0.0, 0);
    for y in rows {
        for x in 1..w - 1 {
            let mut blur = Vec3::ZERO;
            for dy in [-1i32, 0, 1] {
                for dx in [-1i32, 0, 1] {
                    blur += e((x as i32 + dx) as u32, (y as i32 + dy) as u32);
                }
            }
            sum += (e(x, y) - blur / 9.0).abs().element_sum();
            n += 1;
        }
    }
    sum / n as f32
}

/// The scene rendered at `ss`× the size and box-filtered down.
fn supersampled(s: &Scene, ss: u32) -> Vec<Vec3> {
    let mut big = s.clone();
    big.settings.width *= ss;
    big.settings.height *= ss;
    let f = render(&big, 2);
    let (w, h) = (s.settings.width, s.settings.height);
    let mut out = vec![Vec3::ZERO; (w * h) as usize];
    for y in 0..h * ss {
        for x in 0..w * ss {
            out[((y / ss) * w + x / ss) as usize] += rgb(f.pixel(x, y));
        }
    }
    out.iter().map(|c| *c / (ss * ss) as f32).collect()
}

#[test]
fn far_away_a_bump_map_does_not_sparkle() {
    // A plane receding to the horizon under a noise height map. In the far
    // rows, where many texels fall into each pixel, the bump-mapped picture's
    // high-frequency error against a 4×4-supersampled reference is no larger
    // than that of the plain plane (plus a small allowance), because the
    // height's slopes come from the filtered map at the pixel's level of
    // detail. The same bump map without mipmaps (`MinFilter::Linear`:
    // slopes of level 0 at every distance) sparkles, which shows the measure
    // can fail.
    let (tw, th) = (256u32, 256u32);
    let mut rng = Rng::new(3);
    let noise: Vec<f32> = (0..tw * th).map(|_| rng.rangef(0.0, 1.0)).collect();
    let tex = Arc::new(grey(tw, th, |i, j| noise[(j * tw + i) as usize]));
    // 2000 × 2000 units, 128 texels per unit: the far edge is within a pixel
    // of the horizon (the middle row), so no silhouette is in the measure.
    let plane = crate::common::edit(uv_quad(2000.0, 2000.0), |m| {
        for uv in &mut m.uvs {
            *uv *= Vec2::new(1000.0, 1000.0);
        }
    });
    let lights = vec![
        Light::Ambient {
            color: Vec3::splat(0.1),
        },
        Light::Directional {
            direction: Vec3::new(0.3, -1.0, -0.6),
            color: Vec3::ONE,
            shadow: None,
        },
    ];
    let mut cam = perspective_camera(Vec3::new(0.0, 0.6, 0.0), Vec3::new(0.0, 0.6, -10.0), 50.0);
    cam.far = 5000.0;
    let make = |m: Material| {
        let mut o = object(plane.clone(), m, Shading::Phong, Cull::None);
        o.world_from_object = Mat4::from_translation(Vec3::new(0.0, 0.0, -1000.0))
            * Mat4::from_rotation_x(-1.5707964);
        scene(96, 64, cam, lights.clone(), vec![o])
    };
    let base = Material {
        ks: Vec3::splat(0.4),
        shininess: 16.0,
        ..Material::default()
    };
    let bump = |sampler: Sampler| {
        make(Material {
            bump: Some(BumpMap {
                map: TextureMap::uv(tex.clone(), sampler),
                strength: 6.0,
                space: BumpSpace::Texel,
            }),
            ..base.clone()
        })
    };
    let hf = |s: &Scene, rows: std::ops::Range<u32>| {
        high_frequency_error(&render(s, 2), &supersampled(s, 4), rows)
    };
    let plain = make(base.clone());
    let filtered = bump(Sampler::default());
    let unfiltered = bump(Sampler {
        min: gloss::MinFilter::Linear,
        ..Sampler::default()
    });
    // The far rows: below the horizon (row 32) down to where a pixel still
    // spans some 70 texels of the map.
    let far = 33..41;
    let (p, f, u) = (
        hf(&plain, far.clone()),
        hf(&filtered, far.clone()),
        hf(&unfiltered, far),
    );
    eprintln!("far rows: plain {p}, filtered bump {f}, unfiltered bump {u}");
    assert!(f <= p + 0.001, "filtered bump {f} > plain {p} + 0.001");
    assert!(
        u > 10.0 * f.max(0.0005),
        "unfiltered bump {u} should sparkle (10× the filtered {f})"
    );
}

// ------------------------------------------------------------- cube maps

fn flat_face(n: u32, c: Vec3) -> Texture {
    Texture::from_rgba_f32(n, n, &[c.x, c.y, c.z, 1.0].repeat((n * n) as usize)).unwrap()
}

fn face_color(k: usize) -> Vec3 {
    [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 1.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 1.0, 0.0),
    ][k]
}

fn flat_cube(n: u32) -> CubeMap {
    CubeMap::new(std::array::from_fn(|k| flat_face(n, face_color(k)))).unwrap()
}

#[test]
fn cube_face_selection_with_its_ties() {
    // The dominant axis picks the face; ties go to z, then y, then x.
    let cases: [(Vec3, u8); 10] = [
        (Vec3::new(1.0, 0.2, -0.3), 0),
        (Vec3::new(-1.0, 0.2, -0.3), 1),
        (Vec3::new(0.1, 2.0, -0.3), 2),
        (Vec3::new(0.1, -2.0, 0.3), 3),
        (Vec3::new(0.1, 0.2, 0.5), 4),
        (Vec3::new(0.1, 0.2, -0.5), 5),
        (Vec3::new(1.0, 1.0, 1.0), 4),
        (Vec3::new(1.0, -1.0, 0.0), 3),
        (Vec3::new(-1.0, 0.0, -1.0), 5),
        (Vec3::new(-1.0, 1.0, 0.5), 2),
    ];
    let cube = flat_cube(2);
    for (d, face) in cases {
        assert_eq!(mapping::cube_face_uv(d).0, face, "{d}");
        // Away from ties the lookup shows that face's colour.
        let c = cube.sample(&Sampler::default(), d * 1.0, Vec3::ZERO, Vec3::ZERO);
        let m = d.abs();
        let tie =
            (m.x == m.y && m.x >= m.z) || (m.x == m.z && m.x >= m.y) || (m.y == m.z && m.y >= m.x);
        if !tie {
            assert_eq!(Vec3::new(c[0], c[1], c[2]), face_color(face as usize));
        }
    }
}

#[test]
fn every_cube_face_is_oriented_as_opengl() {
    // A labelled cube: on each face the texel (column i, row j from the top)
    // encodes (face, i, j). Sampling the direction of each texel centre by
    // the GL face table (sc = 2(i+½)/n − 1, tc = 2(j+½)/n − 1; +X: (1, −tc,
    // −sc), −X: (−1, −tc, sc), +Y: (sc, 1, tc), −Y: (sc, −1, −tc), +Z: (sc,
    // −tc, 1), −Z: (−sc, −tc, −1)) must give back that texel.
    let n = 4u32;
    let label = |f: usize, i: u32, j: u32| {
        Vec3::new(
            f as f32 / 8.0,
            (i as f32 + 1.0) / 8.0,
            (j as f32 + 1.0) / 8.0,
        )
    };
    let faces: [Texture; 6] = std::array::from_fn(|f| {
        let data: Vec<f32> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .flat_map(|(i, j)| {
                let c = label(f, i, j);
                [c.x, c.y, c.z, 1.0]
            })
            .collect();
        Texture::from_rgba_f32(n, n, &data).unwrap()
    });
    let cube = CubeMap::new(faces).unwrap();
    let s = Sampler {
        mag: gloss::MagFilter::Nearest,
        ..Sampler::default()
    };
    for f in 0..6 {
        for j in 0..n {
            for i in 0..n {
                let sc = 2.0 * (i as f32 + 0.5) / n as f32 - 1.0;
                let tc = 2.0 * (j as f32 + 0.5) / n as f32 - 1.0;
                let d = match f {
                    0 => Vec3::new(1.0, -tc, -sc),
                    1 => Vec3::new(-1.0, -tc, sc),
                    2 => Vec3::new(sc, 1.0, tc),
                    3 => Vec3::new(sc, -1.0, -tc),
                    4 => Vec3::new(sc, -tc, 1.0),
                    _ => Vec3::new(-sc, -tc, -1.0),
                };
                let c = cube.sample(&s, d, Vec3::ZERO, Vec3::ZERO);
                assert_eq!(
                    Vec3::new(c[0], c[1], c[2]),
                    label(f, i, j),
                    "face {f} ({i}, {j})"
                );
                // Bilinear at a texel centre is the texel too.
                let c = cube.sample(&Sampler::default(), d, Vec3::ZERO, Vec3::ZERO);
                assert!(
                    (Vec3::new(c[0], c[1], c[2]) - label(f, i, j))
                        .abs()
                        .max_element()
                        < 1e-6
                );
            }
        }
    }
}

#[test]
fn seamless_filtering_across_edges_and_corners() {
    let cube = flat_cube(4);
    let s = Sampler::default();
    let c = |d: Vec3| {
        let c = cube.sample(&s, d, Vec3::ZERO, Vec3::ZERO);
        Vec3::new(c[0], c[1], c[2])
    };
    // Every corner: the mean of its three faces.
    for sx in [-1.0f32, 1.0] {
        for sy in [-1.0f32, 1.0] {
            for sz in [-1.0f32, 1.0] {
                let faces = [
                    if sx > 0.0 { 0 } else { 1 },
                    if sy > 0.0 { 2 } else { 3 },
                    if sz > 0.0 { 4 } else { 5 },
                ];
                let want = faces.iter().map(|&f| face_color(f)).sum::<Vec3>() / 3.0;
                let got = c(Vec3::new(sx, sy, sz));
                assert!(
                    (got - want).abs().max_element() < 1e-6,
                    "corner {sx} {sy} {sz}: {got}"
                );
            }
        }
    }
    // On an edge (the middle of +x | +z): half of each face.
    let got = c(Vec3::new(1.0, 0.1, 1.0));
    let want = (face_color(0) + face_color(4)) * 0.5;
    assert!((got - want).abs().max_element() < 1e-6, "edge: {got}");
    // Just inside +z near that edge: a quarter texel from the edge blends
    // 3/4 of +z with 1/4 of +x (the texel across the edge).
    let n = 4.0;
    let x = 1.0 - 0.25 / n * 2.0; // sc of a point ¼ texel inside the edge
    let got = c(Vec3::new(x, 0.1, 1.0));
    let want = face_color(4) * 0.75 + face_color(0) * 0.25;
    assert!(
        (got - want).abs().max_element() < 1e-5,
        "near the edge: {got}"
    );
}

#[test]
fn a_one_by_one_cube_map_works() {
    let cube = flat_cube(1);
    let mut rng = Rng::new(8);
    for _ in 0..200 {
        let d = rng.unit();
        let c = cube.sample(&Sampler::default(), d, Vec3::splat(0.3), Vec3::splat(-0.2));
        assert!(c.iter().all(|v| v.is_finite()));
        let (face, _) = mapping::cube_face_uv(d);
        // With one texel per face, bilinear mixes the face's texel with the
        // neighbours across the edges; the face's own colour always weighs
        // in, and the result is a mix of face colours.
        assert!(c[..3].iter().all(|v| (0.0..=1.0).contains(v)));
        let _ = face;
    }
    // Along an axis: exactly the centre of that face's single texel.
    for f in 0..6 {
        let mut d = Vec3::ZERO;
        d[f / 2] = if f % 2 == 0 { 1.0 } else { -1.0 };
        let c = cube.sample(&Sampler::default(), d, Vec3::ZERO, Vec3::ZERO);
        assert_eq!(Vec3::new(c[0], c[1], c[2]), face_color(f));
    }
}

// ------------------------------------------------------- mirror spheres

fn mirror(env: EnvSource) -> Material {
    Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        reflection: Some(Reflection {
            source: env,
            sampler: Sampler::default(),
            reflectivity: Vec3::ONE,
            combine: EnvCombine::Mix,
        }),
        ..Material::default()
    }
}

#[test]
fn a_mirror_sphere_reflects_the_eye_direction_at_its_centre() {
    // At the pixel that sees the sphere's centre the normal points at the
    // eye, so the reflected ray goes back to the eye: the face of the eye's
    // direction. Six eyes, six faces.
    let env = Arc::new(Environment::Cube(flat_cube(8)));
    for f in 0..6 {
        let mut eye = Vec3::ZERO;
        eye[f / 2] = if f % 2 == 0 { 4.0 } else { -4.0 };
        let up = if f / 2 == 1 { Vec3::Z } else { Vec3::Y };
        let mut cam = perspective_camera(eye, Vec3::ZERO, 30.0);
        cam.up = up;
        let o = object(
            sphere_mesh(1.0, 4),
            mirror(EnvSource::Map(env.clone())),
            Shading::Phong,
            Cull::Back,
        );
        let frame = render(&scene(33, 33, cam, vec![], vec![o]), 2);
        let got = rgb(frame.pixel(16, 16));
        assert!(
            (got - face_color(f)).abs().max_element() < 1e-5,
            "eye at {eye}: {got}"
        );
    }
}

/// A smooth latitude-longitude environment: colour as a function of (u, v).
fn smooth_env_color(u: f32, v: f32) -> Vec3 {
    let a = std::f32::consts::TAU * u;
    Vec3::new(0.5 + 0.4 * a.sin(), 0.5 + 0.4 * a.cos(), v)
}

#[test]
fn moving_the_eye_moves_the_reflection_as_the_reflected_ray_predicts() {
    let (tw, th) = (512u32, 256u32);
    let data: Vec<f32> = (0..th)
        .flat_map(|j| (0..tw).map(move |i| (i, j)))
        .flat_map(|(i, j)| {
            let c = smooth_env_color(
                (i as f32 + 0.5) / tw as f32,
                1.0 - (j as f32 + 0.5) / th as f32,
            );
            [c.x, c.y, c.z, 1.0]
        })
        .collect();
    let env = Arc::new(Environment::Sphere(
        Texture::from_rgba_f32(tw, th, &data).unwrap(),
    ));
    let (w, h) = (64u32, 64u32);
    for eye in [
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(2.5, 1.0, 3.0),
        Vec3::new(-3.0, -0.5, 2.0),
    ] {
        let cam = perspective_camera(eye, Vec3::ZERO, 35.0);
        let o = object(
            sphere_mesh(1.0, 5),
            mirror(EnvSource::Map(env.clone())),
            Shading::Phong,
            Cull::Back,
        );
        let frame = render(&scene(w, h, cam, vec![], vec![o]), 2);
        // The exact sphere hit of a few pixel rays, in f64, and the colour
        // the reflected direction should show.
        let clip_from_world = clip_from_world(&cam, w, h);
        let world_from_clip = clip_from_world.as_dmat4().inverse();
        let mut checked = 0;
        for (x, y) in [(32u32, 32u32), (26, 30), (40, 36), (30, 40), (36, 24)] {
            let ndc = glam::DVec2::new(
                2.0 * (x as f64 + 0.5) / w as f64 - 1.0,
                1.0 - 2.0 * (y as f64 + 0.5) / h as f64,
            );
            let far = world_from_clip.project_point3(DVec3::new(ndc.x, ndc.y, 1.0));
            let o = eye.as_dvec3();
            let d = (far - o).normalize();
            let b = o.dot(d);
            let disc = b * b - (o.length_squared() - 1.0);
            if disc <= 0.0 {
                continue;
            }
            let t = -b - disc.sqrt();
            let n = (o + d * t).normalize();
            let r = d - n * (2.0 * n.dot(d));
            let uv = mapping::environment_uv(Surface::Sphere, r.as_vec3()).unwrap();
            let want = smooth_env_color(uv.x, uv.y);
            let got = rgb(frame.pixel(x, y));
            assert!(
                (got - want).abs().max_element() < 0.03,
                "eye {eye}, pixel ({x}, {y}): {got} != {want}"
            );
            checked += 1;
        }
        assert!(checked >= 4);
    }
}

fn red_cube_at_plus_x() -> Object {
    let mut cube = object(
        gloss::Shape::Cube { size: 1.0 }.mesh(),
        Material {
            ka: Vec3::ZERO,
            kd: Vec3::ZERO,
            ks: Vec3::ZERO,
            emission: Vec3::new(1.0, 0.0, 0.0),
            ..Material::default()
        },
        Shading::Constant,
        Cull::Back,
    );
    cube.world_from_object = Mat4::from_translation(Vec3::new(3.0, 0.0, 0.0));
    cube
}

#[test]
fn a_map_made_from_the_scene_shows_a_red_cube_on_its_side() {
    // A mirror sphere at the origin, a red cube at +x, a grey background,
    // the camera at +z: the red appears on the sphere's +x half (the right
    // of the picture) and nowhere on its −x half.
    let sphere = object(
        sphere_mesh(1.0, 4),
        mirror(EnvSource::Scene { face_size: 32 }),
        Shading::Phong,
        Cull::Back,
    );
    let cam = perspective_camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 30.0);
    let mut s = scene(64, 64, cam, vec![], vec![sphere, red_cube_at_plus_x()]);
    s.settings.background = [0.2, 0.2, 0.2, 1.0];
    let f = render(&s, 2);
    // The sphere covers the disc of radius ≈ 1/tan(15°)/5·32 ≈ 23.8 px.
    let (mut red_right, mut red_left) = (0, 0);
    for y in 0..64u32 {
        for x in 0..64u32 {
            let (dx, dy) = (x as f32 + 0.5 - 32.0, y as f32 + 0.5 - 32.0);
            if dx * dx + dy * dy > 20.0 * 20.0 {
                continue;
            }
            let c = rgb(f.pixel(x, y));
            let red = c.x > 0.5 && c.y < 0.1 && c.z < 0.1;
            if red {
                if dx > 0.0 {
                    red_right += 1;
                } else {
                    red_left += 1;
                }
            }
        }
    }
    assert!(red_right >= 5, "only {red_right} red pixels on the +x side");
    assert_eq!(red_left, 0, "red on the −x side");
}

#[test]
fn a_rendered_cube_map_sees_each_object_in_its_direction() {
    // Red, green and blue cubes off the face centres (so a mirrored face
    // would put them elsewhere); the made map, sampled towards each cube,
    // shows its colour, and sampled towards the mirror image of that
    // direction, the background.
    let place = |at: Vec3, c: Vec3| {
        let mut o = red_cube_at_plus_x();
        o.materials[0].emission = c;
        o.world_from_object = Mat4::from_translation(at) * Mat4::from_scale(Vec3::splat(0.8));
        o
    };
    let cubes = [
        (Vec3::new(4.0, 0.8, 1.6), Vec3::X),
        (Vec3::new(-1.5, 4.0, 1.0), Vec3::Y),
        (Vec3::new(1.2, -0.7, -4.0), Vec3::Z),
    ];
    let cam = perspective_camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 30.0);
    let mut s = scene(
        32,
        32,
        cam,
        vec![],
        cubes.iter().map(|&(a, c)| place(a, c)).collect(),
    );
    s.settings.background = [0.2, 0.2, 0.2, 1.0];
    let cube = gloss::testing::render_cube(&s, Vec3::ZERO).unwrap();
    let nearest = Sampler {
        mag: gloss::MagFilter::Nearest,
        min: gloss::MinFilter::Nearest,
        ..Sampler::default()
    };
    let look = |d: Vec3| {
        let c = cube.sample(&nearest, d, Vec3::ZERO, Vec3::ZERO);
        Vec3::new(c[0], c[1], c[2])
    };
    for (at, c) in cubes {
        assert_eq!(look(at), c, "towards {at}");
        // Mirror the off-centre component within the face.
        let axis = at.abs().max_position();
        let other = (axis + 1) % 3;
        let mut m = at;
        m[other] = -m[other];
        assert_eq!(look(m), Vec3::splat(0.2), "towards the mirror image {m}");
    }
}

#[test]
fn scene_maps_have_the_same_bytes_for_any_thread_count_and_bounces_work() {
    let make = |bounces: u32| {
        let mut a = object(
            sphere_mesh(0.8, 3),
            mirror(EnvSource::Scene { face_size: 16 }),
            Shading::Phong,
            Cull::Back,
        );
        a.world_from_object = Mat4::from_translation(Vec3::new(-1.0, 0.0, 0.0));
        let mut b = a.clone();
        b.world_from_object = Mat4::from_translation(Vec3::new(1.0, 0.0, 0.0));
        let cam = perspective_camera(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, 40.0);
        let mut s = scene(48, 32, cam, vec![], vec![a, b, red_cube_at_plus_x()]);
        s.settings.bounces = bounces;
        s.settings.background = [0.1, 0.3, 0.5, 1.0];
        s
    };
    let one = render(&make(1), 1);
    let two = render(&make(1), 3);
    assert!(one
        .color
        .iter()
        .flatten()
        .zip(two.color.iter().flatten())
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    // A second bounce changes the picture (each sphere now sees the other
    // one's reflection) but keeps it finite.
    let b2 = render(&make(2), 2);
    assert!(b2.color.iter().flatten().all(|v| v.is_finite()));
    assert!(one.color.iter().zip(&b2.color).any(|(a, b)| a != b));
}

#[test]
fn the_background_shows_the_environment_along_each_view_ray() {
    let env = Arc::new(Environment::Cube(flat_cube(4)));
    let cam = perspective_camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 60.0);
    let mut s = scene(31, 31, cam, vec![], vec![]);
    s.settings.environment = Some(env);
    let f = render(&s, 1);
    // Looking down −z: the −z face in the middle.
    assert_eq!(rgb(f.pixel(15, 15)), face_color(5));
    let mut right = cam;
    right.target = Vec3::X;
    s.camera = right;
    let f = render(&s, 1);
    assert_eq!(rgb(f.pixel(15, 15)), face_color(0));
}

#[test]
fn a_normal_map_tilts_by_its_texel_and_respects_mirrored_uvs() {
    // One texel meaning the tangent-space normal (sin θ, 0, cos θ) or
    // (0, sin θ, cos θ); a quad seen head on, lit from L. The tangent follows
    // +u and the bitangent +v (conventions §6's v up), so with u mirrored the x
    // tilt turns round and the y tilt does not (handedness w = −1).
    let th = 0.5f32;
    let texel = |n: Vec3| {
        let c = n * 0.5 + Vec3::splat(0.5);
        Arc::new(Texture::from_rgba_f32(1, 1, &[c.x, c.y, c.z, 1.0]).unwrap())
    };
    let along_x = Vec3::new(th.sin(), 0.0, th.cos());
    let along_y = Vec3::new(0.0, th.sin(), th.cos());
    let mirrored = crate::common::edit(uv_quad(16.0, 16.0), |m| {
        for uv in &mut m.uvs {
            uv.x = 1.0 - uv.x;
        }
    });
    let l = Vec3::new(0.6, 0.3, 1.0).normalize();
    for (mesh, tilt, want) in [
        (uv_quad(16.0, 16.0), along_x, along_x),
        (uv_quad(16.0, 16.0), along_y, along_y),
        (
            mirrored.clone(),
            along_x,
            Vec3::new(-th.sin(), 0.0, th.cos()),
        ),
        (mirrored, along_y, along_y),
    ] {
        let m = Material {
            normal_map: Some(gloss::NormalMap {
                map: TextureMap::uv(texel(tilt), Sampler::default()),
                scale: 1.0,
            }),
            ..diffuse_only()
        };
        let o = object(mesh, m, Shading::Phong, Cull::Back);
        let s = scene(
            16,
            16,
            ortho_camera(16.0),
            vec![Light::Directional {
                direction: -l,
                color: Vec3::ONE,
                shadow: None,
            }],
            vec![o],
        );
        let f = render(&s, 1);
        // The 8-bit-free linear value: kd · N'·L. The texel passes through
        // an f32 texture exactly; allow for the renormalisation.
        let got = f.pixel(8, 8)[0];
        let expect = want.normalize().dot(l).max(0.0);
        assert!(
            (got - expect).abs() < 1e-4,
            "tilt {tilt}: N'·L = {got}, want {expect}"
        );
    }
}

fn write_png(path: &std::path::Path, w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) {
    let mut img = image::RgbImage::new(w, h);
    for (x, y, p) in img.enumerate_pixels_mut() {
        *p = image::Rgb(f(x, y));
    }
    img.save(path).unwrap();
}

const FACE_BYTES: [[u8; 3]; 6] = [
    [255, 0, 0],
    [0, 255, 255],
    [0, 255, 0],
    [255, 0, 255],
    [0, 0, 255],
    [255, 255, 0],
];

#[test]
fn cube_maps_load_from_six_named_files_and_from_a_cross() {
    use gloss::{ColorSpace, Limits};
    // The four naming schemes behind a file-name prefix, in any case
    // (right/left/top/bottom/front/back as OpenGL tutorials ship them).
    let names = [
        ["px", "nx", "py", "ny", "pz", "nz"],
        ["posx", "negx", "posy", "negy", "posz", "negz"],
        ["+x", "-x", "+y", "-y", "+z", "-z"],
        ["right", "left", "top", "bottom", "front", "back"],
        ["Right", "LEFT", "Top", "Bottom", "FRONT", "back"],
        ["PX", "NX", "PY", "NY", "PZ", "NZ"],
    ];
    for (k, set) in names.iter().enumerate() {
        let dir = fresh_dir("bump-env", &format!("faces{k}"));
        for (f, n) in set.iter().enumerate() {
            write_png(&dir.join(format!("sky_{n}.png")), 4, 4, |_, _| {
                FACE_BYTES[f]
            });
        }
        let cube = gloss::image::load_cube_faces(
            &dir.join("sky_"),
            ColorSpace::Linear,
            &Limits::default(),
        )
        .unwrap();
        for f in 0..6 {
            let t = cube.face(f).level(0).unwrap().texel(1, 2);
            let want = FACE_BYTES[f].map(|b| b as f32 / 255.0);
            assert_eq!([t[0], t[1], t[2]], want, "{set:?} face {f}");
        }
    }
    // Each scheme puts its faces on the same directions: a probe along each
    // axis sees that face's colour.
    for (k, set) in names.iter().enumerate() {
        let dir = fresh_dir("bump-env", &format!("probe{k}"));
        for (f, n) in set.iter().enumerate() {
            write_png(&dir.join(format!("{n}.png")), 4, 4, |_, _| FACE_BYTES[f]);
        }
        let cube =
            gloss::image::load_cube_faces(&dir, ColorSpace::Linear, &Limits::default()).unwrap();
        let env = gloss::Environment::Cube(cube);
        let axes = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
        for (f, axis) in axes.iter().enumerate() {
            let c = env
                .sample(&gloss::Sampler::default(), *axis, Vec3::ZERO, Vec3::ZERO)
                .expect("a cube sees every direction");
            let want = Vec3::from(FACE_BYTES[f].map(|b| b as f32 / 255.0));
            assert!(
                (c - want).abs().max_element() < 1e-6,
                "{set:?}: {axis} saw {c}"
            );
        }
    }
    // A folder of other names: the message lists what is there and what was tried.
    let dir = fresh_dir("bump-env", "strange");
    for n in ["east", "west", "up", "down", "north", "south"] {
        write_png(&dir.join(format!("{n}.png")), 2, 2, |_, _| [9, 9, 9]);
    }
    let e = gloss::image::load_cube_faces(&dir, ColorSpace::Linear, &Limits::default())
        .unwrap_err()
        .to_string();
    for part in [
        "no cube face 'px'",
        "right left top bottom front back",
        "east.png",
        "west.png",
        "posx",
    ] {
        assert!(e.contains(part), "{part}: {e}");
    }
    // Five faces of one scheme: the sixth is named.
    let dir = fresh_dir("bump-env", "five");
    for n in ["right", "left", "top", "bottom", "front"] {
        write_png(&dir.join(format!("{n}.jpg")), 2, 2, |_, _| [9, 9, 9]);
    }
    let e = gloss::image::load_cube_faces(&dir, ColorSpace::Linear, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no back"), "{e}");

    // A missing face is an error naming it.
    let dir = fresh_dir("bump-env", "missing");
    for n in ["px", "nx", "py", "ny", "pz"] {
        write_png(&dir.join(format!("{n}.png")), 2, 2, |_, _| [9, 9, 9]);
    }
    let e = gloss::image::load_cube_faces(&dir, ColorSpace::Linear, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("nz"), "{e}");
    // Faces of different sizes are refused.
    write_png(&dir.join("nz.png"), 3, 3, |_, _| [9, 9, 9]);
    let e = gloss::image::load_cube_faces(&dir, ColorSpace::Linear, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("square") || e.contains("3x3"), "{e}");

    // A horizontal cross 4n × 3n: −x +z +x −z in the middle row, +y above
    // +z, −y below; each face keeps its orientation (a marker in the face's
    // top-left texel stays there).
    let n = 4u32;
    let cells: [(u32, u32); 6] = [(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)];
    let dir = fresh_dir("bump-env", "cross");
    write_png(&dir.join("cross.png"), 4 * n, 3 * n, |x, y| {
        match cells.iter().position(|&(c, r)| c == x / n && r == y / n) {
            Some(_) if x % n == 0 && y % n == 0 => [255, 255, 255],
            Some(f) => FACE_BYTES[f],
            None => [0, 0, 0],
        }
    });
    let cross = gloss::image::load(
        dir.join("cross.png"),
        ColorSpace::Linear,
        &Limits::default(),
    )
    .unwrap();
    let cube = CubeMap::from_cross(&cross).unwrap();
    for f in 0..6 {
        let l = cube.face(f).level(0).unwrap();
        assert_eq!(l.texel(0, 0)[..3], [1.0, 1.0, 1.0], "face {f} marker");
        let t = l.texel(2, 1);
        assert_eq!(
            [t[0], t[1], t[2]],
            FACE_BYTES[f].map(|b| b as f32 / 255.0),
            "face {f}"
        );
    }
    // Not a cross.
    assert!(CubeMap::from_cross(&Texture::from_rgba_f32(5, 3, &[0.0; 60]).unwrap()).is_err());
}

#[test]
fn the_shared_humus_cube_map_loads() {
    let dir =
        assets_or_skip!("the_shared_humus_cube_map_loads").join("envmaps/cube_humus_magnum_512");
    let cube =
        gloss::image::load_cube_faces(&dir, gloss::ColorSpace::Srgb, &gloss::Limits::default())
            .unwrap();
    assert_eq!(cube.size(), 512);
    assert_eq!(cube.face(0).levels(), 10);
    // Every direction gives a finite colour, seamlessly filtered.
    let mut rng = Rng::new(4);
    for _ in 0..500 {
        let c = cube.sample(
            &Sampler::default(),
            rng.unit(),
            Vec3::splat(0.01),
            Vec3::ZERO,
        );
        assert!(c.iter().all(|v| v.is_finite() && *v >= 0.0));
    }
}

#[test]
fn a_normal_map_under_a_mirroring_transform_keeps_its_handedness() {
    // The glTF path: tangents made in object space, the instance mirrored
    // (x → −x) and its triangles re-wound so they face the camera. In the
    // world, ∂P/∂u now points along −x and ∂P/∂v along +y, so an x tilt in
    // tangent space leans the normal towards −x and a y tilt towards +y.
    let th = 0.5f32;
    let texel = |n: Vec3| {
        let c = n * 0.5 + Vec3::splat(0.5);
        Arc::new(Texture::from_rgba_f32(1, 1, &[c.x, c.y, c.z, 1.0]).unwrap())
    };
    let l = Vec3::new(0.6, 0.3, 1.0).normalize();
    for (tilt, want) in [
        (
            Vec3::new(th.sin(), 0.0, th.cos()),
            Vec3::new(-th.sin(), 0.0, th.cos()),
        ),
        (
            Vec3::new(0.0, th.sin(), th.cos()),
            Vec3::new(0.0, th.sin(), th.cos()),
        ),
    ] {
        let quad = uv_quad(16.0, 16.0);
        let tangents = gloss::testing::tangents::mikktspace(&quad).unwrap();
        let mesh = crate::common::edit(quad, |m| {
            m.tangents = tangents;
            for t in &mut m.triangles {
                t.swap(1, 2);
            }
        });
        let m = Material {
            normal_map: Some(gloss::NormalMap {
                map: TextureMap::uv(texel(tilt), Sampler::default()),
                scale: 1.0,
            }),
            ..diffuse_only()
        };
        let mut o = object(mesh, m, Shading::Phong, Cull::Back);
        o.world_from_object = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        let s = scene(
            16,
            16,
            ortho_camera(16.0),
            vec![Light::Directional {
                direction: -l,
                color: Vec3::ONE,
                shadow: None,
            }],
            vec![o],
        );
        let got = render(&s, 1).pixel(8, 8)[0];
        let expect = want.normalize().dot(l);
        assert!(
            (got - expect).abs() < 1e-4,
            "tilt {tilt}: N'·L = {got}, want {expect}"
        );
    }
}
