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
//!
//! Textures: an object's `texture` / `specular_texture` ([`TextureDescription`],
//! checked by [`parse`]) become the diffuse / specular map of every slot in
//! [`SceneDescription::build_with`], which loads the image (under the scene's
//! `texture_limits`, relative to the scene's folder) or renders the
//! procedural pattern, and fits a two-part frame to the object's mesh where
//! the file leaves it open. Without a `material` key, the MTL's `map_Kd` and
//! `map_Ks` are loaded too (relative to [`MtlMaterial::dir`], with `-s`,
//! `-o`, `-clamp`); a scene texture replaces the MTL map of its kind. Every
//! image file is decoded once per build and shared. A scene texture that
//! cannot be made is an error at its key; an MTL map that cannot, a warning.
//!
//! Bump, normal and environment mapping: `bump` and `normal_map` are
//! texture tables (linear by default: data textures) with `strength` /
//! `space` and `scale` (the uv scale is then `uv_scale`); they replace the
//! MTL's `bump` (strength = its `-bm`, [`BumpSpace::Surface`]) and `norm`.
//! `reflection` takes an environment table ([`EnvDescription`]: one of
//! `cube`, `cross`, `sphere`, `cylinder`) or `"scene"`; `[render]
//! environment` is the background and `bounces` the rounds of maps made
//! from the scene. Environments are loaded once per build (per kind, file
//! and colour space) under `texture_limits` and shared. An object that is
//! not Phong-shaded but has a bump or normal map gets a warning: the map
//! has no effect there.
//!
//! glTF: a `mesh` path ending in `.gltf` / `.glb` is [`MeshSource::Gltf`];
//! the build loads it with [`gltf::load`] (once per path) and the entry
//! becomes one object per primitive instance, `world_from_object` = the
//! entry's transform × the file's node transform, with the entry's
//! `material`, maps, `shading`, `cull`, `interpolation` and `normals`
//! applied where they are given ([`GivenKeys`]). [`LoadedScene::sources`]
//! says which entry each object came from.

mod lights;
mod reader;
mod schema;
mod tree;
pub mod words;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use crate::color::ColorSpace;
use crate::error::{Error, Result};
use crate::geometry::shapes::Shape;
use crate::geometry::{normals, Mesh, MtlMaterial};
use crate::io::resolve::{Disk, Resolver};
use crate::io::{env, gltf, image, obj};
use crate::limits::Limits;
use crate::mapping::{Frame, OMapping, Surface};
use crate::model::{
    AlphaMode, BumpMap, BumpSpace, Camera, Cull, EnvCombine, EnvSource, Interpolation, Light,
    Material, NormalMap, NormalOptions, Object, Reflection, RenderSettings, Scene, Shading,
    TexCoords, TextureMap,
};
use crate::texture::env::{CubeMap, Environment};
use crate::texture::procedural::Procedural;
use crate::texture::{MagFilter, MinFilter, Sampler, Texture, Wrap};

/// Largest scene file accepted, in bytes (64 MiB).
pub const MAX_SCENE_FILE_BYTES: u64 = 64 << 20;

/// The syntax of a scene file; the schema is the same for both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Format {
    /// TOML (any file name not ending in `.json`).
    #[default]
    Toml,
    /// JSON with the same keys and nesting (`.json`, any case).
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
    /// The validated scene, its meshes loaded with final vertex normals.
    pub scene: Scene,
    /// Problems that did not stop the load, each naming its object.
    pub warnings: Vec<String>,
    /// Per object of `scene`, the index of the `[[objects]]` entry it came
    /// from (a glTF file's entry gives several objects).
    pub sources: Vec<usize>,
}

/// A position in a scene file: where a key's value was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The scene file, as named to [`parse`].
    pub file: PathBuf,
    /// 1-based.
    pub line: usize,
    /// 1-based, in characters.
    pub column: usize,
    /// The key path, e.g. `objects[0].mesh`.
    pub key: String,
}

