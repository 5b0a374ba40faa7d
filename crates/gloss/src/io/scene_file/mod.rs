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
//! (`schema`, with `lights` and the words of `words`); docs/scene-format.md
//! documents that schema key by key. The build (`build`) makes each texture
//! and environment once (`textures`) and an object's materials from its
//! MTL (`mtl`).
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
//! `cube`, `cross`, `sphere`, `cylinder`, or `procedural`, a pattern such
//! as the built-in `"sky"` rendered as a sphere environment) or `"scene"`; `[render]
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

mod budget;
mod build;
mod lights;
mod mtl;
mod reader;
mod schema;
mod textures;
mod tree;
pub mod edit;
pub mod words;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use crate::color::ColorSpace;
use crate::error::{Error, Result};
use crate::geometry::shapes::Shape;
use crate::geometry::{normals, Mesh, MtlMaterial};
use crate::io::resolve::{Disk, Resolver, Sandbox};
use crate::io::{env, gltf, image, obj};
use crate::limits::{Budget, Limits, DEFAULT_MEMORY_LIMIT};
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
    /// `[render] memory_limit` (default [`DEFAULT_MEMORY_LIMIT`]): the
    /// memory budget the build checks before it allocates (docs/robustness.md,
    /// "Budgets"); a caller may set it before the build (`--memory-limit`).
    pub memory_limit: u64,
    /// Where the keys the budget names are written.
    pub(crate) spots: Spots,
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

/// Where the keys the memory budget names are written: the `[render]`
/// table and each `[[lights]]` entry.
#[derive(Clone, Debug, Default)]
pub(crate) struct Spots {
    pub(crate) render: Option<Location>,
    pub(crate) lights: Vec<Location>,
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
/// = … }`, `{ cylinder = … }`, `{ procedural = "sky" }`); the path is
/// resolved against the scene's folder.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvDescription {
    /// Which of `cube`, `cross`, `sphere`, `cylinder` and `procedural` was given.
    pub kind: EnvKind,
    /// That key's value: a folder or file-name prefix for `cube`, else an
    /// image file (the scene's folder when `faces` are named, or for
    /// `procedural`, which reads no file).
    pub path: PathBuf,
    /// `cube = { px = …, nx = …, py = …, ny = …, pz = …, nz = … }`: the six
    /// face files named one by one (+x, −x, +y, −y, +z, −z), for names no
    /// scheme of [`FACE_SCHEMES`](crate::image::FACE_SCHEMES) matches.
    pub faces: Option<Box<[PathBuf; 6]>>,
    /// The `color_space` key (default sRGB): how 8-bit images are read;
    /// float images are linear anyway.
    pub color_space: ColorSpace,
    /// Where the path (or the `procedural` name) is written (load errors
    /// are reported there).
    pub location: Location,
    /// `procedural = "NAME"` with its `params` and `size`: the pattern
    /// rendered as a latitude-longitude (sphere) environment. `Some` exactly
    /// when `kind` is [`EnvKind::Procedural`].
    pub procedural: Option<ProceduralEnvironment>,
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

/// A procedural pattern as a sphere environment: `{ procedural = "sky",
/// params = { … }, size = [w, h] }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProceduralEnvironment {
    /// The pattern with its `params` set and validated.
    pub pattern: Procedural,
    /// The `size` key's width (default 1024).
    pub width: u32,
    /// The `size` key's height (default 512).
    pub height: u32,
}

/// The four ways an environment image is laid out, and the generated one.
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
    /// A procedural pattern ([`EnvDescription::procedural`]) rendered as a
    /// latitude-longitude image: a sphere environment made without a file.
    Procedural,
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

/// [`load`] for a scene from someone else: every file it names (meshes,
/// MTL files and their maps, textures, environments, glTF buffers and
/// images) must lie inside the scene file's own folder, through a
/// [`Sandbox`] of the disk (docs/robustness.md, "Paths and sandbox"). A
/// path that leaves it is an error at its key, and is never opened. For
/// another resolver, [`load_in`] with [`Sandbox::for_file`].
pub fn load_sandboxed(path: &Path) -> Result<LoadedScene> {
    load_in(&Sandbox::for_file(Disk, path), path)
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

/// Reads and checks a scene without loading any mesh (no file is opened),
/// under the default memory limit ([`parse_within`]).
pub fn parse(text: &str, format: Format, file: &Path) -> Result<SceneDescription> {
    parse_within(text, format, file, DEFAULT_MEMORY_LIMIT)
}

/// [`parse`], refusing before it parses a text whose reading could take
/// more than `memory_limit` bytes (its size times the format's measured
/// factor, and its objects: docs/robustness.md, "Budgets"). The scene's
/// own `[render] memory_limit` is known only once it is read, so it
/// cannot raise this one; it bounds the build. The description's
/// `memory_limit` is the scene's key (or the default): a caller whose
/// limit overrides the scene's sets it after.
pub fn parse_within(
    text: &str,
    format: Format,
    file: &Path,
    memory_limit: u64,
) -> Result<SceneDescription> {
    if text.len() as u64 <= MAX_SCENE_FILE_BYTES {
        budget::check_text(text, format, file, memory_limit)?;
    }
    let root = syntax_tree(text, format, file)?;
    let ctx = reader::Ctx::new(file, text, format);
    let dir = file.parent().unwrap_or(Path::new(""));
    schema::scene(&ctx, &root, dir)
}

/// Checks only that `text` is well-formed TOML or JSON within
/// [`MAX_SCENE_FILE_BYTES`], with the error [`parse`] gives for it
/// (`file:line:column: TOML syntax error: …`); the keys are not read. For a
/// caller that edits the text's tree itself (the browser lab's scene
/// document) and leaves the keys to [`parse`].
pub fn check_syntax(text: &str, format: Format, file: &Path) -> Result<()> {
    syntax_tree(text, format, file).map(|_| ())
}

/// The size check, then the syntax tree.
fn syntax_tree(text: &str, format: Format, file: &Path) -> Result<tree::Node> {
    if text.len() as u64 > MAX_SCENE_FILE_BYTES {
        return Err(Error::Limit(format!(
            "{}: a scene file may be at most {} bytes, this one is {}",
            file.display(),
            MAX_SCENE_FILE_BYTES,
            text.len()
        )));
    }
    tree::parse(text, format, file)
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
    let ctx = reader::Ctx::new(file, &text, Format::Toml);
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
