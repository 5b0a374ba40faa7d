//! Stage 7 — the framebuffer: linear RGBA f32 colour and f32 depth.

use crate::color::{DisplayTransform, Rgba8Encoder};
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
    /// exposed and tone-mapped by the [`DisplayTransform`] (an [`Encoding`](crate::Encoding)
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
        let encoder = Rgba8Encoder::new(&transform.into());
        let mut out = vec![0u8; self.color.len() * 4];
        crate::exec::for_each_chunk_pair(&mut out, 4 * 4096, &self.color, 4096, |o, c| {
            encoder.encode_row(c, o)
        });
        out
    }
}

/// An 8-bit RGBA picture as [`Renderer::render_rgba8`](crate::Renderer::render_rgba8)
/// makes it: row 0 at the top, 4 bytes a pixel, the bytes
/// [`Framebuffer::to_rgba8`] gives of the same frame.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Rgba8Image {
    width: u32,
    height: u32,
    /// Row-major RGBA, `4 · width · height` bytes.
    pub rgba: Vec<u8>,
    drawn: bool,
}

impl Rgba8Image {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether any pixel's depth came nearer than the far clear 1: what
    /// [`Scene::blank_frame_warning`](crate::Scene::blank_frame_warning)
    /// asks of a [`Framebuffer`]'s depths, kept when the depths are not.
    pub fn drawn(&self) -> bool {
        self.drawn
    }

    /// Makes this picture `width`×`height` (checked as
    /// [`Framebuffer::check_size`]), reusing its memory; the bytes are
    /// left as they are, for a render to overwrite every one.
    pub(crate) fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        Framebuffer::check_size(width, height)?;
        self.width = width;
        self.height = height;
        self.rgba.resize(width as usize * height as usize * 4, 0);
        Ok(())
    }

    /// Records whether anything was drawn (see [`Rgba8Image::drawn`]).
    pub(crate) fn set_drawn(&mut self, drawn: bool) {
        self.drawn = drawn;
    }

    /// The picture of `frame` encoded by `transform`: `frame.to_rgba8`'s
    /// bytes, and drawn where a depth is below 1.
    pub(crate) fn from_frame(frame: &Framebuffer, transform: DisplayTransform) -> Rgba8Image {
        Rgba8Image {
            width: frame.width,
            height: frame.height,
            rgba: frame.to_rgba8(transform),
            drawn: frame.any_drawn(),
        }
    }
}

impl Framebuffer {
    /// Whether any depth is nearer than the far clear 1.
    pub(crate) fn any_drawn(&self) -> bool {
        self.depth.iter().any(|&d| d < 1.0)
    }
}
