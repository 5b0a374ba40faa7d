//! Shadow maps (conventions §4, "Shadows"): a cube's shadow matches the
//! analytic square under directional, point and spot lights; planes never
//! shadow themselves at grazing light; shadows meet their casters at a
//! contact; Gouraud and constant shading test shadows at their own points;
//! the ambient term is never shadowed; the bytes do not depend on threads.
//!
//! Most pictures look straight down at a floor with an orthographic camera
//! whose near plane lies below the casters, so the camera sees the whole
//! floor while the shadow maps (which ignore the camera) see the casters.
//! The shadow per pixel is `(unshadowed − shadowed) / (unshadowed − ambient)`.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use gloss::{
    Camera, Cull, Encoding, Framebuffer, Interpolation, Light, Material, Object, Projection,
    RenderSettings, Renderer, Scene, Shading, Shadow, ShadowFilter, Shape,
};

use crate::common::test_output_dir;

/// Frame side; the camera shows 4 × 4 world units, 64 pixels per unit.
const N: u32 = 256;
const PX_PER_UNIT: f32 = 64.0;
const AMBIENT: f32 = 0.25;

fn floor(subdivisions: u32, shading: Shading) -> Object {
    Object {
        name: "floor".into(),
        mesh: Arc::new(
            Shape::Plane {
                size: 8.0,
                subdivisions,
            }
            .mesh(),
        ),
        world_from_object: Mat4::IDENTITY,
        materials: vec![Material {
            ka: Vec3::ONE,
            kd: Vec3::ONE,
            ks: Vec3::ZERO,
            ..Material::default()
        }],
        shading,
        cull: Cull::Back,
        interpolation: Interpolation::Perspective,
    }
}

/// A unit cube whose bottom face is at height `y`.
fn cube_at(y: f32) -> Object {
    Object {
        name: "cube".into(),
        mesh: Arc::new(Shape::Cube { size: 1.0 }.mesh()),
        world_from_object: Mat4::from_translation(Vec3::new(0.0, y + 0.5, 0.0)),
        materials: vec![Material::default()],
        shading: Shading::Phong,
        cull: Cull::Back,
        interpolation: Interpolation::Perspective,
    }
}

/// Looking straight down from y = 10 at the floor, +x to the right and +z
/// down the picture; only what lies below `height` is drawn.
fn top_camera(height: f32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, 10.0, 0.0),
        target: Vec3::ZERO,
        up: Vec3::NEG_Z,
        projection: Projection::Orthographic { height: 4.0 },
        near: 10.0 - height,
        far: 11.0,
    }
}

fn scene(light: Light, objects: Vec<Object>, camera: Camera) -> Scene {
    Scene {
        settings: RenderSettings {
            width: N,
            height: N,
            background: [0.0, 0.0, 0.0, 1.0],
            encoding: Encoding::Linear,
            ..RenderSettings::default()
        },
        camera,
        lights: vec![
            Light::Ambient {
                color: Vec3::splat(AMBIENT),
            },
            light,
        ],
        objects,
    }
}

fn with_shadow(l: Light, s: Option<Shadow>) -> Light {
    match l {
        Light::Directional {
            direction, color, ..
        } => Light::Directional {
            direction,
            color,
            shadow: s,
        },
        Light::Point {
            position,
            color,
            attenuation,
            ..
        } => Light::Point {
            position,
            color,
            attenuation,
            shadow: s,
        },
        Light::Spot {
            position,
            direction,
            color,
            attenuation,
            inner_deg,
            outer_deg,
            ..
        } => Light::Spot {
            position,
            direction,
            color,
            attenuation,
            inner_deg,
            outer_deg,
            shadow: s,
        },
        a => a,
    }
}

fn render(s: &Scene) -> Framebuffer {
    Renderer::new(2).unwrap().render(s).unwrap()
}

/// The shadow of every pixel (red channel), 0 lit to 1 in full shadow,
/// from the scene with `shadow` and the same scene without.
fn shadow_of(light: Light, shadow: Shadow, objects: Vec<Object>, camera: Camera) -> Vec<f32> {
    let on = render(&scene(
        with_shadow(light, Some(shadow)),
        objects.clone(),
        camera,
    ));
    let off = render(&scene(with_shadow(light, None), objects, camera));
    on.color
        .iter()
        .zip(&off.color)
        .map(|(a, b)| {
            let span = b[0] - AMBIENT;
            if span > 1e-4 {
                ((b[0] - a[0]) / span).clamp(-1.0, 2.0)
            } else {
                0.0
            }
        })
        .collect()
}

