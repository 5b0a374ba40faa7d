//! `gloss._gloss.Scene`: a validated scene with its meshes and textures
//! loaded, made by the library's scene-file loader from a file, a text, or
//! the JSON text that `gloss.Scene` builds from Python objects and dicts.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use gloss::resolve::{Disk, Sandbox};
use gloss::scene_file::{
    self, EnvSourceDescription, Format, GivenEnvironment, MeshSource, SceneDescription,
    TextureSource,
};
use pyo3::prelude::*;

use crate::environment::PyEnvironment;
use crate::errors::{guard, internal, message_key, piece_error, to_py};
use crate::keywords;
use crate::mesh::PyMesh;
use crate::texture::PyTexture;

/// A scene ready to render.
#[pyclass(name = "NativeScene", module = "gloss._gloss", frozen)]
pub struct PyScene {
    pub scene: Arc<gloss::Scene>,
    pub warnings: Vec<String>,
}

/// Parses `text`, a JSON scene made around one piece of a scene (a camera,
/// a light, …) at `prefix`; an error is reported as the piece's own: its
/// key without the prefix, no file or line.
pub fn stub(what: &str, prefix: &str, text: &str) -> PyResult<SceneDescription> {
    scene_file::parse(text, Format::Json, Path::new("<python>")).map_err(|e| match e {
        gloss::Error::Scene { message, .. } => {
            let key = message_key(&message).map(|k| {
                k.strip_prefix(prefix)
                    .map(|rest| rest.trim_start_matches('.').to_string())
                    .unwrap_or_else(|| k.to_string())
            });
            let mut shown = message.clone();
            if !prefix.is_empty() {
                shown = shown
                    .replace(&format!("{prefix}."), "")
                    .replace(&format!(" in {prefix}"), &format!(" in {what}"));
                if let Some(stripped) = shown.strip_prefix(&format!("{prefix}: ")) {
                    shown = stripped.to_string();
                }
            }
            piece_error(what, key.filter(|k| !k.is_empty()), shown)
        }
        other => to_py(other),
    })
}

