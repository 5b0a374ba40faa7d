//! The scene file: TOML (or JSON with the same schema) → [`Scene`].
//!
//! Contract:
//! - Input: a file (`.json` is JSON, anything else TOML; at most
//!   [`MAX_SCENE_FILE_BYTES`]) or a string with its [`Format`] and the path it
//!   stands for (used in messages and to resolve relative mesh paths, which are
//!   relative to the scene file's folder).
//! - Output: a [`LoadedScene`] — a fully validated [`Scene`] whose meshes are
//!   loaded and have final vertex normals — plus warnings (a missing MTL, …),
//!   which the library returns and never prints.
//! - Every mistake is an [`Error::Scene`] naming the file, the 1-based line and
//!   column, and the key path (`objects[1].material.kd: …`): syntax errors,
//!   unknown keys and enum values (with "did you mean"), wrong types,
//!   out-of-range or non-finite numbers, missing keys, a degenerate camera or
//!   transform, and meshes that fail to load (the message then also carries
//!   the mesh file's own `file:line`). Nothing here panics on input.
//!
//! The work is split in two so that each half can be used alone:
//! [`parse`] reads and checks the text into a [`SceneDescription`] without
//! touching the file system, and [`SceneDescription::build`] (or
//! [`SceneDescription::build_with`], with a mesh loader of the caller's
//! choice) loads the meshes. Inside, both formats are parsed into one spanned
//! tree (`tree`), read by one typed reader (`reader`) following one schema
//! (`schema`); docs/scene-format.md documents that schema key by key.
//!
//! Materials: an object gets one [`Material`] per material slot of its mesh
//! (`max(mesh.materials.len(), largest triangle_material + 1, 1)` entries), so
//! `materials[slot]` is always valid. Without a `material` key the slots come
//! from the mesh's MTL materials (Ka→ka, Kd→kd, Ks→ks, Ns→shininess, Ke→emission,
//! missing values from [`Material::default`]); with one, every slot is a copy of it.

mod reader;
mod schema;
mod tree;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::geometry::shapes::Shape;
use crate::geometry::{normals, obj, Mesh, MtlMaterial};
use crate::scene::{
    Camera, Cull, Interpolation, Light, Material, NormalOptions, Object, RenderSettings, Scene,
    Shading,
};

/// Largest scene file accepted, in bytes (64 MiB).
pub const MAX_SCENE_FILE_BYTES: u64 = 64 << 20;

/// The syntax of a scene file; the schema is the same for both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Format {
    #[default]
    Toml,
    Json,
}

impl Format {
    /// `.json` (any case) is JSON; everything else is TOML.
    pub fn from_path(path: &Path) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => Format::Json,
            _ => Format::Toml,
        }
    }
}

/// A scene ready to render, with the warnings met while loading it.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    /// Problems that did not stop the load, each naming its object.
    pub warnings: Vec<String>,
}

/// A position in a scene file: where a key's value was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    pub file: PathBuf,
    /// 1-based.
    pub line: usize,
    /// 1-based, in characters.
    pub column: usize,
    /// The key path, e.g. `objects[0].mesh`.
    pub key: String,
}

impl Location {
    /// An [`Error::Scene`] at this location: `key: message`.
    pub fn error(&self, message: impl std::fmt::Display) -> Error {
        Error::Scene {
            file: self.file.clone(),
            line: self.line,
            column: self.column,
            message: format!("{}: {message}", self.key),
        }
    }
}

/// Where an object's mesh comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSource {
    /// An OBJ file; the path is already resolved against the scene's folder.
    File(PathBuf),
    /// A built-in shape.
    Shape(Shape),
}

/// A parsed and validated scene whose meshes are not loaded yet.
#[derive(Clone, Debug)]
pub struct SceneDescription {
    pub settings: RenderSettings,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub objects: Vec<ObjectDescription>,
}

/// One `[[objects]]` entry, validated, before its mesh is loaded.
#[derive(Clone, Debug)]
pub struct ObjectDescription {
    pub name: String,
    pub mesh: MeshSource,
    /// Where the `mesh` value is in the scene file (for load errors).
    pub mesh_location: Location,
    pub world_from_object: Mat4,
    /// The `material` key: overrides every material slot of the mesh.
    pub material: Option<Material>,
    pub normals: NormalOptions,
    pub shading: Shading,
    pub cull: Cull,
    pub interpolation: Interpolation,
}