/// Saves the shadow image to target/test-output/`name`.png (to look at
/// when a test fails).
fn save(name: &str, s: &[f32]) -> String {
    let img: Vec<u8> = s
        .iter()
        .flat_map(|&v| {
            let g = (255.0 * (1.0 - v.clamp(0.0, 1.0))) as u8;
            [g, g, g, 255]
        })
        .collect();
    let path = test_output_dir().join(format!("shadow-{name}.png"));
    image::save_buffer(&path, &img, N, N, image::ExtendedColorType::Rgba8).unwrap();
    path.display().to_string()
}

/// The columns where row `y`'s shadow starts and ends (s > ½), if any.
fn row_extent(s: &[f32], y: u32) -> Option<(u32, u32)> {
    let row = &s[(y * N) as usize..((y + 1) * N) as usize];
    let first = row.iter().position(|&v| v > 0.5)? as u32;
    let last = row.iter().rposition(|&v| v > 0.5)? as u32;
    Some((first, last))
}

fn col_extent(s: &[f32], x: u32) -> Option<(u32, u32)> {
    let col: Vec<f32> = (0..N).map(|y| s[(y * N + x) as usize]).collect();
    let first = col.iter().position(|&v| v > 0.5)? as u32;
    let last = col.iter().rposition(|&v| v > 0.5)? as u32;
    Some((first, last))
}

/// A square shadow of side `side` (world units) centred on the origin:
/// its area within one pixel per edge, and every edge within one pixel
/// of the analytic one along the middle row and column.
fn assert_square(name: &str, s: &[f32], side: f32) {
    let edge_px = side * PX_PER_UNIT;
    let want = edge_px * edge_px;
    let area: f32 = s.iter().sum();
    let lo = N as f32 / 2.0 - edge_px / 2.0;
    let hi = N as f32 / 2.0 + edge_px / 2.0 - 1.0; // the last pixel inside
    let ok_area = (area - want).abs() <= 4.0 * edge_px;
    let mid = N / 2;
    let (r, c) = (row_extent(s, mid), col_extent(s, mid));
    let near = |e: Option<(u32, u32)>| {
        e.is_some_and(|(a, b)| (a as f32 - lo).abs() <= 1.0 && (b as f32 - hi).abs() <= 1.0)
    };
    assert!(
        ok_area && near(r) && near(c),
        "{name}: area {area:.1} px² for an analytic {want:.1} (±{:.0}); middle row {r:?}, \
         column {c:?}, want ({lo}, {hi}) ±1; shadow image {}",
        4.0 * edge_px,
        save(name, s)
    );
}

fn sun(shadow: Option<Shadow>) -> Light {
    Light::Directional {
        direction: Vec3::NEG_Y,
        color: Vec3::ONE,
        shadow,
    }
}

#[test]
fn a_cube_under_a_vertical_sun_casts_its_square() {
    for filter in [ShadowFilter::Hard, ShadowFilter::Pcf] {
        let shadow = Shadow {
            filter,
            ..Shadow::default()
        };
        let s = shadow_of(
            sun(None),
            shadow,
            vec![floor(1, Shading::Phong), cube_at(1.0)],
            top_camera(0.5),
        );
        assert_square(&format!("sun-{filter:?}"), &s, 1.0);
        // Full shadow inside, none two pixels outside.
        assert!(s[(128 * N + 128) as usize] > 0.999);
        assert!(s[(128 * N + 128 + 34) as usize].abs() < 1e-6);
    }
}

#[test]
fn a_coarse_map_still_gives_the_square_within_its_texels() {
    // A 256-texel map over the fitted 8.08-unit box: a texel is about two
    // pixels, and PCF's half-way line still lands on the cube's edge.
    let shadow = Shadow {
        resolution: 256,
        ..Shadow::default()
    };
    let s = shadow_of(
        sun(None),
        shadow,
        vec![floor(1, Shading::Phong), cube_at(1.0)],
        top_camera(0.5),
    );
    assert_square("sun-coarse", &s, 1.0);
}

