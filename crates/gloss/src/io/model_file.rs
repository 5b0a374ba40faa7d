//! A model file shown alone (OBJ + MTL, or glTF / GLB): its objects, with
//! their own materials and maps, under default lights, framed by
//! [`Scene::framing_camera`](crate::Scene::framing_camera). What
//! `gloss render model.obj` and Python's `gloss.Scene.load("model.glb")` see.

use std::path::Path;

use super::resolve::{Disk, Resolver};
use super::scene_file::{self, Format, LoadedScene, MeshSource};
use crate::error::{Error, Result};
use crate::geometry::normals::NormalOptions;
use crate::limits::Limits;

/// The lights of a model shown alone: some ambient, a key light from
/// above, front and left, a weaker fill from the right and behind. The
/// template is checked by the scene-file parser like any scene; only its
/// one object's mesh is replaced by the model (so no path needs escaping).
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

/// Whether `path` names a model file rather than a scene file, by its
/// extension (any case): `.obj`, `.gltf` or `.glb`.
pub fn is_model_file(path: &Path) -> bool {
    model_source(path).is_some()
}

/// The mesh source of a model file, by its extension (any case): `.gltf`
/// and `.glb` are [`MeshSource::Gltf`], `.obj` is [`MeshSource::File`];
/// `None` for anything else (a scene file).
pub fn model_source(path: &Path) -> Option<MeshSource> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "gltf" | "glb" => Some(MeshSource::Gltf(path.to_path_buf())),
        "obj" => Some(MeshSource::File(path.to_path_buf())),
        _ => None,
    }
}

/// [`load_model_in`] from the disk.
pub fn load_model(path: &Path, width: u32, height: u32, limits: Limits) -> Result<LoadedScene> {
    load_model_in(&Disk, path, width, height, limits)
}

/// Loads the model file `path` (see [`is_model_file`]) as a scene of
/// `width` × `height` whose textures obey `limits`. Errors and warnings
/// name the model file, never the template.
pub fn load_model_in(
    files: &dyn Resolver,
    path: &Path,
    width: u32,
    height: u32,
    limits: Limits,
) -> Result<LoadedScene> {
    let options = ModelOptions {
        width,
        height,
        limits,
        normals: None,
        memory_limit: None,
    };
    load_model_with(files, path, &options)
}

/// How [`load_model_with`] loads a model alone.
#[derive(Clone, Copy, Debug)]
pub struct ModelOptions {
    /// The frame's width in pixels.
    pub width: u32,
    /// The frame's height in pixels.
    pub height: u32,
    /// What its textures may be.
    pub limits: Limits,
    /// Its objects' vertex normals; `None`: the scene file's default
    /// (`normals = "file"`, conventions §5).
    pub normals: Option<NormalOptions>,
    /// The memory budget of its load (`None`: the default, 4 GiB;
    /// docs/robustness.md, "Budgets").
    pub memory_limit: Option<u64>,
}

/// [`load_model_in`] with every option.
pub fn load_model_with(
    files: &dyn Resolver,
    path: &Path,
    options: &ModelOptions,
) -> Result<LoadedScene> {
    let ModelOptions {
        width,
        height,
        limits,
        normals,
        memory_limit,
    } = *options;
    if !files.is_file(path) {
        let source = if files.is_dir(path) {
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "is a folder, not a model file",
            )
        } else {
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file")
        };
        return Err(Error::Io {
            path: path.to_path_buf(),
            source,
        });
    }
    let source = model_source(path).ok_or_else(|| Error::Invalid {
        what: "model",
        message: format!("{}: not a model file (.obj, .gltf or .glb)", path.display()),
    })?;
    let virtual_file = path.with_extension("model.toml");
    let mut desc = scene_file::parse(MODEL_SCENE, Format::Toml, &virtual_file)?;
    if let Some(m) = memory_limit {
        desc.memory_limit = m;
    }
    desc.texture_limits = limits;
    desc.settings.width = width;
    desc.settings.height = height;
    if let Some(o) = desc.objects.first_mut() {
        o.mesh = source;
        o.name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "model".into());
        if let Some(n) = normals {
            o.normals = n;
            o.given.normals = true;
        }
    }
    // The model's own errors (its file and line), not the template's.
    let mut loaded = desc.build_model_in(files)?;
    loaded.scene.camera = loaded
        .scene
        .framing_camera(width as f32 / height.max(1) as f32);
    // The template's key path means nothing to the user either.
    for w in &mut loaded.warnings {
        if let Some(rest) = w.strip_prefix("objects[0].mesh: ") {
            *w = rest.to_string();
        }
    }
    Ok(loaded)
}

/// The scene file (TOML) of a model shown alone: what
/// [`load_model_in`] makes of `path` at `width` × `height`, written out
/// (the frame's size, the framing camera, the default lights, one object
/// with the model as its mesh), so that it can be edited and renders to
/// the same bytes. Its textures are loaded under `limits` on the way (the
/// framing needs the loaded model). The browser lab starts a dropped model
/// from it.
pub fn model_scene_toml(
    files: &dyn Resolver,
    path: &Path,
    width: u32,
    height: u32,
    limits: Limits,
) -> Result<String> {
    let loaded = load_model_in(files, path, width, height, limits)?;
    let c = &loaded.scene.camera;
    let vec3 = |v: glam::Vec3| format!("[{}, {}, {}]", v.x, v.y, v.z);
    let fov = match c.projection {
        crate::model::Projection::Perspective { fov_y_deg } => fov_y_deg,
        // framing_camera makes perspective cameras only.
        crate::model::Projection::Orthographic { .. } => 40.0,
    };
    let path_text = path.to_string_lossy();
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    let (lights, _) = MODEL_SCENE
        .split_once("[[objects]]")
        .expect("the template has an object");
    Ok(format!(
        "[render]\nwidth = {width}\nheight = {height}\n\n\
         [camera]\neye = {}\ntarget = {}\nup = {}\nfov = {fov}\nnear = {}\nfar = {}\n\
         {}\
         [[objects]]\nname = {}\nmesh = {}\n",
        vec3(c.eye),
        vec3(c.target),
        vec3(c.up),
        c.near,
        c.far,
        lights.trim_end().to_string() + "\n\n",
        toml_string(&name),
        toml_string(&path_text),
    ))
}

/// `s` as a TOML basic string, quoted and escaped.
fn toml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                out.push_str(&format!("\\u{:04X}", c as u32));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
