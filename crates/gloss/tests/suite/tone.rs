//! Exposure and tone mapping (conventions §3): each operator against its
//! published formula at known values within 1e-5 (f32 against the numbers
//! below, computed from
//! the formulas in f64 apart from this code), exposure in whole stops,
//! the identity keeping every byte, and an HDR background that `aces` no
//! longer clips.

use std::sync::Arc;

use gloss::{
    DisplayTransform, Encoding, Environment, Framebuffer, Renderer, Scene, Texture, ToneMap,
};

fn close(got: [f32; 3], want: [f64; 3], what: &str) {
    for k in 0..3 {
        assert!(
            (got[k] as f64 - want[k]).abs() < 1e-5,
            "{what}: channel {k} is {}, the formula gives {}",
            got[k],
            want[k]
        );
    }
}

#[test]
fn each_curve_matches_its_formula_at_known_values() {
    close(
        ToneMap::Reinhard.apply([1.0, 3.0, 0.0]),
        [0.5, 0.75, 0.0],
        "reinhard",
    );
    close(
        ToneMap::Reinhard.apply([-1.0, 1e30, 0.25]),
        [0.0, 1.0, 0.2],
        "reinhard edges",
    );
    // Hill's ACES fit.
    let aces: [([f32; 3], [f64; 3]); 4] = [
        ([0.18; 3], [0.1055912, 0.1055912, 0.1055902]),
        ([1.0; 3], [0.6191154, 0.6191154, 0.6191092]),
        ([10.0; 3], [0.9738218, 0.9738218, 0.9738121]),
        ([1.0, 0.5, 0.1], [0.6388707, 0.3838670, 0.0822001]),
    ];
    for (c, want) in aces {
        close(ToneMap::Aces.apply(c), want, &format!("aces {c:?}"));
    }
    // Wrensch's minimal AgX, then the 2.2 power.
    let agx: [([f32; 3], [f64; 3]); 4] = [
        ([0.18; 3], [0.2144674, 0.2145327, 0.2145367]),
        ([1.0; 3], [0.5899770, 0.5902072, 0.5902215]),
        ([10.0; 3], [0.9549186, 0.9553566, 0.9553839]),
        ([1.0, 0.5, 0.1], [0.6241500, 0.4390840, 0.1746965]),
    ];
    for (c, want) in agx {
        close(ToneMap::Agx.apply(c), want, &format!("agx {c:?}"));
    }
    for t in [
        ToneMap::None,
        ToneMap::Reinhard,
        ToneMap::Aces,
        ToneMap::Agx,
    ] {
        assert_eq!(t.apply([0.0; 3]), [0.0; 3], "{t:?} keeps black");
        // Monotonic along grey, into [0, 1].
        let mut last = -1.0;
        for k in 0..200 {
            let v = t.apply([k as f32 * 0.05; 3])[1];
            assert!(v >= last, "{t:?} at {}", k as f32 * 0.05);
            if t != ToneMap::None {
                assert!((0.0..=1.0).contains(&v), "{t:?}: {v}");
            }
            last = v;
        }
    }
}

#[test]
fn exposure_is_whole_stops_and_the_identity_keeps_the_bytes() {
    let frame = Framebuffer::new(3, 1, [0.1, 0.3, 0.02, 0.5]).unwrap();
    let plain = frame.to_rgba8(Encoding::Srgb);
    let identity = DisplayTransform::from(Encoding::Srgb);
    assert!(identity.is_identity());
    assert_eq!(frame.to_rgba8(identity), plain);
    let up = DisplayTransform {
        exposure: 1.0,
        ..identity
    };
    assert_eq!(up.scale(), 2.0);
    assert_eq!(up.apply([0.1, 0.3, 0.02, 0.5]), [0.2, 0.6, 0.04, 0.5]);
    let doubled = Framebuffer::new(3, 1, [0.2, 0.6, 0.04, 0.5]).unwrap();
    assert_eq!(frame.to_rgba8(up), doubled.to_rgba8(Encoding::Srgb));
    let down = DisplayTransform {
        exposure: -2.0,
        ..identity
    };
    assert_eq!(down.apply([1.0, 2.0, 4.0, 1.0]), [0.25, 0.5, 1.0, 1.0]);
}