#[test]
fn a_point_light_casts_the_projection_of_the_cube() {
    // Light 6 above the floor, the cube's top at 2: its shadow is the top
    // face scaled by 6 / (6 − 2) = 1.5 (the sides fall inside it).
    let point = Light::Point {
        position: Vec3::new(0.0, 6.0, 0.0),
        color: Vec3::ONE,
        attenuation: [1.0, 0.0, 0.0],
        shadow: None,
    };
    let spot = Light::Spot {
        position: Vec3::new(0.0, 6.0, 0.0),
        direction: Vec3::NEG_Y,
        color: Vec3::ONE,
        attenuation: [1.0, 0.0, 0.0],
        inner_deg: 40.0,
        outer_deg: 60.0,
        shadow: None,
    };
    for (name, light) in [("point", point), ("spot", spot)] {
        for filter in [ShadowFilter::Hard, ShadowFilter::Pcf] {
            let shadow = Shadow {
                filter,
                ..Shadow::default()
            };
            let s = shadow_of(
                light,
                shadow,
                vec![floor(1, Shading::Phong), cube_at(1.0)],
                top_camera(0.5),
            );
            assert_square(&format!("{name}-{filter:?}"), &s, 1.5);
        }
    }
}

#[test]
fn the_ambient_term_is_never_shadowed() {
    let on = render(&scene(
        sun(Some(Shadow::default())),
        vec![floor(1, Shading::Phong), cube_at(1.0)],
        top_camera(0.5),
    ));
    // In full shadow only ka·Ia is left: exactly the ambient light.
    assert_eq!(on.color[(128 * N + 128) as usize][0], AMBIENT);
    // And lit: ka·Ia + kd·Il·(N·L) = 0.25 + 1.
    assert_eq!(on.color[(10 * N + 10) as usize][0], AMBIENT + 1.0);
}

/// A lone plane lit at angle `deg` from its normal, as a directional and
/// as a point light far along the same direction: with the default
/// biases, shadows change no pixel (no acne), for both filters and for
/// maps coarse and fine.
#[test]
fn a_plane_never_shadows_itself_at_grazing_angles() {
    let camera = Camera {
        eye: Vec3::new(0.5, 3.0, 4.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: 50.0 },
        near: 0.1,
        far: 20.0,
    };
    for deg in [0.0f32, 30.0, 60.0, 75.0, 80.0, 85.0, 88.0] {
        let (s, c) = deg.to_radians().sin_cos();
        let towards = Vec3::new(s * 0.8, c, s * 0.6);
        let lights = [
            sun(None),
            Light::Point {
                position: towards * 12.0,
                color: Vec3::ONE,
                attenuation: [1.0, 0.0, 0.0],
                shadow: None,
            },
        ];
        for light in lights {
            let light = match light {
                Light::Directional { color, shadow, .. } => Light::Directional {
                    direction: -towards,
                    color,
                    shadow,
                },
                l => l,
            };
            for filter in [ShadowFilter::Hard, ShadowFilter::Pcf] {
                for resolution in [128, 1024] {
                    let shadow = Shadow {
                        filter,
                        resolution,
                        ..Shadow::default()
                    };
                    let s = shadow_of(light, shadow, vec![floor(3, Shading::Phong)], camera);
                    let worst = s.iter().cloned().fold(0.0f32, f32::max);
                    assert!(
                        worst == 0.0,
                        "{deg}° {light:?} {filter:?} {resolution}: a pixel {worst} in shadow; image {}",
                        save(&format!("acne-{deg}-{filter:?}-{resolution}"), &s)
                    );
                }
            }
        }
    }
}

#[test]
fn a_shadow_meets_its_caster_at_the_contact() {
    // The cube stands on the floor; light travels along (1, −1, 0), so the
    // shadow covers x from −0.5 (under the cube) to 1.5 (the top edge's
    // image), z from −0.5 to 0.5. The camera sees the floor below y = 0.02.
    for filter in [ShadowFilter::Hard, ShadowFilter::Pcf] {
        let light = Light::Directional {
            direction: Vec3::new(1.0, -1.0, 0.0),
            color: Vec3::ONE,
            shadow: None,
        };
        let shadow = Shadow {
            filter,
            ..Shadow::default()
        };
        let s = shadow_of(
            light,
            shadow,
            vec![floor(1, Shading::Phong), cube_at(0.0)],
            top_camera(0.02),
        );
        let px = |w: f32| (w * PX_PER_UNIT + N as f32 / 2.0) as u32;
        let mut leaks = 0;
        for y in px(-0.5) + 1..px(0.5) - 1 {
            for x in px(-0.5) + 1..px(1.5) - 1 {
                if s[(y * N + x) as usize] < 0.999 {
                    leaks += 1;
                }
            }
        }
        // The contact line x = 0.5 itself, and the far edge within a pixel.
        let at_contact = s[(128 * N + px(0.5)) as usize];
        let r = row_extent(&s, 128);
        assert!(
            leaks == 0 && at_contact > 0.999 && r.is_some_and(|(_, b)| b.abs_diff(px(1.5)) <= 1),
            "{filter:?}: {leaks} pixels of light under or beside the cube, {at_contact} at \
             the contact, row extent {r:?} (want the end at {}); image {}",
            px(1.5),
            save(&format!("contact-{filter:?}"), &s)
        );
    }
}

