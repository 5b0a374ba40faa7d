//! The scene schema: walks the checked tree into a [`SceneDescription`].
//!
//! Every key of the format is read here, and only here, with its type,
//! default and allowed range; docs/scene-format.md describes the same keys.
//! No file is opened: mesh paths are resolved against the scene's folder but
//! not loaded.

use std::path::{Path, PathBuf};

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use crate::color::ColorSpace;
use crate::geometry::shapes::Shape;
use crate::limits::Limits;
use crate::mapping::{Frame, OMapping, Surface};
use crate::model::{AlphaMode, Camera, Material, NormalOptions, Projection, RenderSettings};
use crate::texture::env::FACE_NAMES;
use crate::texture::procedural::{self, Param, Procedural};
use crate::texture::{Sampler, Texture};

use super::reader::{Ctx, Field, OwnedField, Result, Table};
use super::tree::Node;
use super::words::*;
use super::{
    BumpDescription, EnvDescription, EnvKind, EnvSourceDescription, GivenKeys, Location,
    MappingDescription, MeshSource, NormalMapDescription, ObjectDescription, ProceduralEnvironment,
    ReflectionDescription, SceneDescription, TextureDescription, TextureSource,
};

/// Largest image side accepted.
pub(crate) const MAX_SIDE: i64 = crate::limits::MAX_FRAME_SIDE as i64;
/// Most worker threads accepted.
const MAX_THREADS: i64 = crate::limits::MAX_THREADS as i64;
/// Most segments (rings, subdivisions per side) of a built-in shape.
const MAX_SEGMENTS: u32 = 4096;

const TOP_KEYS: &[&str] = &["render", "camera", "lights", "objects"];
const RENDER_KEYS: &[&str] = &[
    "width",
    "height",
    "background",
    "threads",
    "encoding",
    "exposure",
    "tone_map",
    "tone_map_floats",
    "texture_limits",
    "environment",
    "bounces",
    "blend_order",
    "supersample",
    "samples",
    "memory_limit",
];
/// Largest `[render] exposure` either way, in stops (2^±64 spans f32's range).
const MAX_EXPOSURE: f32 = 64.0;
/// Largest `[render] supersample` factor (8×8 = 64 renders' worth of pixels).
const MAX_SUPERSAMPLE: u32 = crate::limits::MAX_SUPERSAMPLE;
/// Most `[render] bounces`.
const MAX_BOUNCES: i64 = 8;
/// Largest `face_size` of a cube map made from the scene.
const MAX_FACE_SIZE: u32 = crate::limits::MAX_SCENE_MAP_FACE;
const ENV_KEYS: &[&str] = &[
    "cube",
    "cross",
    "sphere",
    "cylinder",
    "procedural",
    "params",
    "size",
    "color_space",
];
const ENV_KINDS: &[(&str, EnvKind)] = &[
    ("cube", EnvKind::Cube),
    ("cross", EnvKind::Cross),
    ("sphere", EnvKind::Sphere),
    ("cylinder", EnvKind::Cylinder),
    ("procedural", EnvKind::Procedural),
];
/// The texels of a procedural environment without a `size`: 2:1, as a
/// latitude-longitude image is (0.35° a texel around the horizon).
const PROCEDURAL_ENV_SIZE: (u32, u32) = (1024, 512);
const REFLECTION_KEYS: &[&str] = &[
    "environment",
    "face_size",
    "reflectivity",
    "combine",
    "filter",
    "mag_filter",
    "lod_bias",
];
const LIMIT_KEYS: &[&str] = &["max_width", "max_height", "max_bytes"];
const CAMERA_KEYS: &[&str] = &[
    "eye",
    "target",
    "up",
    "projection",
    "fov",
    "height",
    "near",
    "far",
];
const OBJECT_KEYS: &[&str] = &[
    "name",
    "mesh",
    "transform",
    "material",
    "shading",
    "normals",
    "crease_angle",
    "cull",
    "interpolation",
    "texture",
    "specular_texture",
    "bump",
    "normal_map",
    "reflection",
    "alpha_mode",
    "alpha_cutoff",
];
const TEXTURE_KEYS: &[&str] = &[
    "image",
    "procedural",
    "params",
    "size",
    "color_space",
    "mapping",
    "filter",
    "mag_filter",
    "wrap",
    "scale",
    "offset",
    "lod_bias",
    "max_anisotropy",
];
const MAPPING_KEYS: &[&str] = &["surface", "via", "centre", "axes", "size", "blend"];
const TRANSFORM_KEYS: &[&str] = &["translate", "rotate", "scale", "matrix"];
const MATERIAL_KEYS: &[&str] = &[
    "name",
    "ka",
    "kd",
    "ks",
    "shininess",
    "emission",
    "model",
    "miss_color",
    "alpha",
];

#[derive(Clone, Copy)]
enum ShapeKind {
    Teapot,
    UvSphere,
    Icosphere,
    Cube,
    Cylinder,
    Cone,
    Torus,
    Plane,
}

const SHAPES: &[(&str, ShapeKind)] = &[
    ("teapot", ShapeKind::Teapot),
    ("uv_sphere", ShapeKind::UvSphere),
    ("icosphere", ShapeKind::Icosphere),
    ("cube", ShapeKind::Cube),
    ("cylinder", ShapeKind::Cylinder),
    ("cone", ShapeKind::Cone),
    ("torus", ShapeKind::Torus),
    ("plane", ShapeKind::Plane),
];

