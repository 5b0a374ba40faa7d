//! Stage 5 — rasterisation.