#[test]
fn gouraud_tests_shadows_at_vertices_and_constant_at_polygons() {
    let shadow = Shadow {
        filter: ShadowFilter::Hard,
        ..Shadow::default()
    };
    let objects = |sub, shading| vec![floor(sub, shading), cube_at(1.0)];
    // A floor of one quad: its four corners are lit, so Gouraud shows no
    // shadow at all — the lecture's point about per-vertex lighting.
    let s = shadow_of(
        sun(None),
        shadow,
        objects(1, Shading::Gouraud),
        top_camera(0.5),
    );
    assert!(
        s.iter().all(|&v| v.abs() < 1e-6),
        "Gouraud on one quad shows a shadow"
    );
    // 64 quads per side (8 pixels each): the vertices inside the square are
    // dark and the colours between them blend, so the shadow's area is the
    // square's within a band of one quad around it.
    let s = shadow_of(
        sun(None),
        shadow,
        objects(64, Shading::Gouraud),
        top_camera(0.5),
    );
    let area: f32 = s.iter().sum();
    assert!(
        (area - 4096.0).abs() < 4.0 * 64.0 * 8.0,
        "Gouraud area {area}; image {}",
        save("gouraud", &s)
    );
    assert!(s[(128 * N + 128) as usize] > 0.999);
    // Constant shading tests each quad at its centre: the 8 × 8 quads whose
    // centres lie inside the unit square, exactly.
    let s = shadow_of(
        sun(None),
        shadow,
        objects(64, Shading::Constant),
        top_camera(0.5),
    );
    let dark = s.iter().filter(|&&v| v > 0.999).count();
    let lit = s.iter().filter(|&&v| v.abs() < 1e-6).count();
    assert_eq!(
        (dark, lit),
        (4096, (N * N) as usize - 4096),
        "constant: image {}",
        save("constant", &s)
    );
}

#[test]
fn the_default_teapot_shadows_its_floor() {
    let shadowed = gloss::default_scene(160, 120).unwrap();
    assert!(
        shadowed.lights.iter().any(|l| matches!(
            l,
            Light::Point {
                shadow: Some(_),
                ..
            }
        )),
        "the default scene's key light casts shadows"
    );
    let mut plain = shadowed.clone();
    for l in &mut plain.lights {
        *l = with_shadow(*l, None);
    }
    let (a, b) = (render(&shadowed), render(&plain));
    let mut darker = 0;
    let mut lighter = 0;
    for (p, q) in a.color.iter().zip(&b.color) {
        if p[0] < q[0] * 0.8 {
            darker += 1;
        }
        if p[0] > q[0] {
            lighter += 1;
        }
    }
    // The teapot's shadow on the floor (and its self-shadowing): over 2% of
    // the 19200 pixels darker by a fifth, and no pixel lighter.
    assert!(
        darker > 384 && lighter == 0,
        "{darker} darker, {lighter} lighter"
    );
}

#[test]
fn shadowed_frames_have_the_same_bytes_on_any_thread_count_and_path() {
    let mut s = gloss::default_scene(200, 150).unwrap();
    s.settings.samples = 4;
    for l in &mut s.lights {
        if let Light::Directional { .. } = l {
            *l = with_shadow(*l, Some(Shadow::default()));
        }
    }
    let one = Renderer::new(1).unwrap().render(&s).unwrap();
    let two = Renderer::new(2).unwrap().render(&s).unwrap();
    let scalar = Renderer::new(2)
        .unwrap()
        .with_four_wide(false)
        .render(&s)
        .unwrap();
    assert!(one.color == two.color && one.depth == two.depth);
    assert!(one.color == scalar.color);
}

