//! # gloss-web — Gloss in WebAssembly, for the browser lab
//!
//! The page (`web/`, docs/lab.md) keeps its scene as a scene document (a
//! JSON object with the keys of a scene file, docs/scene-format.md) and
//! hands its TOML text to a [`Lab`] in a Web Worker; the lab renders it
//! with the same library and the same rules as `gloss render`, so the
//! page's pixels are the command line's bytes. Files the page was given
//! (dropped models, their MTL and textures, images) live in the lab's
//! memory and are read through the library's resolver, by the names the
//! scene uses.
//!
//! Every function here is plain Rust over strings and bytes, so the
//! native tests (`tests/lab.rs`) check exactly what the page calls; the
//! `#[wasm_bindgen]` attributes only export them, turning an `Err` into a
//! JavaScript exception whose message is the library's error (file, line
//! and key).

// No unsafe code here: every unsafe block of the project is in the library
// (and one each in the command and the Python binding), listed in
// docs/robustness.md ("Guarantees"). Forbidden where the native tests
// build this same source; for wasm32 `#[wasm_bindgen]` expands to its own
// unsafe glue (the ABI shims), which is wasm-bindgen's, not ours.
#![cfg_attr(not(target_arch = "wasm32"), forbid(unsafe_code))]

use std::path::Path;

use gloss::resolve::{Memory, Sandbox};
use gloss::scene_file::{self, Format};
use gloss::{Encoding, PassKind, RenderSettings, Renderer, Scene};
use wasm_bindgen::prelude::*;

/// The name the page's scene goes by in messages (`lab.toml:3:9: …`) and
/// the folder its file names start from (the lab's memory root).
pub const SCENE_NAME: &str = "lab.toml";

/// The built-in scene as a scene file (docs/examples/teapot.toml: the same
/// bytes as `gloss render` with no scene), the lab's starting scene.
pub const DEFAULT_SCENE: &str = include_str!("../../../docs/examples/teapot.toml");

/// An error for the page: the library's message, as `gloss` prints it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabError(pub String);

impl std::fmt::Display for LabError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<gloss::Error> for LabError {
    fn from(e: gloss::Error) -> LabError {
        LabError(e.to_string())
    }
}

impl From<LabError> for JsValue {
    fn from(e: LabError) -> JsValue {
        JsError::new(&e.0).into()
    }
}

/// What the lab's functions return: a value, or the message of what is
/// wrong.
pub type LabResult<T> = std::result::Result<T, LabError>;

/// A rendered picture: 8-bit RGBA rows, top row first, as `gloss render`
/// writes them to a PNG (the scene's exposure, tone curve and encoding).
#[wasm_bindgen]
#[derive(Debug, Clone)]
pub struct Picture {
    width: u32,
    height: u32,
    rgba: Vec<u8>,
    warnings: Vec<String>,
}

#[wasm_bindgen]
impl Picture {
    /// Width in pixels.
    #[wasm_bindgen(getter)]
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    #[wasm_bindgen(getter)]
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The pixels, width × height × 4 bytes (a copy).
    pub fn rgba(&self) -> Vec<u8> {
        self.rgba.clone()
    }
    /// The scene's warnings (what loaded with a problem), one per entry.
    pub fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }
}

impl Picture {
    /// The pixels, borrowed.
    pub fn bytes(&self) -> &[u8] {
        &self.rgba
    }
}

/// A pixel's trace, as JSON and as the text `gloss trace` prints.
#[wasm_bindgen]
#[derive(Debug, Clone)]
pub struct Trace {
    json: String,
    text: String,
}

#[wasm_bindgen]
impl Trace {
    /// The data of `gloss trace --json`.
    pub fn json(&self) -> String {
        self.json.clone()
    }
    /// The text of `gloss trace`.
    pub fn text(&self) -> String {
        self.text.clone()
    }
}

/// The lab: the files the page was given, and the renderer.
#[wasm_bindgen]
#[derive(Default)]
pub struct Lab {
    files: Memory,
}

