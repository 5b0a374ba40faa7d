//! Getting the scene a command works on: a scene file (TOML or JSON, through
//! the library's loader), a model file alone (OBJ or glTF: framed by a
//! default camera and lit by default lights) or, without one, the built-in
//! default scene. Warnings are returned, never printed here.

use std::path::{Path, PathBuf};

use glam::Vec3;
use gloss::scene_file::{self, MeshSource};
use gloss::{Camera, Projection};
use gloss::{Error, Result, Scene};

use crate::args::Size;

/// The default scene's size when no `--size` is given.
pub const DEFAULT_SIZE: Size = Size {
    width: 800,
    height: 600,
};

/// A scene and where each object's mesh came from.
pub struct Loaded {
    pub scene: Scene,
    pub warnings: Vec<String>,
    /// One entry per object of `scene`: its mesh source, in words.
    pub mesh_sources: Vec<String>,
    /// The scene file, `None` for the default scene.
    pub path: Option<PathBuf>,
}

/// Loads `path` (or the default scene at `size`, default 800×600); `size`
/// overrides a scene file's own size.
pub fn load(path: Option<&Path>, size: Option<Size>) -> Result<Loaded> {
    load_with(path, size, None)
}

/// As [`load`]; `max_texture_side` overrides the width and height of the
/// scene's `texture_limits` before any image is decoded.
pub fn load_with(
    path: Option<&Path>,
    size: Option<Size>,
    max_texture_side: Option<u32>,
) -> Result<Loaded> {
    let Some(path) = path else {
        let s = size.unwrap_or(DEFAULT_SIZE);
        let scene = gloss::default_scene(s.width, s.height)?;
        let mesh_sources = scene
            .objects
            .iter()
            .map(|o| format!("built-in ({})", o.mesh.name))
            .collect();
        return Ok(Loaded {
            scene,
            warnings: Vec::new(),
            mesh_sources,
            path: None,
        });
    };
    if model_kind(path).is_some() {
        return load_model(path, size, max_texture_side);
    }
    let meta = std::fs::metadata(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    if meta.is_dir() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "is a folder, not a scene file",
            ),
        });
    }
    if meta.len() > scene_file::MAX_SCENE_FILE_BYTES {
        return Err(Error::Limit(format!(
            "{}: a scene file may be at most {} bytes, this one is {}",
            path.display(),
            scene_file::MAX_SCENE_FILE_BYTES,
            meta.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| Error::Scene {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        message: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })?;
    let mut desc = scene_file::parse(&text, scene_file::Format::from_path(path), path)?;
    if let Some(side) = max_texture_side {
        desc.texture_limits.max_width = side;
        desc.texture_limits.max_height = side;
    }
    let described: Vec<String> = desc
        .objects
        .iter()
        .map(|o| describe_source(&o.mesh))
        .collect();
    let loaded = desc.build()?;
    let mesh_sources = loaded
        .sources
        .iter()
        .map(|i| described.get(*i).cloned().unwrap_or_default())
        .collect();
    let mut scene = loaded.scene;
    if let Some(s) = size {
        scene.settings.width = s.width;
        scene.settings.height = s.height;
    }
    Ok(Loaded {
        scene,
        warnings: loaded.warnings,
        mesh_sources,
        path: Some(path.to_path_buf()),
    })
}

/// A mesh source in words, for `gloss info`.
fn describe_source(m: &MeshSource) -> String {
    match m {
        MeshSource::File(p) => p.display().to_string(),
        MeshSource::Gltf(p) => format!("{} (glTF)", p.display()),
        MeshSource::Shape(shape) => format!("shape {shape:?}"),
    }
}

/// `Some(true)` for a glTF file (`.gltf`, `.glb`), `Some(false)` for an
/// OBJ file, by the extension (any case); `None` for anything else (a
/// scene file).
pub fn model_kind(path: &Path) -> Option<bool> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "gltf" | "glb" => Some(true),
        "obj" => Some(false),
        _ => None,
    }
}

