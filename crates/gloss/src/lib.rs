//! # Gloss — a fast, exact CPU renderer of classic shading and texturing
//!
//! A frame is one trip through these stages; the modules are listed in the
//! order the data passes through them.
//!
//! 1. [`scene`] — camera, lights, materials, objects; the scene file.
//! 2. [`geometry`] — meshes, polygons, vertex normals, OBJ/MTL, built-in shapes.
//! 3. [`mapping`] — texture coordinates: S-maps × O-maps (SPEC §7).
//! 4. [`vertex`] — object → world → clip per vertex; Gouraud's per-vertex lighting.
//! 5. [`clip`] — near-plane and guard-band clipping in homogeneous space.
//! 6. [`raster`] — setup (snap, edges, planes), binning, tiled traversal.
//! 7. [`shade`] — the Phong lighting model; constant, Gouraud and Phong shading;
//!    [`texture`] — texture storage, mipmaps, filtering, procedural textures;
//!    [`texturing`] — per pixel texture coordinates, analytic derivatives
//!    and the filtered colour that shading multiplies in.
//! 8. [`framebuffer`] — linear colour and depth, resolved to 8-bit or float;
//!    [`output`] writes them to files.
//! 9. [`render`] — the [`Renderer`] that runs the stages in order.
//!
//! Beside the trip: [`error`] (one error type) and [`bench`](mod@bench) (the llvmpipe
//! benchmark scenes and image comparison).
//!
//! ```
//! let scene = gloss::default_scene(320, 240).unwrap();
//! let frame = gloss::Renderer::new(2).unwrap().render(&scene).unwrap();
//! assert_eq!(frame.width(), 320);
//! ```

pub mod error;
pub mod scene;
pub mod geometry;
pub mod mapping;
pub mod vertex;
pub mod clip;
pub mod raster;
pub mod shade;
pub mod texture;
pub mod texturing;
pub mod framebuffer;
pub mod output;
pub mod render;
pub mod bench;

pub use error::{Error, Result};
pub use framebuffer::Framebuffer;
pub use render::{Progress, Renderer};
pub use scene::{default_scene, Scene};