#[wasm_bindgen]
impl Lab {
    /// A lab with no files.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Lab {
        Lab::default()
    }

    /// Adds (or replaces) the file `name` (a path relative to the scene:
    /// `"spot.obj"`, `"textures/brick.png"`) with its bytes.
    pub fn add_file(&mut self, name: &str, bytes: &[u8]) {
        self.files.insert(name, bytes.to_vec());
    }

    /// Forgets every file.
    pub fn clear_files(&mut self) {
        self.files = Memory::new();
    }

    /// The names of the files held, in order.
    pub fn file_names(&self) -> Vec<String> {
        self.files
            .paths()
            .map(|p| p.to_string_lossy().into_owned())
            .collect()
    }

    /// Renders the scene file `scene` (TOML text) as `gloss render` would:
    /// with 4 samples unless it says otherwise, one thread.
    pub fn render(&self, scene: &str) -> LabResult<Picture> {
        let (scene, warnings) = self.load(scene)?;
        let frame = renderer()?.render(&scene)?;
        Ok(Picture {
            width: frame.width(),
            height: frame.height(),
            rgba: frame.to_rgba8(scene.settings.display()),
            warnings,
        })
    }

    /// One diagnostic pass of the scene (docs/passes.md), as `gloss render
    /// --pass NAME` writes it to a PNG (the viewable values, linear bytes).
    pub fn render_pass(&self, scene: &str, pass: &str) -> LabResult<Picture> {
        let kind = PassKind::from_name(pass).ok_or_else(|| {
            let names: Vec<&str> = PassKind::ALL.iter().map(|p| p.name()).collect();
            LabError(format!(
                "unknown pass \"{pass}\" (the passes: {})",
                names.join(", ")
            ))
        })?;
        let (scene, warnings) = self.load(scene)?;
        let mut images = renderer()?.passes(&scene, &[kind])?;
        let image = images.remove(0).display();
        Ok(Picture {
            width: image.width(),
            height: image.height(),
            rgba: image.to_rgba8(Encoding::Linear),
            warnings,
        })
    }

    /// The trace of pixel (`x`, `y`) (docs/trace.md), traced once and
    /// given both ways: the data of `gloss trace --json` and its text.
    pub fn trace(&self, scene: &str, x: u32, y: u32) -> LabResult<Trace> {
        let (scene, _) = self.load(scene)?;
        let trace = renderer()?.trace(&scene, x, y)?;
        Ok(Trace {
            json: trace.to_json(),
            text: trace.to_text(),
        })
    }

    /// A scene file (TOML) that shows the model file `name` (one of the
    /// lab's files: OBJ, glTF or GLB) as `gloss render MODEL` does: a
    /// camera framing it, the default lights, at `width` × `height`.
    pub fn model_scene(&self, name: &str, width: u32, height: u32) -> LabResult<String> {
        let limits = gloss::Limits {
            max_width: MAX_TEXTURE_SIDE,
            max_height: MAX_TEXTURE_SIDE,
            max_bytes: MAX_TEXTURE_BYTES,
            ..gloss::Limits::default()
        };
        Ok(scene_file::model_scene_toml(
            &self.files,
            Path::new(name),
            width,
            height,
            limits,
        )?)
    }

    /// The camera that frames the scene's objects from `azimuth` degrees
    /// around and `elevation` degrees up (the three-quarter view is 35,
    /// 25), as JSON `{ "eye": [..], "target": [..], "up": [..], "fov": f,
    /// "near": n, "far": f }`.
    pub fn framed_camera(&self, scene: &str, azimuth: f32, elevation: f32) -> LabResult<String> {
        let (scene, _) = self.load(scene)?;
        let s = &scene.settings;
        let framing = gloss::Framing {
            azimuth_deg: azimuth,
            elevation_deg: elevation,
            ..gloss::Framing::default()
        };
        let camera = scene.frame(s.width as f32 / s.height.max(1) as f32, &framing);
        let fov = match camera.projection {
            gloss::Projection::Perspective { fov_y_deg } => fov_y_deg,
            gloss::Projection::Orthographic { .. } => framing.fov_y_deg,
        };
        Ok(serde_json::json!({
            "eye": camera.eye.to_array(),
            "target": camera.target.to_array(),
            "up": camera.up.to_array(),
            "fov": fov,
            "near": camera.near,
            "far": camera.far,
        })
        .to_string())
    }
}

/// The most bytes one texture (its decoded image, and separately its mip
/// chain) may take in the lab, and its largest side: a WebAssembly module
/// has 4 GiB of memory at most, and running out of it cannot be caught, so
/// the lab refuses sooner than the command line (whose defaults are 1 GiB
/// and 16384). A scene's own `texture_limits` may lower these, not raise
/// them.
pub const MAX_TEXTURE_BYTES: u64 = 128 << 20;
/// See [`MAX_TEXTURE_BYTES`].
pub const MAX_TEXTURE_SIDE: u32 = 4096;
/// The lab's memory budget of a whole scene (docs/robustness.md,
/// "Budgets"): 1 GiB, where the command's default is 4 GiB, since a
/// WebAssembly module has 4 GiB at most and the page's own copies of the
/// files and pictures share it. A scene's own `memory_limit` may lower it,
/// not raise it.
pub const MAX_MEMORY: u64 = 1 << 30;
/// The most pixels a frame may have in the lab, counting supersampling's
/// enlarged frame: 4096 × 4096 (the command line allows 2^26).
pub const MAX_FRAME_PIXELS: u64 = 4096 * 4096;