/// Reads a whole document.
pub(crate) fn scene(ctx: &Ctx<'_>, root: &Node, scene_dir: &Path) -> Result<SceneDescription> {
    let root_field = Field {
        ctx,
        node: root,
        path: "",
    };
    if !matches!(root.value, super::tree::Value::Table(_)) {
        return Err(root_field.type_error("a table (a JSON object)"));
    }
    let top = root_field.table(TOP_KEYS)?;
    let (settings, texture_limits, environment) = match top.get("render") {
        Some(f) => render(f.field(), scene_dir)?,
        None => (RenderSettings::default(), Limits::default(), None),
    };
    let render_at = top.get("render").map(|f| location(f.field()));
    let memory_limit = match top.get("render") {
        Some(f) => {
            let field = f.field();
            let t = field.table(RENDER_KEYS)?;
            t.opt("memory_limit", memory_limit)?
        }
        None => None,
    };
    let camera = match top.get("camera") {
        Some(f) => camera(f.field())?,
        None => Camera::default(),
    };
    let mut lights = Vec::new();
    let mut light_locations = Vec::new();
    if let Some(f) = top.get("lights") {
        for item in f.field().array("an array of tables ([[lights]])")? {
            lights.push(super::lights::light(item.field())?);
            light_locations.push(location(item.field()));
        }
    }
    let mut objects = Vec::new();
    if let Some(f) = top.get("objects") {
        for (i, item) in f
            .field()
            .array("an array of tables ([[objects]])")?
            .iter()
            .enumerate()
        {
            objects.push(object(item.field(), i, scene_dir)?);
        }
    }
    // Values each finite can still make matrices that overflow (fov = 1e-40).
    let aspect = settings.width as f32 / settings.height as f32;
    if !camera.view_from_world().is_finite() || !camera.clip_from_view(aspect).is_finite() {
        let msg = "the view or projection matrix is not finite (values too large or too small)";
        return Err(match top.get("camera") {
            Some(f) => f.field().error(msg),
            None => root_field.error(msg),
        });
    }
    Ok(SceneDescription {
        settings,
        texture_limits,
        memory_limit: memory_limit.unwrap_or(crate::limits::DEFAULT_MEMORY_LIMIT),
        spots: super::Spots {
            render: render_at,
            lights: light_locations,
        },
        camera,
        lights,
        objects,
        environment,
    })
}

fn render(
    f: Field<'_>,
    scene_dir: &Path,
) -> Result<(RenderSettings, Limits, Option<EnvDescription>)> {
    let t = f.table(RENDER_KEYS)?;
    let mut s = RenderSettings::default();
    if let Some(v) = t.opt("width", |f| f.int_in(1, MAX_SIDE))? {
        s.width = v as u32;
    }
    if let Some(v) = t.opt("height", |f| f.int_in(1, MAX_SIDE))? {
        s.height = v as u32;
    }
    if s.width as u64 * s.height as u64 > crate::limits::MAX_FRAME_PIXELS {
        return Err(t.error(format!(
            "{}x{} is over the limit of {} pixels (8192x8192)",
            s.width,
            s.height,
            crate::limits::MAX_FRAME_PIXELS
        )));
    }
    if let Some(v) = t.opt("background", background)? {
        s.background = v;
    }
    if let Some(v) = t.opt("threads", |f| f.int_in(0, MAX_THREADS))? {
        s.threads = v as usize;
    }
    if let Some(v) = t.opt("encoding", |f| f.choice(ENCODINGS))? {
        s.encoding = v;
    }
    if let Some(v) = t.opt("exposure", |f| {
        f.f32_where(
            |v| (-MAX_EXPOSURE..=MAX_EXPOSURE).contains(&v),
            "must be between -64 and 64 stops",
        )
    })? {
        s.exposure = v;
    }
    if let Some(v) = t.opt("tone_map", |f| f.choice(TONE_MAPS))? {
        s.tone_map = v;
    }
    if let Some(v) = t.opt("tone_map_floats", |f| f.bool())? {
        s.tone_map_floats = v;
    }
    let limits = t.opt("texture_limits", texture_limits)?.unwrap_or_default();
    if let Some(b) = t.opt("blend_order", |f| f.choice(BLEND_ORDERS))? {
        s.blend_order = b;
    }
    if let Some(b) = t.opt("bounces", |f| f.int_in(1, MAX_BOUNCES))? {
        s.bounces = b as u32;
    }
    if let Some(n) = t.opt("samples", |f| {
        let n = f.int_in(1, 16)?;
        if crate::raster::samples::COUNTS.contains(&(n as u32)) {
            Ok(n as u32)
        } else {
            Err(f.error(format!("must be 1, 2, 4, 8 or 16, found {n}")))
        }
    })? {
        s.samples = n;
    }
    if let Some(k) = t.opt("supersample", |f| f.int_in(1, MAX_SUPERSAMPLE as i64))? {
        s.supersample = k as u32;
    }
    let env = t.opt("environment", |f| environment(f, scene_dir))?;
    Ok((s, limits, env))
}

