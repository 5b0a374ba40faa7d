//! Loaders and writers: everything that turns files into the model and
//! frames into files. Above the model and the stages, beside the renderer:
//! io never renders and the renderer never reads a file.
//!
//! - [`scene_file`] — TOML / JSON scene files → a [`crate::Scene`];
//! - [`obj`] — Wavefront OBJ + MTL → [`crate::geometry::Mesh`];
//! - [`gltf`] — glTF 2.0 (`.gltf`, `.glb`) → objects with their materials;
//! - [`image`] — PNG, JPEG, TGA, BMP, HDR, EXR → [`crate::texture::Texture`];
//! - [`env`] — cube-map faces beside a prefix;
//! - [`model_file`] — an OBJ or glTF file alone, lit and framed as a scene;
//! - [`output`] — a frame → PNG or EXR;
//! - [`resolve`] — where every loader gets its bytes: the disk or memory.

pub mod env;
pub mod gltf;
pub mod image;
pub mod model_file;
pub mod obj;
pub mod output;
pub mod resolve;
pub mod scene_file;
