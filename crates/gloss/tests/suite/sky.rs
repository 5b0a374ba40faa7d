//! The procedural sky and procedural environments
//! (docs/scene-format.md, "Environment tables"): the sky's colours are
//! known answers looked up through the environment by direction (straight
//! up the zenith, at the horizon the horizon, below it the ground, at the
//! sun's direction the sun, in the sphere mapping's azimuth convention);
//! `{ procedural = "sky" }` parses and builds to a sphere environment made
//! once and shared, renders on a mirror sphere (top: sky, bottom: ground)
//! with the same bytes twice and on 1 and 2 threads; mistakes are errors at
//! their line and column. (More bad tables are in scene_file.rs's corpus,
//! tests/data/bad_scenes/env_procedural_*.toml.)

use crate::common::{object_named, scene_error};

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;
use gloss::procedural::{Param, Procedural};
use gloss::scene_file::{self, EnvKind, EnvSourceDescription, Format, ProceduralEnvironment};
use gloss::{EnvSource, Environment, Renderer, Sampler, Scene, Wrap};

fn build(text: &str) -> gloss::Result<scene_file::LoadedScene> {
    scene_file::from_str(text, Format::Toml, Path::new("/scenes/sky.toml"))
}

/// The `[render] environment` of `table`, built.
fn background(table: &str) -> Arc<Environment> {
    let loaded =
        build(&format!("[render]\nenvironment = {table}\n")).unwrap_or_else(|e| panic!("{e}"));
    loaded.scene.settings.environment.expect("a background")
}

/// The colour along `dir`, filtered at level 0 (zero derivatives), v clamped
/// as the background is, so the pole rows do not wrap into each other.
fn look(env: &Environment, dir: Vec3) -> Vec3 {
    let s = Sampler {
        wrap_v: Wrap::Clamp,
        ..Sampler::default()
    };
    env.sample(&s, dir, Vec3::ZERO, Vec3::ZERO)
        .expect("a sphere never misses")
}

/// A direction at `azimuth` degrees from +z towards +x, `elevation` up.
fn direction(azimuth: f32, elevation: f32) -> Vec3 {
    let (a, e) = (azimuth.to_radians(), elevation.to_radians());
    Vec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos())
}

fn close(got: Vec3, want: [f32; 3], tol: f32, what: &str) {
    let want = Vec3::from(want);
    assert!(
        (got - want).abs().max_element() <= tol,
        "{what}: got {got}, want {want} (±{tol})"
    );
}

fn sky_fields(p: Procedural) -> ([f32; 3], [f32; 3], [f32; 3], [f32; 3]) {
    match p {
        Procedural::Sky {
            zenith,
            horizon,
            ground,
            sun_color,
            ..
        } => (zenith, horizon, ground, sun_color),
        other => panic!("{other:?}"),
    }
}

// ------------------------------------------------------------- the pattern

#[test]
fn the_sky_by_direction_is_zenith_horizon_ground_and_sun() {
    let sky = Procedural::from_name("sky").unwrap();
    let (zenith, horizon, ground, sun) = sky_fields(sky);
    let env = background("{ procedural = \"sky\" }");
    let Environment::Sphere(t) = &*env else {
        panic!("{env:?}")
    };
    assert_eq!((t.width(), t.height()), (1024, 512), "the default size");

    // Straight up: the zenith (the top row is 0.18° from it: (1 − s)³ ≈ 0).
    close(look(&env, Vec3::Y), zenith, 1e-6, "straight up");
    // Just above the horizon, the horizon colour; just below, the ground.
    for az in [0.0, 90.0, 200.0, -120.0] {
        close(
            look(&env, direction(az, 0.2)),
            horizon,
            0.02,
            &format!("horizon at {az}°"),
        );
        close(
            look(&env, direction(az, -0.2)),
            ground,
            0.002,
            &format!("ground at {az}°"),
        );
    }
    // The nadir: the ground at 0.6 of its brightness. (Not −Vec3::Y: its
    // −0 components give atan2(−0, −0) = −π but the derivative probe
    // dir + 0 = +0 gives 0, a half-turn "difference" that picks the
    // coarsest mip level.)
    close(
        look(&env, Vec3::new(0.0, -1.0, 0.0)),
        ground.map(|g| 0.6 * g),
        1e-4,
        "nadir",
    );
    // On the uv grid itself: the middle row is exactly the horizon.
    let h = sky.eval(0.3, 0.5);
    assert_eq!([h[0], h[1], h[2]], horizon);

    // The sun: 30° from +z towards +x, 35° up, brighter than white.
    assert!(sun.iter().all(|c| *c > 1.0), "{sun:?}");
    let at_sun = look(&env, direction(30.0, 35.0));
    close(at_sun, sun, 1e-3 * sun[0], "the sun's centre");
    // Within its 1.5° radius, still the disk; 30° away, the sky (no glow).
    close(
        look(&env, direction(30.0, 36.0)),
        sun,
        1e-3 * sun[0],
        "the disk",
    );
    let away = look(&env, direction(-30.0, 35.0));
    assert!(away.max_element() < 1.0, "{away}");
    // Just outside the disk, the glow: brighter than the sky, darker than the sun.
    let glow = look(&env, direction(30.0, 39.0));
    let bare_sky = look(&env, direction(-30.0, 39.0));
    assert!(
        glow.x > bare_sky.x + 0.1 && glow.x < sun[0] * 0.2,
        "{glow} vs {bare_sky}"
    );
}

