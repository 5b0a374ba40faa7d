//! Determinism: a render is a function of the scene alone — the
//! same bytes (linear colour and depth, bit for bit, and the 8-bit output)
//! with 1, 2, 3, 7 and 16 threads, in every shading mode.

use crate::common::*;
use glam::{Mat4, Vec3};
use gloss::{Cull, Encoding, Interpolation, Light, Material, Scene, Shading};
use gloss::{Framebuffer, Renderer};

const THREADS: [usize; 5] = [1, 2, 3, 7, 16];

/// Many overlapping triangles (3000 random ones — more than one setup chunk
/// of 2048 — and a 5120-triangle sphere), several tiles (200×136 with 64-pixel
/// tiles), culling off so back faces are drawn too.
fn busy_scene(shading: Shading) -> Scene {
    let mut rng = Rng::new(21);
    let soup = triangle_soup(&mut rng, 3000, Vec3::ZERO, 1.5);
    let m = Material {
        ks: Vec3::splat(0.5),
        shininess: 20.0,
        ..Material::default()
    };
    let mut sphere = object(sphere_mesh(0.9, 4), m.clone(), shading, Cull::Back);
    sphere.world_from_object = Mat4::from_translation(Vec3::new(0.3, -0.2, 0.4));
    let mut soup = object(soup, m, shading, Cull::None);
    soup.interpolation = Interpolation::Perspective;
    let lights = vec![
        Light::Ambient {
            color: Vec3::splat(0.2),
        },
        Light::Point {
            position: Vec3::new(2.0, 3.0, 4.0),
            color: Vec3::new(0.9, 0.8, 0.7),
            attenuation: [1.0, 0.02, 0.01],
            shadow: None,
        },
        Light::Directional {
            direction: Vec3::new(1.0, -0.5, -1.0),
            color: Vec3::splat(0.4),
            shadow: None,
        },
    ];
    scene(
        200,
        136,
        perspective_camera(Vec3::new(0.5, 0.8, 5.0), Vec3::ZERO, 45.0),
        lights,
        vec![sphere, soup],
    )
}

fn bits(f: &Framebuffer) -> (Vec<u32>, Vec<u32>) {
    (
        f.color.iter().flatten().map(|c| c.to_bits()).collect(),
        f.depth.iter().map(|d| d.to_bits()).collect(),
    )
}

#[test]
fn same_bytes_for_any_thread_count() {
    for shading in [Shading::Constant, Shading::Gouraud, Shading::Phong] {
        let s = busy_scene(shading);
        let frames: Vec<Framebuffer> = THREADS
            .iter()
            .map(|&t| {
                let r = Renderer::new(t).unwrap();
                assert_eq!(r.threads(), if gloss::testing::PARALLEL { t } else { 1 });
                r.render(&s).unwrap()
            })
            .collect();
        let reference = bits(&frames[0]);
        let rgba = frames[0].to_rgba8(Encoding::Srgb);
        let drawn = frames[0].depth.iter().filter(|&&d| d < 1.0).count();
        assert!(drawn > 10_000, "{shading:?}: only {drawn} pixels drawn");
        for (f, t) in frames.iter().zip(THREADS).skip(1) {
            let b = bits(f);
            assert!(
                b.0 == reference.0,
                "{shading:?}: colour differs with {t} threads"
            );
            assert!(
                b.1 == reference.1,
                "{shading:?}: depth differs with {t} threads"
            );
            assert!(
                f.to_rgba8(Encoding::Srgb) == rgba,
                "{shading:?}: 8-bit output differs with {t} threads"
            );
        }
    }
}

/// The same renderer twice, and a fresh one: the same bytes (no state kept
/// between frames).
#[test]
fn same_bytes_on_repeated_renders() {
    let s = busy_scene(Shading::Phong);
    let r = Renderer::new(3).unwrap();
    let a = bits(&r.render(&s).unwrap());
    let other = busy_scene(Shading::Gouraud);
    let _ = r.render(&other).unwrap();
    let b = bits(&r.render(&s).unwrap());
    let c = bits(&Renderer::new(0).unwrap().render(&s).unwrap());
    assert!(a == b && a == c);
}

/// FNV-1a over the bits of a frame's colour and depth.
fn frame_hash(f: &Framebuffer) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for v in f.color.iter().flatten().chain(f.depth.iter()) {
        for b in v.to_bits().to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The built-in scene gives these exact frames in both builds of the
/// library: with `parallel` (2 worker threads) and without it (the calling
/// thread), which `.ci/run` tests in turn, and on every instruction set
/// this CPU has (`gloss::Isa`). A change meant to keep the bytes
/// keeps these numbers; one that changes a picture on purpose updates them.
/// (Phong's changed when the specular power came from `libm` instead of
/// the platform's `powf`, src/math.rs: some floats moved by an ulp, none
/// of the scene's 8-bit bytes.)
#[test]
fn the_default_scene_has_known_bits_with_and_without_threads() {
    // (shading, shadows, hash); without shadows, the frames from before
    // shadow maps.
    let want: [(Shading, bool, u64); 6] = [
        (Shading::Constant, false, 11735567721457311577),
        (Shading::Gouraud, false, 2646215881449691597),
        (Shading::Phong, false, 17932923906810090062),
        (Shading::Constant, true, 11920430073420947180),
        (Shading::Gouraud, true, 9869128864085477557),
        (Shading::Phong, true, 12770968691444849079),
    ];
    crate::common::on_each_isa(|isa| {
        let got = default_scene_hashes(&want);
        assert_eq!(
            got,
            want,
            "{isa}, parallel build: {}",
            gloss::testing::PARALLEL
        );
    });
}

/// The hashes of [`the_default_scene_has_known_bits_with_and_without_threads`]'s frames.
fn default_scene_hashes(want: &[(Shading, bool, u64)]) -> Vec<(Shading, bool, u64)> {
    let mut got = Vec::new();
    for &(shading, shadows, _) in want {
        let mut s = gloss::default_scene(320, 240).unwrap();
        for o in &mut s.objects {
            o.shading = shading;
        }
        if !shadows {
            crate::common::without_shadows(&mut s);
        }
        got.push((
            shading,
            shadows,
            frame_hash(&Renderer::new(2).unwrap().render(&s).unwrap()),
        ));
    }
    got
}
