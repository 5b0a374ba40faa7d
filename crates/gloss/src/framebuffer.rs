//! Stage 7 — the framebuffer: linear RGBA f32 colour and f32 depth.

use crate::color::{self, DisplayTransform, Encoding, SrgbEncoder};
use crate::error::Result;
use crate::limits;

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
    pub const MAX_SIDE: u32 = limits::MAX_FRAME_SIDE;
    /// Largest pixel count accepted: 8192² = 2^26 pixels, 1.3 GB of colour and depth.
    pub const MAX_PIXELS: u64 = limits::MAX_FRAME_PIXELS;

    /// A framebuffer cleared to `background` (linear RGBA) and the far depth
    /// 1. Rejects a side of 0, a side over [`Framebuffer::MAX_SIDE`] and more
    /// than [`Framebuffer::MAX_PIXELS`] pixels.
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

    /// Accepts sizes from 1×1 to [`Framebuffer::MAX_SIDE`] on each side and
    /// at most [`Framebuffer::MAX_PIXELS`] pixels.
    pub fn check_size(width: u32, height: u32) -> Result<()> {
        limits::check_frame_size(width, height)
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Linear RGBA of pixel (x, y), (0, 0) the top-left; needs x < width and y < height.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        self.color[(y * self.width + x) as usize]
    }

    /// Fills this frame with the k×k box average of `big` (k times this
    /// frame's size on each side), in linear light: colour and alpha the
    /// mean (summed in f32, block rows in order, then × 1/k²), depth the
    /// nearest of the block.
    pub fn downsample_from(&mut self, big: &Framebuffer, k: u32) {
        assert!(big.width == self.width * k && big.height == self.height * k);
        let (w, bw, k) = (self.width as usize, big.width as usize, k as usize);
        let scale = 1.0 / (k * k) as f32;
        let (color, depth) = (&mut self.color, &mut self.depth);
        for (y, (crow, drow)) in color
            .chunks_exact_mut(w)
            .zip(depth.chunks_exact_mut(w))
            .enumerate()
        {
            for x in 0..w {
                let mut sum = [0.0f32; 4];
                let mut near = f32::INFINITY;
                for j in 0..k {
                    let row = (y * k + j) * bw + x * k;
                    for i in 0..k {
                        let c = big.color[row + i];
                        for (s, v) in sum.iter_mut().zip(c) {
                            *s += v;
                        }
                        near = near.min(big.depth[row + i]);
                    }
                }
                crow[x] = sum.map(|v| v * scale);
                drow[x] = near;
            }
        }
    }

    /// 8-bit RGBA, row 0 at the top, encoded as asked (conventions §3): colour is
    /// exposed and tone-mapped by the [`DisplayTransform`] (an [`Encoding`]
    /// alone does neither), clamped to [0, 1], then sRGB-encoded (or not) and
    /// rounded to nearest; alpha is always stored linearly.
    ///
    /// ```
    /// use gloss::{Encoding, Framebuffer};
    ///
    /// // Linear 0.5 grey, half transparent.
    /// let frame = Framebuffer::new(2, 1, [0.5, 0.5, 0.5, 0.5])?;
    /// // sRGB-encoded, 0.5 is the byte 188; linear, 128. Alpha is linear in both.
    /// assert_eq!(frame.to_rgba8(Encoding::Srgb), [188, 188, 188, 128, 188, 188, 188, 128]);
    /// assert_eq!(&frame.to_rgba8(Encoding::Linear)[..4], [128, 128, 128, 128]);
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn to_rgba8(&self, transform: impl Into<DisplayTransform>) -> Vec<u8> {
        let transform: DisplayTransform = transform.into();
        let (encoding, map) = (transform.encoding, transform.mapper());
        let mut out = vec![0u8; self.color.len() * 4];
        let srgb = SrgbEncoder::get();
        let encode = |(o, c): (&mut [u8], &[[f32; 4]])| {
            for (o, c) in o.chunks_exact_mut(4).zip(c) {
                let c = map(*c);
                for k in 0..3 {
                    o[k] = match encoding {
                        Encoding::Srgb => srgb.encode(c[k]),
                        Encoding::Linear => color::linear_to_u8(c[k]),
                    };
                }
                o[3] = color::linear_to_u8(c[3]);
            }
        };
        crate::exec::for_each_chunk_pair(&mut out, 4 * 4096, &self.color, 4096, |o, c| {
            encode((o, c))
        });
        out
    }
}