#[test]
fn the_sun_follows_its_azimuth_and_hides_below_the_horizon() {
    // Azimuth 90° is +x (u = ¾ of the image), as the sphere lookup has it.
    let env = background(
        "{ procedural = \"sky\", params = { sun_azimuth = 90, sun_elevation = 10, sun_size = 3, sun_color = [50, 40, 30] } }",
    );
    close(
        look(&env, direction(90.0, 10.0)),
        [50.0, 40.0, 30.0],
        0.05,
        "+x",
    );
    assert!(look(&env, direction(30.0, 35.0)).max_element() < 1.0);
    let Environment::Sphere(t) = &*env else {
        panic!()
    };
    // Texel column ¾·W − ½ of the row at 10°: the sun.
    let (w, h) = (t.width(), t.height());
    let row = ((0.5 - 10.0 / 180.0) * h as f32) as u32;
    assert_eq!(t.level(0).unwrap().texel(3 * w / 4, row)[0], 50.0);

    // A sun below the horizon is hidden by the ground; sun_size = 0 has none.
    for params in ["sun_elevation = -10", "sun_size = 0"] {
        let env = background(&format!(
            "{{ procedural = \"sky\", params = {{ {params}, sun_azimuth = 90 }}, size = [256, 128] }}"
        ));
        let Environment::Sphere(t) = &*env else {
            panic!()
        };
        let brightest = t
            .level(0)
            .unwrap()
            .texels()
            .iter()
            .map(|c| c[0].max(c[1]).max(c[2]))
            .fold(0.0f32, f32::max);
        assert!(brightest <= 1.0, "{params}: {brightest}");
    }
}

