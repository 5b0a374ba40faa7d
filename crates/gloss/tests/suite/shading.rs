//! Shading against an f64 evaluation of conventions §4–5, the known answer of a
//! plane lit head-on, and invariance of coverage and
//! depth under the shading mode.

use crate::common::*;
use glam::{DVec3, Vec3};
use gloss::testing::raster::{rasterize, RasterOutput};
use gloss::{
    Camera, Cull, Interpolation, Light, LightingModel, Material, Projection, Scene, Shading,
};
use gloss::{Framebuffer, Renderer};

const W: u32 = 96;
const H: u32 = 96;
const SHADINGS: [Shading; 3] = [Shading::Constant, Shading::Gouraud, Shading::Phong];

fn material(model: LightingModel) -> Material {
    Material {
        name: "test".into(),
        ka: Vec3::new(0.3, 0.3, 0.4),
        kd: Vec3::new(0.6, 0.4, 0.3),
        ks: Vec3::new(0.4, 0.45, 0.5),
        shininess: 16.0,
        emission: Vec3::new(0.02, 0.0, 0.01),
        model,
        ..Material::default()
    }
}

fn lights() -> Vec<Light> {
    vec![
        Light::Ambient {
            color: Vec3::new(0.1, 0.12, 0.15),
        },
        Light::Directional {
            direction: Vec3::new(-1.0, -1.0, -1.0),
            color: Vec3::new(0.7, 0.6, 0.5),
            shadow: None,
        },
        Light::Point {
            position: Vec3::new(2.0, 3.0, 3.0),
            color: Vec3::new(0.5, 0.5, 0.6),
            attenuation: [1.0, 0.05, 0.01],
            shadow: None,
        },
    ]
}

fn camera() -> Camera {
    perspective_camera(Vec3::new(0.3, 0.4, 4.0), Vec3::ZERO, 40.0)
}

/// A unit sphere (icosphere, 5 subdivisions: 20480 triangles) with exact normals.
fn sphere_scene(shading: Shading, model: LightingModel) -> Scene {
    let o = object(sphere_mesh(1.0, 5), material(model), shading, Cull::Back);
    scene(W, H, camera(), lights(), vec![o])
}

/// The scene's visibility through the raster API, from the same clip coordinates.
fn visibility(s: &Scene) -> RasterOutput {
    let o = &s.objects[0];
    let clip = clip_triangles(o, clip_from_world(&s.camera, W, H));
    rasterize(W, H, mode(o.cull, o.interpolation), &clip).unwrap()
}

fn render(s: &Scene) -> Framebuffer {
    Renderer::new(2).unwrap().render(s).unwrap()
}

fn max_channel_error(got: [f32; 4], expect: DVec3) -> f64 {
    (0..3)
        .map(|k| (got[k] as f64 - expect[k]).abs())
        .fold(0.0, f64::max)
}

/// The renderer draws exactly the pixels the raster API says, at the same depth (bitwise).
fn assert_same_visibility(frame: &Framebuffer, vis: &RasterOutput) {
    for i in 0..frame.depth.len() {
        let drawn = frame.depth[i] < 1.0;
        assert_eq!(drawn, vis.triangle[i] != NONE, "pixel {i}");
        assert_eq!(
            frame.depth[i].to_bits(),
            vis.depth[i].to_bits(),
            "depth of pixel {i}"
        );
    }
}

