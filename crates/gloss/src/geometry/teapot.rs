//! The Utah teapot: Newell's 32 bicubic Bezier patches and their control points.
