//! Stage 4 — clipping.
