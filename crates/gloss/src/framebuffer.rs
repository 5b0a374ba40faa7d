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

    /// A framebuffer cleared to `background` and the far depth. Rejects 0×0
    /// and sides over [`Framebuffer::MAX_SIDE`].
    pub fn new(width: u32, height: u32, background: [f32; 4]) -> Result<Framebuffer> {
        if width == 0 || height == 0 {
            return Err(Error::Invalid { what: "image size", message: format!("{width}x{height}: both sides must be at least 1") });
        }
        if width > Self::MAX_SIDE || height > Self::MAX_SIDE {
            return Err(Error::Limit(format!("image size {width}x{height}: the largest side allowed is {}", Self::MAX_SIDE)));
        }
        let n = width as usize * height as usize;
        Ok(Framebuffer { width, height, color: vec![background; n], depth: vec![1.0; n] })
    }

    pub fn width(&self) -> u32 { self.width }
    pub fn height(&self) -> u32 { self.height }

    /// Linear RGBA of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        self.color[(y * self.width + x) as usize]
    }

    /// 8-bit RGBA, row 0 at the top, encoded as asked (SPEC §3).
    pub fn to_rgba8(&self, encoding: Encoding) -> Vec<u8> {
        let _ = encoding;
        todo!()
    }
}