/// The lights of a model shown alone: some ambient, a key light from
/// above, front and left, a weaker fill from the right and behind.
const MODEL_SCENE: &str = r#"
[[lights]]
type = "ambient"
intensity = 0.25

[[lights]]
type = "directional"
direction = [0.5, -1, -0.7]
intensity = 0.8

[[lights]]
type = "directional"
direction = [-0.6, -0.3, 0.8]
intensity = 0.3

[[objects]]
mesh = { shape = "cube" }
"#;

/// A model file alone: its objects (an OBJ's MTL materials, a glTF's
/// node hierarchy, materials and maps) under default lights, framed by a
/// perspective camera that looks at the middle of their bounds from the
/// front, a little above and to the right, with the whole bounding sphere
/// in view.
fn load_model(path: &Path, size: Option<Size>, max_texture_side: Option<u32>) -> Result<Loaded> {
    let meta = std::fs::metadata(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    if !meta.is_file() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"),
        });
    }
    let gltf = model_kind(path) == Some(true);
    // The template is checked by the library like any scene; only its one
    // object's mesh is replaced by the model (so no path needs escaping).
    let virtual_file = path.with_extension("model.toml");
    let mut desc = scene_file::parse(MODEL_SCENE, scene_file::Format::Toml, &virtual_file)?;
    if let Some(side) = max_texture_side {
        desc.texture_limits.max_width = side;
        desc.texture_limits.max_height = side;
    }
    let s = size.unwrap_or(DEFAULT_SIZE);
    desc.settings.width = s.width;
    desc.settings.height = s.height;
    let source = if gltf {
        MeshSource::Gltf(path.to_path_buf())
    } else {
        MeshSource::File(path.to_path_buf())
    };
    let described = describe_source(&source);
    if let Some(o) = desc.objects.first_mut() {
        o.mesh = source;
        o.name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "model".into());
    }
    let loaded = desc.build().map_err(|e| match e {
        // The template's position means nothing to the user: keep the
        // loader's message, which names the model file.
        Error::Scene { message, .. } => Error::Invalid {
            what: "model",
            message: message
                .split_once(": cannot load the ")
                .and_then(|(_, rest)| rest.split_once(": "))
                .map(|(_, inner)| inner.to_string())
                .unwrap_or(message),
        },
        other => other,
    })?;
    let mut scene = loaded.scene;
    scene.camera = frame_camera(&scene, s.width as f32 / s.height as f32);
    let mesh_sources = vec![described; scene.objects.len()];
    // The template's key path means nothing to the user either.
    let warnings = loaded
        .warnings
        .into_iter()
        .map(|w| match w.strip_prefix("objects[0].mesh: ") {
            Some(rest) => rest.to_string(),
            None => w,
        })
        .collect();
    Ok(Loaded {
        scene,
        warnings,
        mesh_sources,
        path: Some(path.to_path_buf()),
    })
}

/// A camera that sees every object of `scene` (their world bounds' sphere
/// fits the vertical and the horizontal field of view).
pub fn frame_camera(scene: &Scene, aspect: f32) -> Camera {
    let mut bounds: Option<(Vec3, Vec3)> = None;
    for o in &scene.objects {
        for p in &o.mesh.positions {
            let w = o.world_from_object.transform_point3(*p);
            if !w.is_finite() {
                continue;
            }
            bounds = Some(match bounds {
                None => (w, w),
                Some((a, b)) => (a.min(w), b.max(w)),
            });
        }
    }
    let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    let fov_y: f32 = 40.0;
    let half_y = (fov_y.to_radians() * 0.5).tan();
    let half = half_y.min(half_y * aspect).atan();
    let distance = radius / half.sin() * 1.05;
    let dir = Vec3::new(0.45, 0.35, 1.0).normalize();
    Camera {
        eye: centre + dir * distance,
        target: centre,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: fov_y },
        near: (distance - radius * 1.5).max(distance * 1e-3),
        far: distance + radius * 1.5,
    }
}

/// Prints each warning as `warning: …` on stderr.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
