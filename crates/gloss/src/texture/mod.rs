//! Texture storage, mip chains, wrap modes, filters and samplers (conventions §6, §8).
//!
//! **Input**: linear-light RGBA f32 texels ([`Texture::from_rgba_f32`]) or an
//! image file ([`load`](fn@load), decoded from sRGB for colour textures, kept linear
//! for data textures, under caller-set [`Limits`]).
//! **Output**: filtered linear RGBA per lookup ([`Texture::sample`],
//! [`Texture::sample_tc`]), and 8-bit sRGB copies of each level for the
//! `gloss mipmaps` command ([`Texture::level_rgba8_srgb`]).
//!
//! **Invariants**: a [`Texture`] always has at least one level and every
//! level at least 1×1 texel; level k is max(1, ⌊W/2^k⌋) × max(1, ⌊H/2^k⌋),
//! down to 1×1 (conventions §8), for any size, built in linear light by an exact
//! area-weighted box filter ([`mip`]). Texels are stored row-major with row 0
//! the TOP row of the file; texture space has u to the right and v UP, so
//! texel (i, j) has its centre at u = (i + ½)/W, v = 1 − (j + ½)/H (conventions §6).
//!
//! **Why this shape**: a texture owns its storage
//! only; the sampling policy is a small `Copy` [`Sampler`] passed per lookup,
//! and coordinates travel with their screen derivatives ([`TexCoord`]) so the
//! level of detail is computed where the lookup happens. Lookups have exact
//! OpenGL 4.5 §8.14 semantics and allocate nothing; [`sampler`] does one at a
//! time (the reference), [`quad`] four at once in SSE2 with the same bits.
//! A level whose channels are all exactly `b / 255` (an 8-bit image, linear)
//! also keeps them as bytes, 4 a texel (25 % more memory for such a level),
//! which the four-wide kernels read instead of the floats (conventions §3,
//! "8-bit texels"); [`Level::texels`] and the scalar lookups see the floats.
//!
//! Anisotropic and EWA minification are [`MinFilter`] variants, bounded by
//! [`Sampler::max_anisotropy`] ([`aniso`]). Environment maps (cube, sphere,
//! cylinder) are in [`env`](mod@env); the renderer's use of textures in
//! [`crate::texturing`].

pub mod aniso;
pub mod env;
mod explain;
pub mod mip;
pub mod quad;
pub mod sampler;

pub use explain::{LevelRead, Lookup};
pub use quad::lod4;
pub use sampler::{lod, MagFilter, MinFilter, Sampler, TexCoord, Wrap};

use crate::color::{linear_to_u8, rgba8_to_linear, ColorSpace, SrgbEncoder};
use crate::error::{Error, Result};
use crate::limits::MAX_TEXTURE_SIDE;

/// One level of a mip chain: `width × height` linear RGBA texels, row-major,
/// row 0 at the top of the image.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    width: u32,
    height: u32,
    texels: Vec<[f32; 4]>,
    /// The same texels as bytes, where every channel of every texel is
    /// exactly `b as f32 / 255.0` for a byte b: the four-wide kernels read
    /// these (a quarter of the memory) and decode them to the same floats
    /// (conventions §3, "8-bit texels"). `None` for any other level. Three
    /// zero texels follow the level's own, so that a 16-byte load at any
    /// texel stays inside the allocation.
    bytes: Option<Vec<[u8; 4]>>,
}

impl Level {
    /// A level of `width × height` texels (`texels.len()` = width · height,
    /// checked by the callers), with its 8-bit mirror where it has one.
    ///
    /// The unchecked texel reads of the sampler and of the SIMD kernels
    /// rest on this size (docs/robustness.md, "Guarantees"), so it is
    /// asserted in every build: a wrong one is a panic here, never a read
    /// outside the level.
    pub(crate) fn new(width: u32, height: u32, texels: Vec<[f32; 4]>) -> Level {
        assert!(
            width >= 1 && height >= 1 && texels.len() == width as usize * height as usize,
            "a {width}×{height} level with {} texels",
            texels.len()
        );
        let bytes = exact_bytes(&texels);
        Level {
            width,
            height,
            texels,
            bytes,
        }
    }