/// Phong: per pixel, the f64 model at the interpolated position with the
/// interpolated, re-normalised normal (β from the raster API) — within 2e-5
/// (f32 arithmetic of one model evaluation, values ≤ 1.5; measured ≈ 2e-6); and the f64 model
/// on the ANALYTIC sphere at the ray–sphere hit point with the true normal —
/// within 4/255 per channel where the surface faces the viewer (N·V > 0.25;
/// the tessellation's faceting error there is below 1e-3 in the normal).
#[test]
fn phong_sphere_matches_f64_model() {
    for model in [LightingModel::Phong, LightingModel::Blinn] {
        let s = sphere_scene(Shading::Phong, model);
        let frame = render(&s);
        let vis = visibility(&s);
        assert_same_visibility(&frame, &vis);
        let mesh = &s.objects[0].mesh;
        let m = &s.objects[0].materials[0];
        let eye = d3(s.camera.eye);
        let (mut worst_interp, mut worst_analytic, mut analytic_pixels) = (0f64, 0f64, 0);
        let fwd = (d3(s.camera.target) - eye).normalize();
        let side = fwd.cross(DVec3::Y).normalize();
        let up = side.cross(fwd);
        let tan_half = (20f64).to_radians().tan();
        for y in 0..H {
            for x in 0..W {
                let i = (y * W + x) as usize;
                let t = vis.triangle[i];
                if t == NONE {
                    continue;
                }
                let b = vis.barycentrics[i].map(|v| v as f64);
                let tri = mesh.triangles[t as usize];
                let pos: DVec3 = (0..3)
                    .map(|k| d3(mesh.positions[tri[k] as usize]) * b[k])
                    .sum();
                let n: DVec3 = (0..3)
                    .map(|k| d3(mesh.normals[tri[k] as usize]) * b[k])
                    .sum();
                let expect = phong_f64(pos, n.normalize(), eye, m, &s.lights);
                let e = max_channel_error(frame.color[i], expect);
                worst_interp = worst_interp.max(e);
                assert!(
                    e < 2e-5,
                    "{model:?} ({x}, {y}): {:?} vs {expect:?}",
                    frame.color[i]
                );

                // The analytic sphere.
                let ndc = (
                    2.0 * (x as f64 + 0.5) / W as f64 - 1.0,
                    1.0 - 2.0 * (y as f64 + 0.5) / H as f64,
                );
                let dir = (fwd + side * ndc.0 * tan_half + up * ndc.1 * tan_half).normalize();
                let bq = eye.dot(dir);
                let disc = bq * bq - (eye.length_squared() - 1.0);
                if disc <= 0.0 {
                    continue;
                }
                let hit = eye + dir * (-bq - disc.sqrt());
                let normal = hit.normalize();
                if normal.dot(-dir) < 0.25 {
                    continue;
                }
                let expect = phong_f64(hit, normal, eye, m, &s.lights);
                let e = max_channel_error(frame.color[i], expect);
                worst_analytic = worst_analytic.max(e);
                analytic_pixels += 1;
                assert!(
                    e <= 4.0 / 255.0,
                    "{model:?} ({x}, {y}): {:?} vs analytic {expect:?}",
                    frame.color[i]
                );
            }
        }
        assert!(analytic_pixels > 2000, "{analytic_pixels}");
        println!("{model:?}: worst interpolated-model error {worst_interp:.2e}, analytic {worst_analytic:.2e}");
    }
}

/// Constant: each triangle (its own polygon) is filled with the f64 model at
/// its centroid with its face normal normalize((v1 − v0) × (v2 − v0)); all
/// its pixels carry the same colour bit for bit. Tolerance 1e-4 (f32 model).
#[test]
fn constant_sphere_matches_f64_model_at_centroids() {
    for model in [LightingModel::Phong, LightingModel::Blinn] {
        let s = sphere_scene(Shading::Constant, model);
        let frame = render(&s);
        let vis = visibility(&s);
        assert_same_visibility(&frame, &vis);
        let mesh = &s.objects[0].mesh;
        let m = &s.objects[0].materials[0];
        let eye = d3(s.camera.eye);
        let mut seen: std::collections::HashMap<u32, [u32; 4]> = Default::default();
        for i in 0..frame.color.len() {
            let t = vis.triangle[i];
            if t == NONE {
                continue;
            }
            let p = mesh.triangles[t as usize].map(|k| d3(mesh.positions[k as usize]));
            let centroid = (p[0] + p[1] + p[2]) / 3.0;
            let normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            let expect = phong_f64(centroid, normal, eye, m, &s.lights);
            let e = max_channel_error(frame.color[i], expect);
            assert!(
                e < 1e-4,
                "{model:?} triangle {t}: {:?} vs {expect:?}",
                frame.color[i]
            );
            let bits = frame.color[i].map(f32::to_bits);
            assert_eq!(
                *seen.entry(t).or_insert(bits),
                bits,
                "triangle {t} is not flat"
            );
        }
        assert!(seen.len() > 1000);
    }
}