/// An environment table: exactly one of `cube`, `cross`, `sphere`,
/// `cylinder` (a path) and `color_space`, or `procedural` (a pattern's
/// name) with `params` and `size`.
fn environment(f: Field<'_>, scene_dir: &Path) -> Result<EnvDescription> {
    if !matches!(f.node.value, super::tree::Value::Table(_)) {
        return Err(f.type_error(
            "an environment table ({ cube = \"folder/\" }, { cross = … }, { sphere = … }, { cylinder = … } or { procedural = \"sky\" })",
        ));
    }
    let t = f.table(ENV_KEYS)?;
    let mut given: Vec<(OwnedField<'_>, EnvKind)> = ENV_KINDS
        .iter()
        .filter_map(|(k, kind)| t.get(k).map(|g| (g, *kind)))
        .collect();
    given.sort_by_key(|(g, _)| g.key_offset);
    if given.len() > 1 {
        return Err(f.ctx.error_at(
            given[1].0.key_offset,
            format!(
                "{}: give exactly one of cube, cross, sphere, cylinder and procedural",
                t.path
            ),
        ));
    }
    let Some((pf, kind)) = given.pop() else {
        return Err(t.missing(
            "cube",
            " (or \"cross\", \"sphere\", \"cylinder\": the environment's image file(s); \
             or \"procedural\": a generated one, such as { procedural = \"sky\" })",
        ));
    };
    let procedural_only = |key: &str, why: &str| -> Result<()> {
        match t.get(key) {
            Some(k) if kind != EnvKind::Procedural => Err(k.field().error(why)),
            _ => Ok(()),
        }
    };
    procedural_only(
        "params",
        "only a procedural environment has params (an image's texels come from its file)",
    )?;
    procedural_only(
        "size",
        "only a procedural environment has a size (an image's size is that of its file)",
    )?;
    if kind == EnvKind::Procedural {
        if let Some(c) = t.get("color_space") {
            return Err(c.field().error(
                "a procedural environment is linear already; color_space is for image files",
            ));
        }
        let name_field = pf.field();
        let (pattern, width, height) = procedural_source(&t, name_field, PROCEDURAL_ENV_SIZE)?;
        return Ok(EnvDescription {
            kind,
            path: scene_dir.to_path_buf(),
            faces: None,
            color_space: ColorSpace::Linear,
            location: location(name_field),
            procedural: Some(ProceduralEnvironment {
                pattern,
                width,
                height,
            }),
            given: None,
        });
    }
    // `cube = { px = "…", nx = "…", … }`: six files named one by one.
    let field = pf.field();
    let faces = match (&field.node.value, kind) {
        (super::tree::Value::Table(_), EnvKind::Cube) => {
            let ft = field.table(&FACE_NAMES)?;
            let mut faces: Vec<PathBuf> = Vec::with_capacity(6);
            for name in FACE_NAMES {
                let face = ft.get(name).ok_or_else(|| {
                    ft.missing(
                        name,
                        " (a cube table names all six faces: px nx py ny pz nz)",
                    )
                })?;
                let p = face.field().str()?;
                if p.is_empty() {
                    return Err(face.field().error("the path is empty"));
                }
                faces.push(scene_dir.join(p));
            }
            Some(Box::new(faces.try_into().expect("six faces")))
        }
        _ => None,
    };
    let path = match faces {
        Some(_) => String::new(),
        None => {
            let p = field.str().map_err(|_| {
                field.type_error(if kind == EnvKind::Cube {
                    "a folder or file-name prefix (\"sky/\"), or a table of six files { px = …, nx = …, py = …, ny = …, pz = …, nz = … }"
                } else {
                    "an image file path"
                })
            })?;
            if p.is_empty() {
                return Err(field.error("the path is empty"));
            }
            p.to_string()
        }
    };
    let color_space = t
        .opt("color_space", |f| f.choice(COLOR_SPACES))?
        .unwrap_or(ColorSpace::Srgb);
    Ok(EnvDescription {
        kind,
        path: scene_dir.join(path),
        faces,
        color_space,
        location: location(pf.field()),
        procedural: None,
        given: None,
    })
}

/// `memory_limit`: bytes, an integer or a string with a unit ("4 GiB").
fn memory_limit(f: Field<'_>) -> Result<u64> {
    match &f.node.value {
        super::tree::Value::Int(_) => Ok(f.int_in(1, i64::MAX)? as u64),
        super::tree::Value::Str(_) => crate::limits::parse_bytes(f.str()?).map_err(|m| f.error(m)),
        _ => Err(f.type_error("a number of bytes or a size such as \"512 MiB\"")),
    }
}

/// `{ max_width, max_height, max_bytes }`, each optional.
fn texture_limits(f: Field<'_>) -> Result<Limits> {
    let t = f.table(LIMIT_KEYS)?;
    let mut l = Limits::default();
    let side = |f: Field<'_>| f.u32_in(1, Texture::MAX_SIDE);
    if let Some(v) = t.opt("max_width", side)? {
        l.max_width = v;
    }
    if let Some(v) = t.opt("max_height", side)? {
        l.max_height = v;
    }
    if let Some(v) = t.opt("max_bytes", |f| f.int_in(1, i64::MAX))? {
        l.max_bytes = v as u64;
    }
    Ok(l)
}

/// `[r, g, b]`, `[r, g, b, a]` or one grey number; alpha defaults to 1.
fn background(f: Field<'_>) -> Result<[f32; 4]> {
    const EXPECTED: &str = "a number or an array of 3 or 4 numbers";
    let v = match &f.node.value {
        super::tree::Value::Array(items) if items.len() == 3 || items.len() == 4 => {
            f.numbers(items.len(), EXPECTED)?
        }
        super::tree::Value::Array(_) => return Err(f.type_error(EXPECTED)),
        _ => vec![f.color()?.x],
    };
    let rgba = match v.as_slice() {
        [g] => [*g, *g, *g, 1.0],
        [r, g, b] => [*r, *g, *b, 1.0],
        [r, g, b, a] => [*r, *g, *b, *a],
        _ => return Err(f.type_error(EXPECTED)),
    };
    if rgba[..3].iter().any(|c| *c < 0.0) || !(0.0..=1.0).contains(&rgba[3]) {
        return Err(f.error(format!(
            "colour channels must be ≥ 0 and alpha in [0, 1], found {}",
            f.source()
        )));
    }
    Ok(rgba)
}

#[derive(Clone, Copy)]
enum ProjectionKind {
    Perspective,
    Orthographic,
}

fn camera(f: Field<'_>) -> Result<Camera> {
    let t = f.table(CAMERA_KEYS)?;
    let mut c = Camera::default();
    let eye = t.get("eye");
    let target = t.get("target");
    let up = t.get("up");
    if let Some(e) = &eye {
        c.eye = e.field().vec3()?;
    }
    if let Some(e) = &target {
        c.target = e.field().vec3()?;
    }
    if let Some(e) = &up {
        c.up = e.field().direction()?;
    }
    let kind = t
        .opt("projection", |f| {
            f.choice(&[
                ("perspective", ProjectionKind::Perspective),
                ("orthographic", ProjectionKind::Orthographic),
            ])
        })?
        .unwrap_or(ProjectionKind::Perspective);
    let fov = t.get("fov");
    let height = t.get("height");
    c.projection = match kind {
        ProjectionKind::Perspective => {
            if let Some(h) = &height {
                return Err(h.field().error(
                    "only an orthographic camera has a height (use fov for a perspective one)",
                ));
            }
            let fov_y_deg = match &fov {
                Some(f) => f.field().f32_where(
                    |v| v > 0.0 && v < 180.0,
                    "must be between 0 and 180 degrees (exclusive)",
                )?,
                None => 45.0,
            };
            Projection::Perspective { fov_y_deg }
        }
        ProjectionKind::Orthographic => {
            if let Some(f) = &fov {
                return Err(f.field().error("only a perspective camera has a field of view (use height for an orthographic one)"));
            }
            let h = t.get("height").ok_or_else(|| {
                t.missing(
                    "height",
                    " (the vertical extent of the view in world units, for an orthographic camera)",
                )
            })?;
            Projection::Orthographic {
                height: h.field().f32_where(|v| v > 0.0, "must be > 0")?,
            }
        }
    };
    let near = t.get("near");
    let far = t.get("far");
    if let Some(n) = &near {
        c.near = match kind {
            ProjectionKind::Perspective => n
                .field()
                .f32_where(|v| v > 0.0, "must be > 0 for a perspective camera")?,
            ProjectionKind::Orthographic => n.field().f32()?,
        };
    }
    if let Some(fa) = &far {
        c.far = fa.field().f32()?;
    }
    if c.far <= c.near {
        let at = far.as_ref().or(near.as_ref());
        let msg = format!("far ({}) must be greater than near ({})", c.far, c.near);
        return Err(match at {
            Some(a) => a.field().error(msg),
            None => t.error(msg),
        });
    }
    // The look-at frame must exist: a view direction, and an up not along it.
    let view = c.target - c.eye;
    let first = |fields: [&Option<OwnedField<'_>>; 2], msg: &str| match fields
        .iter()
        .find_map(|f| f.as_ref())
    {
        Some(f) => f.field().error(msg),
        None => t.error(msg),
    };
    if !view.length_squared().is_finite() {
        return Err(first(
            [&target, &eye],
            "eye and target are too far apart (the distance overflows)",
        ));
    }
    if view.length_squared() <= 1e-20 * c.eye.length_squared().max(1.0) {
        return Err(first(
            [&target, &eye],
            "eye and target are the same point: the camera has no view direction",
        ));
    }
    if view.normalize().cross(c.up.normalize()).length() < 1e-6 {
        return Err(first(
            [&up, &target],
            "up is parallel to the view direction (target − eye), so the camera's roll is undefined",
        ));
    }
    Ok(c)
}

fn object(f: Field<'_>, index: usize, scene_dir: &Path) -> Result<ObjectDescription> {
    let t = f.table(OBJECT_KEYS)?;
    let mesh_field = t.require("mesh")?;
    let mesh = mesh_source(mesh_field.field(), scene_dir)?;
    let (line, column) = f.ctx.position(mesh_field.node.span.start);
    let mesh_location = Location {
        file: f.ctx.file.to_path_buf(),
        line,
        column,
        key: mesh_field.path.clone(),
    };
    let name = match t.opt("name", |f| f.str().map(str::to_string))? {
        Some(n) => n,
        None => default_name(&mesh, index),
    };
    let world_from_object = match t.get("transform") {
        Some(tr) => transform(tr.field())?,
        None => Mat4::IDENTITY,
    };
    let material = t.opt("material", |f| material(f, &name))?;
    let shading = t
        .opt("shading", |f| f.choice(SHADINGS))?
        .unwrap_or_default();
    let source = t
        .opt("normals", |f| f.choice(NORMAL_SOURCES))?
        .unwrap_or_default();
    let crease_deg = t.opt("crease_angle", |f| {
        f.f32_where(
            |v| (0.0..=180.0).contains(&v),
            "must be between 0 and 180 degrees",
        )
    })?;
    let cull = t.opt("cull", |f| f.choice(CULLS))?.unwrap_or_default();
    let interpolation = t
        .opt("interpolation", |f| f.choice(INTERPOLATIONS))?
        .unwrap_or_default();
    let diffuse_map = t.opt("texture", |f| texture(f, scene_dir))?;
    let specular_map = t.opt("specular_texture", |f| texture(f, scene_dir))?;
    let bump = t.opt("bump", |f| bump(f, scene_dir))?;
    let normal_map = t.opt("normal_map", |f| normal_map(f, scene_dir))?;
    let reflection = t.opt("reflection", |f| reflection(f, scene_dir))?;
    let alpha_mode = alpha_mode(&t)?;
    let given = GivenKeys {
        shading: t.get("shading").is_some(),
        cull: t.get("cull").is_some(),
        normals: t.get("normals").is_some() || t.get("crease_angle").is_some(),
        interpolation: t.get("interpolation").is_some(),
    };
    Ok(ObjectDescription {
        name,
        mesh,
        mesh_location,
        texture: diffuse_map,
        specular_texture: specular_map,
        bump,
        normal_map,
        reflection,
        given,
        world_from_object,
        material,
        normals: NormalOptions { source, crease_deg },
        shading,
        cull,
        interpolation,
        alpha_mode,
    })
}

/// An object's `alpha_mode` and `alpha_cutoff` keys (docs/scene-format.md,
/// "Alpha masks").
fn alpha_mode(t: &Table<'_>) -> Result<Option<AlphaMode>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mode {
        Opaque,
        Mask,
        Blend,
    }
    let mode = t.opt("alpha_mode", |f| {
        f.choice(&[
            ("opaque", Mode::Opaque),
            ("mask", Mode::Mask),
            ("blend", Mode::Blend),
        ])
    })?;
    let cutoff = t.opt("alpha_cutoff", |f| {
        f.f32_where(|v| (0.0..=1.0).contains(&v), "must be between 0 and 1")
    })?;
    if cutoff.is_some() && mode != Some(Mode::Mask) {
        let f = t.get("alpha_cutoff").expect("read above");
        return Err(f
            .field()
            .error("has no effect without alpha_mode = \"mask\""));
    }
    Ok(match mode {
        None => None,
        Some(Mode::Opaque) => Some(AlphaMode::Opaque),
        Some(Mode::Blend) => Some(AlphaMode::Blend),
        Some(Mode::Mask) => Some(AlphaMode::Mask {
            cutoff: cutoff.unwrap_or(0.5),
        }),
    })
}

fn default_name(mesh: &MeshSource, index: usize) -> String {
    match mesh {
        MeshSource::File(p) | MeshSource::Gltf(p) => {
            p.file_stem().map(|s| s.to_string_lossy().into_owned())
        }
        MeshSource::Mesh(m) => Some(m.name.clone()),
        MeshSource::Shape(s) => SHAPES
            .iter()
            .find(|(_, k)| shape_kind(s) as u8 == *k as u8)
            .map(|(n, _)| n.to_string()),
    }
    .unwrap_or_else(|| format!("object {index}"))
}

fn shape_kind(s: &Shape) -> ShapeKind {
    match s {
        Shape::Teapot { .. } => ShapeKind::Teapot,
        Shape::UvSphere { .. } => ShapeKind::UvSphere,
        Shape::Icosphere { .. } => ShapeKind::Icosphere,
        Shape::Cube { .. } => ShapeKind::Cube,
        Shape::Cylinder { .. } => ShapeKind::Cylinder,
        Shape::Cone { .. } => ShapeKind::Cone,
        Shape::Torus { .. } => ShapeKind::Torus,
        Shape::Plane { .. } => ShapeKind::Plane,
    }
}

fn mesh_source(f: Field<'_>, scene_dir: &Path) -> Result<MeshSource> {
    match &f.node.value {
        super::tree::Value::Str(s) => {
            if s.is_empty() {
                return Err(f.error("the mesh path is empty"));
            }
            let path = scene_dir.join(s);
            let gltf = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
            Ok(if gltf {
                MeshSource::Gltf(path)
            } else {
                MeshSource::File(path)
            })
        }
        super::tree::Value::Table(entries) => {
            // `mesh = { file = "a.obj" }` is a guess many make: say how a file is given.
            if let Some(e) = entries
                .iter()
                .find(|e| matches!(e.key.as_str(), "file" | "path" | "obj" | "gltf"))
            {
                return Err(f.ctx.error_at(
                    e.key_span.start,
                    format!(
                        "\"{}\": a mesh file is given as the path itself: {} = \"model.obj\" (a table is a built-in shape: {{ shape = \"teapot\" }})",
                        e.key, f.path
                    ),
                ));
            }
            Ok(MeshSource::Shape(shape(f)?))
        }
        _ => Err(f.type_error("a file path (a string) or a shape table ({ shape = \"teapot\" })")),
    }
}

/// `{ shape = "name", parameter = value, … }`.
pub(crate) fn shape(f: Field<'_>) -> Result<Shape> {
    let names: Vec<&str> = SHAPES.iter().map(|(n, _)| *n).collect();
    let kind = match &f.node.value {
        super::tree::Value::Table(entries) => match entries.iter().find(|e| e.key == "shape") {
            Some(e) => Field {
                ctx: f.ctx,
                node: &e.node,
                path: &super::reader::child_path(f.path, "shape"),
            }
            .choice(SHAPES)?,
            None => {
                // Report a misspelt key (such as "shap") before the missing shape.
                let all = [
                    "shape",
                    "level",
                    "radius",
                    "segments",
                    "rings",
                    "subdivisions",
                    "size",
                    "height",
                    "capped",
                    "major",
                    "minor",
                    "segments_major",
                    "segments_minor",
                ];
                return Err(f
                    .table(&all)?
                    .missing("shape", &format!(" (one of {})", names.join(", "))));
            }
        },
        _ => return Err(f.type_error("a table")),
    };
    let count = |t: &Table<'_>, key: &str, lo: u32, default: u32| -> Result<u32> {
        Ok(t.opt(key, |f| f.u32_in(lo, MAX_SEGMENTS))?
            .unwrap_or(default))
    };
    let size = |t: &Table<'_>, key: &str, default: f32| -> Result<f32> {
        Ok(t.opt(key, |f| f.f32_where(|v| v > 0.0, "must be > 0"))?
            .unwrap_or(default))
    };
    Ok(match kind {
        ShapeKind::Teapot => {
            let t = f.table(&["shape", "level"])?;
            Shape::Teapot {
                level: t.opt("level", |f| f.u32_in(1, 64))?.unwrap_or(8),
            }
        }
        ShapeKind::UvSphere => {
            let t = f.table(&["shape", "radius", "segments", "rings"])?;
            Shape::UvSphere {
                radius: size(&t, "radius", 1.0)?,
                segments: count(&t, "segments", 3, 32)?,
                rings: count(&t, "rings", 2, 16)?,
            }
        }
        ShapeKind::Icosphere => {
            let t = f.table(&["shape", "radius", "subdivisions"])?;
            Shape::Icosphere {
                radius: size(&t, "radius", 1.0)?,
                subdivisions: t.opt("subdivisions", |f| f.u32_in(0, 8))?.unwrap_or(3),
            }
        }
        ShapeKind::Cube => {
            let t = f.table(&["shape", "size"])?;
            Shape::Cube {
                size: size(&t, "size", 2.0)?,
            }
        }
        ShapeKind::Cylinder | ShapeKind::Cone => {
            let t = f.table(&["shape", "radius", "height", "segments", "capped"])?;
            let radius = size(&t, "radius", 1.0)?;
            let height = size(&t, "height", 2.0)?;
            let segments = count(&t, "segments", 3, 32)?;
            let capped = t.opt("capped", |f| f.bool())?.unwrap_or(true);
            match kind {
                ShapeKind::Cone => Shape::Cone {
                    radius,
                    height,
                    segments,
                    capped,
                },
                _ => Shape::Cylinder {
                    radius,
                    height,
                    segments,
                    capped,
                },
            }
        }
        ShapeKind::Torus => {
            let t = f.table(&[
                "shape",
                "major",
                "minor",
                "segments_major",
                "segments_minor",
            ])?;
            Shape::Torus {
                major: size(&t, "major", 1.0)?,
                minor: size(&t, "minor", 0.25)?,
                segments_major: count(&t, "segments_major", 3, 48)?,
                segments_minor: count(&t, "segments_minor", 3, 24)?,
            }
        }
        ShapeKind::Plane => {
            let t = f.table(&["shape", "size", "subdivisions"])?;
            Shape::Plane {
                size: size(&t, "size", 2.0)?,
                subdivisions: count(&t, "subdivisions", 1, 1)?,
            }
        }
    })
}

