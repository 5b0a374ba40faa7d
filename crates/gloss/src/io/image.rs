//! Loading a texture from an image file under decode limits (conventions §3, §6).
//!
//! **Input**: a path (PNG, JPEG, TGA, BMP, HDR, EXR; the format is guessed
//! from the content, then the extension), a [`ColorSpace`], and [`Limits`].
//! **Output**: a [`Texture`] of linear-light RGBA f32 with its mip chain.
//!
//! **Colour**: `Srgb` decodes 8-bit channels through a 256-entry table of
//! [`srgb_to_linear`] and 16-bit channels by the formula; `Linear` divides by
//! 255 or 65535. Float images (HDR, EXR) are linear by definition and kept
//! as they are in both spaces. Alpha is always linear. Grey is replicated to
//! RGB; a missing alpha is 1.
//!
//! **Limits** are given to image-rs (`ImageReader` + `image::Limits`) before
//! any pixel is decoded: only the header is read, so a tiny file that
//! declares 100000×100000 is refused without allocating. `max_bytes` bounds
//! both the decoder's buffer and the texture's f32 storage (16 bytes per
//! texel, × 4/3 for the chain), so an 8-bit grey image cannot expand past it
//! either. Every error names the file.

use std::path::Path;

use image::{ColorType, DynamicImage, ImageDecoder, ImageError};

use crate::color::{rgba8_to_linear, srgb_to_linear, ColorSpace};
use crate::error::{Error, Result};
use crate::io::resolve::{Disk, Resolver};
use crate::limits::{Limits, MAX_TEXTURE_SIDE};
use crate::texture::Texture;

fn image_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Image {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn map_image_error(path: &Path, e: ImageError) -> Error {
    match e {
        ImageError::Limits(l) => Error::Limit(format!("{}: {l}", path.display())),
        ImageError::IoError(io) => {
            // A short read while decoding is a truncated file, not a disk fault.
            image_error(path, format!("truncated or unreadable image: {io}"))
        }
        other => image_error(path, plain_words(&other.to_string())),
    }
}

/// A decoder's message without the Rust debug text some decoders put in
/// it (docs/scene-format.md, "Errors"): the png crate's
/// `ChunkType { type: IHDR, critical: true, … }` becomes `IHDR`, and an
/// enum variant's name such as `BadZlibHeader` becomes `bad zlib header`.
pub(crate) fn plain_words(message: &str) -> String {
    const CHUNK: &str = "ChunkType { type: ";
    let mut s = message.to_string();
    while let Some(at) = s.find(CHUNK) {
        let rest = &s[at + CHUNK.len()..];
        let (Some(comma), Some(close)) = (rest.find(','), rest.find('}')) else {
            break;
        };
        let name = rest[..comma.min(close)].trim().to_string();
        s.replace_range(at..at + CHUNK.len() + close + 1, &name);
    }
    let words: Vec<String> = s
        .split(' ')
        .map(|w| {
            let (core, tail) = w.split_at(w.trim_end_matches(['.', ',', ':', ')']).len());
            match camel_humps(core) {
                Some(parts) if parts.len() >= 2 => format!("{}{tail}", parts.join(" ")),
                _ => w.to_string(),
            }
        })
        .collect();
    words.join(" ")
}

/// `BadZlibHeader` → ["bad", "zlib", "header"]; `None` unless the word is
/// ASCII letters and digits in humps of a capital and at least one more
/// character (so `IHDR`, `0x1f` and the one hump `Png` are left alone).
fn camel_humps(w: &str) -> Option<Vec<String>> {
    if !w.starts_with(|c: char| c.is_ascii_uppercase())
        || !w.chars().all(|c| c.is_ascii_alphanumeric())
    {
        return None;
    }
    let mut parts: Vec<String> = Vec::new();
    for c in w.chars() {
        if c.is_ascii_uppercase() {
            parts.push(String::new());
        }
        parts.last_mut()?.push(c.to_ascii_lowercase());
    }
    parts.iter().all(|p| p.len() > 1).then_some(parts)
}

/// Loads `path` from the disk as a texture (see the module contract).
pub fn load(path: impl AsRef<Path>, space: ColorSpace, limits: &Limits) -> Result<Texture> {
    load_in(&Disk, path.as_ref(), space, limits)
}

/// Loads `path` through `files` as a texture: [`load`] for any
/// [`Resolver`]. A file longer than `limits.max_bytes` is refused unread.
pub fn load_in(
    files: &dyn Resolver,
    path: &Path,
    space: ColorSpace,
    limits: &Limits,
) -> Result<Texture> {
    let reader = image::ImageReader::new(files.open(path, limits.max_bytes)?)
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?;
    let mut reader = reader;
    if reader.format().is_none() {
        if let Ok(f) = image::ImageFormat::from_path(path) {
            reader.set_format(f);
        } else {
            return Err(image_error(path, "unknown image format"));
        }
    }
    decode(reader, path, space, limits)
}

/// Decodes an image held in memory (a GLB's or a data URI's), under the
/// same limits and rules as [`load`]; `label` names it in errors (the
/// file it came from, with the image's index or name).
pub fn load_from_memory(
    bytes: &[u8],
    label: &Path,
    space: ColorSpace,
    limits: &Limits,
) -> Result<Texture> {
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::io(label, e))?;
    if reader.format().is_none() {
        return Err(image_error(label, "unknown image format"));
    }
    decode(reader, label, space, limits)
}

