//! Getting the scene a command works on: a scene file (TOML or JSON, through
//! the library's loader), a model file alone (OBJ or glTF: framed by a
//! default camera and lit by default lights) or, without one, the built-in
//! default scene. Warnings are returned, never printed here.

use std::path::{Path, PathBuf};

use gloss::resolve::Resolver;
use gloss::scene_file::{self, MeshSource};
use gloss::{Error, Result, Scene};

use crate::args::Size;
use gloss::scene_file::edit::{self as scene_edit, Edit};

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

/// What a command may change of a scene as it is loaded.
#[derive(Clone, Copy, Debug, Default)]
pub struct LoadOptions<'a> {
    /// The frame's size, overriding a scene file's (the default scene's
    /// and a model's default: 800×600).
    pub size: Option<Size>,
    /// The width and height of the scene's `texture_limits`, set before any
    /// image is decoded.
    pub max_texture_side: Option<u32>,
    /// Every object's crease angle.
    pub crease_deg: Option<f32>,
    /// The memory budget (`--memory-limit`), overriding the scene's
    /// `[render] memory_limit`; it bounds the scene's parse too.
    pub memory_limit: Option<u64>,
    /// Read images only to their headers (`Limits::headers_only`): for
    /// `gloss info`, which describes textures without their texels.
    pub headers_only: bool,
    /// Keys of the scene file set from the command line (`--vary`), before
    /// it is checked: only for a scene file (an error for the built-in
    /// scene and for a model alone, which have no keys).
    pub edits: &'a [Edit],
}

/// Loads `path` (or the default scene) with `options`, reading every file
/// through `files`.
pub fn load_with(
    path: Option<&Path>,
    options: &LoadOptions,
    files: &dyn Resolver,
) -> Result<Loaded> {
    let LoadOptions { size, edits, .. } = *options;
    if let Some(e) = edits.first() {
        scene_edit::check_has_keys(path, e)?;
    }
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
    if scene_file::is_model_file(path) {
        return load_model(path, options, files);
    }
    check_scene_extension(path)?;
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
    let text = scene_file::read_text(files, path)?;
    let format = scene_file::Format::from_path(path);
    if !edits.is_empty() {
        return scene_edit::load(&text, format, path, edits, |text, format| {
            build(path, text, format, options, files)
        });
    }
    build(path, &text, format, options, files)
}

/// A scene file's `text` (in `format`), parsed, changed by `options` and
/// built with every file it names read through `files`.
fn build(
    path: &Path,
    text: &str,
    format: scene_file::Format,
    options: &LoadOptions,
    files: &dyn Resolver,
) -> Result<Loaded> {
    let LoadOptions {
        size,
        max_texture_side,
        crease_deg,
        headers_only,
        memory_limit,
        ..
    } = *options;
    let limit = memory_limit.unwrap_or(gloss::limit::DEFAULT_MEMORY_LIMIT);
    let mut desc = scene_file::parse_within(text, format, path, limit)?;
    if let Some(m) = memory_limit {
        desc.memory_limit = m;
    }
    if let Some(side) = max_texture_side {
        desc.texture_limits.max_width = side;
        desc.texture_limits.max_height = side;
    }
    desc.texture_limits.headers_only = headers_only;
    if let Some(a) = crease_deg {
        for o in &mut desc.objects {
            o.normals.crease_deg = Some(a);
            o.given.normals = true;
        }
    }
    let described: Vec<String> = desc
        .objects
        .iter()
        .map(|o| describe_source(&o.mesh))
        .collect();
    let loaded = desc.build_in(files)?;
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
        MeshSource::Shape(shape) => scene_file::words::shape_table(shape),
        MeshSource::Mesh(mesh) => format!("mesh '{}' made in code", mesh.name),
    }
}

/// A model file alone, through the library (`scene_file::load_model`):
/// its objects under default lights, framed by a default camera.
fn load_model(path: &Path, options: &LoadOptions, files: &dyn Resolver) -> Result<Loaded> {
    let s = options.size.unwrap_or(DEFAULT_SIZE);
    let mut limits = gloss::Limits {
        headers_only: options.headers_only,
        ..Default::default()
    };
    if let Some(side) = options.max_texture_side {
        limits.max_width = side;
        limits.max_height = side;
    }
    let described = scene_file::model_source(path)
        .map(|m| describe_source(&m))
        .unwrap_or_else(|| path.display().to_string());
    let options = scene_file::ModelOptions {
        width: s.width,
        height: s.height,
        limits,
        normals: options.crease_deg.map(|a| gloss::NormalOptions {
            source: gloss::NormalSource::File,
            crease_deg: Some(a),
        }),
        memory_limit: options.memory_limit,
    };
    let loaded = scene_file::load_model_with(files, path, &options)?;
    let mesh_sources = vec![described; loaded.scene.objects.len()];
    Ok(Loaded {
        scene: loaded.scene,
        warnings: loaded.warnings,
        mesh_sources,
        path: Some(path.to_path_buf()),
    })
}

/// Prints each warning as `warning: …` on stderr.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

/// The extensions of files the command reads: scene files, then models.
pub const INPUT_EXTENSIONS: &[&str] = &["toml", "json", "obj", "gltf", "glb"];

/// A file with an extension that is neither a scene's nor a model's is
/// refused by name, not parsed as TOML (`model.stl` would otherwise fail
/// with a TOML syntax error on its first line). A file without an
/// extension is read as a TOML scene.
fn check_scene_extension(path: &Path) -> Result<()> {
    let Some(ext) = path.extension().and_then(|e| e.to_str()) else {
        return Ok(());
    };
    if INPUT_EXTENSIONS.iter().any(|k| ext.eq_ignore_ascii_case(k)) {
        return Ok(());
    }
    Err(Error::Invalid {
        what: "input file",
        message: format!(
            "{}: unsupported format '.{ext}': gloss reads scene files (.toml, .json) and models (.obj, .gltf, .glb)",
            path.display()
        ),
    })
}
