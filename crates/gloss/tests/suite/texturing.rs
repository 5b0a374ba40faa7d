//! Textures through the renderer (conventions §5–8): what a pixel shows when a
//! material has a diffuse or specular map, through uvs or a two-part mapping.
//!
//! Known answers: a 1:1 mapped quad reproduces the texels (orientation
//! included: the file's top row at the top of the screen); a 2:1 minified
//! quad picks mip level 1 exactly and the LOD bias moves it by its value; a
//! constant texture is the same as multiplying the material's colours; a
//! plane-mapped quad equals its own uv mapping; a cylinder's open top gives
//! `miss_color`; a sphere-mapped sphere shows no seam column; and textured
//! frames have the same bytes for every thread count.

use std::sync::Arc;

use crate::common::*;
use glam::{Mat4, Vec2, Vec3};
use gloss::testing::mapping::{OMapping, Surface};
use gloss::Shape;
use gloss::{Cull, Light, Material, Object, Scene, Shading, TexCoords, TextureMap};
use gloss::{Framebuffer, Renderer};
use gloss::{MagFilter, MinFilter, Sampler, Texture, Wrap};

const MODES: [Shading; 3] = [Shading::Constant, Shading::Gouraud, Shading::Phong];

/// A material that shows its diffuse texture unlit: ka = 1 under an
/// ambient light of 1, no diffuse or specular term.
fn unlit(map: TextureMap) -> Material {
    Material {
        ka: Vec3::ONE,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        diffuse_map: Some(map),
        ..Material::default()
    }
}

fn ambient_one() -> Vec<Light> {
    vec![Light::Ambient { color: Vec3::ONE }]
}

fn random_texture(rng: &mut Rng, w: u32, h: u32) -> Texture {
    let data: Vec<f32> = (0..w * h * 4)
        .map(|k| {
            if k % 4 == 3 {
                1.0
            } else {
                rng.rangef(0.0, 1.0)
            }
        })
        .collect();
    Texture::from_rgba_f32(w, h, &data).unwrap()
}

fn render(scene: &Scene, threads: usize) -> Framebuffer {
    Renderer::new(threads).unwrap().render(scene).unwrap()
}