    /// The 8-bit mirror: texel k's channels as the bytes b with
    /// `b as f32 / 255.0` = the channel, bit for bit; `None` where a
    /// channel of the level is no such value (conventions §3).
    /// (The kernels read the field, whose three zero texels follow.)
    #[cfg(test)]
    fn bytes(&self) -> Option<&[[u8; 4]]> {
        let n = self.texels.len();
        self.bytes.as_deref().map(|b| &b[..n])
    }

    /// Width in texels (≥ 1).
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in texels (≥ 1).
    pub fn height(&self) -> u32 {
        self.height
    }
    /// All texels, row-major, row 0 at the top.
    pub fn texels(&self) -> &[[f32; 4]] {
        &self.texels
    }
    /// Texel (i, j), j = 0 the top row. Panics if out of range (a caller bug,
    /// not an input error: the sampler wraps indices before it asks).
    #[inline]
    pub fn texel(&self, i: u32, j: u32) -> [f32; 4] {
        self.texels[j as usize * self.width as usize + i as usize]
    }
}

/// The zero texels after a level's 8-bit mirror (see [`Level::bytes`]).
const BYTES_PAD: usize = 3;

/// Every texel's channels as bytes b with `b as f32 / 255.0` equal to the
/// channel bit for bit, or `None` as soon as one channel is not such a value
/// (outside [0, 1], −0, NaN, or between two of them).
fn exact_bytes(texels: &[[f32; 4]]) -> Option<Vec<[u8; 4]>> {
    let byte = |c: f32| -> Option<u8> {
        if !(0.0..=1.0).contains(&c) {
            return None;
        }
        // c·255 is within 2^-16 of b when c is b/255 rounded to f32.
        let b = (c * 255.0 + 0.5) as u8;
        (decode8(b).to_bits() == c.to_bits()).then_some(b)
    };
    let mut out = Vec::with_capacity(texels.len() + BYTES_PAD);
    for t in texels {
        out.push([byte(t[0])?, byte(t[1])?, byte(t[2])?, byte(t[3])?]);
    }
    out.resize(texels.len() + BYTES_PAD, [0; 4]);
    Some(out)
}

/// The float an 8-bit channel stands for in [`Level::bytes`]: b / 255 in
/// f32. The kernels compute it as h·2^-24 + h·2^-48 with h = b·65793
/// (conventions §3), equal for all 256 bytes (tested).
#[inline]
fn decode8(b: u8) -> f32 {
    b as f32 / 255.0
}

/// A texture: its mip chain, level 0 first, down to 1×1 (conventions §8),
/// linear RGBA f32, row 0 the top of the image, v up (conventions §6).
///
/// ```
/// use gloss::{Sampler, Texture};
/// use glam::Vec2;
///
/// // 2×2 linear RGBA, row 0 on top: red, green / blue, white.
/// let texels = [
///     1.0, 0.0, 0.0, 1.0,   0.0, 1.0, 0.0, 1.0,
///     0.0, 0.0, 1.0, 1.0,   1.0, 1.0, 1.0, 1.0,
/// ];
/// let tex = Texture::from_rgba_f32(2, 2, &texels)?;
/// assert_eq!(tex.levels(), 2); // 2×2, then 1×1
///
/// // The top-left texel's centre is u = 0.25, v = 0.75; λ = 0 magnifies.
/// let s = Sampler::default();
/// assert_eq!(tex.sample(s, Vec2::new(0.25, 0.75), 0.0), [1.0, 0.0, 0.0, 1.0]);
/// // λ = 1 reads the 1×1 level: the mean of the four texels.
/// assert_eq!(tex.sample(s, Vec2::new(0.25, 0.75), 1.0), [0.5, 0.5, 0.5, 1.0]);
/// # Ok::<(), gloss::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    levels: Vec<Level>,
    /// The image size a [`Texture::stand_in`] stands in for.
    stands_in_for: Option<(u32, u32)>,
}

impl Texture {
    /// Largest side accepted by [`Texture::from_rgba_f32`] (the loader's
    /// [`Limits`](crate::Limits) may be stricter).
    pub const MAX_SIDE: u32 = MAX_TEXTURE_SIDE;

