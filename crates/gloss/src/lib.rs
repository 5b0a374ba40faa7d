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

#![deny(missing_docs)]
// Every `unsafe` block says why it is sound, and so does every unsafe
// function's body: the list in docs/robustness.md ("Guarantees") stays
// complete because the build refuses an undocumented one.
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]
#![deny(clippy::missing_safety_doc)]

// The modules, from the leaves up (a module uses only those above it in
// this list, except where two stand on one line: those two do not use each
// other). `tests/layers.rs` checks this order on every `use crate::` line.
mod math;
mod error;
mod limits;
mod color;
mod exec;
mod simd;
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

pub use color::{ColorSpace, DisplayTransform, Encoding, ToneMap};
pub use error::{Error, ErrorKind, Result};
pub use framebuffer::{Framebuffer, Rgba8Image};
pub use geometry::normals::{NormalOptions, NormalSource};
pub use geometry::shapes::Shape;
pub use geometry::{Mesh, MeshParts, MtlMaterial, Polygon};
pub use io::scene_file::load as load_scene;
pub use limits::{Budget, Limits};
pub use mapping::{Frame as MappingFrame, OMapping, Surface, TwoPart};
pub use model::{
    default_scene, AlphaMode, BlendOrder, BumpMap, BumpSpace, Camera, Cull, EnvCombine, EnvSource,
    Framing, Interpolation, Light, LightingModel, Material, NormalMap, Object, Projection,
    Reflection, RenderSettings, Scene, Shading, Shadow, ShadowFilter, TexCoords, TextureMap,
};
pub use render::{Legend, PassImage, PassKind, PixelTrace, Progress, Renderer, Stage};
pub use simd::isa::Isa;
/// The parts of a [`PixelTrace`] (docs/trace.md).
pub mod trace {
    pub use crate::render::{
        ConstantTrace, DepthTest, DisplayTrace, EdgePoint, FragmentTrace, GouraudTrace, LayerTrace,
        LevelTrace, LightTrace, LitTrace, LookupTrace, PerturbTrace, PixelTrace, ReflectionTrace,
        SampleTrace, Scanline, SurfaceTrace, TexelRead, VertexTrace,
    };
}
pub use texture::env::{CubeMap, Environment};
pub use texture::procedural::{Param, Procedural};
pub use texture::{
    Level, LevelRead, Lookup, MagFilter, MinFilter, Sampler, TexCoord, Texture, Wrap,
};

/// Scene files: TOML or JSON text → a validated [`Scene`] with its meshes
/// loaded (docs/scene-format.md is the schema).
///
/// [`load`](scene_file::load) reads a file; [`from_str`](scene_file::from_str)
/// takes the text, with a path that names it in messages and whose folder
/// relative mesh paths start from:
///
/// ```
/// use std::path::Path;
/// use gloss::scene_file::{self, Format};
///
/// let text = r#"
///     [render]
///     width = 32
///     height = 24
///
///     [[lights]]
///     type = "directional"
///     direction = [0, 0, -1]
///
///     [[objects]]
///     mesh = { shape = "cube" }
/// "#;
/// let loaded = scene_file::from_str(text, Format::Toml, Path::new("inline.toml"))?;
/// assert_eq!((loaded.scene.settings.width, loaded.scene.settings.height), (32, 24));
/// assert_eq!(loaded.scene.objects.len(), 1);
/// assert!(loaded.warnings.is_empty());
///
/// // A mistake is an error that names the file, line and column.
/// let err = scene_file::from_str("[render]\nwidth = 0\n", Format::Toml, Path::new("bad.toml"))
///     .unwrap_err();
/// assert_eq!(err.kind(), gloss::ErrorKind::Format);
/// assert!(err.to_string().starts_with("bad.toml:2:"), "{err}");
/// # Ok::<(), gloss::Error>(())
/// ```
pub mod scene_file {
    pub use crate::io::model_file::{
        is_model_file, load_model, load_model_in, load_model_with, model_scene_toml, model_source,
        ModelOptions,
    };
    pub use crate::io::scene_file::edit;
    /// The scene file's words for the model's enumerations, both ways.
    pub use crate::io::scene_file::words;
    pub use crate::io::scene_file::{
        check_syntax, filter_from_name, from_str, from_str_in, load, load_in, load_mesh,
        load_mesh_in, load_sandboxed, parse, parse_shape, parse_within, read_text, BumpDescription,
        EnvDescription, EnvKind, EnvSourceDescription, Format, GivenEnvironment, GivenKeys,
        LoadedScene, Location, MappingDescription, MeshSource, NormalMapDescription,
        ObjectDescription, ProceduralEnvironment, ReflectionDescription, SceneDescription,
        TextureDescription, TextureSource, FILTERS, MAX_SCENE_FILE_BYTES,
    };
}

/// Wavefront OBJ + MTL → [`Mesh`] (docs/scene-format.md, Meshes).
pub mod obj {
    pub use crate::io::obj::{
        load, load_from_str, load_in, triangulate, ObjFile, MAX_COUNT, MAX_EAR_CLIP, MAX_FILE_BYTES,
    };
}

/// glTF 2.0 (`.gltf`, `.glb`) → objects with their materials (docs/gltf.md).
pub mod gltf {
    pub use crate::io::gltf::{
        load, load_in, shininess_from_roughness, GltfScene, TextureTransform, MAX_FILE_BYTES,
        MAX_VERTICES, SUPPORTED_EXTENSIONS,
    };
}

/// Image files → [`Texture`]s and cube maps, under [`Limits`].
pub mod image {
    pub use crate::io::env::{load_cube_faces, load_cube_faces_in};
    pub use crate::io::image::{load, load_from_memory, load_in};
    pub use crate::texture::env::FACE_SCHEMES;
}

/// Procedural textures by name, with their parameters.
pub mod procedural {
    pub use crate::texture::procedural::{
        Param, Procedural, MAX_SIDE, MAX_SUN_COLOR, MAX_TEXELS, NAMES,
    };
}

/// Where the loaders get the bytes of the files a scene names: the disk
/// ([`Disk`](resolve::Disk), what every `load` without `_in` uses) or files
/// held in memory ([`Memory`](resolve::Memory)), or any [`Resolver`](resolve::Resolver) of
/// the caller's. Every `*_in` loader takes one.
pub mod resolve {
    pub use crate::io::resolve::{normalize, Disk, Memory, ReadSeek, Resolver, Sandbox};
}

/// A frame → PNG (8-bit, sRGB or linear) or EXR (linear f32).
pub mod output {
    pub use crate::io::output::{
        encode, encode_rgba8, load_rgba8, save, save_exr_layers, save_rgba8, Format,
    };
}

/// The constants behind every bound the library enforces.
pub mod limit {
    pub use crate::limits::{
        image_peak_bytes, parse_bytes, show_bytes, texture_bytes, DEFAULT_MEMORY_LIMIT,
        MAX_FRAME_PIXELS, MAX_FRAME_SIDE, MAX_PROCEDURAL_SIDE, MAX_SCENE_MAP_FACE,
        MAX_SHADOW_CUBE_FACE, MAX_SHADOW_SIDE, MAX_TEXTURE_SIDE, MAX_THREADS, MAX_TRIANGLES,
    };
}

#[cfg(feature = "testing")]
#[doc(hidden)]
pub mod testing;
