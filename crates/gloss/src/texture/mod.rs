//! Texture storage, mip chains, wrap modes, filters and samplers (SPEC §6, §8).
//!
//! Work in progress for issue 3; not yet used by the renderer.
