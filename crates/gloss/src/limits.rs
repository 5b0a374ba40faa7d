//! The bounds every input is held to, in one place, below everything that
//! checks them: a loader refuses what a later stage could not hold, before
//! it allocates, and names the bound it hit.
//!
//! A leaf module: it imports only [`crate::error`].

use crate::error::{Error, Result};

/// Largest width or height of a frame.
pub const MAX_FRAME_SIDE: u32 = 16384;

/// Largest pixel count of a frame: 8192² = 2^26 pixels, 1.3 GB of colour and depth.
pub const MAX_FRAME_PIXELS: u64 = 1 << 26;

/// Triangles per setup chunk (the chunking never depends on the thread count).
pub const CHUNK_TRIS: usize = 2048;

/// Bits of a visibility id that index a triangle inside its chunk; the rest
/// index the chunk.
pub const CHUNK_LOCAL_BITS: u32 = 15;

/// Largest number of input triangles one frame accepts: every visible
/// triangle must have a visibility id below 2³¹ (the top bit is the
/// multisampled planes' "misses the pixel centre" flag, `raster::OFF_CENTRE`).
pub const MAX_TRIANGLES: usize = (1usize << (31 - CHUNK_LOCAL_BITS)) * CHUNK_TRIS - 1;

/// Largest face side of an environment map made from the scene: six
/// 2048² faces with their mip chains hold about 540 MB of f32 texels.
pub const MAX_SCENE_MAP_FACE: u32 = 2048;

/// Largest side of a directional light's shadow map (an f32 per texel:
/// 256 MiB at most).
pub const MAX_SHADOW_SIDE: u32 = 8192;

/// Largest face side of a point or spot light's cube shadow map (six
/// faces: 96 MiB at most).
pub const MAX_SHADOW_CUBE_FACE: u32 = 2048;

/// Most worker threads a renderer (or a scene's `threads`) may ask for.
pub const MAX_THREADS: usize = 4096;

/// Largest side of a texture made from texels (a loader's [`Limits`] may
/// be stricter).
pub const MAX_TEXTURE_SIDE: u32 = 1 << 16;

/// Largest side of a procedural texture.
pub const MAX_PROCEDURAL_SIDE: u32 = 16384;

/// Decode limits of images, set by the scene, the command or the API.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest width accepted.
    pub max_width: u32,
    /// Largest height accepted.
    pub max_height: u32,
    /// Largest number of bytes for the decoded image and, separately, for
    /// the texture's f32 mip chain.
    pub max_bytes: u64,
    /// Read each image only up to its header (its size, checked against
    /// the limits above) and make a [`Texture::stand_in`](crate::Texture::stand_in)
    /// of that size instead of decoding it: for describing a scene
    /// (`gloss info`) at no cost of memory or time. Off by default.
    pub headers_only: bool,
}

impl Default for Limits {
    /// 16384 × 16384 and 1 GiB (a 7000×7000 texture fits; raise it for more).
    fn default() -> Limits {
        Limits {
            max_width: 16384,
            max_height: 16384,
            max_bytes: 1 << 30,
            headers_only: false,
        }
    }
}

impl Limits {
    /// Checks a texture of `width` × `height` texels that is made, not
    /// decoded (a procedural pattern called `what`), before any texel is:
    /// its sides, and its f32 RGBA mip chain (16 bytes per texel, at most
    /// 4/3 of level 0) against `max_bytes`. Under the defaults the largest
    /// square is 7094² (8192² needs 1.43 GB).
    pub fn check_made(&self, what: &str, width: u32, height: u32) -> Result<()> {
        let storage = (width as u64 * height as u64).saturating_mul(16) / 3 * 4;
        if width > self.max_width || height > self.max_height || storage > self.max_bytes {
            return Err(Error::Limit(format!(
                "a {width}x{height} {what} texture ({storage} bytes with its mip chain) is over \
                 the limits {}x{} and {} bytes",
                self.max_width, self.max_height, self.max_bytes
            )));
        }
        Ok(())
    }
}

/// Largest `supersample` factor k (the frame is rendered k×k times larger).
pub const MAX_SUPERSAMPLE: u32 = 8;

/// Checks the frame a `supersample` factor `k` renders for a `width` ×
/// `height` picture: every limit of [`check_frame_size`] holds for it.
pub fn check_supersampled_size(width: u32, height: u32, k: u32) -> Result<()> {
    check_frame_size(width, height)?;
    if k == 0 || k > MAX_SUPERSAMPLE {
        return Err(Error::Invalid {
            what: "supersample",
            message: format!("{k}: must be between 1 and {MAX_SUPERSAMPLE}"),
        });
    }
    let (w, h) = (width as u64 * k as u64, height as u64 * k as u64);
    if w > MAX_FRAME_SIDE as u64 || h > MAX_FRAME_SIDE as u64 || w * h > MAX_FRAME_PIXELS {
        return Err(Error::Limit(format!(
            "supersample {k}: {width}x{height} is rendered at {w}x{h}, over the frame limits \
             ({MAX_FRAME_SIDE} a side, {MAX_FRAME_PIXELS} pixels)"
        )));
    }
    Ok(())
}

/// Accepts frame sizes from 1×1 to [`MAX_FRAME_SIDE`] on each side and at
/// most [`MAX_FRAME_PIXELS`] pixels.
pub fn check_frame_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::Invalid {
            what: "image size",
            message: format!("{width}x{height}: both sides must be at least 1"),
        });
    }
    if width > MAX_FRAME_SIDE || height > MAX_FRAME_SIDE {
        return Err(Error::Limit(format!(
            "image size {width}x{height}: the largest side allowed is {MAX_FRAME_SIDE}"
        )));
    }
    if width as u64 * height as u64 > MAX_FRAME_PIXELS {
        return Err(Error::Limit(format!(
            "image size {width}x{height}: at most {MAX_FRAME_PIXELS} pixels (8192x8192; 20 bytes each)"
        )));
    }
    Ok(())
}

/// Checks a frame's triangle count against [`MAX_TRIANGLES`].
pub fn check_triangle_count(n: usize) -> Result<()> {
    if n > MAX_TRIANGLES {
        return Err(Error::Limit(format!(
            "{n} triangles in one frame; at most {MAX_TRIANGLES}"
        )));
    }
    Ok(())
}
