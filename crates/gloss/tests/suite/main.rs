//! The library's integration tests, gathered into one binary (one link of
//! the library instead of one per file), a module per area. Shared helpers
//! and the `assets_or_skip!` macro are in `common`.

#[macro_use]
mod common;

mod alpha;
mod antialias;
mod assets_render;
mod budget;
mod bump_env;
mod cull;
mod determinism;
mod four_wide;
mod fuzz_regressions;
mod framing;
mod geometry_obj;
mod geometry_shapes;
mod gltf;
mod golden;
mod layers;
mod load_time;
mod mapping;
mod passes;
mod raster;
mod resolve;
mod sandbox;
mod rgba8;
mod robustness;
mod scene_env;
mod scene_file;
mod scene_texture;
mod shading;
mod shadows;
mod sky;
mod texture_aniso;
mod texture_lookup;
mod texture_mip;
mod texture_procedural;
mod texturing;
mod tone;
mod trace;