#[test]
fn an_hdr_background_is_not_clipped_with_aces() {
    // A sky whose rows go from 0.5 to 16 (linear): without a curve every
    // row above 1 is 255; with aces each stays distinct and below 255.
    let (w, h) = (8u32, 64u32);
    let mut texels = Vec::new();
    for j in 0..h {
        let v = 0.5 * (32f32).powf(1.0 - j as f32 / (h - 1) as f32);
        for _ in 0..w {
            texels.extend_from_slice(&[v, v, v, 1.0]);
        }
    }
    let sky = Arc::new(Environment::Sphere(
        Texture::from_rgba_f32(w, h, &texels).unwrap(),
    ));
    let mut scene = Scene::default();
    scene.settings.width = 48;
    scene.settings.height = 48;
    scene.settings.environment = Some(sky);
    scene.camera.eye = glam::Vec3::new(0.0, 0.0, 1.0);
    scene.camera.target = glam::Vec3::new(0.0, 1.0, 1.0); // looking straight up the sky's gradient
    scene.camera.up = glam::Vec3::Z;
    let frame = Renderer::new(1).unwrap().render(&scene).unwrap();
    let bright = frame.color.iter().filter(|c| c[1] > 1.0).count();
    assert!(bright > 100, "the test needs values above 1: {bright}");
    let clipped = |t: DisplayTransform| {
        frame
            .to_rgba8(t)
            .chunks_exact(4)
            .zip(&frame.color)
            .filter(|(_, c)| c[1] > 1.0)
            .filter(|(p, _)| p[1] == 255)
            .count()
    };
    let none = DisplayTransform::from(Encoding::Srgb);
    assert_eq!(
        clipped(none),
        bright,
        "without a curve, every value above 1 is 255"
    );
    let aces = DisplayTransform {
        tone_map: ToneMap::Aces,
        ..none
    };
    assert_eq!(clipped(aces), 0, "aces keeps the bright sky below white");
    // And it keeps its gradient: more distinct bytes than without.
    let distinct = |t: DisplayTransform| {
        let mut v: Vec<u8> = frame.to_rgba8(t).chunks_exact(4).map(|p| p[1]).collect();
        v.sort();
        v.dedup();
        v.len()
    };
    assert!(
        distinct(aces) > distinct(none),
        "{} vs {}",
        distinct(aces),
        distinct(none)
    );
}

#[test]
fn the_scene_file_keys() {
    let parse = |text: &str| {
        gloss::scene_file::parse(
            text,
            gloss::scene_file::Format::Toml,
            std::path::Path::new("t.toml"),
        )
    };
    let d =
        parse("[render]\nexposure = -1.5\ntone_map = \"agx\"\ntone_map_floats = true\n").unwrap();
    let t = d.settings.display();
    assert_eq!(
        (t.exposure, t.tone_map, t.floats_too),
        (-1.5, ToneMap::Agx, true)
    );
    let d = parse("[render]\n").unwrap();
    assert!(
        d.settings.display().is_identity(),
        "the defaults keep existing pictures' bytes"
    );
    for (text, part) in [
        (
            "[render]\ntone_map = \"filmic\"\n",
            "unknown value \"filmic\"",
        ),
        (
            "[render]\nexposure = 100\n",
            "must be between -64 and 64 stops",
        ),
        ("[render]\nexposure = nan\n", "must be a finite number"),
        ("[render]\ntone_map_floats = 1\n", "tone_map_floats"),
    ] {
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains(part), "{text}: {e}");
    }
}

#[test]
fn float_output_is_the_linear_frame_unless_asked() {
    use gloss::output::{encode, Format};
    let frame = Framebuffer::new(4, 2, [0.1, 0.3, 2.5, 1.0]).unwrap();
    let doubled = Framebuffer::new(4, 2, [0.2, 0.6, 5.0, 1.0]).unwrap();
    let up = DisplayTransform {
        exposure: 1.0,
        ..DisplayTransform::from(Encoding::Srgb)
    };
    for format in [Format::Exr, Format::Hdr] {
        let linear = encode(&frame, format, Encoding::Srgb).unwrap();
        assert_eq!(
            encode(&frame, format, up).unwrap(),
            linear,
            "{format:?}: unmapped by default"
        );
        let asked = DisplayTransform {
            floats_too: true,
            ..up
        };
        assert_eq!(
            encode(&frame, format, asked).unwrap(),
            encode(&doubled, format, Encoding::Srgb).unwrap(),
            "{format:?}: exposed when asked"
        );
    }
}