/// Reads, checks and loads a scene file (`.json` → JSON, else TOML).
pub fn load(path: &Path) -> Result<LoadedScene> {
    let text = read_limited(path)?;
    from_str(&text, Format::from_path(path), path)
}

/// Reads, checks and loads a scene from `text`; `file` names it in messages
/// and its folder is where relative mesh paths start.
pub fn from_str(text: &str, format: Format, file: &Path) -> Result<LoadedScene> {
    parse(text, format, file)?.build()
}

/// Reads and checks a scene without loading any mesh (no file is opened).
pub fn parse(text: &str, format: Format, file: &Path) -> Result<SceneDescription> {
    if text.len() as u64 > MAX_SCENE_FILE_BYTES {
        return Err(Error::Limit(format!(
            "{}: a scene file may be at most {} bytes, this one is {}",
            file.display(),
            MAX_SCENE_FILE_BYTES,
            text.len()
        )));
    }
    let root = tree::parse(text, format, file)?;
    let ctx = reader::Ctx { file, text, format };
    let dir = file.parent().unwrap_or(Path::new(""));
    schema::scene(&ctx, &root, dir)
}

/// Parses a shape for the command line: `teapot`, `torus:major=1,minor=0.3`,
/// or an inline TOML table `{ shape = "cube", size = 2 }`. Parameters and
/// defaults are those of a scene file's `mesh = { shape = … }`.
pub fn parse_shape(spec: &str) -> Result<Shape> {
    let spec = spec.trim();
    let inline = if spec.starts_with('{') {
        spec.to_string()
    } else {
        let (name, params) = spec.split_once(':').unwrap_or((spec, ""));
        let mut s = format!("{{ shape = {:?}", name.trim());
        for p in params.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = p.split_once('=').ok_or_else(|| Error::Invalid {
                what: "shape",
                message: format!("\"{p}\": expected key=value"),
            })?;
            s.push_str(&format!(", {} = {}", k.trim(), v.trim()));
        }
        s.push_str(" }");
        s
    };
    let text = format!("shape = {inline}\n");
    let file = Path::new("<shape>");
    let to_invalid = |e: Error| match e {
        Error::Scene { message, .. } => Error::Invalid {
            what: "shape",
            message,
        },
        other => other,
    };
    let root = tree::parse(&text, Format::Toml, file).map_err(to_invalid)?;
    let ctx = reader::Ctx {
        file,
        text: &text,
        format: Format::Toml,
    };
    let tree::Value::Table(entries) = &root.value else {
        return Err(Error::Invalid {
            what: "shape",
            message: "expected a shape".into(),
        });
    };
    let entry = entries
        .iter()
        .find(|e| e.key == "shape")
        .ok_or_else(|| Error::Invalid {
            what: "shape",
            message: "expected a shape".into(),
        })?;
    schema::shape(reader::Field {
        ctx: &ctx,
        node: &entry.node,
        path: "shape",
    })
    .map_err(to_invalid)
}

/// Loads a mesh source the default way: OBJ files with [`obj::load`], shapes
/// with [`Shape::mesh`]. Returns the mesh and the loader's warnings.
pub fn load_mesh(source: &MeshSource) -> Result<(Mesh, Vec<String>)> {
    match source {
        MeshSource::File(path) => obj::load(path).map(|o| (o.mesh, o.warnings)),
        MeshSource::Shape(shape) => Ok((shape.mesh(), Vec::new())),
    }
}

impl SceneDescription {
    /// Loads every mesh with [`load_mesh`] and assembles the [`Scene`].
    pub fn build(self) -> Result<LoadedScene> {
        self.build_with(load_mesh)
    }

