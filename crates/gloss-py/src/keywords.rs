//! The keywords of `gloss.render` and `Scene.replace` (width, shading,
//! filter, …), each checked exactly as the scene file checks its key, by
//! parsing a tiny scene around the value. Every complaint is an
//! `ArgumentError` whose `what` is the keyword (docs/python.md, "Errors").

use std::path::Path;

use gloss::scene_file::{self, Format, SceneDescription};
use gloss::{Encoding, MagFilter, MinFilter, Shading};
use pyo3::prelude::*;

use crate::errors::{argument_error, key_of};

/// Parses `text` (a JSON scene around the value of keyword `name` of
/// `func`); an error is the keyword's, without the stub's key path.
fn parse(func: &str, name: &str, text: &str) -> PyResult<SceneDescription> {
    scene_file::parse(text, Format::Json, Path::new("<python>")).map_err(|e| {
        let message = match e {
            gloss::Error::Scene { message, .. } => message,
            other => other.to_string(),
        };
        let complaint = match key_of(&message) {
            Some(k) => message[k.len() + 2..].to_string(),
            None => message,
        };
        argument_error(name, format!("{func}: {name}: {complaint}"))
    })
}

/// A key of the `[render]` table, given as JSON text.
pub fn render_setting(func: &str, name: &str, json: &str) -> PyResult<gloss::RenderSettings> {
    let text = format!(r#"{{"render": {{"{name}": {json}}}}}"#);
    Ok(parse(func, name, &text)?.settings)
}

/// `width` or `height`: 1 ..= the largest side.
pub fn side(func: &str, name: &str, json: &str) -> PyResult<u32> {
    let s = render_setting(func, name, json)?;
    Ok(if name == "width" { s.width } else { s.height })
}

/// `threads`: 0 (one per core) ..= the most the library accepts.
pub fn threads(func: &str, json: &str) -> PyResult<usize> {
    Ok(render_setting(func, "threads", json)?.threads)
}

/// `time_limit`: seconds, more than 0 and at most a week (as `gloss
/// --time-limit`); not a scene key, so checked here.
pub fn time_limit(func: &str, seconds: f64) -> PyResult<std::time::Duration> {
    gloss_batch::job::seconds(seconds).map_err(|m| {
        argument_error(
            "time_limit",
            format!("{func}: time_limit={seconds}: seconds, {m}"),
        )
    })
}

/// `encoding`: "srgb" or "linear".
pub fn encoding(func: &str, json: &str) -> PyResult<Encoding> {
    Ok(render_setting(func, "encoding", json)?.encoding)
}

/// `background`: a grey level or an RGB(A) colour.
pub fn background(func: &str, json: &str) -> PyResult<[f32; 4]> {
    Ok(render_setting(func, "background", json)?.background)
}

/// `shading`: an object key, so it is checked on an object.
pub fn shading(func: &str, json: &str) -> PyResult<Shading> {
    let text = format!(r#"{{"objects": [{{"mesh": {{"shape": "cube"}}, "shading": {json}}}]}}"#);
    Ok(parse(func, "shading", &text)?.objects.remove(0).shading)
}

/// `filter`: a filter name of the scene file's `filter` key.
pub fn filter(func: &str, name: &str) -> PyResult<(MinFilter, Option<MagFilter>)> {
    scene_file::filter_from_name(name).map_err(|e| {
        let message = match e {
            gloss::Error::Invalid { message, .. } => message,
            other => other.to_string(),
        };
        argument_error("filter", format!("{func}: filter: {message}"))
    })
}

/// `max_anisotropy`: a texture key, so it is checked on a texture.
pub fn max_anisotropy(func: &str, json: &str) -> PyResult<f32> {
    let text = format!(
        r#"{{"objects": [{{"mesh": {{"shape": "plane"}}, "texture": {{"procedural": "checker", "size": 1, "max_anisotropy": {json}}}}}]}}"#
    );
    let texture = parse(func, "max_anisotropy", &text)?
        .objects
        .remove(0)
        .texture;
    Ok(texture.map_or(1.0, |t| t.sampler.max_anisotropy))
}

/// `shadows`: a light key (a boolean), so it is checked on a light.
pub fn shadows(func: &str, json: &str) -> PyResult<bool> {
    let text = format!(
        r#"{{"lights": [{{"type": "directional", "direction": [0, -1, 0], "shadows": {json}}}]}}"#
    );
    let lights = parse(func, "shadows", &text)?.lights;
    Ok(matches!(
        lights.first(),
        Some(gloss::Light::Directional {
            shadow: Some(_),
            ..
        })
    ))
}