/// Checks one piece of a scene (JSON text) as the scene-file parser would
/// check it in place: `slot` is where it goes.
#[pyfunction]
pub fn validate(slot: &str, piece_json: &str) -> PyResult<()> {
    let cube = r#"{"shape": "cube"}"#;
    let (what, prefix, text) = match slot {
        "camera" => ("Camera", "camera", format!(r#"{{"camera": {piece_json}}}"#)),
        "light" => (
            "Light",
            "lights[0]",
            format!(r#"{{"lights": [{piece_json}]}}"#),
        ),
        "render" => ("render", "render", format!(r#"{{"render": {piece_json}}}"#)),
        "environment" => (
            "Environment",
            "render.environment",
            format!(r#"{{"render": {{"environment": {piece_json}}}}}"#),
        ),
        "object" => (
            "Object",
            "objects[0]",
            format!(r#"{{"objects": [{piece_json}]}}"#),
        ),
        "material" | "texture" | "specular_texture" | "bump" | "normal_map" | "reflection"
        | "transform" => {
            let what = match slot {
                "material" => "Material",
                "texture" | "specular_texture" => "Texture",
                "bump" => "Bump",
                "normal_map" => "NormalMap",
                "reflection" => "Reflection",
                _ => "transform",
            };
            let prefix = format!("objects[0].{slot}");
            let text = format!(r#"{{"objects": [{{"mesh": {cube}, "{slot}": {piece_json}}}]}}"#);
            return stub(what, &prefix, &text).map(|_| ());
        }
        other => return Err(internal(&format!("no such slot '{other}'"))),
    };
    stub(what, prefix, &text).map(|_| ())
}

impl PyScene {
    fn new(loaded: scene_file::LoadedScene) -> PyScene {
        PyScene {
            scene: Arc::new(with_picture_samples(loaded.scene)),
            warnings: loaded.warnings,
        }
    }
}

/// A scene entering Python that chose no sample count is drawn as `gloss
/// render` draws it: anti-aliased (`RenderSettings::DEFAULT_PICTURE_SAMPLES`).
fn with_picture_samples(mut scene: gloss::Scene) -> gloss::Scene {
    if scene.settings.samples == 0 {
        scene.settings.samples = gloss::RenderSettings::DEFAULT_PICTURE_SAMPLES;
    }
    scene
}

#[pymethods]
impl PyScene {
    /// A scene file (TOML, JSON) or a model file alone (OBJ, glTF, GLB,
    /// framed and lit by default, 800×600); with `sandbox`, every file it
    /// names must lie inside its own folder.
    #[staticmethod]
    #[pyo3(signature = (path, sandbox=false))]
    fn load(py: Python<'_>, path: PathBuf, sandbox: bool) -> PyResult<PyScene> {
        let loaded = py.detach(|| {
            guard(|| {
                let disk = gloss::resolve::Disk;
                let sandboxed = gloss::resolve::Sandbox::for_file(disk, &path);
                let files: &dyn gloss::resolve::Resolver = if sandbox { &sandboxed } else { &disk };
                if scene_file::is_model_file(&path) {
                    let limits = gloss::Limits::default();
                    scene_file::load_model_in(files, &path, 800, 600, limits)
                } else {
                    scene_file::load_in(files, &path)
                }
            })
        })?;
        Ok(PyScene::new(loaded))
    }

    /// The built-in scene (the teapot on a floor).
    #[staticmethod]
    #[pyo3(signature = (width=800, height=600))]
    fn default(width: i64, height: i64) -> PyResult<PyScene> {
        let width = keywords::side("default_scene", "width", &width.to_string())?;
        let height = keywords::side("default_scene", "height", &height.to_string())?;
        let scene = guard(|| gloss::default_scene(width, height))?;
        Ok(PyScene {
            scene: Arc::new(with_picture_samples(scene)),
            warnings: Vec::new(),
        })
    }

    /// A scene from its text; `file` names it in messages and is where
    /// relative paths start. `meshes` and `textures` replace the
    /// placeholders `gloss.Scene` wrote for arrays: (object index, mesh) and
    /// (object index, slot, texture). With `sandbox` (a folder), every file
    /// the scene names must lie inside that folder (`gloss::resolve::Sandbox`,
    /// docs/python.md).
    #[staticmethod]
    #[pyo3(signature = (text, format, file, meshes=Vec::new(), textures=Vec::new(), environments=Vec::new(), sandbox=None))]
    #[allow(clippy::too_many_arguments)] // one caller, gloss/_scene.py
    fn from_text(
        py: Python<'_>,
        text: &str,
        format: &str,
        file: PathBuf,
        meshes: Vec<(usize, PyRef<'_, PyMesh>)>,
        textures: Vec<(usize, String, PyRef<'_, PyTexture>)>,
        environments: Vec<(Option<usize>, PyRef<'_, PyEnvironment>)>,
        sandbox: Option<PathBuf>,
    ) -> PyResult<PyScene> {
        let format = if format == "json" {
            Format::Json
        } else {
            Format::Toml
        };
        let mut desc = guard(|| scene_file::parse(text, format, &file))?;
        for (i, m) in meshes {
            let o = desc
                .objects
                .get_mut(i)
                .ok_or_else(|| internal("a mesh for an object past the end"))?;
            o.mesh = MeshSource::Mesh(m.mesh.clone());
        }
        for (i, slot, t) in textures {
            let o = desc
                .objects
                .get_mut(i)
                .ok_or_else(|| internal("a texture for an object past the end"))?;
            let d = match slot.as_str() {
                "texture" => o.texture.as_mut(),
                "specular_texture" => o.specular_texture.as_mut(),
                "bump" => o.bump.as_mut().map(|b| &mut b.texture),
                "normal_map" => o.normal_map.as_mut().map(|b| &mut b.texture),
                _ => None,
            }
            .ok_or_else(|| internal(&format!("no '{slot}' placeholder for an array texture")))?;
            d.source = TextureSource::Texture(t.texture.clone());
        }
        for (i, e) in environments {
            // None: the background; Some(i): object i's reflection.
            let d = match i {
                None => desc.environment.as_mut(),
                Some(i) => desc
                    .objects
                    .get_mut(i)
                    .and_then(|o| o.reflection.as_mut())
                    .and_then(|r| match &mut r.source {
                        EnvSourceDescription::Map(m) => Some(m),
                        EnvSourceDescription::Scene { .. } => None,
                    }),
            }
            .ok_or_else(|| internal("no environment placeholder for an array environment"))?;
            d.given = Some(GivenEnvironment(e.environment.clone()));
        }
        let loaded = py.detach(|| {
            guard(|| match &sandbox {
                Some(root) => desc.build_in(&Sandbox::new(Disk, root)),
                None => desc.build(),
            })
        })?;
        Ok(PyScene::new(loaded))
    }

    /// This scene with another camera and/or lights (JSON text of a
    /// `camera` table and of a `lights` list), and/or another size.
    #[pyo3(signature = (camera=None, lights=None, width=None, height=None))]
    fn replace(
        &self,
        camera: Option<&str>,
        lights: Option<&str>,
        width: Option<&str>,
        height: Option<&str>,
    ) -> PyResult<PyScene> {
        let mut scene = (*self.scene).clone();
        if let Some(c) = camera {
            let text = format!(r#"{{"camera": {c}}}"#);
            scene.camera = stub("Camera", "camera", &text)?.camera;
        }
        if let Some(l) = lights {
            let text = format!(r#"{{"lights": {l}}}"#);
            scene.lights = stub("lights", "", &text)?.lights;
        }
        if let Some(w) = width {
            scene.settings.width = keywords::side("replace", "width", w)?;
        }
        if let Some(h) = height {
            scene.settings.height = keywords::side("replace", "height", h)?;
        }
        Ok(PyScene {
            scene: Arc::new(scene),
            warnings: self.warnings.clone(),
        })
    }

    /// This scene seen by a camera that frames every object (as a model
    /// file alone is framed).
    fn framed(&self) -> PyScene {
        let mut scene = (*self.scene).clone();
        let s = &scene.settings;
        scene.camera = scene.framing_camera(s.width as f32 / s.height.max(1) as f32);
        PyScene {
            scene: Arc::new(scene),
            warnings: self.warnings.clone(),
        }
    }

    #[getter]
    fn width(&self) -> u32 {
        self.scene.settings.width
    }

    #[getter]
    fn height(&self) -> u32 {
        self.scene.settings.height
    }

    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// (name, triangles, vertices) per object.
    #[getter]
    fn objects(&self) -> Vec<(String, usize, usize)> {
        self.scene
            .objects
            .iter()
            .map(|o| {
                (
                    o.name.clone(),
                    o.mesh.triangles.len(),
                    o.mesh.positions.len(),
                )
            })
            .collect()
    }

    /// The mesh of object `i`, as drawn (normals finished).
    fn mesh(&self, i: usize) -> PyResult<PyMesh> {
        let o = self.scene.objects.get(i).ok_or_else(|| {
            pyo3::exceptions::PyIndexError::new_err(format!(
                "object {i} of {}",
                self.scene.objects.len()
            ))
        })?;
        Ok(PyMesh {
            mesh: o.mesh.clone(),
        })
    }

    #[getter]
    fn light_count(&self) -> usize {
        self.scene.lights.len()
    }

    /// The camera as (eye, target, up).
    #[getter]
    fn camera(&self) -> ([f32; 3], [f32; 3], [f32; 3]) {
        let c = &self.scene.camera;
        (c.eye.to_array(), c.target.to_array(), c.up.to_array())
    }

    #[getter]
    fn encoding(&self) -> &'static str {
        match self.scene.settings.encoding {
            gloss::Encoding::Linear => "linear",
            _ => "srgb",
        }
    }
}