#[test]
fn shadow_settings_out_of_range_are_refused_before_a_frame() {
    for (bad, what) in [
        (
            Shadow {
                kernel: 4,
                ..Shadow::default()
            },
            "kernel 4",
        ),
        (
            Shadow {
                kernel: 17,
                ..Shadow::default()
            },
            "kernel 17",
        ),
        (
            Shadow {
                resolution: 9000,
                ..Shadow::default()
            },
            "resolution 9000",
        ),
        (
            Shadow {
                bias: f32::NAN,
                ..Shadow::default()
            },
            "bias NaN",
        ),
        (
            Shadow {
                bounds: Some((Vec3::ONE, Vec3::ZERO)),
                ..Shadow::default()
            },
            "box",
        ),
    ] {
        let s = scene(
            sun(Some(bad)),
            vec![floor(1, Shading::Phong)],
            top_camera(0.5),
        );
        let e = Renderer::new(1)
            .unwrap()
            .render(&s)
            .unwrap_err()
            .to_string();
        assert!(e.contains("shadow") && e.contains(what), "{what}: {e}");
    }
    // A cube map's faces have their own bound.
    let point = Light::Point {
        position: Vec3::Y * 3.0,
        color: Vec3::ONE,
        attenuation: [1.0, 0.0, 0.0],
        shadow: Some(Shadow {
            resolution: 4096,
            ..Shadow::default()
        }),
    };
    let s = scene(point, vec![floor(1, Shading::Phong)], top_camera(0.5));
    let e = Renderer::new(1)
        .unwrap()
        .render(&s)
        .unwrap_err()
        .to_string();
    assert!(e.contains("resolution 4096: at most 2048"), "{e}");
}

#[test]
fn a_given_box_limits_the_map_but_not_the_casters() {
    // The map covers only x, z in [−1, 1] (a texel of 2/2048), yet the
    // cube still casts its square, and the floor outside the box is lit.
    let shadow = Shadow {
        bounds: Some((Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 1.0))),
        ..Shadow::default()
    };
    let s = shadow_of(
        sun(None),
        shadow,
        vec![floor(1, Shading::Phong), cube_at(1.0)],
        top_camera(0.5),
    );
    assert_square("box", &s, 1.0);
    // A box beside the cube: no shadow anywhere (the cube lies outside it).
    let shadow = Shadow {
        bounds: Some((Vec3::new(1.0, 0.0, 1.0), Vec3::new(2.0, 0.0, 2.0))),
        ..Shadow::default()
    };
    let s = shadow_of(
        sun(None),
        shadow,
        vec![floor(1, Shading::Phong), cube_at(1.0)],
        top_camera(0.5),
    );
    assert!(
        s.iter().all(|&v| v.abs() < 1e-6),
        "image {}",
        save("box-beside", &s)
    );
}