/// How [`SceneDescription::build_parts`] reports a mesh loader's error.
#[derive(Clone, Copy)]
enum LoadErrors {
    /// Wrapped as an [`Error::Scene`] at the object's `mesh` key.
    AtKey,
    /// Returned as the loader gave it.
    AsTheyAre,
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
#[derive(Clone, Debug)]
pub enum MeshSource {
    /// An OBJ file; the path is already resolved against the scene's folder.
    File(PathBuf),
    /// A built-in shape.
    Shape(Shape),
    /// A glTF 2.0 file (`.gltf` or `.glb`, by the extension): it expands
    /// into the file's objects, placed by its node hierarchy under the
    /// scene object's transform. Loaded by [`SceneDescription::build_with`]
    /// itself (with [`gltf::load`]), never by the caller's mesh loader.
    Gltf(PathBuf),
    /// A mesh made by the caller (the Python package's arrays, an editor's
    /// geometry): used as it is, its normals finished by the object's
    /// `normals` options. Two such sources are equal when they hold the
    /// same `Arc`. Put in place of a parsed source, it leaves the object's
    /// `name` as parsing made it.
    Mesh(Arc<Mesh>),
}

impl PartialEq for MeshSource {
    fn eq(&self, other: &MeshSource) -> bool {
        match (self, other) {
            (MeshSource::File(a), MeshSource::File(b)) => a == b,
            (MeshSource::Shape(a), MeshSource::Shape(b)) => a == b,
            (MeshSource::Gltf(a), MeshSource::Gltf(b)) => a == b,
            (MeshSource::Mesh(a), MeshSource::Mesh(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

/// A parsed and validated scene whose meshes are not loaded yet.
#[derive(Clone, Debug)]
pub struct SceneDescription {
    /// The `[render]` table; `environment` is left for the build to load.
    pub settings: RenderSettings,
    /// `[render] texture_limits`: limits of every texture the scene loads
    /// or makes (its `texture` keys, its meshes' MTL maps, procedural
    /// patterns).
    pub texture_limits: Limits,
    /// The `[camera]` table (the default camera when there is none).
    pub camera: Camera,
    /// The `[[lights]]` entries, in file order.
    pub lights: Vec<Light>,
    /// The `[[objects]]` entries, in file order.
    pub objects: Vec<ObjectDescription>,
    /// `[render] environment`: the background, loaded by the build into
    /// `settings.environment`.
    pub environment: Option<EnvDescription>,
}

/// One `[[objects]]` entry, validated, before its mesh is loaded.
#[derive(Clone, Debug)]
pub struct ObjectDescription {
    /// The `name` key; by default the mesh file's stem or the shape's name.
    pub name: String,
    /// The `mesh` key: an OBJ or glTF file, or a built-in shape.
    pub mesh: MeshSource,
    /// Where the `mesh` value is in the scene file (for load errors).
    pub mesh_location: Location,
    /// The `transform` key as one matrix, T · Rz · Ry · Rx · S or the given
    /// `matrix` (conventions §1); identity when absent.
    pub world_from_object: Mat4,
    /// The `material` key: overrides every material slot of the mesh.
    pub material: Option<Material>,
    /// The `texture` key: the diffuse map of every material slot
    /// (overriding an MTL `map_Kd`).
    pub texture: Option<TextureDescription>,
    /// The `specular_texture` key: the specular map of every slot
    /// (overriding an MTL `map_Ks`).
    pub specular_texture: Option<TextureDescription>,
    /// The `bump` key: the bump map of every slot (overriding an MTL `bump`).
    pub bump: Option<BumpDescription>,
    /// The `normal_map` key: the normal map of every slot (overriding an
    /// MTL `norm`).
    pub normal_map: Option<NormalMapDescription>,
    /// The `reflection` key: the environment reflection of every slot.
    pub reflection: Option<ReflectionDescription>,
    /// The `normals` and `crease_angle` keys (default `file`, no crease).
    pub normals: NormalOptions,
    /// The `shading` key (default `phong`).
    pub shading: Shading,
    /// The `cull` key (default `back`).
    pub cull: Cull,
    /// The `interpolation` key (default `perspective`).
    pub interpolation: Interpolation,
    /// The `alpha_mode` and `alpha_cutoff` keys: every material slot's
    /// alpha mode, overriding the mesh's (`None`: the materials keep theirs).
    pub alpha_mode: Option<AlphaMode>,
    /// Which of `shading`, `cull`, `normals`, `interpolation` the file
    /// gives (a glTF object keeps its own where the file gives none).
    pub given: GivenKeys,
}

/// Which per-object keys were written in the file (not defaulted).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GivenKeys {
    /// `shading` was written.
    pub shading: bool,
    /// `cull` was written.
    pub cull: bool,
    /// `normals` or `crease_angle` was written.
    pub normals: bool,
    /// `interpolation` was written.
    pub interpolation: bool,
}

/// A `bump` key: a height map (its red channel), a data texture.
#[derive(Clone, Debug, PartialEq)]
pub struct BumpDescription {
    /// The table's texture keys (`color_space` defaults to linear here).
    pub texture: TextureDescription,
    /// The `strength` key k (default 1; negative makes dents), conventions §9.
    pub strength: f32,
    /// The `space` key: what k means (default [`BumpSpace::Surface`]).
    pub space: BumpSpace,
}

/// A `normal_map` key: a tangent-space normal map, a data texture.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMapDescription {
    /// The table's texture keys, its uv scale from `uv_scale`
    /// (`color_space` defaults to linear here).
    pub texture: TextureDescription,
    /// The `scale` key (default 1): multiplies the map's x and y (glTF's
    /// `normalTexture.scale`).
    pub scale: f32,
}

/// A `reflection` key, validated; its environment is not loaded yet.
#[derive(Clone, Debug, PartialEq)]
pub struct ReflectionDescription {
    /// The `environment` key (required): a table or `"scene"`.
    pub source: EnvSourceDescription,
    /// The `filter`, `mag_filter` and `lod_bias` keys (default trilinear).
    pub sampler: Sampler,
    /// The `reflectivity` key ρ, per channel in [0, 1] (default 0.8).
    pub reflectivity: Vec3,
    /// The `combine` key: how the environment joins the lit colour
    /// (default [`EnvCombine::Add`]), conventions §10.
    pub combine: EnvCombine,
    /// Where the reflection table is.
    pub location: Location,
}

/// Where a reflection's environment comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvSourceDescription {
    /// An environment table.
    Map(EnvDescription),
    /// `environment = "scene"`: a cube map rendered from the scene.
    Scene {
        /// The `face_size` key: each face's side in pixels, 1 – 2048
        /// (default 256).
        face_size: u32,
    },
}

/// An environment table (`{ cube = "sky/" }`, `{ cross = … }`, `{ sphere
/// = … }`, `{ cylinder = … }`); the path is resolved against the scene's
/// folder.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvDescription {
    /// Which of `cube`, `cross`, `sphere` and `cylinder` was given.
    pub kind: EnvKind,
    /// That key's value: a folder or file-name prefix for `cube`, else an
    /// image file (the scene's folder when `faces` are named).
    pub path: PathBuf,
    /// `cube = { px = …, nx = …, py = …, ny = …, pz = …, nz = … }`: the six
    /// face files named one by one (+x, −x, +y, −y, +z, −z), for names no
    /// scheme of [`FACE_SCHEMES`](crate::image::FACE_SCHEMES) matches.
    pub faces: Option<Box<[PathBuf; 6]>>,
    /// The `color_space` key (default sRGB): how 8-bit images are read;
    /// float images are linear anyway.
    pub color_space: ColorSpace,
    /// Where the path is written (load errors are reported there).
    pub location: Location,
    /// A caller-made environment used instead of reading `path` (how the
    /// Python package passes NumPy arrays); `None` from a scene file.
    /// Compared by identity, as [`TextureSource::Texture`] is.
    pub given: Option<GivenEnvironment>,
}

/// A caller's [`Environment`] in an [`EnvDescription`]; two are equal when
/// they are the same allocation (no texel-by-texel comparison).
#[derive(Clone, Debug)]
pub struct GivenEnvironment(pub Arc<Environment>);

impl PartialEq for GivenEnvironment {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// The four ways an environment image is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EnvKind {
    /// Six face images, a folder or a file-name prefix
    /// ([`load_cube_faces`](crate::image::load_cube_faces)).
    Cube,
    /// One cross-layout image ([`CubeMap::from_cross`]).
    Cross,
    /// A latitude-longitude image.
    Sphere,
    /// A cylinder panorama.
    Cylinder,
}

/// A `texture` or `specular_texture` key, validated; its image is not
/// loaded yet and a two-part frame is not fitted yet (both need files).
#[derive(Clone, Debug, PartialEq)]
pub struct TextureDescription {
    /// The `image` or `procedural` key (exactly one is given).
    pub source: TextureSource,
    /// The `filter`, `mag_filter`, `wrap`, `lod_bias` and `max_anisotropy`
    /// keys (default trilinear, linear magnification, repeat).
    pub sampler: Sampler,
    /// The `mapping` key (default `"uv"`, the mesh's uvs).
    pub mapping: MappingDescription,
    /// The `scale` key (`uv_scale` in a `normal_map`), default (1, 1): the
    /// lookup is at uv ⊙ scale + offset.
    pub scale: Vec2,
    /// The `offset` key, default (0, 0).
    pub offset: Vec2,
    /// Where the texture table is in the scene file.
    pub location: Location,
    /// Where its `image` path or `procedural` name is.
    pub source_location: Location,
    /// Where its `mapping` is (the texture table when there is none).
    pub mapping_location: Location,
}

/// Where a texture's texels come from.
#[derive(Clone, Debug)]
pub enum TextureSource {
    /// A texture made by the caller (the Python package's arrays), linear
    /// already, used as it is. Two such sources are equal when they hold
    /// the same `Arc` (as two [`TextureMap`]s are).
    Texture(Arc<Texture>),
    /// An image file; the path is already resolved against the scene's folder.
    Image {
        /// The `image` key.
        path: PathBuf,
        /// The `color_space` key: how 8-bit values are read (default sRGB;
        /// linear for `bump` and `normal_map`).
        color_space: ColorSpace,
    },
    /// A generated pattern rendered at `width` × `height` (linear already).
    Procedural {
        /// The pattern named by `procedural`, with its `params` set.
        pattern: Procedural,
        /// Texels across, from `size` (default 512).
        width: u32,
        /// Texels down, from `size` (default 512).
        height: u32,
    },
}

impl PartialEq for TextureSource {
    fn eq(&self, other: &TextureSource) -> bool {
        match (self, other) {
            (TextureSource::Texture(a), TextureSource::Texture(b)) => Arc::ptr_eq(a, b),
            (
                TextureSource::Image { path, color_space },
                TextureSource::Image {
                    path: p,
                    color_space: c,
                },
            ) => path == p && color_space == c,
            (
                TextureSource::Procedural {
                    pattern,
                    width,
                    height,
                },
                TextureSource::Procedural {
                    pattern: q,
                    width: w,
                    height: h,
                },
            ) => pattern == q && width == w && height == h,
            _ => false,
        }
    }
}

/// How a texture's (u, v) are found, before the frame is fitted to the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MappingDescription {
    /// The mesh's own uvs (the mesh must have them).
    Uv,
    /// Two-part mapping; what is `None` is fitted to the mesh's bounds
    /// ([`TexCoords::fit`]): centre, axes (the object's), size in
    /// [`Frame`]'s convention per component.
    TwoPart {
        /// The `surface` key (required): the intermediate surface.
        surface: Surface,
        /// The `via` key: the O-map (default [`OMapping::SurfaceNormal`]).
        via: OMapping,
        /// The `centre` key, object space.
        centre: Option<Vec3>,
        /// The `axes` key: x, y, z, unit, orthogonal, right-handed.
        axes: Option<[Vec3; 3]>,
        /// The `size` key: plane (w, h, —), cylinder (r, h, r), sphere
        /// (r, r, r), box the half edges (the file gives whole edges).
        size: [Option<f32>; 3],
        /// The `blend` key b in [0, 1] (box only; default 0), conventions §7.
        blend: f32,
    },
}

/// The texture filter names of the scene file's `filter` key and of
/// `gloss render --filter`: the minification filter, and for `nearest` the
/// magnification filter too. `bilinear` is `linear` (GL_LINEAR: bilinear
/// in level 0), `trilinear` is `linear_mipmap_linear`.
pub const FILTERS: &[(&str, MinFilter, Option<MagFilter>)] = &[
    ("nearest", MinFilter::Nearest, Some(MagFilter::Nearest)),
    ("linear", MinFilter::Linear, None),
    ("bilinear", MinFilter::Linear, None),
    (
        "nearest_mipmap_nearest",
        MinFilter::NearestMipmapNearest,
        None,
    ),
    (
        "linear_mipmap_nearest",
        MinFilter::LinearMipmapNearest,
        None,
    ),
    (
        "nearest_mipmap_linear",
        MinFilter::NearestMipmapLinear,
        None,
    ),
    ("linear_mipmap_linear", MinFilter::LinearMipmapLinear, None),
    ("trilinear", MinFilter::LinearMipmapLinear, None),
    ("anisotropic", MinFilter::Anisotropic, None),
    ("ewa", MinFilter::Ewa, None),
];

/// A filter by its name in [`FILTERS`] (exact, lower case): the
/// minification filter and, for `nearest`, the magnification filter. An
/// unknown name is an [`Error::Invalid`] listing the names, with "did you
/// mean" for a near miss.
pub fn filter_from_name(name: &str) -> Result<(MinFilter, Option<MagFilter>)> {
    if let Some((_, min, mag)) = FILTERS.iter().find(|(n, _, _)| *n == name) {
        return Ok((*min, *mag));
    }
    let names: Vec<&str> = FILTERS.iter().map(|(n, _, _)| *n).collect();
    let hint = crate::error::did_you_mean(name, &names);
    Err(Error::Invalid {
        what: "texture filter",
        message: format!(
            "unknown filter \"{name}\"{hint} (valid filters: {})",
            names.join(", ")
        ),
    })
}

/// Reads, checks and loads a scene file (`.json` → JSON, else TOML) from
/// the disk, with every file it names.
pub fn load(path: &Path) -> Result<LoadedScene> {
    load_in(&Disk, path)
}

/// [`load`] through `files`: the scene file and every mesh, material
/// library, texture and environment it names are read through the resolver.
pub fn load_in(files: &dyn Resolver, path: &Path) -> Result<LoadedScene> {
    let text = read_limited(files, path)?;
    from_str_in(files, &text, Format::from_path(path), path)
}

/// Reads, checks and loads a scene from `text`; `file` names it in messages
/// and its folder is where relative mesh paths start (on the disk).
pub fn from_str(text: &str, format: Format, file: &Path) -> Result<LoadedScene> {
    parse(text, format, file)?.build()
}

/// [`from_str`] with the files it names read through `files`.
pub fn from_str_in(
    files: &dyn Resolver,
    text: &str,
    format: Format,
    file: &Path,
) -> Result<LoadedScene> {
    parse(text, format, file)?.build_in(files)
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
/// with [`Shape::mesh`]. Returns the mesh and the loader's warnings. A glTF
/// source is not a mesh (the build expands it into objects): an error.
pub fn load_mesh(source: &MeshSource) -> Result<(Mesh, Vec<String>)> {
    load_mesh_in(&Disk, source)
}

/// [`load_mesh`] with OBJ files read through `files`.
pub fn load_mesh_in(files: &dyn Resolver, source: &MeshSource) -> Result<(Mesh, Vec<String>)> {
    match source {
        MeshSource::File(path) => obj::load_in(files, path).map(|o| (o.mesh, o.warnings)),
        MeshSource::Shape(shape) => Ok((shape.mesh(), Vec::new())),
        MeshSource::Mesh(mesh) => Ok(((**mesh).clone(), Vec::new())),
        MeshSource::Gltf(path) => Err(Error::Invalid {
            what: "mesh",
            message: format!(
                "{} is a glTF file: it holds objects, not one mesh (SceneDescription::build \
                 expands it)",
                path.display()
            ),
        }),
    }
}

impl SceneDescription {
    /// Loads every mesh with [`load_mesh`] and assembles the [`Scene`].
    pub fn build(self) -> Result<LoadedScene> {
        self.build_in(&Disk)
    }

    /// As [`SceneDescription::build`], with every file read through `files`.
    pub fn build_in(self, files: &dyn Resolver) -> Result<LoadedScene> {
        self.build_with_in(files, |s| load_mesh_in(files, s))
    }

    /// As [`SceneDescription::build_with_in`], reading textures, glTF files
    /// and environments from the disk.
    pub fn build_with(
        self,
        loader: impl FnMut(&MeshSource) -> Result<(Mesh, Vec<String>)>,
    ) -> Result<LoadedScene> {
        self.build_with_in(&Disk, loader)
    }

    /// As [`SceneDescription::build_in`], with `loader` making each mesh. Each
    /// distinct source is loaded once; objects that share a source and normal
    /// options share one mesh. A loader error is reported at the object's
    /// `mesh` key, with the loader's own message (and its file:line) inside.
    ///
    /// Textures: each distinct image file (in one colour space) and each
    /// distinct procedural texture is made once and shared. A `texture` that
    /// fails to load is an error at its key; an MTL map that fails (missing
    /// file, undecodable, over the limits, a mesh without uvs) is a warning
    /// and the map is dropped.
    pub fn build_with_in(
        self,
        files: &dyn Resolver,
        loader: impl FnMut(&MeshSource) -> Result<(Mesh, Vec<String>)>,
    ) -> Result<LoadedScene> {
        self.build_parts(files, loader, LoadErrors::AtKey)
    }

    /// As [`SceneDescription::build_in`] for a model file shown alone
    /// (`scene_file::load_model`): the scene around it is a template the
    /// user never wrote, so the mesh loader's own error (with the model's
    /// file and line) is returned as it is, not wrapped at a template key.
    pub(crate) fn build_model_in(self, files: &dyn Resolver) -> Result<LoadedScene> {
        self.build_parts(files, |s| load_mesh_in(files, s), LoadErrors::AsTheyAre)
    }

    fn build_parts(
        self,
        files: &dyn Resolver,
        mut loader: impl FnMut(&MeshSource) -> Result<(Mesh, Vec<String>)>,
        load_errors: LoadErrors,
    ) -> Result<LoadedScene> {
        // A loader's error: at the object's `mesh` key, or as it is.
        let at_key = |at: &Location, doing: &str, e: Error| match load_errors {
            LoadErrors::AtKey => at.error(format!("{doing}: {e}")),
            LoadErrors::AsTheyAre => e,
        };
        let mut warnings = Vec::new();
        let mut raw: Vec<(MeshSource, Arc<Mesh>)> = Vec::new();
        let mut done: Vec<(MeshSource, NormalOptions, Arc<Mesh>)> = Vec::new();
        let mut gltfs: Vec<(PathBuf, Arc<Vec<Object>>)> = Vec::new();
        let mut textures = TextureCache::new(files, self.texture_limits);
        let mut envs = EnvCache::new(files);
        let mut settings = self.settings;
        if let Some(e) = &self.environment {
            settings.environment = Some(envs.get(e, &self.texture_limits)?);
        }
        let mut objects = Vec::with_capacity(self.objects.len());
        let mut sources = Vec::with_capacity(self.objects.len());
        for (index, d) in self.objects.into_iter().enumerate() {
            let at = &d.mesh_location;
            let overrides = MapOverrides {
                diffuse: d.texture.is_some(),
                specular: d.specular_texture.is_some(),
                bump: d.bump.is_some(),
                normal: d.normal_map.is_some(),
            };
            let parts: Vec<Object> = match &d.mesh {
                MeshSource::Gltf(path) => {
                    let loaded = match gltfs.iter().find(|(p, _)| p == path) {
                        Some((_, g)) => g.clone(),
                        None => {
                            let g = gltf::load_in(files, path, &self.texture_limits)
                                .map_err(|e| at_key(at, "cannot load the glTF file", e))?;
                            warnings.extend(g.warnings.iter().map(|w| format!("{}: {w}", at.key)));
                            if g.objects.is_empty() {
                                warnings.push(format!(
                                    "{}: the glTF file has no triangles to draw",
                                    at.key
                                ));
                            }
                            let g = Arc::new(g.objects);
                            gltfs.push((path.clone(), g.clone()));
                            g
                        }
                    };
                    loaded.iter().map(|g| gltf_part(&d, g, &mut done)).collect()
                }
                MeshSource::File(_) | MeshSource::Shape(_) | MeshSource::Mesh(_) => {
                    let found = match &d.mesh {
                        // The caller's mesh is its own loaded form.
                        MeshSource::Mesh(m) => Some(m.clone()),
                        _ => raw
                            .iter()
                            .find(|(s, _)| *s == d.mesh)
                            .map(|(_, m)| m.clone()),
                    };
                    let source_mesh = match found {
                        Some(m) => m,
                        None => {
                            let (mesh, w) = loader(&d.mesh)
                                .map_err(|e| at_key(at, "cannot load the mesh", e))?;
                            mesh.validate()
                                .map_err(|e| at_key(at, "cannot use the mesh", e))?;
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
                    let materials = materials_for(
                        &mesh,
                        d.material.as_ref(),
                        at,
                        &mut warnings,
                        &mut textures,
                        overrides,
                    )?;
                    vec![Object {
                        name: d.name.clone(),
                        mesh,
                        world_from_object: d.world_from_object,
                        materials,
                        shading: d.shading,
                        cull: d.cull,
                        interpolation: d.interpolation,
                    }]
                }
            };
            for mut o in parts {
                apply_maps(&d, &mut o, &mut textures, &mut envs, &self.texture_limits)?;
                apply_alpha(&d, &mut o, &mut warnings);
                warn_unused_maps(&d, &o, &mut warnings);
                objects.push(o);
                sources.push(index);
            }
        }
        let scene = Scene {
            settings,
            camera: self.camera,
            lights: self.lights,
            objects,
        };
        Ok(LoadedScene {
            scene,
            warnings,
            sources,
        })
    }
}

/// One object of a glTF file under the scene object `d`: placed by `d`'s
/// transform, with `d`'s shading, cull, interpolation, normals and
/// material where the file gives them (a `material` replaces every slot,
/// maps included, as it replaces an MTL material).
fn gltf_part(
    d: &ObjectDescription,
    g: &Object,
    done: &mut Vec<(MeshSource, NormalOptions, Arc<Mesh>)>,
) -> Object {
    let mut o = g.clone();
    o.name = if g.name.is_empty() {
        d.name.clone()
    } else {
        format!("{}/{}", d.name, g.name)
    };
    o.world_from_object = d.world_from_object * g.world_from_object;
    if d.given.shading {
        o.shading = d.shading;
    }
    if d.given.cull {
        o.cull = d.cull;
    }
    if d.given.interpolation {
        o.interpolation = d.interpolation;
    }
    if d.given.normals {
        // Keyed by the mesh's address: instances of one glTF mesh share it.
        let key = MeshSource::File(PathBuf::from(format!(
            "{}#{:p}",
            d.mesh_location.key,
            Arc::as_ptr(&g.mesh)
        )));
        o.mesh = match done.iter().find(|(s, n, _)| *s == key && *n == d.normals) {
            Some((_, _, m)) => m.clone(),
            None => {
                let mut m = normals::apply(&g.mesh, d.normals);
                m.parts_mut().tangents.clear();
                let m = Arc::new(m);
                done.push((key, d.normals, m.clone()));
                m
            }
        };
    }
    if let Some(m) = &d.material {
        o.materials = vec![m.clone(); o.materials.len().max(1)];
    }
    o
}

/// The object's `alpha_mode` for every material slot of `o`; without one,
/// a warning for each translucent material drawn opaque.
fn apply_alpha(d: &ObjectDescription, o: &mut Object, warnings: &mut Vec<String>) {
    if let Some(mode) = d.alpha_mode {
        for m in &mut o.materials {
            m.alpha_mode = mode;
        }
        return;
    }
    for m in &o.materials {
        if m.alpha < 1.0 && m.alpha_mode == AlphaMode::Opaque {
            warnings.push(format!(
                "{}: material \"{}\" is translucent (alpha {}) but drawn opaque: alpha_mode = \"blend\" \
                 on the object draws it translucent, \"mask\" cuts it out",
                d.mesh_location.key, m.name, m.alpha
            ));
        }
    }
    // A glTF file says OPAQUE itself (its alpha then means nothing); an
    // OBJ's or a shape's opaque texture with transparent texels is most
    // likely a cut-out the user expects to see (issue 13 §2).
    if matches!(d.mesh, MeshSource::Gltf(_)) {
        return;
    }
    let mut seen: Vec<*const crate::texture::Texture> = Vec::new();
    for m in o
        .materials
        .iter()
        .filter(|m| m.alpha_mode == AlphaMode::Opaque)
    {
        let Some(map) = &m.diffuse_map else { continue };
        let t = Arc::as_ptr(&map.texture);
        if seen.contains(&t) {
            continue;
        }
        seen.push(t);
        let transparent = map
            .texture
            .level(0)
            .is_some_and(|l| l.texels().iter().any(|c| c[3] < 1.0));
        if transparent {
            warnings.push(format!(
                "{}: the diffuse texture of material \"{}\" has transparent texels, but the object \
                 is drawn opaque, so its alpha is ignored: alpha_mode = \"mask\" cuts it out, \
                 \"blend\" draws it translucent",
                d.mesh_location.key, m.name
            ));
        }
    }
}

/// The object's own `texture`, `specular_texture`, `bump`, `normal_map`
/// and `reflection` keys, given to every material slot of `o`.
fn apply_maps(
    d: &ObjectDescription,
    o: &mut Object,
    textures: &mut TextureCache,
    envs: &mut EnvCache,
    limits: &Limits,
) -> Result<()> {
    let mesh = o.mesh.clone();
    if let Some(t) = &d.texture {
        let map = textures.map(t, &mesh)?;
        for m in &mut o.materials {
            m.diffuse_map = Some(map.clone());
        }
    }
    if let Some(t) = &d.specular_texture {
        let map = textures.map(t, &mesh)?;
        for m in &mut o.materials {
            m.specular_map = Some(map.clone());
        }
    }
    if let Some(b) = &d.bump {
        let bump = BumpMap {
            map: textures.map(&b.texture, &mesh)?,
            strength: b.strength,
            space: b.space,
        };
        for m in &mut o.materials {
            m.bump = Some(bump.clone());
        }
    }
    if let Some(n) = &d.normal_map {
        if mesh.uvs.is_empty() && n.texture.mapping == MappingDescription::Uv {
            return Err(n.texture.location.error(format!(
                "mesh '{}' has no texture coordinates (uvs), which a normal map needs for its \
                 tangent frame; give the normal map a mapping, e.g. mapping = {{ surface = \"sphere\" }}",
                mesh.name
            )));
        }
        let normal = NormalMap {
            map: textures.map(&n.texture, &mesh)?,
            scale: n.scale,
        };
        for m in &mut o.materials {
            m.normal_map = Some(normal.clone());
        }
    }
    if let Some(r) = &d.reflection {
        let source = match &r.source {
            EnvSourceDescription::Map(e) => EnvSource::Map(envs.get(e, limits)?),
            EnvSourceDescription::Scene { face_size } => EnvSource::Scene {
                face_size: *face_size,
            },
        };
        let reflection = Reflection {
            source,
            sampler: r.sampler,
            reflectivity: r.reflectivity,
            combine: r.combine,
        };
        for m in &mut o.materials {
            m.reflection = Some(reflection.clone());
        }
    }
    Ok(())
}

/// Bump and normal maps act in Phong shading only (ARCHITECTURE.md): an
/// object shaded otherwise that has one gets a warning saying so.
fn warn_unused_maps(d: &ObjectDescription, o: &Object, warnings: &mut Vec<String>) {
    if o.shading == Shading::Phong {
        return;
    }
    let mode = words::word(words::SHADINGS, o.shading);
    let object = d
        .mesh_location
        .key
        .strip_suffix(".mesh")
        .unwrap_or(&d.mesh_location.key);
    let has = |f: fn(&Material) -> bool| o.materials.iter().any(f);
    for (what, key, present) in [
        ("bump map", "bump", has(|m| m.bump.is_some())),
        ("normal map", "normal_map", has(|m| m.normal_map.is_some())),
    ] {
        if !present {
            continue;
        }
        let given = match key {
            "bump" => d.bump.is_some(),
            _ => d.normal_map.is_some(),
        };
        let at = if given {
            format!("{object}.{key}")
        } else {
            format!("{object}.mesh")
        };
        warnings.push(format!(
            "{at}: the {what} of '{}' has no effect: bump and normal maps act in Phong shading \
             only, and this object is shaded {mode}",
            o.name
        ));
    }
}

/// What makes two environment tables the same environment: the layout,
/// the file (or the six named faces) and the colour space.
type EnvKey = (EnvKind, PathBuf, Option<Vec<PathBuf>>, ColorSpace);

/// The environments of one scene build, each loaded once and shared.
struct EnvCache<'a> {
    files: &'a dyn Resolver,
    loaded: Vec<(EnvKey, Arc<Environment>)>,
}

impl<'a> EnvCache<'a> {
    fn new(files: &'a dyn Resolver) -> EnvCache<'a> {
        EnvCache {
            files,
            loaded: Vec::new(),
        }
    }

    /// The environment of `e`, loaded once (under `limits`); errors name
    /// its path's key.
    fn get(&mut self, e: &EnvDescription, limits: &Limits) -> Result<Arc<Environment>> {
        if let Some(GivenEnvironment(env)) = &e.given {
            return Ok(env.clone());
        }
        let key = (
            e.kind,
            self.files.identity(&e.path),
            e.faces
                .as_ref()
                .map(|f| f.iter().map(|p| self.files.identity(p)).collect::<Vec<_>>()),
            e.color_space,
        );
        if let Some((_, env)) = self.loaded.iter().find(|(k, _)| *k == key) {
            return Ok(env.clone());
        }
        let env = load_environment(self.files, e, limits).map_err(|err| {
            e.location
                .error(format!("cannot load the environment: {err}"))
        })?;
        let env = Arc::new(env);
        self.loaded.push((key, env.clone()));
        Ok(env)
    }
}

/// Loads one environment table's image(s).
fn load_environment(
    files: &dyn Resolver,
    e: &EnvDescription,
    limits: &Limits,
) -> Result<Environment> {
    let one = |path: &Path| image::load_in(files, path, e.color_space, limits);
    Ok(match e.kind {
        EnvKind::Cube => Environment::Cube(match &e.faces {
            Some(faces) => env::load_cube_files_in(files, faces, &e.path, e.color_space, limits)?,
            None => env::load_cube_faces_in(files, &e.path, e.color_space, limits)?,
        }),
        EnvKind::Cross => Environment::Cube(CubeMap::from_cross(&one(&e.path)?)?),
        EnvKind::Sphere => Environment::Sphere(one(&e.path)?),
        EnvKind::Cylinder => Environment::Cylinder(one(&e.path)?),
    })
}

/// The textures of one scene build: each image file (per colour space) and
/// each procedural texture is made once, then shared through its `Arc`.
struct TextureCache<'a> {
    files: &'a dyn Resolver,
    limits: Limits,
    images: Vec<((PathBuf, ColorSpace), Arc<Texture>)>,
    procedurals: Vec<((Procedural, u32, u32), Arc<Texture>)>,
}

impl<'a> TextureCache<'a> {
    fn new(files: &'a dyn Resolver, limits: Limits) -> TextureCache<'a> {
        TextureCache {
            files,
            limits,
            images: Vec::new(),
            procedurals: Vec::new(),
        }
    }

    /// The image at `path`, loaded once. Two spellings of one file (`./a.png`
    /// and `a.png`) are one entry: the key is the resolver's identity of the
    /// file (on disk, the canonical path).
    fn image(&mut self, path: &Path, space: ColorSpace) -> Result<Arc<Texture>> {
        let key = (self.files.identity(path), space);
        if let Some((_, t)) = self.images.iter().find(|(k, _)| *k == key) {
            return Ok(t.clone());
        }
        let t = Arc::new(image::load_in(self.files, path, space, &self.limits)?);
        self.images.push((key, t.clone()));
        Ok(t)
    }

    /// The pattern rendered at `w` × `h`, made once; the scene's limits
    /// bound it as they bound a decoded image.
    fn procedural(&mut self, p: &Procedural, w: u32, h: u32) -> Result<Arc<Texture>> {
        let key = (*p, w, h);
        if let Some((_, t)) = self.procedurals.iter().find(|(k, _)| *k == key) {
            return Ok(t.clone());
        }
        self.limits.check_made(p.name(), w, h)?;
        let t = Arc::new(p.to_texture(w, h)?);
        self.procedurals.push((key, t.clone()));
        Ok(t)
    }

    /// The [`TextureMap`] of a `texture` key on `mesh`; errors name the key.
    fn map(&mut self, d: &TextureDescription, mesh: &Mesh) -> Result<TextureMap> {
        let coords = tex_coords(d, mesh)?;
        let texture = match &d.source {
            TextureSource::Texture(t) => t.clone(),
            TextureSource::Image { path, color_space } => {
                self.image(path, *color_space).map_err(|e| {
                    d.source_location
                        .error(format!("cannot load the texture: {e}"))
                })?
            }
            TextureSource::Procedural {
                pattern,
                width,
                height,
            } => self.procedural(pattern, *width, *height).map_err(|e| {
                d.source_location
                    .error(format!("cannot make the texture: {e}"))
            })?,
        };
        Ok(TextureMap {
            texture,
            sampler: d.sampler,
            coords,
            scale: d.scale,
            offset: d.offset,
            rotation: 0.0,
        })
    }
}

/// The texture coordinates of a `texture` key on `mesh`: its uvs (which it
/// must have) or a two-part mapping, fitted where the key leaves it open.
fn tex_coords(d: &TextureDescription, mesh: &Mesh) -> Result<TexCoords> {
    let at = &d.mapping_location;
    match d.mapping {
        MappingDescription::Uv => {
            if mesh.uvs.is_empty() {
                return Err(at.error(format!(
                    "mesh '{}' has no texture coordinates (uvs); give the texture a mapping, \
                     e.g. mapping = {{ surface = \"sphere\" }}",
                    mesh.name
                )));
            }
            Ok(TexCoords::Uv)
        }
        MappingDescription::TwoPart {
            surface,
            via,
            centre,
            axes,
            size,
            blend,
        } => {
            let fitted =
                TexCoords::fit(surface, via, mesh).map_err(|e| at.error(bare_message(e)))?;
            let TexCoords::TwoPart {
                mut mapping,
                centroid,
            } = fitted
            else {
                return Err(at.error("the fitted mapping is not a two-part mapping"));
            };
            let f = mapping.frame;
            let [x, y, z] = axes.unwrap_or(f.axes());
            let fs = f.size();
            let size = Vec3::new(
                size[0].unwrap_or(fs.x),
                size[1].unwrap_or(fs.y),
                size[2].unwrap_or(fs.z),
            );
            mapping.frame = Frame::new(centre.unwrap_or(f.centre()), x, y, z, size)
                .map_err(|e| at.error(bare_message(e)))?;
            mapping.box_blend = blend;
            Ok(TexCoords::TwoPart { mapping, centroid })
        }
    }
}

/// A library error's message without the "invalid …:" prefix.
fn bare_message(e: Error) -> String {
    match e {
        Error::Invalid { message, .. } => message,
        other => other.to_string(),
    }
}

/// Most material slots a mesh may use.
const MAX_MATERIAL_SLOTS: usize = 1 << 16;

/// Which MTL maps the object's own keys replace (and so are not loaded).
#[derive(Clone, Copy)]
struct MapOverrides {
    diffuse: bool,
    specular: bool,
    bump: bool,
    normal: bool,
}

/// One material per slot of `mesh` (see the module doc).
fn materials_for(
    mesh: &Mesh,
    given: Option<&Material>,
    at: &Location,
    warnings: &mut Vec<String>,
    textures: &mut TextureCache,
    overrides: MapOverrides,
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
                Some(mtl) => {
                    let mut m = from_mtl(mtl, at, warnings);
                    let has_uvs = !mesh.uvs.is_empty();
                    let mut map = |statement: &str,
                                   path: Option<&str>,
                                   options: &str,
                                   space: ColorSpace,
                                   warnings: &mut Vec<String>| {
                        mtl_map(
                            mtl, statement, path, options, space, has_uvs, at, warnings, textures,
                        )
                    };
                    if !overrides.diffuse {
                        m.diffuse_map = map(
                            "map_Kd",
                            mtl.map_kd.as_deref(),
                            &mtl.map_kd_options,
                            ColorSpace::Srgb,
                            warnings,
                        )
                        .map(|(t, _)| t);
                    }
                    if !overrides.specular {
                        m.specular_map = map(
                            "map_Ks",
                            mtl.map_ks.as_deref(),
                            &mtl.map_ks_options,
                            ColorSpace::Srgb,
                            warnings,
                        )
                        .map(|(t, _)| t);
                    }
                    if !overrides.bump {
                        m.bump = map(
                            "bump",
                            mtl.map_bump.as_deref(),
                            &mtl.map_bump_options,
                            ColorSpace::Linear,
                            warnings,
                        )
                        .map(|(map, bm)| BumpMap {
                            map,
                            strength: bm.unwrap_or(1.0),
                            space: BumpSpace::Surface,
                        });
                    }
                    if !overrides.normal {
                        m.normal_map = map(
                            "norm",
                            mtl.map_norm.as_deref(),
                            &mtl.map_norm_options,
                            ColorSpace::Linear,
                            warnings,
                        )
                        .map(|(map, _)| NormalMap { map, scale: 1.0 });
                    }
                    m
                }
                None => Material::default(),
            })
            .collect(),
    })
}