fn decode<R: std::io::BufRead + std::io::Seek>(
    mut reader: image::ImageReader<R>,
    path: &Path,
    space: ColorSpace,
    limits: &Limits,
) -> Result<Texture> {
    // image-rs is given the absolute side bound and the byte bound; the
    // scene's own sides are checked below from the header, so the message
    // can state the image's actual size (image-rs's does not).
    let mut il = image::Limits::default();
    il.max_image_width = Some(MAX_TEXTURE_SIDE);
    il.max_image_height = Some(MAX_TEXTURE_SIDE);
    il.max_alloc = Some(limits.max_bytes);
    reader.limits(il);

    // Only the header has been read here; the limits are checked by image-rs
    // and again below, before any pixel buffer exists.
    let decoder = reader.into_decoder().map_err(|e| match e {
        ImageError::Limits(l) => Error::Limit(format!(
            "{}: {l} (the limits are {}x{} and {} bytes)",
            path.display(),
            limits.max_width,
            limits.max_height,
            limits.max_bytes
        )),
        other => map_image_error(path, other),
    })?;
    let (w, h) = decoder.dimensions();
    if w == 0 || h == 0 {
        return Err(image_error(path, format!("empty image ({w}x{h})")));
    }
    let (max_w, max_h) = (
        limits.max_width.min(MAX_TEXTURE_SIDE),
        limits.max_height.min(MAX_TEXTURE_SIDE),
    );
    if w > max_w || h > max_h {
        return Err(Error::Limit(format!(
            "{}: image size {w}x{h} exceeds the limit {max_w}x{max_h}",
            path.display(),
        )));
    }
    let decoded = decoder.total_bytes();
    // f32 RGBA chain: 16 bytes per texel, at most 4/3 of level 0 in all.
    let storage = (w as u64 * h as u64).saturating_mul(16) / 3 * 4;
    if decoded > limits.max_bytes || storage > limits.max_bytes {
        return Err(Error::Limit(format!(
            "{}: image {w}x{h} needs {} bytes decoded and {} bytes of texture, over the limit of {} bytes",
            path.display(),
            decoded,
            storage,
            limits.max_bytes
        )));
    }
    if let Some(left) = limits.memory_left {
        let peak = crate::limits::image_peak_bytes(w, h, decoded);
        if peak > left {
            return Err(Error::Limit(format!(
                "{}: image {w}x{h} needs {} to decode and keep ({decoded} bytes decoded, its \
                 RGBA and linear copies and its mip chain), over the {} the memory limit has \
                 left ([render] memory_limit, --memory-limit)",
                path.display(),
                crate::limits::show_bytes(peak),
                crate::limits::show_bytes(left)
            )));
        }
    }
    if limits.headers_only {
        return Ok(Texture::stand_in(w, h));
    }
    let img = DynamicImage::from_decoder(decoder).map_err(|e| map_image_error(path, e))?;
    let texels = to_linear(&img, space);
    if texels.len() != w as usize * h as usize {
        return Err(image_error(path, "decoded size differs from the header"));
    }
    // A float image (EXR, HDR) can store NaN and infinities, which no
    // filter or blend can make finite again: refused, as a scene file
    // refuses a non-finite number (docs/robustness.md, "Fuzzing").
    if let Some(k) = texels.iter().position(|t| !t.iter().all(|c| c.is_finite())) {
        let (x, y) = (k % w as usize, k / w as usize);
        return Err(image_error(
            path,
            format!(
                "texel ({x}, {y}) is {:?}: an image's values must be finite (no NaN or infinity)",
                texels[k]
            ),
        ));
    }
    Ok(Texture::from_texels(w, h, texels))
}

/// Linear RGBA texels of a decoded image, row 0 at the top.
fn to_linear(img: &DynamicImage, space: ColorSpace) -> Vec<[f32; 4]> {
    match img.color() {
        ColorType::L8 | ColorType::La8 | ColorType::Rgb8 | ColorType::Rgba8 => {
            let rgba = img.to_rgba8();
            rgba.as_raw()
                .chunks_exact(4)
                .map(|p| rgba8_to_linear([p[0], p[1], p[2], p[3]], space))
                .collect()
        }
        ColorType::L16 | ColorType::La16 | ColorType::Rgb16 | ColorType::Rgba16 => {
            let rgba = img.to_rgba16();
            rgba.as_raw()
                .chunks_exact(4)
                .map(|p| {
                    let c = |k: u16| {
                        let v = k as f32 / 65535.0;
                        match space {
                            ColorSpace::Srgb => srgb_to_linear(v),
                            ColorSpace::Linear => v,
                        }
                    };
                    [c(p[0]), c(p[1]), c(p[2]), p[3] as f32 / 65535.0]
                })
                .collect()
        }
        // Float (HDR, EXR) and anything else: linear values as stored.
        _ => {
            let rgba = img.to_rgba32f();
            rgba.as_raw()
                .chunks_exact(4)
                .map(|p| [p[0], p[1], p[2], p[3]])
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::plain_words;

    #[test]
    fn decoder_messages_lose_their_debug_text() {
        assert_eq!(
            plain_words(
                "Format error decoding Png: CRC error: expected 0x26930929 have 0x6fdc0562 while \
                 decoding ChunkType { type: IHDR, critical: true, private: false, reserved: false, \
                 safecopy: false } chunk."
            ),
            "Format error decoding Png: CRC error: expected 0x26930929 have 0x6fdc0562 while \
             decoding IHDR chunk."
        );
        assert_eq!(
            plain_words("Format error decoding Png: Corrupt deflate stream. BadZlibHeader"),
            "Format error decoding Png: Corrupt deflate stream. bad zlib header"
        );
        // Words that are not a variant's name stay as they are.
        for kept in [
            "Invalid bit depth 7.",
            "IHDR IDAT JPEG Png OpenEXR",
            "x86_64 0xFF",
        ] {
            assert_eq!(plain_words(kept), kept);
        }
    }
}