/// Gouraud: per pixel, Σ β_k C_k with C_k the f64 model at vertex k with its
/// vertex normal (β from the raster API). Tolerance 1e-4 (f32 model per vertex).
#[test]
fn gouraud_sphere_matches_f64_interpolated_vertex_colours() {
    for model in [LightingModel::Phong, LightingModel::Blinn] {
        let s = sphere_scene(Shading::Gouraud, model);
        let frame = render(&s);
        let vis = visibility(&s);
        assert_same_visibility(&frame, &vis);
        let mesh = &s.objects[0].mesh;
        let m = &s.objects[0].materials[0];
        let eye = d3(s.camera.eye);
        let colours: Vec<DVec3> = (0..mesh.positions.len())
            .map(|k| {
                phong_f64(
                    d3(mesh.positions[k]),
                    d3(mesh.normals[k]).normalize(),
                    eye,
                    m,
                    &s.lights,
                )
            })
            .collect();
        let mut n = 0;
        for i in 0..frame.color.len() {
            let t = vis.triangle[i];
            if t == NONE {
                continue;
            }
            let b = vis.barycentrics[i].map(|v| v as f64);
            let tri = mesh.triangles[t as usize];
            let expect: DVec3 = (0..3).map(|k| colours[tri[k] as usize] * b[k]).sum();
            let e = max_channel_error(frame.color[i], expect);
            assert!(
                e < 1e-4,
                "{model:?} pixel {i}: {:?} vs {expect:?}",
                frame.color[i]
            );
            n += 1;
        }
        assert!(n > 2000);
    }
}

/// conventions §2, §5 (invariance): coverage and depth are bit-identical
/// whatever the shading, on a sphere plus an overlapping triangle soup, with
/// back-face culling and without, perspective and screen interpolation.
#[test]
fn coverage_and_depth_do_not_depend_on_shading() {
    let mut rng = Rng::new(11);
    let soup = triangle_soup(&mut rng, 300, Vec3::new(0.0, 0.0, 0.5), 1.2);
    for cull in [Cull::Back, Cull::None] {
        for interpolation in [Interpolation::Perspective, Interpolation::Screen] {
            let frames: Vec<Framebuffer> = SHADINGS
                .iter()
                .map(|&shading| {
                    let mut a = object(
                        sphere_mesh(1.0, 3),
                        material(LightingModel::Phong),
                        shading,
                        cull,
                    );
                    let mut b = object(soup.clone(), material(LightingModel::Blinn), shading, cull);
                    a.interpolation = interpolation;
                    b.interpolation = interpolation;
                    render(&scene(W, H, camera(), lights(), vec![a, b]))
                })
                .collect();
            let drawn = frames[0].depth.iter().filter(|&&d| d < 1.0).count();
            assert!(drawn > 1000);
            for f in &frames[1..] {
                assert!(
                    f.depth
                        .iter()
                        .zip(&frames[0].depth)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "depth differs between shading modes ({cull:?}, {interpolation:?})"
                );
                // The non-background pixels are the same set too (emission > 0,
                // so no drawn pixel is background-black), and are the drawn ones.
                let non_bg = |fr: &Framebuffer| -> Vec<bool> {
                    fr.color
                        .iter()
                        .map(|c| *c != [0.0, 0.0, 0.0, 1.0])
                        .collect()
                };
                let drawn_set =
                    |fr: &Framebuffer| -> Vec<bool> { fr.depth.iter().map(|&d| d < 1.0).collect() };
                assert_eq!(non_bg(f), non_bg(&frames[0]), "{cull:?}, {interpolation:?}");
                assert_eq!(non_bg(f), drawn_set(f), "{cull:?}, {interpolation:?}");
            }
        }
    }
}

