//! The scene file's words for the model's enumerations: one table per
//! enumeration, read by the schema (a word to its value) and by whoever
//! describes a scene in the file's words (`gloss info`: a value to its
//! word, so that what it prints can be pasted into a scene). Where a table
//! has two words for one value, the first is the value's word.

use crate::color::{ColorSpace, ToneMap};
use crate::geometry::shapes::Shape;
use crate::mapping::{OMapping, Surface};
use crate::model::{
    BlendOrder, BumpSpace, Cull, Encoding, EnvCombine, Interpolation, LightingModel, NormalSource,
    Shading,
};
use crate::texture::{MagFilter, MinFilter, Wrap};

/// `shading` of an object.
pub const SHADINGS: &[(&str, Shading)] = &[
    ("constant", Shading::Constant),
    // The command's other name for it (`--shading flat`).
    ("flat", Shading::Constant),
    ("gouraud", Shading::Gouraud),
    ("phong", Shading::Phong),
];
/// `cull` of an object.
pub const CULLS: &[(&str, Cull)] = &[
    ("back", Cull::Back),
    ("front", Cull::Front),
    ("none", Cull::None),
];
/// `interpolation` of an object.
pub const INTERPOLATIONS: &[(&str, Interpolation)] = &[
    ("perspective", Interpolation::Perspective),
    ("screen", Interpolation::Screen),
];
/// `normals` of an object.
pub const NORMAL_SOURCES: &[(&str, NormalSource)] = &[
    ("file", NormalSource::File),
    ("average", NormalSource::Average),
    ("area", NormalSource::Area),
    ("angle", NormalSource::Angle),
];
/// `model` of a material.
pub const LIGHTING_MODELS: &[(&str, LightingModel)] = &[
    ("phong", LightingModel::Phong),
    ("blinn", LightingModel::Blinn),
];
/// `[render] encoding`.
pub const ENCODINGS: &[(&str, Encoding)] =
    &[("srgb", Encoding::Srgb), ("linear", Encoding::Linear)];
/// `[render] tone_map`.
pub const TONE_MAPS: &[(&str, ToneMap)] = &[
    ("none", ToneMap::None),
    ("reinhard", ToneMap::Reinhard),
    ("aces", ToneMap::Aces),
    ("agx", ToneMap::Agx),
];
/// `[render] blend_order`.
pub const BLEND_ORDERS: &[(&str, BlendOrder)] = &[
    ("objects", BlendOrder::Objects),
    ("triangles", BlendOrder::Triangles),
];
/// `color_space` of a texture or environment.
pub const COLOR_SPACES: &[(&str, ColorSpace)] =
    &[("srgb", ColorSpace::Srgb), ("linear", ColorSpace::Linear)];
/// `combine` of a reflection.
pub const COMBINES: &[(&str, EnvCombine)] = &[
    ("add", EnvCombine::Add),
    ("mix", EnvCombine::Mix),
    ("multiply", EnvCombine::Multiply),
];
/// `space` of a bump map.
pub const BUMP_SPACES: &[(&str, BumpSpace)] =
    &[("surface", BumpSpace::Surface), ("texel", BumpSpace::Texel)];
/// `surface` of a two-part mapping (the S mapping).
pub const SURFACES: &[(&str, Surface)] = &[
    ("plane", Surface::Plane),
    ("cylinder", Surface::Cylinder),
    ("sphere", Surface::Sphere),
    ("box", Surface::Box),
];
/// `via` of a two-part mapping (the O mapping).
pub const O_MAPPINGS: &[(&str, OMapping)] = &[
    ("normal", OMapping::Normal),
    ("centroid", OMapping::Centroid),
    ("surface_normal", OMapping::SurfaceNormal),
    ("reflection", OMapping::Reflection),
];
/// `wrap` of a texture.
pub const WRAPS: &[(&str, Wrap)] = &[
    ("repeat", Wrap::Repeat),
    ("clamp", Wrap::Clamp),
    ("mirror", Wrap::Mirror),
];
/// `mag_filter` of a texture.
pub const MAG_FILTERS: &[(&str, MagFilter)] = &[
    ("nearest", MagFilter::Nearest),
    ("linear", MagFilter::Linear),
];

/// The word of `value` in `table` (its first entry).
pub fn word<T: PartialEq + Copy>(table: &[(&'static str, T)], value: T) -> &'static str {
    table
        .iter()
        .find(|(_, v)| *v == value)
        .map_or("?", |(w, _)| *w)
}

/// A minification filter's name in the scene file's `filter` (the first of
/// [`super::FILTERS`] that gives it: `trilinear` is also
/// `linear_mipmap_linear`, the first written).
pub fn filter_word(min: MinFilter) -> &'static str {
    super::FILTERS
        .iter()
        .find(|(_, m, _)| *m == min)
        .map_or("?", |(w, _, _)| *w)
}

/// A built-in shape as the scene file's `mesh` table, every parameter
/// given: `{ shape = "cube", size = 2 }`.
pub fn shape_table(shape: &Shape) -> String {
    let n = |v: f32| {
        let s = format!("{v}");
        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
    };
    match *shape {
        Shape::Teapot { level } => format!("{{ shape = \"teapot\", level = {level} }}"),
        Shape::UvSphere {
            radius,
            segments,
            rings,
        } => format!(
            "{{ shape = \"uv_sphere\", radius = {}, segments = {segments}, rings = {rings} }}",
            n(radius)
        ),
        Shape::Icosphere {
            radius,
            subdivisions,
        } => format!(
            "{{ shape = \"icosphere\", radius = {}, subdivisions = {subdivisions} }}",
            n(radius)
        ),
        Shape::Cube { size } => format!("{{ shape = \"cube\", size = {} }}", n(size)),
        Shape::Cylinder {
            radius,
            height,
            segments,
            capped,
        } => format!(
            "{{ shape = \"cylinder\", radius = {}, height = {}, segments = {segments}, capped = {capped} }}",
            n(radius),
            n(height)
        ),
        Shape::Cone {
            radius,
            height,
            segments,
            capped,
        } => format!(
            "{{ shape = \"cone\", radius = {}, height = {}, segments = {segments}, capped = {capped} }}",
            n(radius),
            n(height)
        ),
        Shape::Torus {
            major,
            minor,
            segments_major,
            segments_minor,
        } => format!(
            "{{ shape = \"torus\", major = {}, minor = {}, segments_major = {segments_major}, segments_minor = {segments_minor} }}",
            n(major),
            n(minor)
        ),
        Shape::Plane { size, subdivisions } => format!(
            "{{ shape = \"plane\", size = {}, subdivisions = {subdivisions} }}",
            n(size)
        ),
    }
}