/// `{ translate, rotate, scale }` (T · Rz · Ry · Rx · S) or `{ matrix }`.
fn transform(f: Field<'_>) -> Result<Mat4> {
    let t = f.table(TRANSFORM_KEYS)?;
    let mut given: Vec<OwnedField<'_>> = TRANSFORM_KEYS.iter().filter_map(|k| t.get(k)).collect();
    if given.len() > 1 && given.iter().any(|g| g.path.ends_with(".matrix")) {
        // Name the second of the conflicting keys in document order.
        given.sort_by_key(|g| g.key_offset);
        return Err(f.ctx.error_at(
            given[1].key_offset,
            format!(
                "{}: give either matrix or translate/rotate/scale, not both",
                t.path
            ),
        ));
    }
    if let Some(m) = t.get("matrix") {
        return matrix(m.field());
    }
    let translate = t.opt("translate", |f| f.vec3())?.unwrap_or(Vec3::ZERO);
    let rotate = t.opt("rotate", |f| f.vec3())?.unwrap_or(Vec3::ZERO);
    let scale = match t.get("scale") {
        Some(s) => {
            let s = s.field();
            let v = match &s.node.value {
                super::tree::Value::Array(_) => s.vec3()?,
                super::tree::Value::Int(_) | super::tree::Value::Float(_) => Vec3::splat(s.f32()?),
                _ => return Err(s.type_error("a number or an array of 3 numbers")),
            };
            if v.x == 0.0 || v.y == 0.0 || v.z == 0.0 {
                return Err(s.error(
                    "a zero scale makes the transform singular (the object would be flat)",
                ));
            }
            v
        }
        None => Vec3::ONE,
    };
    let r = rotate * (std::f32::consts::PI / 180.0);
    // Column vectors: S acts first, then Rx, Ry, Rz, then T.
    let m = Mat4::from_translation(translate)
        * Mat4::from_rotation_z(r.z)
        * Mat4::from_rotation_y(r.y)
        * Mat4::from_rotation_x(r.x)
        * Mat4::from_scale(scale);
    if !m.is_finite() {
        return Err(f.error("the transform overflows a 32-bit float"));
    }
    Ok(m)
}

