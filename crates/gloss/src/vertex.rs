//! Stage 3 — vertex stage.