/// A plane facing +z, lit head-on by a directional
/// light along −z, with ks = 0, gives kd·I + ka·Ia in the linear framebuffer
/// in every shading mode, perspective and orthographic — bit for bit in
/// constant mode (N·L = 1 exactly), and within 8 f32 ulps where the normal
/// is interpolated and re-normalised or the colours are interpolated: the
/// three β are rounded and Σβ ≠ 1 by a few ulps, and Σ β_k·C adds three
/// rounded products — a handful of half-ulp errors, no more.
/// Seen from behind with culling off, the same plane is lit two-sided: the
/// same answer.
#[test]
fn known_answer_plane_lit_head_on() {
    let ka = Vec3::new(0.3, 0.4, 0.5);
    let kd = Vec3::new(0.5, 0.25, 0.75);
    let ia = Vec3::new(0.2, 0.1, 0.3);
    let il = Vec3::new(0.8, 0.6, 0.4);
    let m = Material {
        name: "plane".into(),
        ka,
        kd,
        ks: Vec3::ZERO,
        shininess: 10.0,
        emission: Vec3::ZERO,
        model: LightingModel::Phong,
        ..Material::default()
    };
    let lights = vec![
        Light::Ambient { color: ia },
        Light::Directional {
            direction: Vec3::new(0.0, 0.0, -1.0),
            color: il,
            shadow: None,
        },
    ];
    let expect = ka * ia + kd * il;
    for ortho in [false, true] {
        for back in [false, true] {
            for &shading in &SHADINGS {
                let mut mesh = square_mesh(2.0);
                if back {
                    let mut mesh_p = mesh.clone().into_parts();
                    // Facing −z: clockwise seen from +z, normals −z.
                    for t in mesh_p.triangles.iter_mut() {
                        t.swap(1, 2);
                    }
                    for n in mesh_p.normals.iter_mut() {
                        *n = -*n;
                    }
                    mesh = gloss::Mesh::from_triangles(
                        "back",
                        mesh_p.positions,
                        mesh_p.normals,
                        mesh_p.uvs,
                        mesh_p.triangles,
                    )
                    .unwrap();
                }
                let cull = if back { Cull::None } else { Cull::Back };
                let mut cam = perspective_camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 30.0);
                if ortho {
                    cam.projection = Projection::Orthographic { height: 3.0 };
                }
                let s = scene(
                    64,
                    48,
                    cam,
                    lights.clone(),
                    vec![object(mesh, m.clone(), shading, cull)],
                );
                let frame = render(&s);
                let mut n = 0;
                for (c, d) in frame.color.iter().zip(&frame.depth) {
                    if *d >= 1.0 {
                        continue;
                    }
                    n += 1;
                    for k in 0..3 {
                        let (g, e) = (c[k], expect[k]);
                        if shading == Shading::Constant {
                            assert_eq!(
                                g.to_bits(),
                                e.to_bits(),
                                "{shading:?} ortho {ortho} back {back}: {g} vs {e}"
                            );
                        } else {
                            let ulps = (g.to_bits() as i64 - e.to_bits() as i64).abs();
                            assert!(
                                ulps <= 8,
                                "{shading:?} ortho {ortho} back {back}: {g} vs {e} ({ulps} ulps)"
                            );
                        }
                    }
                }
                assert!(
                    n > 1000,
                    "{shading:?} ortho {ortho} back {back}: only {n} pixels drawn"
                );
            }
        }
    }
}

// ------------------------------------------------------------ spot lights