/// The shadow keys of a scene file: defaults, every key, and mistakes with
/// their line.
#[test]
fn shadow_scene_keys() {
    let parse = |light: &str| {
        gloss::scene_file::parse(
            &format!("[[lights]]\n{light}\n"),
            gloss::scene_file::Format::Toml,
            std::path::Path::new("s.toml"),
        )
    };
    let shadow_of = |l: &Light| match *l {
        Light::Directional { shadow, .. }
        | Light::Point { shadow, .. }
        | Light::Spot { shadow, .. } => shadow,
        Light::Ambient { .. } => None,
    };
    let sun = "type = \"directional\"\ndirection = [0, -1, 0]";
    // Off unless asked for; on with the defaults.
    assert_eq!(shadow_of(&parse(sun).unwrap().lights[0]), None);
    let d = parse(&format!("{sun}\nshadows = true")).unwrap();
    assert_eq!(shadow_of(&d.lights[0]), Some(Shadow::default()));
    assert_eq!(
        (Shadow::default().bias, Shadow::default().slope_bias),
        (1.0, 1.0)
    );
    assert_eq!(Shadow::default().resolution_or_default(false), 2048);
    assert_eq!(Shadow::default().resolution_or_default(true), 1024);
    // Every key.
    let d = parse(&format!(
        "{sun}\nshadows = true\nshadow_bias = 0.5\nshadow_slope_bias = 2\nshadow_filter = \"hard\"\n\
         shadow_kernel = 5\nshadow_resolution = 512\nshadow_box = {{ min = [-1, 0, -2], max = [1, 1, 2] }}"
    ))
    .unwrap();
    assert_eq!(
        shadow_of(&d.lights[0]),
        Some(Shadow {
            bias: 0.5,
            slope_bias: 2.0,
            filter: ShadowFilter::Hard,
            kernel: 5,
            resolution: 512,
            bounds: Some((Vec3::new(-1.0, 0.0, -2.0), Vec3::new(1.0, 1.0, 2.0))),
        })
    );
    // shadows = false keeps the settings, checked, while shadows are off.
    let d = parse(&format!("{sun}\nshadows = false\nshadow_kernel = 7")).unwrap();
    assert_eq!(shadow_of(&d.lights[0]), None);
    for light in [
        "type = \"point\"\nposition = [0, 4, 0]\nshadows = true",
        "type = \"spot\"\nposition = [0, 4, 0]\ndirection = [0, -1, 0]\nshadows = true",
    ] {
        assert_eq!(
            shadow_of(&parse(light).unwrap().lights[0]),
            Some(Shadow::default()),
            "{light}"
        );
    }
    for (light, part) in [
        (format!("{sun}\nshadow_bias = 2"), "s.toml:4:15: lights[0].shadow_bias: has no effect without \"shadows = true\""),
        (format!("{sun}\nshadows = 1"), "expected a boolean"),
        (format!("{sun}\nshadows = true\nshadow_kernel = 4"), "must be odd"),
        (format!("{sun}\nshadows = true\nshadow_kernel = 17"), "between 1 and 15"),
        (format!("{sun}\nshadows = true\nshadow_bias = -1"), "must be ≥ 0 (texels)"),
        (format!("{sun}\nshadows = true\nshadow_filter = \"pfc\""), "did you mean \"pcf\""),
        (format!("{sun}\nshadows = true\nshadow_resolution = 9000"), "between 1 and 8192"),
        (format!("{sun}\nshadows = true\nshadow_box = {{ min = [1, 1, 1], max = [0, 2, 2] }}"), "shadow_box.max: must be ≥ min"),
        (format!("{sun}\nshadows = true\nshadow_box = {{ min = [0, 0, 0] }}"), "missing key \"max\""),
        ("type = \"point\"\nposition = [0, 4, 0]\nshadows = true\nshadow_resolution = 4096".into(), "between 1 and 2048"),
        ("type = \"point\"\nposition = [0, 4, 0]\nshadows = true\nshadow_box = { min = [0, 0, 0], max = [1, 1, 1] }".into(), "\"shadow_box\": unknown key"),
        ("type = \"ambient\"\nshadows = true".into(), "\"shadows\": unknown key"),
    ] {
        let e = parse(&light).unwrap_err().to_string();
        assert!(e.contains(part), "{light}: {e}");
    }
}

/// Scenes a stranger might write: shadows from a light inside an object, on
/// a scene that is one flat plane seen edge-on by the light, with a
/// degenerate (zero-size) object, with a far-off object, and a light with a
/// zero direction: every frame renders, every pixel finite.
#[test]
fn degenerate_shadow_scenes_render_finite_frames() {
    let point_at = |p: Vec3| Light::Point {
        position: p,
        color: Vec3::ONE,
        attenuation: [1.0, 0.0, 0.0],
        shadow: Some(Shadow::default()),
    };
    let mut dot = cube_at(0.0);
    dot.world_from_object = Mat4::from_scale(Vec3::ZERO);
    let mut far = cube_at(0.0);
    far.world_from_object = Mat4::from_translation(Vec3::splat(1e18));
    let cases: Vec<(&str, Light, Vec<Object>)> = vec![
        (
            "inside",
            point_at(Vec3::new(0.0, 1.5, 0.0)),
            vec![floor(1, Shading::Phong), cube_at(1.0)],
        ),
        (
            "at a vertex",
            point_at(Vec3::new(0.5, 2.0, 0.5)),
            vec![floor(1, Shading::Gouraud), cube_at(1.0)],
        ),
        (
            "edge-on",
            Light::Directional {
                direction: Vec3::X,
                color: Vec3::ONE,
                shadow: Some(Shadow::default()),
            },
            vec![floor(1, Shading::Phong)],
        ),
        (
            "zero-size",
            sun(Some(Shadow::default())),
            vec![floor(1, Shading::Constant), dot],
        ),
        (
            "far",
            sun(Some(Shadow::default())),
            vec![floor(1, Shading::Phong), far],
        ),
        (
            "no direction",
            Light::Directional {
                direction: Vec3::ZERO,
                color: Vec3::ONE,
                shadow: Some(Shadow::default()),
            },
            vec![floor(1, Shading::Phong), cube_at(1.0)],
        ),
        ("nothing", sun(Some(Shadow::default())), vec![]),
    ];
    for (name, light, objects) in cases {
        let s = scene(light, objects, top_camera(0.5));
        let f = Renderer::new(2)
            .unwrap()
            .render(&s)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            f.color.iter().all(|c| c.iter().all(|v| v.is_finite())),
            "{name}: a non-finite pixel"
        );
    }
}