/// Four rows of four numbers, row-major, for column vectors; affine, invertible.
fn matrix(f: Field<'_>) -> Result<Mat4> {
    const EXPECTED: &str = "an array of 4 rows of 4 numbers";
    let rows = f.array(EXPECTED)?;
    if rows.len() != 4 {
        return Err(f.type_error(EXPECTED));
    }
    let mut m = [[0.0f32; 4]; 4];
    for (i, row) in rows.iter().enumerate() {
        let v = row.field().numbers(4, "an array of 4 numbers (one row)")?;
        m[i].copy_from_slice(&v);
    }
    if m[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(rows[3].field().error(format!(
            "the last row must be [0, 0, 0, 1] (an affine transform), found {}",
            rows[3].field().source()
        )));
    }
    // Rows as written are the columns of the transpose.
    let mat = Mat4::from_cols_array_2d(&m).transpose();
    // det / (product of the column lengths) is scale-free: |sin| of how far
    // the columns are from lying in one plane. In f64 so that it cannot overflow.
    let linear = Mat3::from_mat4(mat).as_dmat3();
    let lengths = linear.x_axis.length() * linear.y_axis.length() * linear.z_axis.length();
    if lengths == 0.0 || (linear.determinant() / lengths).abs() < 1e-6 {
        return Err(f.error("the matrix is singular (it flattens the object and has no inverse)"));
    }
    debug_assert_eq!(mat.row(3), Vec4::W);
    Ok(mat)
}

