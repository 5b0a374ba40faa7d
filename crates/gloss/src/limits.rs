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
    /// Memory the scene's budget has left when this image is loaded
    /// (`None`: no budget): an image whose decode needs more (the decoder's
    /// buffer, its RGBA copy and the f32 mip chain, [`image_peak_bytes`])
    /// is refused from its header, before any pixel is decoded
    /// (docs/robustness.md, "Budgets").
    pub memory_left: Option<u64>,
}

impl Default for Limits {
    /// 16384 × 16384 and 1 GiB (a 7000×7000 texture fits; raise it for more).
    fn default() -> Limits {
        Limits {
            max_width: 16384,
            max_height: 16384,
            max_bytes: 1 << 30,
            headers_only: false,
            memory_left: None,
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

/// The default memory budget of a scene: 4 GiB.
pub const DEFAULT_MEMORY_LIMIT: u64 = 4 << 30;

/// Bytes of a texture's f32 RGBA mip chain of `width` × `height` texels
/// (16 bytes a texel, at most 4/3 of level 0), with its 8-bit mirror (4
/// bytes a texel, 4/3 too) that exactly 8-bit levels keep.
pub fn texture_bytes(width: u32, height: u32) -> u64 {
    (width as u64 * height as u64).saturating_mul(20) / 3 * 4
}

/// The most memory decoding an image of `width` × `height` takes at once:
/// the decoder's buffer (`decoded` bytes), the RGBA copy it is converted
/// through (at most 16 bytes a texel), the linear texels (16 bytes a
/// texel) and the texture's chain ([`texture_bytes`]).
pub fn image_peak_bytes(width: u32, height: u32, decoded: u64) -> u64 {
    let texels = width as u64 * height as u64;
    decoded
        .saturating_add(texels.saturating_mul(32))
        .saturating_add(texture_bytes(width, height))
}

/// A memory budget and what has been counted against it so far: the
/// scene's `[render] memory_limit`, the command's `--memory-limit`
/// (docs/robustness.md, "Budgets"). Every loader asks it before it
/// allocates what the budget covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// The limit, in bytes.
    pub limit: u64,
    /// The bytes counted so far.
    pub used: u64,
}

impl Default for Budget {
    /// [`DEFAULT_MEMORY_LIMIT`], nothing counted.
    fn default() -> Budget {
        Budget::new(DEFAULT_MEMORY_LIMIT)
    }
}

impl Budget {
    /// A budget of `limit` bytes, nothing counted.
    pub fn new(limit: u64) -> Budget {
        Budget { limit, used: 0 }
    }

    /// What is left.
    pub fn left(&self) -> u64 {
        self.limit.saturating_sub(self.used)
    }

    /// Counts `bytes` for `what` (say what asked, e.g. "the 4096x4096
    /// plane's 33554432 triangles"): an [`Error::Limit`] saying how much it
    /// needs against the limit when it does not fit, and nothing counted.
    pub fn charge(&mut self, bytes: u64, what: impl std::fmt::Display) -> Result<()> {
        let total = self.used.saturating_add(bytes);
        if total > self.limit {
            return Err(Error::Limit(format!(
                "{what} needs {} ({bytes} bytes){}, over the memory limit of {} \
                 ([render] memory_limit, --memory-limit)",
                show_bytes(bytes),
                match self.used {
                    0 => String::new(),
                    u => format!(" on top of {} already counted", show_bytes(u)),
                },
                show_bytes(self.limit)
            )));
        }
        self.used = total;
        Ok(())
    }

    /// Gives back `bytes` counted before (an estimate replaced by the
    /// measured size).
    pub fn refund(&mut self, bytes: u64) {
        self.used = self.used.saturating_sub(bytes);
    }
}

/// `bytes` for a reader: "3.2 GiB", "512 MiB", "900 B".
pub fn show_bytes(bytes: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if bytes < 1024 {
        return format!("{bytes} B");
    }
    let mut v = bytes as f64 / 1024.0;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    format!("{v:.1} {}", UNITS[unit])
}

/// A size in bytes as a scene or a command writes it: an integer
/// (`536870912`) or a number with a unit, `"512 MiB"`, `"1.5 GiB"`,
/// `"2 GB"` (KiB, MiB, GiB, TiB are powers of 1024; kB, MB, GB, TB of
/// 1000; B is bytes; the space is optional). At least one byte.
pub fn parse_bytes(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = (t[..split].trim(), t[split..].trim());
    let scale: u64 = match unit {
        "" | "B" => 1,
        "KiB" => 1 << 10,
        "MiB" => 1 << 20,
        "GiB" => 1 << 30,
        "TiB" => 1 << 40,
        "kB" | "KB" => 1_000,
        "MB" => 1_000_000,
        "GB" => 1_000_000_000,
        "TB" => 1_000_000_000_000,
        _ => {
            return Err(format!(
                "\"{t}\": unknown unit \"{unit}\" (a number of bytes, or with one of B, KiB, \
                 MiB, GiB, TiB, kB, MB, GB, TB: \"512 MiB\")"
            ))
        }
    };
    let bad = || format!("\"{t}\": expected a size such as 536870912, \"512 MiB\" or \"1.5 GiB\"");
    let bytes = if number.contains('.') {
        let v: f64 = number.parse().map_err(|_| bad())?;
        let b = (v * scale as f64).round();
        if !(b.is_finite() && b < u64::MAX as f64) {
            return Err(format!("\"{t}\": too large"));
        }
        b as u64
    } else {
        let v: u64 = number.parse().map_err(|_| bad())?;
        v.checked_mul(scale)
            .ok_or_else(|| format!("\"{t}\": too large"))?
    };
    if bytes == 0 {
        return Err(format!("\"{t}\": the memory limit must be at least 1 byte"));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_with_units() {
        assert_eq!(parse_bytes("512 MiB"), Ok(512 << 20));
        assert_eq!(parse_bytes("4GiB"), Ok(4 << 30));
        assert_eq!(parse_bytes("2 GB"), Ok(2_000_000_000));
        assert_eq!(parse_bytes("1.5 GiB"), Ok(3 << 29));
        assert_eq!(parse_bytes("100"), Ok(100));
        assert_eq!(parse_bytes("7 kB"), Ok(7000));
        assert!(parse_bytes("0").is_err());
        assert!(parse_bytes("12 parsecs")
            .unwrap_err()
            .contains("unknown unit"));
        assert!(parse_bytes("99999999 TiB")
            .unwrap_err()
            .contains("too large"));
        assert!(parse_bytes("MiB").is_err());
        assert!(parse_bytes("1.2.3 MiB").is_err());
    }

    #[test]
    fn a_charge_over_the_limit_counts_nothing() {
        let mut b = Budget::new(1000);
        b.charge(600, "a").unwrap();
        let e = b.charge(500, "the plane").unwrap_err().to_string();
        assert!(e.contains("the plane needs 500 B"), "{e}");
        assert!(e.contains("on top of 600 B"), "{e}");
        assert_eq!(b.used, 600);
    }
}
