//! `gloss trace` end to end: the bytes it reports are those of the PNG
//! `gloss render` writes with the same options (at its default 4 samples,
//! and with overrides), its text names the steps with their formulas, its
//! JSON has the documented keys, and mistakes are errors.

mod common;

use common::{assert_fails_naming, gloss, stderr, stdout};
use serde_json::Value;

fn ok(args: &[&str]) -> String {
    let o = gloss(args);
    assert!(
        o.status.success(),
        "gloss {}: {}",
        args.join(" "),
        stderr(&o)
    );
    stdout(&o)
}

const SIZE: [&str; 4] = ["--size", "96x72", "--threads", "2"];

/// The PNG of `gloss render ARGS`, and the JSON traces of `pixels` with
/// the same ARGS.
fn render_and_trace(test: &str, args: &[&str], pixels: &[(u32, u32)]) -> (Vec<u8>, Vec<Value>) {
    let dir = common::temp_dir("trace", test);
    let png = dir.join("f.png");
    let mut r = vec!["render", "-o", png.to_str().unwrap()];
    r.extend_from_slice(&SIZE);
    r.extend_from_slice(args);
    ok(&r);
    let spelled: Vec<String> = pixels.iter().map(|(x, y)| format!("{x},{y}")).collect();
    let mut t = vec!["trace", "--json"];
    t.extend_from_slice(&SIZE);
    t.extend_from_slice(args);
    for p in &spelled {
        t.extend_from_slice(&["--pixel", p]);
    }
    let json: Value = serde_json::from_str(&ok(&t)).expect("JSON");
    let traces = match json {
        Value::Array(all) => all,
        one => vec![one],
    };
    (common::rgba(&png), traces)
}

fn bytes(t: &Value) -> Vec<u8> {
    t["display"]["bytes"]
        .as_array()
        .expect("bytes")
        .iter()
        .map(|b| b.as_u64().unwrap() as u8)
        .collect()
}

#[test]
fn the_traced_bytes_are_the_rendered_pngs() {
    let pixels: Vec<(u32, u32)> = (0..24).map(|k| ((k * 37) % 96, (k * 23) % 72)).collect();
    for args in [
        &[][..],
        &["--shading", "gouraud"][..],
        &["--shading", "constant", "--samples", "1"][..],
        &[
            "--exposure",
            "1",
            "--tone-map",
            "aces",
            "--supersample",
            "2",
        ][..],
    ] {
        let (png, traces) = render_and_trace(&args.join("_"), args, &pixels);
        assert_eq!(traces.len(), pixels.len());
        for (&(x, y), t) in pixels.iter().zip(&traces) {
            let at = ((y * 96 + x) * 4) as usize;
            assert_eq!(bytes(t), png[at..at + 4], "{args:?}: pixel ({x}, {y})");
            assert_eq!(t["pixel"], serde_json::json!([x, y]));
        }
    }
}

#[test]
fn the_default_is_gloss_renders_four_samples_and_the_json_has_its_keys() {
    let (_, traces) = render_and_trace("keys", &[], &[(48, 36)]);
    let t = &traces[0];
    assert_eq!(t["samples"].as_array().unwrap().len(), 4);
    for key in [
        "pixel",
        "size",
        "samples",
        "fragments",
        "resolved",
        "layers",
        "linear",
        "display",
        "subpixels",
    ] {
        assert!(t.get(key).is_some(), "no '{key}'");
    }
    let surface = &t["fragments"][0]["surface"];
    assert_eq!(surface["object_name"], "teapot");
    assert_eq!(surface["vertices"].as_array().unwrap().len(), 3);
    assert!(surface["phong"]["lights"].as_array().is_some());
}

#[test]
fn the_text_names_each_step_with_its_formula() {
    let mut args = vec!["trace", "--pixel", "48,36", "--shading", "gouraud"];
    args.extend_from_slice(&SIZE);
    let text = ok(&args);
    for needle in [
        "pixel (48, 36) of a 96×72 frame",
        "visibility: 4 samples",
        "Gouraud shading: the model at each corner",
        "the scanline form",
        "Ia",
        "Ib",
        "Ip",
        "kd·Il·max(N·L, 0)",
        "bytes",
    ] {
        assert!(text.contains(needle), "no '{needle}' in\n{text}");
    }
}

#[test]
fn mistakes_are_errors() {
    let mut outside = vec!["trace", "--pixel", "96,0"];
    outside.extend_from_slice(&SIZE);
    let o = gloss(&outside);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_fails_naming(&o, "outside the 96x72 frame");
    let o = gloss(&["trace", "--pixel", "1,2,3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is not a pixel X,Y"), "{}", stderr(&o));
    let o = gloss(&["trace"]);
    assert_eq!(o.status.code(), Some(2), "--pixel is required");
    let o = gloss(&["trace", "no-such-scene.toml", "--pixel", "0,0"]);
    assert_fails_naming(&o, "no-such-scene.toml");
}
