//! The llvmpipe benchmark scenes (../shared/bench/llvmpipe/export) as Gloss scenes, and image comparison (PSNR).