impl Lab {
    /// Parses, checks and builds `text` with the lab's files under the
    /// lab's memory limits, then gives it `gloss render`'s sample default.
    fn load(&self, text: &str) -> LabResult<(Scene, Vec<String>)> {
        let mut desc =
            scene_file::parse_within(text, Format::Toml, Path::new(SCENE_NAME), MAX_MEMORY)?;
        desc.memory_limit = desc.memory_limit.min(MAX_MEMORY);
        let s = &desc.settings;
        let k = s.supersample.max(1) as u64;
        let pixels = s.width as u64 * s.height as u64 * k * k;
        if pixels > MAX_FRAME_PIXELS {
            let enlarged = if k > 1 {
                format!(" x {k}²")
            } else {
                String::new()
            };
            return Err(LabError(format!(
                "{SCENE_NAME}: render: the lab draws frames of up to {MAX_FRAME_PIXELS} pixels \
                 (4096 x 4096: a WebAssembly page has at most 4 GiB of memory), and this one \
                 is {} x {}{enlarged} = {pixels} (`gloss render` draws it)",
                s.width, s.height
            )));
        }
        let limits = &mut desc.texture_limits;
        limits.max_bytes = limits.max_bytes.min(MAX_TEXTURE_BYTES);
        limits.max_width = limits.max_width.min(MAX_TEXTURE_SIDE);
        limits.max_height = limits.max_height.min(MAX_TEXTURE_SIDE);
        // Only the lab's own files, named inside the scene's folder (a
        // scene from the page or a drop is untrusted): docs/robustness.md.
        let loaded = desc.build_in(&Sandbox::new(&self.files, ""))?;
        let mut scene = loaded.scene;
        if scene.settings.samples == 0 {
            scene.settings.samples = RenderSettings::DEFAULT_PICTURE_SAMPLES;
        }
        Ok((scene, loaded.warnings))
    }
}

/// One thread: the page runs the lab in a Web Worker, off its main thread.
fn renderer() -> LabResult<Renderer> {
    Ok(Renderer::new(1)?)
}

/// The built-in scene as TOML text ([`DEFAULT_SCENE`]).
#[wasm_bindgen]
pub fn default_scene() -> String {
    DEFAULT_SCENE.to_string()
}

/// A scene file's TOML text as a JSON document with the same keys, for the
/// page to edit; the error names the line and column.
#[wasm_bindgen]
pub fn toml_to_json(text: &str) -> LabResult<String> {
    // The library's own size and syntax check, so the message is the one
    // `gloss render` prints (`lab.toml:2:9: TOML syntax error: …`).
    scene_file::check_syntax(text, Format::Toml, Path::new(SCENE_NAME))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| LabError(format!("{SCENE_NAME}: {}", e.message())))?;
    serde_json::to_string(&table).map_err(|e| LabError(e.to_string()))
}

/// A JSON scene document as TOML text (what "download scene" saves).
#[wasm_bindgen]
pub fn json_to_toml(json: &str) -> LabResult<String> {
    let value: serde_json::Value =
        serde_json::from_str(json).map_err(|e| LabError(format!("scene document: {e}")))?;
    let table: toml::Table =
        serde_json::from_value(value).map_err(|e| LabError(format!("scene document: {e}")))?;
    toml::to_string(&table).map_err(|e| LabError(format!("scene document: {e}")))
}

/// The words the scene file accepts for the page's choices, as JSON:
/// shapes, shadings, lighting models, procedural textures, filters, wraps,
/// S-surfaces, O-mappings, passes, tone maps, combine modes, environment
/// kinds and cube face naming schemes.
#[wasm_bindgen]
pub fn vocabulary() -> String {
    use gloss::scene_file::words;
    fn names<T>(table: &[(&str, T)]) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for (w, _) in table {
            if !out.iter().any(|o| o == w) {
                out.push((*w).to_string());
            }
        }
        out
    }
    let filters: Vec<&str> = scene_file::FILTERS.iter().map(|f| f.0).collect();
    let passes: Vec<&str> = PassKind::ALL.iter().map(|p| p.name()).collect();
    serde_json::json!({
        "shapes": ["teapot", "uv_sphere", "icosphere", "cube", "cylinder", "cone", "torus", "plane"],
        "shadings": ["constant", "gouraud", "phong"],
        "lighting_models": names(words::LIGHTING_MODELS),
        "procedurals": gloss::procedural::NAMES,
        "filters": filters,
        "mag_filters": names(words::MAG_FILTERS),
        "wraps": names(words::WRAPS),
        "surfaces": names(words::SURFACES),
        "o_mappings": names(words::O_MAPPINGS),
        "passes": passes,
        "tone_maps": names(words::TONE_MAPS),
        "combines": names(words::COMBINES),
        "bump_spaces": names(words::BUMP_SPACES),
        "environments": ["cube", "cross", "sphere", "cylinder", "procedural"],
        "environment_procedurals": gloss::procedural::NAMES,
    })
    .to_string()
}

/// The library's version, for the page's footer.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}
