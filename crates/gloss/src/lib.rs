//! # Gloss — a fast, exact CPU renderer of classic shading and texturing
//!
//! Build a [`Scene`] (in code, from a scene file through [`scene_file`], or
//! the built-in [`default_scene`]), render it with a [`Renderer`], and read
//! the [`Framebuffer`] or write it with [`output`]:
//!
//! ```
//! let scene = gloss::default_scene(320, 240).unwrap();
//! let frame = gloss::Renderer::new(2).unwrap().render(&scene).unwrap();
//! assert_eq!(frame.width(), 320);
//! let bytes = frame.to_rgba8(gloss::Encoding::Srgb);
//! assert_eq!(bytes.len(), 320 * 240 * 4);
//! ```
//!
//! The public surface is what this page lists: the scene model, meshes and
//! shapes, textures and samplers, the renderer, the frame, one error type,
//! the limits and the loaders. The stages that make a frame are private;
//! ARCHITECTURE.md walks through them and says which module may use which.
//!
//! Code comments cite `conventions §n`: section n of `docs/conventions.md`,
//! the frames, formulas and rules the code relies on.
//!
//! Features: `parallel` (default) renders on a rayon pool; without it the
//! renderer runs on the calling thread and gives the same bytes. `timing`
//! (default) fills [`Progress`]'s stage times from the monotonic clock;
//! without it they stay 0 (`std::time::Instant` panics on
//! `wasm32-unknown-unknown`). The library reads no environment variable.

#![warn(missing_docs)]

// The modules, from the leaves up (a module uses only those above it in
// this list, except where two stand on one line: those two do not use each
// other). `tests/layers.rs` checks this order on every `use crate::` line.
mod error;
mod limits;
mod color;
mod exec;
mod framebuffer;
mod geometry;
mod mapping;
mod texture;
mod model;
mod clip;
mod shade;
mod raster;
mod vertex;
mod texturing;
mod render;
mod io;

pub use color::{ColorSpace, Encoding};
pub use error::{Error, ErrorKind, Result};
pub use framebuffer::Framebuffer;
pub use geometry::normals::{NormalOptions, NormalSource};
pub use geometry::shapes::Shape;
pub use geometry::{Mesh, MtlMaterial, Polygon};
pub use limits::Limits;
pub use mapping::{Frame as MappingFrame, OMapping, Surface, TwoPart};
pub use model::{
    default_scene, BumpMap, BumpSpace, Camera, Cull, EnvCombine, EnvSource, Interpolation, Light,
    LightingModel, Material, NormalMap, Object, Projection, Reflection, RenderSettings, Scene,
    Shading, TexCoords, TextureMap,
};
pub use render::{Progress, Renderer};
pub use texture::env::{CubeMap, Environment};
pub use texture::procedural::{Param, Procedural};
pub use texture::{Level, MagFilter, MinFilter, Sampler, TexCoord, Texture, Wrap};

/// Scene files: TOML or JSON text → a validated [`Scene`] with its meshes
/// loaded (docs/scene-format.md is the schema).
pub mod scene_file {
    pub use crate::io::scene_file::{
        filter_from_name, from_str, load, load_mesh, parse, parse_shape, BumpDescription,
        EnvDescription, EnvKind, EnvSourceDescription, Format, GivenKeys, LoadedScene, Location,
        MappingDescription, MeshSource, NormalMapDescription, ObjectDescription,
        ReflectionDescription, SceneDescription, TextureDescription, TextureSource, FILTERS,
        MAX_SCENE_FILE_BYTES,
    };
}

/// Wavefront OBJ + MTL → [`Mesh`](crate::Mesh) (docs/scene-format.md, Meshes).
pub mod obj {
    pub use crate::io::obj::{
        load, load_from_str, triangulate, ObjFile, MAX_COUNT, MAX_EAR_CLIP, MAX_FILE_BYTES,
    };
}

/// glTF 2.0 (`.gltf`, `.glb`) → objects with their materials (docs/gltf.md).
pub mod gltf {
    pub use crate::io::gltf::{
        load, shininess_from_roughness, GltfScene, TextureTransform, MAX_FILE_BYTES, MAX_VERTICES,
        SUPPORTED_EXTENSIONS,
    };
}

/// Image files → [`Texture`](crate::Texture)s and cube maps, under [`Limits`](crate::Limits).
pub mod image {
    pub use crate::io::env::load_cube_faces;
    pub use crate::io::image::{load, load_from_memory};
}

/// Procedural textures by name, with their parameters.
pub mod procedural {
    pub use crate::texture::procedural::{Param, Procedural, MAX_SIDE, MAX_TEXELS, NAMES};
}

/// A frame → PNG (8-bit, sRGB or linear) or EXR (linear f32).
pub mod output {
    pub use crate::io::output::{load_rgba8, save, save_rgba8, Format};
}

/// The constants behind every bound the library enforces.
pub mod limit {
    pub use crate::limits::{
        MAX_FRAME_PIXELS, MAX_FRAME_SIDE, MAX_PROCEDURAL_SIDE, MAX_SCENE_MAP_FACE,
        MAX_TEXTURE_SIDE, MAX_TRIANGLES,
    };
}

#[cfg(feature = "testing")]
#[doc(hidden)]
pub mod testing;