/// An MTL map (`map_Kd`, `map_Ks`: sRGB colour; `bump`, `norm`: linear
/// data) as a [`TextureMap`] through the mesh's uvs, its path relative to
/// the MTL's folder and its options applied ([`mtl_options`]), with the
/// `-bm` value of a `bump` statement. Every failure is a warning and `None`.
#[allow(clippy::too_many_arguments)]
fn mtl_map(
    mtl: &MtlMaterial,
    statement: &str,
    path: Option<&str>,
    options: &str,
    space: ColorSpace,
    has_uvs: bool,
    at: &Location,
    warnings: &mut Vec<String>,
    textures: &mut TextureCache,
) -> Option<(TextureMap, Option<f32>)> {
    let path = path?;
    let full = mtl.dir.join(path);
    let prefix = format!(
        "{}: material \"{}\": {statement} '{path}'",
        at.key, mtl.name
    );
    if !has_uvs {
        warnings.push(format!(
            "{prefix}: the mesh has no texture coordinates (vt); the map is not used"
        ));
        return None;
    }
    if !textures.files.is_file(&full) {
        // The OBJ loader has already said that the file is missing.
        let said = warnings
            .iter()
            .any(|w| w.contains(&format!("'{path}' not found")));
        if !said {
            warnings.push(format!(
                "{prefix} not found ({}); the map is not used",
                full.display()
            ));
        }
        return None;
    }
    let (sampler, scale, offset, bm) = mtl_options(options, statement == "bump", &mut |w| {
        warnings.push(format!("{prefix}: {w}"))
    });
    match textures.image(&full, space) {
        Ok(texture) => Some((
            TextureMap {
                texture,
                sampler,
                coords: TexCoords::Uv,
                scale,
                offset,
                rotation: 0.0,
            },
            bm,
        )),
        Err(e) => {
            warnings.push(format!(
                "{prefix}: cannot load the texture ({e}); the map is not used"
            ));
            None
        }
    }
}