fn material(f: Field<'_>, object_name: &str) -> Result<Material> {
    let t = f.table(MATERIAL_KEYS)?;
    let mut m = Material {
        name: object_name.to_string(),
        ..Material::default()
    };
    if let Some(n) = t.opt("name", |f| f.str().map(str::to_string))? {
        m.name = n;
    }
    if let Some(v) = t.opt("ka", |f| f.color())? {
        m.ka = v;
    }
    if let Some(v) = t.opt("kd", |f| f.color())? {
        m.kd = v;
    }
    if let Some(v) = t.opt("ks", |f| f.color())? {
        m.ks = v;
    }
    if let Some(v) = t.opt("shininess", |f| f.f32_where(|v| v >= 0.0, "must be ≥ 0"))? {
        m.shininess = v;
    }
    if let Some(v) = t.opt("emission", |f| f.color())? {
        m.emission = v;
    }
    if let Some(v) = t.opt("model", |f| f.choice(LIGHTING_MODELS))? {
        m.model = v;
    }
    if let Some(v) = t.opt("miss_color", |f| f.color())? {
        m.miss_color = v;
    }
    if let Some(v) = t.opt("alpha", |f| {
        f.f32_where(|v| (0.0..=1.0).contains(&v), "must be between 0 and 1")
    })? {
        m.alpha = v;
    }
    Ok(m)
}

/// Where a value was written, as a [`Location`].
fn location(f: Field<'_>) -> Location {
    let (line, column) = f.ctx.position(f.node.span.start);
    Location {
        file: f.ctx.file.to_path_buf(),
        line,
        column,
        key: f.path.to_string(),
    }
}

/// A `texture` or `specular_texture` table (docs/scene-format.md, "Textures").
fn texture(f: Field<'_>, scene_dir: &Path) -> Result<TextureDescription> {
    let t = f.table(TEXTURE_KEYS)?;
    texture_in(f, &t, scene_dir, ColorSpace::Srgb, "scale")
}