/// A spot light 4 units above a plane, pointing straight down, cone 20°–30°,
/// no attenuation, kd = 1: each pixel is N·L times the smoothstep falloff
/// of the angle off the axis, computed here in f64 from the pixel's world
/// position — full inside 20°, nothing beyond 30° — in Phong (per pixel)
/// and, at the vertices of a fine grid, Gouraud.
#[test]
fn spot_light_cone_matches_the_formula() {
    use glam::{Mat4, Vec3};
    use gloss::{Encoding, Object};
    use std::sync::Arc;
    let (w, h) = (64u32, 64u32);
    let half = 4.0f64; // world half-extent of the view
    let height = 4.0f64;
    let (inner, outer) = (20.0f64, 30.0f64);
    let smooth = |cos: f64| {
        let (ci, co) = (inner.to_radians().cos(), outer.to_radians().cos());
        let t = ((cos - co) / (ci - co)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    let expected = |x: f64, y: f64| {
        let d = DVec3::new(-x, -y, height);
        let l = d.normalize();
        l.z * smooth(l.z) // N = +z; cos θ off the axis −z is also l.z
    };
    let material = Material {
        name: "matte".into(),
        ka: Vec3::ZERO,
        kd: Vec3::ONE,
        ks: Vec3::ZERO,
        emission: Vec3::ZERO,
        ..Material::default()
    };
    for (shading, subdivisions, tolerance) in
        [(Shading::Phong, 1u32, 2e-5), (Shading::Gouraud, 128, 2e-3)]
    {
        let plane = gloss::Shape::Plane {
            size: 2.0 * half as f32,
            subdivisions,
        }
        .mesh();
        let mut scene = Scene {
            camera: Camera {
                eye: Vec3::new(0.0, 0.0, 10.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                projection: Projection::Orthographic {
                    height: 2.0 * half as f32,
                },
                near: 0.1,
                far: 100.0,
            },
            lights: vec![Light::Spot {
                position: Vec3::new(0.0, 0.0, height as f32),
                direction: Vec3::new(0.0, 0.0, -1.0),
                color: Vec3::ONE,
                attenuation: [1.0, 0.0, 0.0],
                inner_deg: inner as f32,
                outer_deg: outer as f32,
                shadow: None,
            }],
            objects: vec![Object {
                name: "floor".into(),
                mesh: Arc::new(plane),
                // The plane shape lies in xz facing +y: turn it to face +z.
                world_from_object: Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
                materials: vec![material.clone()],
                shading,
                cull: Cull::None,
                interpolation: Interpolation::Perspective,
            }],
            ..Scene::default()
        };
        scene.settings.width = w;
        scene.settings.height = h;
        scene.settings.encoding = Encoding::Linear;
        scene.settings.background = [0.0, 0.0, 0.0, 1.0];
        let frame = Renderer::new(1).unwrap().render(&scene).unwrap();
        let (mut inside, mut outside, mut ramp) = (0, 0, 0);
        let mut worst: f64 = 0.0;
        for j in 0..h {
            for i in 0..w {
                let x = (i as f64 + 0.5) / w as f64 * 2.0 * half - half;
                let y = half - (j as f64 + 0.5) / h as f64 * 2.0 * half;
                let want = expected(x, y);
                let got = frame.pixel(i, j)[0] as f64;
                worst = worst.max((got - want).abs());
                let angle = (x.hypot(y) / height).atan().to_degrees();
                if angle < inner {
                    inside += 1;
                } else if angle > outer {
                    outside += 1;
                    // (Gouraud interpolates between vertices: a pixel just
                    // past the cone may see a lit vertex.)
                    if shading == Shading::Phong || angle > outer + 1.0 {
                        assert_eq!(got, 0.0, "{shading:?}: lit beyond the cone at ({i}, {j})");
                    }
                } else {
                    ramp += 1;
                }
            }
        }
        assert!(
            inside > 100 && outside > 100 && ramp > 100,
            "{inside} {outside} {ramp}"
        );
        assert!(
            worst < tolerance,
            "{shading:?}: worst |pixel − formula| = {worst}"
        );
    }
}

/// `type = "spot"` in a scene file: its keys, defaults and mistakes.
#[test]
fn spot_light_scene_keys() {
    let parse = |light: &str| {
        gloss::scene_file::parse(
            &format!("[[lights]]\n{light}\n"),
            gloss::scene_file::Format::Toml,
            std::path::Path::new("s.toml"),
        )
    };
    let d = parse("type = \"spot\"\nposition = [0, 4, 0]\ndirection = [0, -1, 0]\ninner_angle = 10\nouter_angle = 25\nintensity = 2").unwrap();
    match d.lights[0] {
        Light::Spot {
            inner_deg,
            outer_deg,
            color,
            attenuation,
            ..
        } => {
            assert_eq!((inner_deg, outer_deg), (10.0, 25.0));
            assert_eq!(color, Vec3::splat(2.0));
            assert_eq!(attenuation, [1.0, 0.0, 0.0]);
        }
        ref other => panic!("{other:?}"),
    }
    let d = parse("type = \"spot\"\nposition = [0, 4, 0]\ndirection = [0, -1, 0]").unwrap();
    assert!(
        matches!(d.lights[0], Light::Spot { inner_deg, outer_deg, .. } if inner_deg == 0.0 && outer_deg == 45.0)
    );
    for (light, part) in [
        ("type = \"spot\"\nposition = [0, 4, 0]", "missing key \"direction\""),
        ("type = \"spot\"\nposition = [0, 4, 0]\ndirection = [0, -1, 0]\nouter_angle = 95", "must be > 0 and ≤ 90 degrees"),
        ("type = \"spot\"\nposition = [0, 4, 0]\ndirection = [0, -1, 0]\ninner_angle = 30\nouter_angle = 20", "less than outer_angle (20)"),
        ("type = \"spot\"\nposition = [0, 4, 0]\ndirection = [0, -1, 0]\nangle = 20", "\"angle\": unknown key"),
        ("type = \"spott\"\nposition = [0, 4, 0]", "did you mean \"spot\""),
    ] {
        let e = parse(light).unwrap_err().to_string();
        assert!(e.contains(part), "{light}: {e}");
    }
}
