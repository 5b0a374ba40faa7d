//! Internals that the integration tests check directly (the raster
//! reference, the mapping functions, the level-of-detail formula, …).
//! Not part of the API: present only with the `testing` feature, which the
//! crate's own tests turn on, and free to change at any time.

pub use crate::color::srgb8_to_linear;
pub use crate::geometry::newell_normal;
pub use crate::geometry::normals;
pub use crate::geometry::tangents;
pub use crate::render::render_cube;
pub use crate::texture::mip::level_count;
pub use crate::texture::sampler::lod;

/// The S-surface × O-mapping functions.
pub mod mapping {
    pub use crate::mapping::{
        box_weights, cube_face_uv, environment_uv, wrap_du, Frame, MapHit, OMapping, Surface,
        TwoPart,
    };
}

/// The rasteriser on its own: setup, tiles and coverage.
pub mod raster {
    pub use crate::limits::check_triangle_count;
    pub use crate::raster::{rasterize, sample_coverage, RasterOutput, SetupMode, NO_TRIANGLE};
}

/// Whether the library was built with the `parallel` feature (without it a
/// renderer has one worker, the calling thread, whatever it was asked for).
pub const PARALLEL: bool = cfg!(feature = "parallel");