/// The texture keys are those of `texture` plus these.
fn with_texture_keys(extra: &[&'static str]) -> Vec<&'static str> {
    TEXTURE_KEYS.iter().chain(extra).copied().collect()
}

/// `bump = { <texture keys>, strength, space }`: a data texture (linear
/// unless `color_space` says otherwise).
fn bump(f: Field<'_>, scene_dir: &Path) -> Result<BumpDescription> {
    let t = f.table(&with_texture_keys(&["strength", "space"]))?;
    let texture = texture_in(f, &t, scene_dir, ColorSpace::Linear, "scale")?;
    let strength = t.opt("strength", |f| f.f32())?.unwrap_or(1.0);
    let space = t
        .opt("space", |f| f.choice(BUMP_SPACES))?
        .unwrap_or_default();
    Ok(BumpDescription {
        texture,
        strength,
        space,
    })
}

/// `normal_map = { <texture keys>, scale }`: `scale` is the normal's x/y
/// scale here, so the uv scale is `uv_scale`.
fn normal_map(f: Field<'_>, scene_dir: &Path) -> Result<NormalMapDescription> {
    let t = f.table(&with_texture_keys(&["uv_scale"]))?;
    let texture = texture_in(f, &t, scene_dir, ColorSpace::Linear, "uv_scale")?;
    let scale = t
        .opt("scale", |f| {
            if let super::tree::Value::Array(_) = f.node.value {
                return Err(f.error(
                    "in a normal_map, scale is the x/y scale of the normals (a number); \
                     the uv scale is uv_scale = [su, sv]",
                ));
            }
            f.f32()
        })?
        .unwrap_or(1.0);
    Ok(NormalMapDescription { texture, scale })
}

/// `reflection = { environment = <table> | "scene", face_size,
/// reflectivity, combine, filter, mag_filter, lod_bias }`.
fn reflection(f: Field<'_>, scene_dir: &Path) -> Result<ReflectionDescription> {
    let t = f.table(REFLECTION_KEYS)?;
    let env = t.require("environment").map_err(|_| {
        t.missing(
            "environment",
            " (an environment table such as { cube = \"sky/\" } or { procedural = \"sky\" }, or \"scene\")",
        )
    })?;
    let ef = env.field();
    let face_size = t.get("face_size");
    let source = match &ef.node.value {
        super::tree::Value::Str(_) => {
            ef.choice(&[("scene", ())])?;
            let size = match &face_size {
                Some(fs) => fs.field().u32_in(1, MAX_FACE_SIZE)?,
                None => 256,
            };
            EnvSourceDescription::Scene { face_size: size }
        }
        _ => {
            if let Some(fs) = &face_size {
                return Err(fs.field().error(
                    "only a cube map made from the scene (environment = \"scene\") has a face_size",
                ));
            }
            EnvSourceDescription::Map(environment(ef, scene_dir)?)
        }
    };
    let reflectivity = match t.get("reflectivity") {
        Some(r) => {
            let r = r.field();
            let c = r.color()?;
            if c.max_element() > 1.0 {
                return Err(r.error(format!(
                    "every channel must be between 0 and 1, found {}",
                    r.source()
                )));
            }
            c
        }
        None => Vec3::splat(0.8),
    };
    let combine = t
        .opt("combine", |f| f.choice(COMBINES))?
        .unwrap_or_default();
    let mut sampler = Sampler::default();
    filter_keys(&t, &mut sampler)?;
    Ok(ReflectionDescription {
        source,
        sampler,
        reflectivity,
        combine,
        location: location(f),
    })
}

/// `filter`, `mag_filter`, `lod_bias`, `max_anisotropy` of a table into
/// `sampler` (what the table does not allow never reaches here).
fn filter_keys(t: &Table<'_>, sampler: &mut Sampler) -> Result<()> {
    if let Some((min, mag)) = t.opt("filter", |f| {
        let names: Vec<(&str, usize)> = super::FILTERS
            .iter()
            .enumerate()
            .map(|(i, (n, _, _))| (*n, i))
            .collect();
        f.choice(&names)
            .map(|i| (super::FILTERS[i].1, super::FILTERS[i].2))
    })? {
        sampler.min = min;
        if let Some(mag) = mag {
            sampler.mag = mag;
        }
    }
    if let Some(mag) = t.opt("mag_filter", |f| f.choice(MAG_FILTERS))? {
        sampler.mag = mag;
    }
    if let Some(b) = t.opt("lod_bias", |f| {
        f.f32_where(|v| v.abs() <= 64.0, "must be between -64 and 64")
    })? {
        sampler.lod_bias = b;
    }
    if let Some(a) = t.opt("max_anisotropy", |f| {
        f.f32_where(
            |v| (1.0..=Sampler::MAX_ANISOTROPY).contains(&v),
            "must be between 1 and 64",
        )
    })? {
        sampler.max_anisotropy = a;
    }
    Ok(())
}

/// The texture keys of table `t` (at `f`); `default_space` is the colour
/// space of an image without `color_space`, `uv_scale_key` the key of the
/// uv scale.
fn texture_in(
    f: Field<'_>,
    t: &Table<'_>,
    scene_dir: &Path,
    default_space: ColorSpace,
    uv_scale_key: &str,
) -> Result<TextureDescription> {
    let image = t.get("image");
    let proc_field = t.get("procedural");
    let source_field = match (&image, &proc_field) {
        (Some(a), Some(b)) => {
            let second = if a.key_offset > b.key_offset { a } else { b };
            return Err(f.ctx.error_at(
                second.key_offset,
                format!("{}: give either image or procedural, not both", t.path),
            ));
        }
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => {
            return Err(t.missing(
                "image",
                " (or \"procedural\": a texture is an image file or a generated pattern)",
            ))
        }
    };
    let only_procedural = |key: &str, why: &str| -> Result<()> {
        match (t.get(key), &proc_field) {
            (Some(k), None) => Err(k.field().error(why)),
            _ => Ok(()),
        }
    };
    only_procedural(
        "params",
        "only a procedural texture has params (an image's texels come from its file)",
    )?;
    only_procedural(
        "size",
        "only a procedural texture has a size (an image's size is that of its file)",
    )?;
    if let (Some(c), Some(_)) = (t.get("color_space"), &proc_field) {
        return Err(c
            .field()
            .error("a procedural texture is linear already; color_space is for image files"));
    }
    let source = if image.is_some() {
        let path = source_field.field().str()?;
        if path.is_empty() {
            return Err(source_field.field().error("the image path is empty"));
        }
        let color_space = t
            .opt("color_space", |f| f.choice(COLOR_SPACES))?
            .unwrap_or(default_space);
        TextureSource::Image {
            path: scene_dir.join(path),
            color_space,
        }
    } else {
        let (pattern, width, height) = procedural_source(t, source_field.field(), (512, 512))?;
        TextureSource::Procedural {
            pattern,
            width,
            height,
        }
    };
    let mut sampler = Sampler::default();
    filter_keys(t, &mut sampler)?;
    if let Some(w) = t.get("wrap") {
        let w = w.field();
        let (u, v) =
            match &w.node.value {
                super::tree::Value::Array(items) if items.len() == 2 => {
                    let items = w.array("")?;
                    (
                        items[0].field().choice(WRAPS)?,
                        items[1].field().choice(WRAPS)?,
                    )
                }
                super::tree::Value::Array(_) => return Err(w.type_error(
                    "one of \"repeat\", \"clamp\", \"mirror\" or an array of two of them [u, v]",
                )),
                _ => {
                    let both = w.choice(WRAPS)?;
                    (both, both)
                }
            };
        sampler.wrap_u = u;
        sampler.wrap_v = v;
    }
    let pair = |key: &str, default: Vec2| -> Result<Vec2> {
        Ok(t.opt(key, |f| {
            f.numbers(2, "an array of 2 numbers [u, v]")
                .map(|v| Vec2::new(v[0], v[1]))
        })?
        .unwrap_or(default))
    };
    let scale = pair(uv_scale_key, Vec2::ONE)?;
    let offset = pair("offset", Vec2::ZERO)?;
    let (mapping, mapping_location) = match t.get("mapping") {
        Some(m) => (mapping(m.field())?, location(m.field())),
        None => (MappingDescription::Uv, location(f)),
    };
    Ok(TextureDescription {
        source,
        sampler,
        mapping,
        scale,
        offset,
        location: location(f),
        source_location: location(source_field.field()),
        mapping_location,
    })
}

/// The message of a library error without its "invalid …:" prefix.
fn bare(e: crate::error::Error) -> String {
    match e {
        crate::error::Error::Invalid { message, .. } => message,
        other => other.to_string(),
    }
}

/// The pattern named at `name` with the table's `params`, and the texels
/// its `size` asks for (else `default_size`): a procedural texture's or
/// environment's source.
fn procedural_source(
    t: &Table<'_>,
    name: Field<'_>,
    default_size: (u32, u32),
) -> Result<(Procedural, u32, u32)> {
    let mut pattern = Procedural::from_name(name.str()?).map_err(|e| name.error(bare(e)))?;
    if let Some(p) = t.get("params") {
        procedural_params(p.field(), &mut pattern)?;
    }
    let (width, height) = match t.get("size") {
        Some(sz) => procedural_size(sz.field())?,
        None => default_size,
    };
    Ok((pattern, width, height))
}

/// `params = { key = number or [r, g, b], … }`, the keys those of the pattern.
fn procedural_params(f: Field<'_>, pattern: &mut Procedural) -> Result<()> {
    let t = f.table_described(pattern.keys(), &format!("a {} texture", pattern.name()))?;
    for key in pattern.keys() {
        let Some(p) = t.get(key) else { continue };
        let pf = p.field();
        let value = match &pf.node.value {
            super::tree::Value::Int(i) => Param::Number(*i as f64),
            super::tree::Value::Float(x) if x.is_finite() => Param::Number(*x),
            super::tree::Value::Float(_) => {
                return Err(pf.error(format!("must be a finite number, found {}", pf.source())))
            }
            super::tree::Value::Array(_) => Param::Color(pf.color()?.to_array()),
            _ => return Err(pf.type_error("a number or a colour [r, g, b]")),
        };
        pattern.set(key, value).map_err(|e| pf.error(bare(e)))?;
    }
    pattern.validate().map_err(|e| f.error(bare(e)))
}

/// `size = 512` or `[w, h]`.
fn procedural_size(f: Field<'_>) -> Result<(u32, u32)> {
    let side = |f: Field<'_>| f.u32_in(1, procedural::MAX_SIDE);
    let (w, h) = match &f.node.value {
        super::tree::Value::Array(items) if items.len() == 2 => {
            let items = f.array("")?;
            (side(items[0].field())?, side(items[1].field())?)
        }
        super::tree::Value::Array(_) => {
            return Err(f.type_error("an integer or an array of 2 integers [width, height]"))
        }
        _ => {
            let s = side(f)?;
            (s, s)
        }
    };
    if w as u64 * h as u64 > procedural::MAX_TEXELS {
        return Err(f.error(format!(
            "{w}x{h} is over the limit of {} texels",
            procedural::MAX_TEXELS
        )));
    }
    Ok((w, h))
}

/// `mapping = "uv"` or `{ surface, via, centre, axes, size, blend }`.
fn mapping(f: Field<'_>) -> Result<MappingDescription> {
    if let super::tree::Value::Str(s) = &f.node.value {
        if SURFACES.iter().any(|(n, _)| n == s) {
            return Err(f.error(format!(
                "\"{s}\" is a surface: write mapping = {{ surface = \"{s}\" }} (or \"uv\" for the mesh's own uvs)"
            )));
        }
        return f.choice(&[("uv", MappingDescription::Uv)]);
    }
    if !matches!(f.node.value, super::tree::Value::Table(_)) {
        return Err(f.type_error("\"uv\" or a two-part mapping table ({ surface = \"sphere\" })"));
    }
    let t = f.table(MAPPING_KEYS)?;
    let surface = t
        .require("surface")
        .map_err(|_| t.missing("surface", " (plane, cylinder, sphere or box)"))?
        .field()
        .choice(SURFACES)?;
    let via = t
        .opt("via", |f| f.choice(O_MAPPINGS))?
        .unwrap_or(OMapping::SurfaceNormal);
    let centre = t.opt("centre", |f| f.vec3())?;
    let axes = match t.get("axes") {
        Some(a) => {
            let a = a.field();
            let rows = a.array("an array of 3 axes [[x], [y], [z]]")?;
            if rows.len() != 3 {
                return Err(a.type_error("an array of 3 axes [[x], [y], [z]]"));
            }
            let x = rows[0].field().vec3()?;
            let y = rows[1].field().vec3()?;
            let z = rows[2].field().vec3()?;
            Frame::new(Vec3::ZERO, x, y, z, Vec3::ONE).map_err(|e| a.error(bare(e)))?;
            Some([x, y, z])
        }
        None => None,
    };
    let size = match t.get("size") {
        Some(sz) => frame_size(sz.field(), surface)?,
        None => [None; 3],
    };
    let blend = match t.get("blend") {
        Some(b) if surface != Surface::Box => {
            return Err(b
                .field()
                .error("only a box mapping blends (across the box's edges)"))
        }
        Some(b) => b
            .field()
            .f32_where(|v| (0.0..=1.0).contains(&v), "must be between 0 and 1")?,
        None => 0.0,
    };
    Ok(MappingDescription::TwoPart {
        surface,
        via,
        centre,
        axes,
        size,
        blend,
    })
}

/// A given frame size in [`Frame`]'s convention; unset parts are fitted.
/// plane `[w, h]`, cylinder `[r, h]`, sphere `r`, box `[x, y, z]` (edges).
fn frame_size(f: Field<'_>, surface: Surface) -> Result<[Option<f32>; 3]> {
    let positive = |v: &[f32]| -> Result<()> {
        if v.iter().all(|x| *x > 0.0) {
            Ok(())
        } else {
            Err(f.error(format!("every size must be > 0, found {}", f.source())))
        }
    };
    Ok(match surface {
        Surface::Plane => {
            let v = f.numbers(2, "an array of 2 numbers [width, height] (a plane)")?;
            positive(&v)?;
            [Some(v[0]), Some(v[1]), None]
        }
        Surface::Cylinder => {
            let v = f.numbers(2, "an array of 2 numbers [radius, height] (a cylinder)")?;
            positive(&v)?;
            [Some(v[0]), Some(v[1]), Some(v[0])]
        }
        Surface::Sphere => {
            let r = f.f32_where(|v| v > 0.0, "the radius must be > 0")?;
            [Some(r); 3]
        }
        Surface::Box => {
            let v = match &f.node.value {
                super::tree::Value::Array(_) => {
                    f.numbers(3, "a number or an array of 3 numbers (the box's edges)")?
                }
                _ => vec![f.f32()?; 3],
            };
            positive(&v)?;
            [Some(v[0] * 0.5), Some(v[1] * 0.5), Some(v[2] * 0.5)]
        }
    })
}