    /// A texture from `width × height` linear RGBA texels (`data` holds
    /// 4·width·height floats, row-major, row 0 at the top), with its full mip
    /// chain. Rejects 0×0, sides over [`Texture::MAX_SIDE`] and a wrong length.
    pub fn from_rgba_f32(width: u32, height: u32, data: &[f32]) -> Result<Texture> {
        Ok(Self::from_base(Self::base_level(width, height, data)?))
    }

    /// A texture from `width × height` 8-bit RGBA pixels (`data` holds
    /// 4·width·height bytes, row-major, row 0 at the top), the colour
    /// channels decoded by `space` and alpha linear: the same texels as an
    /// 8-bit RGBA image file of these pixels loaded in that colour space.
    /// Rejects what [`Texture::from_rgba_f32`] rejects.
    ///
    /// ```
    /// use gloss::{ColorSpace, Texture};
    /// let t = Texture::from_rgba8(1, 1, &[128, 0, 255, 255], ColorSpace::Srgb)?;
    /// assert_eq!(t.level(0).unwrap().texel(0, 0), [0.21586053, 0.0, 1.0, 1.0]);
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn from_rgba8(width: u32, height: u32, data: &[u8], space: ColorSpace) -> Result<Texture> {
        let n = width as usize * height as usize;
        if data.len() != n * 4 {
            return Err(Error::Invalid {
                what: "texture data",
                message: format!(
                    "{} bytes are not {width}x{height} RGBA pixels ({} bytes)",
                    data.len(),
                    n * 4
                ),
            });
        }
        Self::check_size(width, height)?;
        let texels = data
            .chunks_exact(4)
            .map(|p| rgba8_to_linear([p[0], p[1], p[2], p[3]], space))
            .collect();
        Ok(Self::from_texels(width, height, texels))
    }

    /// Level 0 from raw floats, validated (see [`Texture::from_rgba_f32`]).
    fn base_level(width: u32, height: u32, data: &[f32]) -> Result<Level> {
        Self::check_size(width, height)?;
        let n = width as usize * height as usize;
        if data.len() != n * 4 {
            return Err(Error::Invalid {
                what: "texture data",
                message: format!(
                    "{} floats are not {width}x{height} RGBA texels ({} floats)",
                    data.len(),
                    n * 4
                ),
            });
        }
        let texels = data
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        Ok(Level::new(width, height, texels))
    }

    /// Both sides at least 1 and at most [`Texture::MAX_SIDE`].
    fn check_size(width: u32, height: u32) -> Result<()> {
        if width == 0 || height == 0 {
            return Err(Error::Invalid {
                what: "texture size",
                message: format!("{width}x{height}: both sides must be at least 1"),
            });
        }
        if width > Self::MAX_SIDE || height > Self::MAX_SIDE {
            return Err(Error::Limit(format!(
                "texture size {width}x{height}: the largest side allowed is {}",
                Self::MAX_SIDE
            )));
        }
        Ok(())
    }

    /// A texture whose levels are given rather than filtered (a precomputed
    /// chain, or a test whose levels must differ): `levels[k]` holds the
    /// 4·w_k·h_k floats of level k, w_k × h_k = max(1, ⌊W/2^k⌋) ×
    /// max(1, ⌊H/2^k⌋), and every level down to 1×1 must be present.
    pub fn from_levels_rgba_f32(width: u32, height: u32, levels: &[Vec<f32>]) -> Result<Texture> {
        let first = levels.first().ok_or_else(|| Error::Invalid {
            what: "texture levels",
            message: "no level given".into(),
        })?;
        let base = Self::from_rgba_f32(width, height, first)?
            .levels
            .swap_remove(0);
        let want = mip::level_count(width, height);
        if levels.len() != want {
            return Err(Error::Invalid {
                what: "texture levels",
                message: format!(
                    "{} levels given; a {width}x{height} chain has {want}",
                    levels.len()
                ),
            });
        }
        let mut out = vec![base];
        for (k, data) in levels.iter().enumerate().skip(1) {
            let (w, h) = ((width >> k).max(1), (height >> k).max(1));
            if data.len() != w as usize * h as usize * 4 {
                return Err(Error::Invalid {
                    what: "texture levels",
                    message: format!(
                        "level {k}: {} floats are not {w}x{h} RGBA texels",
                        data.len()
                    ),
                });
            }
            out.push(Level::new(
                w,
                h,
                data.chunks_exact(4)
                    .map(|c| [c[0], c[1], c[2], c[3]])
                    .collect(),
            ));
        }
        Ok(Texture {
            levels: out,
            stands_in_for: None,
        })
    }

