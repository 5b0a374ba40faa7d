//! Stage 7 — the framebuffer: linear RGBA f32 colour and f32 depth.

use crate::error::{Error, Result};
use crate::scene::Encoding;

/// Linear-light colour and depth of one frame. Pixel (0, 0) is the top-left.
#[derive(Clone, Debug)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    /// Row-major linear RGBA.
    pub color: Vec<[f32; 4]>,
    /// Row-major window depth in [0, 1]; 1 = far (cleared value).
    pub depth: Vec<f32>,
}

impl Framebuffer {
    /// Largest width or height accepted.
    pub const MAX_SIDE: u32 = 16384;
    /// Largest pixel count accepted: 8192² = 2^26 pixels, 1.3 GB of colour and depth.
    pub const MAX_PIXELS: u64 = 1 << 26;

    /// A framebuffer cleared to `background` and the far depth. Rejects 0×0
    /// and sides over [`Framebuffer::MAX_SIDE`].
    pub fn new(width: u32, height: u32, background: [f32; 4]) -> Result<Framebuffer> {
        Self::check_size(width, height)?;
        let n = width as usize * height as usize;
        Ok(Framebuffer {
            width,
            height,
            color: vec![background; n],
            depth: vec![1.0; n],
        })
    }

    /// Accepts sizes from 1×1 to [`Framebuffer::MAX_SIDE`] on each side.
    pub fn check_size(width: u32, height: u32) -> Result<()> {
        if width == 0 || height == 0 {
            return Err(Error::Invalid {
                what: "image size",
                message: format!("{width}x{height}: both sides must be at least 1"),
            });
        }
        if width > Self::MAX_SIDE || height > Self::MAX_SIDE {
            return Err(Error::Limit(format!(
                "image size {width}x{height}: the largest side allowed is {}",
                Self::MAX_SIDE
            )));
        }
        if width as u64 * height as u64 > Self::MAX_PIXELS {
            return Err(Error::Limit(format!(
                "image size {width}x{height}: at most {} pixels (8192x8192; 20 bytes each)",
                Self::MAX_PIXELS
            )));
        }
        Ok(())
    }

    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Linear RGBA of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        self.color[(y * self.width + x) as usize]
    }

    /// 8-bit RGBA, row 0 at the top, encoded as asked (SPEC §3): colour is
    /// clamped to [0, 1], then sRGB-encoded (or not) and rounded to nearest;
    /// alpha is always stored linearly.
    pub fn to_rgba8(&self, encoding: Encoding) -> Vec<u8> {
        use rayon::prelude::*;
        let srgb = SrgbEncoder::new();
        let mut out = vec![0u8; self.color.len() * 4];
        out.par_chunks_mut(4 * 4096)
            .zip(self.color.par_chunks(4096))
            .for_each(|(o, c)| {
                for (o, c) in o.chunks_exact_mut(4).zip(c) {
                    for k in 0..3 {
                        o[k] = match encoding {
                            Encoding::Srgb => srgb.encode(c[k]),
                            Encoding::Linear => linear_to_u8(c[k]),
                        };
                    }
                    o[3] = linear_to_u8(c[3]);
                }
            });
        out
    }
}

/// round(255 · clamp(v, 0, 1)); NaN gives 0.
#[inline(always)]
pub fn linear_to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// The sRGB transfer function (IEC 61966-2-1) on a linear value in [0, 1].
#[inline]
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// Its inverse: an sRGB-encoded value in [0, 1] to linear.
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Exact 8-bit sRGB encoding without a `powf` per pixel: byte k is chosen
/// when the linear value lies between the decoded midpoints of k−1/k and k/k+1.
struct SrgbEncoder {
    /// thresholds[k] = linear value of the sRGB code k + 0.5 (in f64, then f32).
    thresholds: [f32; 255],
}

impl SrgbEncoder {
    fn new() -> SrgbEncoder {
        let mut thresholds = [0f32; 255];
        for (k, t) in thresholds.iter_mut().enumerate() {
            let e = (k as f64 + 0.5) / 255.0;
            let lin = if e <= 0.04045 {
                e / 12.92
            } else {
                ((e + 0.055) / 1.055).powf(2.4)
            };
            *t = lin as f32;
        }
        SrgbEncoder { thresholds }
    }

    /// The byte whose interval holds `v` (binary search; NaN gives 0).
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > 0)` is true for NaN, on purpose.
    fn encode(&self, v: f32) -> u8 {
        if !(v > 0.0) {
            return 0;
        }
        // Number of thresholds ≤ v.
        self.thresholds.partition_point(|&t| t <= v) as u8
    }
}