#[test]
fn sky_params_are_validated() {
    let sky = |k: &str, v: Param| Procedural::with_params("sky", &[(k, v)]);
    assert!(sky("sun_elevation", Param::Number(90.0)).is_ok());
    for (k, v, needle) in [
        (
            "sun_elevation",
            Param::Number(91.0),
            "sun_elevation = 91, must be in [-90, 90]",
        ),
        (
            "sun_azimuth",
            Param::Number(400.0),
            "sun_azimuth = 400, must be in [-360, 360]",
        ),
        (
            "sun_size",
            Param::Number(-1.0),
            "sun_size = -1, must be in [0, 45]",
        ),
        (
            "zenith",
            Param::Color([0.2, 1.5, 0.1]),
            "zenith = [0.2, 1.5, 0.1]",
        ),
        (
            "sun_color",
            Param::Color([2e4, 1.0, 1.0]),
            "sun_color = [20000, 1, 1], each channel must be in [0, 10000]",
        ),
        ("sun_size", Param::Color([1.0; 3]), "expected a number"),
        ("ground", Param::Number(0.5), "expected a colour"),
    ] {
        let e = sky(k, v).expect_err(k).to_string();
        assert!(e.contains(needle), "{k}: {e}");
    }
    let e = sky("sun_colour", Param::Color([1.0; 3]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("did you mean \"sun_color\""), "{e}");
}

// ------------------------------------------------------------- the table

#[test]
fn a_procedural_environment_table_parses_and_is_shared() {
    let text = r#"
[render]
environment = { procedural = "sky" }

[[objects]]
name = "same"
mesh = { shape = "uv_sphere" }
reflection = { environment = { procedural = "sky" } }

[[objects]]
name = "checker"
mesh = { shape = "uv_sphere" }
reflection = { environment = { procedural = "checker", params = { squares_u = 4, squares_v = 2 }, size = [64, 32] } }
"#;
    let d = scene_file::parse(text, Format::Toml, Path::new("/scenes/sky.toml")).unwrap();
    let env = d.environment.as_ref().unwrap();
    assert_eq!(env.kind, EnvKind::Procedural);
    assert_eq!(
        env.procedural,
        Some(ProceduralEnvironment {
            pattern: Procedural::from_name("sky").unwrap(),
            width: 1024,
            height: 512,
        })
    );
    assert_eq!((env.location.line, env.location.column), (3, 30));
    assert_eq!(env.location.key, "render.environment.procedural");
    match &d.objects[1].reflection.as_ref().unwrap().source {
        EnvSourceDescription::Map(e) => {
            let p = e.procedural.expect("a pattern");
            assert_eq!((p.width, p.height), (64, 32));
            assert_eq!(
                p.pattern,
                Procedural::with_params(
                    "checker",
                    &[
                        ("squares_u", Param::Number(4.0)),
                        ("squares_v", Param::Number(2.0))
                    ]
                )
                .unwrap()
            );
        }
        other => panic!("{other:?}"),
    }

    let loaded = build(text).unwrap_or_else(|e| panic!("{e}"));
    let s = &loaded.scene;
    let bg = s.settings.environment.clone().unwrap();
    let env_of = |name: &str| match &object_named(s, name).materials[0]
        .reflection
        .as_ref()
        .unwrap()
        .source
    {
        EnvSource::Map(e) => e.clone(),
        other => panic!("{other:?}"),
    };
    // One sky, made once, for the background and the reflection.
    assert!(Arc::ptr_eq(&bg, &env_of("same")));
    let Environment::Sphere(c) = &*env_of("checker") else {
        panic!()
    };
    assert_eq!((c.width(), c.height()), (64, 32));
    // 4 × 2 squares: the texel at the top-left is in square (0, 1), color_b.
    assert_eq!(c.level(0).unwrap().texel(0, 0)[0], 0.1);
    assert_eq!(c.level(0).unwrap().texel(0, 31)[0], 0.9);
}

#[test]
fn procedural_environment_mistakes_name_line_and_column() {
    let cases: &[(&str, usize, usize, &str)] = &[
        (
            "environment = { procedural = \"skye\" }",
            2,
            30,
            "render.environment.procedural: unknown name \"skye\"; did you mean \"sky\"?",
        ),
        (
            "environment = { procedural = \"sky\", params = { sun_size = 90 } }",
            2,
            46,
            "render.environment.params: sky: sun_size = 90, must be in [0, 45]",
        ),
        (
            "environment = { procedural = \"sky\", params = { sun_colour = [9, 9, 9] } }",
            2,
            48,
            "\"sun_colour\": unknown key in render.environment.params (a sky texture); did you mean \"sun_color\"?",
        ),
        (
            "environment = { procedural = \"sky\", params = { sun_elevation = \"high\" } }",
            2,
            64,
            "render.environment.params.sun_elevation: expected a number or a colour",
        ),
        (
            "environment = { sphere = \"a.hdr\", procedural = \"sky\" }",
            2,
            35,
            "render.environment: give exactly one of cube, cross, sphere, cylinder and procedural",
        ),
        (
            "environment = { sphere = \"a.hdr\", size = 64 }",
            2,
            42,
            "render.environment.size: only a procedural environment has a size",
        ),
        (
            "environment = { cube = \"sky/\", params = { sun_size = 2 } }",
            2,
            41,
            "render.environment.params: only a procedural environment has params",
        ),
        (
            "environment = { procedural = \"sky\", color_space = \"srgb\" }",
            2,
            51,
            "render.environment.color_space: a procedural environment is linear already",
        ),
        (
            "environment = { procedural = \"sky\", size = [0, 4] }",
            2,
            45,
            "render.environment.size[0]: must be between 1 and 16384, found 0",
        ),
        (
            "environment = { procedural = 3 }",
            2,
            30,
            "render.environment.procedural: expected a string",
        ),
    ];
    let mut failures = Vec::new();
    for (line, want_line, want_column, needle) in cases {
        let text = format!("[render]\n{line}\n");
        match build(&text) {
            Err(e) => {
                let (_, l, c, m) = scene_error(e);
                if (l, c) != (*want_line, *want_column) || !m.contains(needle) {
                    failures.push(format!(
                        "{line}\n  got {l}:{c}: {m}\n  want {want_line}:{want_column}: {needle}"
                    ));
                }
            }
            Ok(_) => failures.push(format!("{line}: loaded")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));

    // Over the scene's texture limits: an error when the sky is made, at its name.
    let text = "[render]\ntexture_limits = { max_width = 512 }\n\n[[objects]]\nmesh = { shape = \"cube\" }\nreflection = { environment = { procedural = \"sky\" } }\n";
    let (_, l, c, m) = scene_error(build(text).unwrap_err());
    assert_eq!((l, c), (6, 45), "{m}");
    assert!(
        m.starts_with("objects[0].reflection.environment.procedural: cannot make the environment")
            && m.contains("1024x512"),
        "{m}"
    );
    // ... and within them with a size that fits.
    let text = text.replace("\"sky\" }", "\"sky\", size = [512, 256] }");
    assert!(build(&text).is_ok());
}

// ------------------------------------------------------------- rendered

const MIRROR: &str = r#"
[render]
width = 48
height = 48
environment = { procedural = "sky", size = [256, 128] }

[camera]
eye = [0, 0, 4]
target = [0, 0, 0]
fov = 40

[[objects]]
name = "mirror"
mesh = { shape = "uv_sphere", rings = 48, segments = 96 }
material = { kd = [0, 0, 0], ks = [0, 0, 0], ka = [0, 0, 0] }
reflection = { environment = { procedural = "sky", size = [256, 128] }, reflectivity = 1, combine = "mix" }
"#;

fn mirror_scene() -> Scene {
    build(MIRROR).unwrap_or_else(|e| panic!("{e}")).scene
}

#[test]
fn a_mirror_sphere_reflects_sky_above_and_ground_below() {
    let scene = mirror_scene();
    let frame = Renderer::new(2).unwrap().render(&scene).unwrap();
    let (zenith, horizon, ground, _) = sky_fields(Procedural::from_name("sky").unwrap());
    let px = |x: u32, y: u32| Vec3::from_slice(&frame.pixel(x, y)[..3]);
    // The sphere spans about ±13 pixels around the centre (24, 24).
    let top = px(24, 14);
    let bottom = px(24, 34);
    // Above, the reflected ray points high into the sky: between the
    // horizon and the zenith, and blue.
    assert!(top.z > top.x + 0.2 && top.z > top.y, "top {top}");
    for k in 0..3 {
        let (lo, hi) = (zenith[k].min(horizon[k]), zenith[k].max(horizon[k]));
        assert!(top[k] >= lo - 1e-3 && top[k] <= hi + 1e-3, "top {top}");
    }
    // Below, the ground: its colour, between 0.6 and 1 times it, red above blue.
    assert!(bottom.x > bottom.z, "bottom {bottom}");
    for k in 0..3 {
        assert!(
            bottom[k] >= 0.6 * ground[k] - 1e-3 && bottom[k] <= ground[k] + 1e-3,
            "bottom {bottom}"
        );
    }
    // The background behind: the sky seen along −z at the horizon's height.
    let corner = px(24, 0);
    assert!(corner.z > corner.x, "{corner}");
    assert_eq!(frame.pixel(0, 0)[3], 1.0);
}

#[test]
fn a_sky_scene_gives_the_same_bytes_twice_and_on_1_and_2_threads() {
    let scene = mirror_scene();
    let bits = |t: usize| {
        let f = Renderer::new(t).unwrap().render(&scene).unwrap();
        f.color
            .iter()
            .flat_map(|p| p.map(f32::to_bits))
            .collect::<Vec<u32>>()
    };
    let one = bits(1);
    assert_eq!(one, bits(1), "twice on one thread");
    assert_eq!(one, bits(2), "one and two threads");
    // The sky texture itself, rendered twice.
    let sky = Procedural::from_name("sky").unwrap();
    assert_eq!(sky.render(64, 32).unwrap(), sky.render(64, 32).unwrap());
}

#[test]
fn the_sky_example_loads_and_renders() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/sky.toml");
    let loaded = scene_file::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let mut scene = loaded.scene;
    assert!(matches!(
        scene.settings.environment.as_deref(),
        Some(Environment::Sphere(_))
    ));
    scene.settings.width = 64;
    scene.settings.height = 40;
    let frame = Renderer::new(2).unwrap().render(&scene).unwrap();
    assert!(frame.color.iter().all(|p| p.iter().all(|v| v.is_finite())));
}