    /// A texture from `width × height` linear texels already checked
    /// against the limits (an image decoder's output), with its chain.
    pub(crate) fn from_texels(width: u32, height: u32, texels: Vec<[f32; 4]>) -> Texture {
        debug_assert_eq!(texels.len(), width as usize * height as usize);
        Self::from_base(Level::new(width, height, texels))
    }

    /// The chain from a validated base level.
    fn from_base(base: Level) -> Texture {
        Texture {
            levels: mip::build_chain(base),
            stands_in_for: None,
        }
    }

    /// A 1×1 mid-grey texture (linear 0.5, alpha 1) standing in for a
    /// `width` × `height` image that was not decoded: what the loaders
    /// make under [`Limits::headers_only`](crate::Limits::headers_only),
    /// so that a scene can be described (`gloss info`) without the memory
    /// and time of its images. It samples like any texture.
    ///
    /// ```
    /// let t = gloss::Texture::stand_in(2048, 1024);
    /// assert_eq!((t.width(), t.height(), t.levels()), (1, 1, 1));
    /// assert_eq!(t.stands_in_for(), Some((2048, 1024)));
    /// assert_eq!(t.image_size(), (2048, 1024));
    /// assert_eq!(t.image_levels(), 12);
    /// ```
    pub fn stand_in(width: u32, height: u32) -> Texture {
        let mut t = Self::from_texels(1, 1, vec![[0.5, 0.5, 0.5, 1.0]]);
        t.stands_in_for = Some((width, height));
        t
    }

    /// The size of the image a [`Texture::stand_in`] stands in for;
    /// `None` for a texture of real texels.
    pub fn stands_in_for(&self) -> Option<(u32, u32)> {
        self.stands_in_for
    }

    /// The size of the image this texture is (or stands in for): level 0's
    /// width and height, or a stand-in's image size.
    pub fn image_size(&self) -> (u32, u32) {
        self.stands_in_for.unwrap_or((self.width(), self.height()))
    }

    /// The length of the image's mip chain: [`Texture::levels`], or for a
    /// stand-in the levels its image would have.
    pub fn image_levels(&self) -> usize {
        match self.stands_in_for {
            Some((w, h)) => mip::level_count(w, h),
            None => self.levels(),
        }
    }

    /// Width of level 0.
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }
    /// Height of level 0.
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }
    /// Number of levels: ⌊log2 max(W, H)⌋ + 1 (9 for 256×256).
    pub fn levels(&self) -> usize {
        self.levels.len()
    }
    /// Level k, or `None` past the last (1×1) level.
    pub fn level(&self, k: usize) -> Option<&Level> {
        self.levels.get(k)
    }
    /// All levels, level 0 first.
    pub fn all_levels(&self) -> &[Level] {
        &self.levels
    }

    /// Level k as 8-bit RGBA, colour sRGB-encoded and alpha linear, row 0 at
    /// the top: (width, height, pixels). `None` past the last level.
    pub fn level_rgba8_srgb(&self, k: usize) -> Option<(u32, u32, Vec<u8>)> {
        let l = self.levels.get(k)?;
        let srgb = SrgbEncoder::get();
        let mut out = Vec::with_capacity(l.texels.len() * 4);
        for t in &l.texels {
            out.extend_from_slice(&[
                srgb.encode(t[0]),
                srgb.encode(t[1]),
                srgb.encode(t[2]),
                linear_to_u8(t[3]),
            ]);
        }
        Some((l.width, l.height, out))
    }
}
pub mod procedural;