/// The MTL texture options Gloss honours: `-s u [v [w]]` (scale, v and w
/// default 1), `-o u [v [w]]` (offset, default 0), `-clamp on|off` (wrap
/// clamp on both axes) and, with `bump` (a bump statement), `-bm k` (the
/// bump multiplier, returned). Any other option, and a malformed one, is
/// reported through `warn` and ignored. (`w` is for 3D textures and is
/// ignored.)
fn mtl_options(
    options: &str,
    bump: bool,
    warn: &mut dyn FnMut(String),
) -> (Sampler, Vec2, Vec2, Option<f32>) {
    let mut sampler = Sampler::default();
    let mut scale = Vec2::ONE;
    let mut offset = Vec2::ZERO;
    let mut bm = None;
    let toks: Vec<&str> = options.split_whitespace().collect();
    let mut i = 0;
    while i < toks.len() {
        let name = toks[i];
        i += 1;
        let start = i;
        // An option's arguments run to the next option name ("-0.5" is a number).
        while i < toks.len() && !(toks[i].starts_with('-') && toks[i].parse::<f32>().is_err()) {
            i += 1;
        }
        let args = &toks[start..i];
        let numbers: Option<Vec<f32>> = args
            .iter()
            .map(|a| a.parse::<f32>().ok().filter(|v| v.is_finite()))
            .collect();
        match (name, numbers) {
            ("-s" | "-o", Some(v)) if (1..=3).contains(&v.len()) => {
                let d = if name == "-s" { 1.0 } else { 0.0 };
                let uv = Vec2::new(v[0], v.get(1).copied().unwrap_or(d));
                if name == "-s" {
                    scale = uv;
                } else {
                    offset = uv;
                }
            }
            ("-clamp", _) if args == ["on"] => {
                sampler.wrap_u = Wrap::Clamp;
                sampler.wrap_v = Wrap::Clamp;
            }
            ("-clamp", _) if args == ["off"] => {
                sampler.wrap_u = Wrap::Repeat;
                sampler.wrap_v = Wrap::Repeat;
            }
            ("-bm", Some(v)) if bump && v.len() == 1 => bm = Some(v[0]),
            ("-bm", _) if bump => warn(format!(
                "option -bm {} is malformed (one number); ignored",
                args.join(" ")
            )),
            ("-s" | "-o" | "-clamp", _) => warn(format!(
                "option {name} {} is malformed; ignored",
                args.join(" ")
            )),
            _ => warn(format!("option {name} is not supported; ignored")),
        }
    }
    (sampler, scale, offset, bm)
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
    // Opacity: `d`, else 1 − `Tr` (d wins where both are given, as obj2gltf reads them).
    let alpha = match mtl.d.or(mtl.tr.map(|t| 1.0 - t)) {
        Some(a) if (0.0..=1.0).contains(&a) => a,
        Some(_) => {
            warnings.push(format!(
                "{}: material \"{}\": d (or 1 − Tr) is outside 0 to 1; using 1 (opaque)",
                at.key, mtl.name
            ));
            1.0
        }
        None => 1.0,
    };
    Material {
        name: mtl.name.clone(),
        ka,
        kd,
        ks,
        shininess,
        emission,
        model: d.model,
        alpha,
        ..Material::default()
    }
}

/// Reads at most [`MAX_SCENE_FILE_BYTES`] of `path` as UTF-8 text.
/// A scene file's text through `files`: at most [`MAX_SCENE_FILE_BYTES`],
/// UTF-8 (else an error at the bad byte's line and column).
pub fn read_text(files: &dyn Resolver, path: &Path) -> Result<String> {
    read_limited(files, path)
}

fn read_limited(files: &dyn Resolver, path: &Path) -> Result<String> {
    let bytes = files
        .read(path, MAX_SCENE_FILE_BYTES)
        .map_err(|e| match e {
            Error::Limit(_) => Error::Limit(format!(
                "{}: a scene file may be at most {MAX_SCENE_FILE_BYTES} bytes",
                path.display()
            )),
            e => e,
        })?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let prefix = String::from_utf8_lossy(&e.as_bytes()[..valid]).into_owned();
        let (line, column) = tree::line_column(&prefix, valid);
        Error::Scene {
            file: path.to_path_buf(),
            line,
            column,
            message: format!(
                "not UTF-8 text: byte {:#04x} at offset {valid} (a scene file is UTF-8 TOML or JSON)",
                e.as_bytes()[valid]
            ),
        }
    })
}