fn rgb(p: [f32; 4]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

#[test]
fn one_to_one_quad_reproduces_every_texel_in_every_mode() {
    // 48 × 32 pixels showing a 48 × 32 quad with a 48 × 32 texture: each
    // pixel centre is a texel centre, λ = 0 (magnification), and both
    // magnification filters return the texel itself.
    let (w, h) = (48u32, 32u32);
    let tex = Arc::new(random_texture(&mut Rng::new(5), w, h));
    for mag in [MagFilter::Nearest, MagFilter::Linear] {
        for shading in MODES {
            let sampler = Sampler {
                mag,
                ..Sampler::default()
            };
            let m = unlit(TextureMap::uv(tex.clone(), sampler));
            let o = object(uv_quad(w as f32, h as f32), m, shading, Cull::Back);
            let s = scene(w, h, ortho_camera(h as f32), ambient_one(), vec![o]);
            let f = render(&s, 2);
            let base = tex.level(0).unwrap();
            let mut worst = 0f32;
            for j in 0..h {
                for i in 0..w {
                    let got = rgb(f.pixel(i, j));
                    let want = rgb(base.texel(i, j));
                    worst = worst.max((got - want).abs().max_element());
                }
            }
            assert!(
                worst < 1e-5,
                "{mag:?} {shading:?}: largest difference from the texel {worst}"
            );
        }
    }
}

#[test]
fn scale_offset_and_rotation_move_the_lookup() {
    // R(π)·uv + (1, 1) = (1 − u, 1 − v): the picture turned half a turn;
    // uv ⊙ (−1, 1) + (1, 0) = (1 − u, v): mirrored left to right. Both keep
    // pixel centres on texel centres, so the texels come out exactly.
    let (w, h) = (24u32, 16u32);
    let tex = Arc::new(random_texture(&mut Rng::new(6), w, h));
    let cases: [(Vec2, Vec2, f32, fn(u32, u32, u32, u32) -> (u32, u32)); 2] = [
        (Vec2::ONE, Vec2::ONE, std::f32::consts::PI, |i, j, w, h| {
            (w - 1 - i, h - 1 - j)
        }),
        (
            Vec2::new(-1.0, 1.0),
            Vec2::new(1.0, 0.0),
            0.0,
            |i, j, w, _| (w - 1 - i, j),
        ),
    ];
    for (scale, offset, rotation, texel_of) in cases {
        let map = TextureMap {
            scale,
            offset,
            rotation,
            ..TextureMap::uv(tex.clone(), Sampler::default())
        };
        let o = object(
            uv_quad(w as f32, h as f32),
            unlit(map),
            Shading::Phong,
            Cull::Back,
        );
        let f = render(
            &scene(w, h, ortho_camera(h as f32), ambient_one(), vec![o]),
            1,
        );
        let base = tex.level(0).unwrap();
        for j in 0..h {
            for i in 0..w {
                let (ti, tj) = texel_of(i, j, w, h);
                let d = (rgb(f.pixel(i, j)) - rgb(base.texel(ti, tj)))
                    .abs()
                    .max_element();
                assert!(
                    d < 1e-4,
                    "rotation {rotation}: pixel ({i}, {j}) is off by {d}"
                );
            }
        }
    }
}

/// A texture whose level k is the flat colour `level_color(k)`.
fn levels_texture(side: u32) -> Texture {
    let n = gloss::testing::level_count(side, side);
    let levels: Vec<Vec<f32>> = (0..n)
        .map(|k| {
            let s = (side >> k).max(1);
            let c = level_color(k);
            (0..s * s).flat_map(|_| [c.x, c.y, c.z, 1.0]).collect()
        })
        .collect();
    Texture::from_levels_rgba_f32(side, side, &levels).unwrap()
}

fn level_color(k: usize) -> Vec3 {
    Vec3::new(
        (k as f32 * 0.37).fract(),
        (k as f32 * 0.61 + 0.2).fract(),
        k as f32 / 8.0,
    )
}

#[test]
fn minified_quad_picks_level_one_and_the_bias_moves_it() {
    // A 64 × 64 texture on a quad 32 pixels wide: ρ = 2 texels per pixel,
    // λ = 1 exactly, analytic derivatives (no quad approximation).
    let tex = Arc::new(levels_texture(64));
    let cases: [(MinFilter, f32, Vec3); 4] = [
        (MinFilter::LinearMipmapLinear, 0.0, level_color(1)),
        (MinFilter::NearestMipmapNearest, 0.0, level_color(1)),
        // λ = 1.5: trilinear halfway between levels 1 and 2.
        (
            MinFilter::LinearMipmapLinear,
            0.5,
            (level_color(1) + level_color(2)) * 0.5,
        ),
        // λ = 3 with a bias of 2.
        (MinFilter::LinearMipmapLinear, 2.0, level_color(3)),
    ];
    for (min, bias, want) in cases {
        let sampler = Sampler {
            min,
            lod_bias: bias,
            ..Sampler::default()
        };
        let m = unlit(TextureMap::uv(tex.clone(), sampler));
        let o = object(uv_quad(32.0, 32.0), m, Shading::Phong, Cull::Back);
        let s = scene(32, 32, ortho_camera(32.0), ambient_one(), vec![o]);
        let f = render(&s, 1);
        for (x, y) in [(0, 0), (16, 16), (31, 31), (5, 27)] {
            let got = rgb(f.pixel(x, y));
            assert!(
                (got - want).abs().max_element() < 1e-5,
                "{min:?} bias {bias} at ({x}, {y}): {got} != {want}"
            );
        }
    }
}

fn lit_sphere(material: Material, shading: Shading) -> Scene {
    let mut mesh = Shape::UvSphere {
        radius: 1.0,
        segments: 48,
        rings: 24,
    }
    .mesh();
    if shading == Shading::Constant {
        mesh = crate::common::edit(mesh, |m| m.normals.clear());
    }
    let o = object(mesh, material, shading, Cull::Back);
    let lights = vec![
        Light::Ambient {
            color: Vec3::splat(0.2),
        },
        Light::Point {
            position: Vec3::new(2.0, 3.0, 4.0),
            color: Vec3::new(0.9, 0.8, 0.7),
            attenuation: [1.0, 0.0, 0.0],
            shadow: None,
        },
    ];
    scene(
        80,
        64,
        perspective_camera(Vec3::new(0.3, 0.5, 4.0), Vec3::ZERO, 40.0),
        lights,
        vec![o],
    )
}

#[test]
fn a_constant_texture_multiplies_the_two_lighting_halves() {
    // conventions §5: colour = tex_kd ⊙ (emission + ambient + diffuse) + tex_ks ⊙ specular,
    // in every mode. A 1×1 texture c is the same as ka, kd, ke scaled by c
    // and a 1×1 specular texture s the same as ks scaled by s.
    let c = Vec3::new(0.9, 0.5, 0.25);
    let sp = Vec3::new(0.3, 0.8, 0.6);
    let one = |v: Vec3| Arc::new(Texture::from_rgba_f32(1, 1, &[v.x, v.y, v.z, 1.0]).unwrap());
    let base = Material {
        ka: Vec3::new(0.3, 0.3, 0.4),
        kd: Vec3::new(0.6, 0.5, 0.7),
        ks: Vec3::new(0.4, 0.45, 0.5),
        emission: Vec3::new(0.02, 0.01, 0.0),
        shininess: 12.0,
        ..Material::default()
    };
    for shading in MODES {
        let textured = Material {
            diffuse_map: Some(TextureMap::uv(one(c), Sampler::default())),
            specular_map: Some(TextureMap::uv(one(sp), Sampler::default())),
            ..base.clone()
        };
        let scaled = Material {
            ka: base.ka * c,
            kd: base.kd * c,
            emission: base.emission * c,
            ks: base.ks * sp,
            ..base.clone()
        };
        let a = render(&lit_sphere(textured, shading), 2);
        let b = render(&lit_sphere(scaled, shading), 2);
        let mut worst = 0f32;
        let mut drawn = 0;
        for (p, q) in a.color.iter().zip(&b.color) {
            worst = worst.max((rgb(*p) - rgb(*q)).abs().max_element());
            drawn += (p[0] > 0.0) as usize;
        }
        assert!(drawn > 1000, "{shading:?}: only {drawn} pixels drawn");
        assert!(worst < 2e-6, "{shading:?}: largest difference {worst}");
    }
}

#[test]
fn a_plane_mapped_quad_equals_its_own_uv_mapping() {
    // The fitted plane of a quad in z = 0 spans its bounds, so the S-map
    // (a/w + ½, b/h + ½) is the quad's uv; seen in perspective at an angle,
    // uv and two-part mapping give the same picture (derivatives too: the
    // pictures are minified with trilinear filtering).
    let tex = Arc::new(random_texture(&mut Rng::new(9), 64, 64));
    let mesh = uv_quad(2.0, 1.5);
    let mut objects = Vec::new();
    for coords in [
        TexCoords::Uv,
        TexCoords::fit(Surface::Plane, OMapping::SurfaceNormal, &mesh).unwrap(),
    ] {
        let map = TextureMap {
            coords,
            ..TextureMap::uv(tex.clone(), Sampler::default())
        };
        let mut o = object(mesh.clone(), unlit(map), Shading::Phong, Cull::Back);
        o.world_from_object = Mat4::from_rotation_x(-1.0);
        objects.push(o);
    }
    let cam = perspective_camera(Vec3::new(0.2, 0.3, 3.0), Vec3::ZERO, 30.0);
    let frames: Vec<Framebuffer> = objects
        .into_iter()
        .map(|o| render(&scene(96, 64, cam, ambient_one(), vec![o]), 2))
        .collect();
    let mut worst = 0f32;
    let mut drawn = 0;
    for (p, q) in frames[0].color.iter().zip(&frames[1].color) {
        worst = worst.max((rgb(*p) - rgb(*q)).abs().max_element());
        drawn += (p[3] > 0.0 && rgb(*p) != Vec3::ZERO) as usize;
    }
    assert!(drawn > 1500, "only {drawn} pixels drawn");
    assert!(worst < 2e-3, "largest difference {worst}");
}

#[test]
fn the_open_top_of_a_cylinder_mapping_gives_miss_color() {
    // A cube mapped through its fitted cylinder along the normal (O-map 1):
    // the side faces' normals meet the cylinder, the top face's normal runs
    // parallel to the axis and out of the open end: miss_color there.
    let tex = Arc::new(Texture::from_rgba_f32(1, 1, &[0.2, 0.4, 0.6, 1.0]).unwrap());
    let miss = Vec3::new(1.0, 0.0, 1.0);
    for via in [OMapping::Normal, OMapping::Centroid] {
        let mesh = Shape::Cube { size: 1.0 }.mesh();
        let map = TextureMap {
            coords: TexCoords::fit(Surface::Cylinder, via, &mesh).unwrap(),
            ..TextureMap::uv(tex.clone(), Sampler::default())
        };
        let m = Material {
            miss_color: miss,
            ..unlit(map)
        };
        let o = object(mesh, m, Shading::Phong, Cull::Back);
        // From above and in front: the top face in the upper half, the
        // front face in the lower half of the picture.
        let cam = perspective_camera(Vec3::new(0.0, 2.5, 2.5), Vec3::ZERO, 40.0);
        let f = render(&scene(64, 64, cam, ambient_one(), vec![o]), 2);
        let top = rgb(f.pixel(32, 24));
        let front = rgb(f.pixel(32, 44));
        assert!(
            (top - miss).abs().max_element() < 1e-6,
            "{via:?}: top {top}"
        );
        assert!(
            (front - Vec3::new(0.2, 0.4, 0.6)).abs().max_element() < 1e-6,
            "{via:?}: front {front}"
        );
    }
}

/// Mean over the rows of |C(x + 1, y) − C(x, y)| (summed over RGB) for each
/// x, over the rows where both pixels are drawn.
fn column_steps(f: &Framebuffer) -> Vec<f32> {
    let (w, h) = (f.width(), f.height());
    (0..w - 1)
        .map(|x| {
            let (mut sum, mut n) = (0.0, 0);
            for y in 0..h {
                let (a, b) = (f.pixel(x, y), f.pixel(x + 1, y));
                if a[3] > 0.0 && b[3] > 0.0 && rgb(a) != Vec3::ZERO && rgb(b) != Vec3::ZERO {
                    sum += (rgb(b) - rgb(a)).abs().element_sum();
                    n += 1;
                }
            }
            if n == 0 {
                0.0
            } else {
                sum / n as f32
            }
        })
        .collect()
}

#[test]
fn a_sphere_mapped_sphere_shows_no_seam_column() {
    // The u seam (u = 0 ≡ 1) of the sphere map lies on the −z meridian,
    // which the camera at −z sees as the picture's middle column boundary.
    // A texture that is smooth and periodic in u, minified (trilinear): a
    // derivative that jumped by 1 across the seam would pick the last mip
    // level there (its mean colour, far from the neighbours).
    let (tw, th) = (256u32, 128u32);
    let data: Vec<f32> = (0..th)
        .flat_map(|j| {
            (0..tw).flat_map(move |i| {
                let u = (i as f32 + 0.5) / tw as f32;
                let v = 1.0 - (j as f32 + 0.5) / th as f32;
                let a = (std::f32::consts::TAU * u).sin();
                let b = (std::f32::consts::TAU * 3.0 * u).cos();
                [0.5 + 0.4 * a, 0.5 + 0.3 * b * v, 0.2 + 0.6 * v, 1.0]
            })
        })
        .collect();
    let tex = Arc::new(Texture::from_rgba_f32(tw, th, &data).unwrap());
    for via in [
        OMapping::Centroid,
        OMapping::SurfaceNormal,
        OMapping::Normal,
    ] {
        let mesh = sphere_mesh(1.0, 5);
        let map = TextureMap {
            coords: TexCoords::fit(Surface::Sphere, via, &mesh).unwrap(),
            ..TextureMap::uv(tex.clone(), Sampler::default())
        };
        let o = object(mesh, unlit(map), Shading::Phong, Cull::Back);
        let cam = perspective_camera(Vec3::new(0.0, 0.0, -4.0), Vec3::ZERO, 40.0);
        let f = render(&scene(96, 96, cam, ambient_one(), vec![o]), 2);
        let steps = column_steps(&f);
        // The meridian is the boundary x = 48 between columns 47 and 48;
        // column 47's one-pixel difference crosses it. A wrong footprint
        // there would change column 47, so steps 46 and 47 both show it.
        let seam = steps[46].max(steps[47]);
        let neighbours = steps[36..46]
            .iter()
            .chain(&steps[48..58])
            .fold(0f32, |a, &b| a.max(b));
        assert!(
            seam <= neighbours,
            "{via:?}: step across the seam {seam} > largest neighbouring step {neighbours}"
        );
        // The test can fail: the last level's mean colour is far from the
        // texels next to the seam.
        let mean = rgb(tex.level(tex.levels() - 1).unwrap().texel(0, 0));
        assert!((rgb(f.pixel(47, 48)) - mean).abs().max_element() > 0.1);
    }
}

fn busy_textured_scene(shading: Shading) -> Scene {
    let mut rng = Rng::new(77);
    let tex = Arc::new(random_texture(&mut rng, 64, 32));
    let anisotropic = Sampler {
        min: MinFilter::Anisotropic,
        wrap_u: Wrap::Mirror,
        ..Sampler::default()
    };
    let sphere = Shape::UvSphere {
        radius: 0.8,
        segments: 32,
        rings: 16,
    }
    .mesh();
    let box_mesh = Shape::Cube { size: 1.2 }.mesh();
    let mut box_map = TexCoords::fit(Surface::Box, OMapping::SurfaceNormal, &box_mesh).unwrap();
    if let TexCoords::TwoPart { mapping, .. } = &mut box_map {
        mapping.box_blend = 0.3;
    }
    let mut objects: Vec<Object> = vec![
        object(
            sphere.clone(),
            Material {
                diffuse_map: Some(TextureMap::uv(tex.clone(), anisotropic)),
                ks: Vec3::splat(0.5),
                ..Material::default()
            },
            shading,
            Cull::Back,
        ),
        object(
            box_mesh,
            Material {
                diffuse_map: Some(TextureMap {
                    coords: box_map,
                    ..TextureMap::uv(tex.clone(), Sampler::default())
                }),
                specular_map: Some(TextureMap {
                    coords: TexCoords::fit(Surface::Sphere, OMapping::Reflection, &sphere).unwrap(),
                    ..TextureMap::uv(tex.clone(), Sampler::default())
                }),
                ..Material::default()
            },
            shading,
            Cull::None,
        ),
    ];
    objects[0].world_from_object = Mat4::from_translation(Vec3::new(-0.7, 0.0, 0.3));
    objects[1].world_from_object =
        Mat4::from_translation(Vec3::new(0.7, 0.0, 0.0)) * Mat4::from_rotation_y(0.6);
    let lights = vec![
        Light::Ambient {
            color: Vec3::splat(0.2),
        },
        Light::Directional {
            direction: Vec3::new(-1.0, -1.0, -1.0),
            color: Vec3::splat(0.8),
            shadow: None,
        },
    ];
    scene(
        200,
        136,
        perspective_camera(Vec3::new(0.5, 0.8, 4.0), Vec3::ZERO, 45.0),
        lights,
        objects,
    )
}

#[test]
fn textured_frames_have_the_same_bytes_for_any_thread_count() {
    for shading in MODES {
        let s = busy_textured_scene(shading);
        let one = render(&s, 1);
        for threads in [2, 3, 7] {
            let f = render(&s, threads);
            let same = one
                .color
                .iter()
                .flatten()
                .zip(f.color.iter().flatten())
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{shading:?}: {threads} threads differ from 1");
        }
        assert!(one.color.iter().flatten().all(|v| v.is_finite()));
    }
}
