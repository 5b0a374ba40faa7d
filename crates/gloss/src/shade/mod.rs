//! Stage 6 — shading.