    /// As [`SceneDescription::build`], with `loader` making each mesh. Each
    /// distinct source is loaded once; objects that share a source and normal
    /// options share one mesh. A loader error is reported at the object's
    /// `mesh` key, with the loader's own message (and its file:line) inside.
    pub fn build_with(
        self,
        mut loader: impl FnMut(&MeshSource) -> Result<(Mesh, Vec<String>)>,
    ) -> Result<LoadedScene> {
        let mut warnings = Vec::new();
        let mut raw: Vec<(MeshSource, Arc<Mesh>)> = Vec::new();
        let mut done: Vec<(MeshSource, NormalOptions, Arc<Mesh>)> = Vec::new();
        let mut objects = Vec::with_capacity(self.objects.len());
        for d in self.objects {
            let at = &d.mesh_location;
            let source_mesh = match raw.iter().find(|(s, _)| *s == d.mesh) {
                Some((_, m)) => m.clone(),
                None => {
                    let (mesh, w) = loader(&d.mesh)
                        .map_err(|e| at.error(format!("cannot load the mesh: {e}")))?;
                    mesh.validate()
                        .map_err(|e| at.error(format!("cannot use the mesh: {e}")))?;
                    warnings.extend(w.into_iter().map(|w| format!("{}: {w}", at.key)));
                    let mesh = Arc::new(mesh);
                    raw.push((d.mesh.clone(), mesh.clone()));
                    mesh
                }
            };
            let mesh = match done
                .iter()
                .find(|(s, o, _)| *s == d.mesh && *o == d.normals)
            {
                Some((_, _, m)) => m.clone(),
                None => {
                    let m = Arc::new(normals::apply(&source_mesh, d.normals));
                    done.push((d.mesh.clone(), d.normals, m.clone()));
                    m
                }
            };
            let materials = materials_for(&mesh, d.material.as_ref(), at, &mut warnings)?;
            objects.push(Object {
                name: d.name,
                mesh,
                world_from_object: d.world_from_object,
                materials,
                shading: d.shading,
                cull: d.cull,
                interpolation: d.interpolation,
            });
        }
        let scene = Scene {
            settings: self.settings,
            camera: self.camera,
            lights: self.lights,
            objects,
        };
        Ok(LoadedScene { scene, warnings })
    }
}

/// Most material slots a mesh may use.
const MAX_MATERIAL_SLOTS: usize = 1 << 16;

/// One material per slot of `mesh` (see the module doc).
fn materials_for(
    mesh: &Mesh,
    given: Option<&Material>,
    at: &Location,
    warnings: &mut Vec<String>,
) -> Result<Vec<Material>> {
    let used = mesh
        .triangle_material
        .iter()
        .max()
        .map_or(0, |m| *m as usize + 1);
    let slots = used.max(mesh.materials.len()).max(1);
    if slots > MAX_MATERIAL_SLOTS {
        return Err(at.error(format!(
            "the mesh uses {slots} material slots; at most {MAX_MATERIAL_SLOTS} are supported"
        )));
    }
    Ok(match given {
        Some(m) => vec![m.clone(); slots],
        None => (0..slots)
            .map(|i| match mesh.materials.get(i) {
                Some(mtl) => from_mtl(mtl, at, warnings),
                None => Material::default(),
            })
            .collect(),
    })
}

/// An MTL material as a Phong [`Material`]; unusable values (negative or not
/// finite) fall back to the default with a warning.
fn from_mtl(mtl: &MtlMaterial, at: &Location, warnings: &mut Vec<String>) -> Material {
    let d = Material::default();
    let mut warn = |what: &str| {
        warnings.push(format!(
            "{}: material \"{}\": {what} is negative or not finite; using the default",
            at.key, mtl.name
        ))
    };
    let mut color = |v: Option<Vec3>, default: Vec3, what: &str| match v {
        Some(c) if c.is_finite() && c.min_element() >= 0.0 => c,
        Some(_) => {
            warn(what);
            default
        }
        None => default,
    };
    let ka = color(mtl.ka, d.ka, "Ka");
    let kd = color(mtl.kd, d.kd, "Kd");
    let ks = color(mtl.ks, d.ks, "Ks");
    let emission = color(mtl.ke, d.emission, "Ke");
    let shininess = match mtl.ns {
        Some(n) if n.is_finite() && n >= 0.0 => n,
        Some(_) => {
            warnings.push(format!(
                "{}: material \"{}\": Ns is negative or not finite; using the default",
                at.key, mtl.name
            ));
            d.shininess
        }
        None => d.shininess,
    };
    Material {
        name: mtl.name.clone(),
        ka,
        kd,
        ks,
        shininess,
        emission,
        model: d.model,
        ..Material::default()
    }
}

/// Reads at most [`MAX_SCENE_FILE_BYTES`] of `path` as UTF-8 text.
fn read_limited(path: &Path) -> Result<String> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENE_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > MAX_SCENE_FILE_BYTES {
        return Err(Error::Limit(format!(
            "{}: a scene file may be at most {MAX_SCENE_FILE_BYTES} bytes",
            path.display()
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let prefix = String::from_utf8_lossy(&e.as_bytes()[..valid]).into_owned();
        let (line, column) = tree::line_column(&prefix, valid);
        Error::Scene {
            file: path.to_path_buf(),
            line,
            column,
            message: "the file is not valid UTF-8".into(),
        }
    })
}
