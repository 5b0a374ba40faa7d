//! Writing frames to files, the format chosen by the file's extension, and
//! reading 8-bit images back for comparisons.
//!
//! - `.png`: 8 bits per channel, through the [`DisplayTransform`] (exposure,
//!   tone curve, encoding) by [`Framebuffer::to_rgba8`]; RGB when every
//!   alpha is 255, RGBA otherwise. Pixels keep their RGB whatever their
//!   alpha (compare.py reads it).
//! - `.exr`: OpenEXR, linear f32 RGBA, the framebuffer's values unchanged
//!   (exposed and tone-mapped only when the transform's `floats_too` says so).
//! - `.hdr`: Radiance RGBE, linear RGB (alpha dropped, negative values clamped
//!   to 0), as `.exr`.
//!
//! Errors: an unknown extension or an encoder failure is [`Error::Image`]
//! naming the file; a file that cannot be created or written is [`Error::Io`].

use std::fs::File;
use std::io::{BufWriter, Cursor, Seek, Write};
use std::path::Path;

use image::{DynamicImage, ExtendedColorType, ImageEncoder, ImageError};

use crate::color::DisplayTransform;
use crate::error::{Error, Result};
use crate::framebuffer::Framebuffer;
#[cfg(test)]
use crate::model::Encoding;

/// An output file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// 8-bit PNG, through the [`DisplayTransform`] (exposure, tone curve, encoding).
    Png,
    /// OpenEXR, linear f32 RGBA.
    Exr,
    /// Radiance HDR, linear RGB.
    Hdr,
}

impl Format {
    /// The extensions understood, for messages.
    pub const EXTENSIONS: &'static str = ".png, .exr or .hdr";

    /// The format of `path`'s extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            Some("hdr") => Ok(Format::Hdr),
            Some(other) => Err(Error::Image {
                path: path.to_path_buf(),
                message: format!("unknown output format '.{other}': use {}", Self::EXTENSIONS),
            }),
            None => Err(Error::Image {
                path: path.to_path_buf(),
                message: format!(
                    "no file extension to choose the output format by: use {}",
                    Self::EXTENSIONS
                ),
            }),
        }
    }
}

/// Writes `frame` to `path` in the format of its extension (see the module doc).
pub fn save(
    frame: &Framebuffer,
    path: &Path,
    transform: impl Into<DisplayTransform>,
) -> Result<()> {
    let transform = transform.into();
    let format = Format::from_path(path)?;
    let file = File::create(path).map_err(|e| Error::io(path, e))?;
    let mut out = BufWriter::new(file);
    write(frame, format, &transform, &mut out, path)?;
    out.flush().map_err(|e| Error::io(path, e))
}

/// The bytes of the file [`save`] would write in `format` (what a notebook
/// shows, what a web page downloads), with the same bytes.
pub fn encode(
    frame: &Framebuffer,
    format: Format,
    transform: impl Into<DisplayTransform>,
) -> Result<Vec<u8>> {
    let transform = transform.into();
    let mut out = Cursor::new(Vec::new());
    write(frame, format, &transform, &mut out, Path::new("<memory>"))?;
    Ok(out.into_inner())
}

/// `frame` in `format` into `out` (seekable: the EXR and HDR writers go
/// back to fill in offsets); `path` names the file in messages.
fn write<W: Write + Seek>(
    frame: &Framebuffer,
    format: Format,
    transform: &DisplayTransform,
    out: &mut W,
    path: &Path,
) -> Result<()> {
    // Float output is the linear frame as rendered unless the transform
    // asks for its exposure and curve there too.
    let mapped;
    let floats = if transform.floats_too && !transform.is_identity() {
        let mut f = frame.clone();
        let map = transform.mapper();
        f.color.iter_mut().for_each(|c| *c = map(*c));
        mapped = f;
        &mapped
    } else {
        frame
    };
    match format {
        Format::Png => write_png(
            out,
            path,
            frame.width(),
            frame.height(),
            &frame.to_rgba8(*transform),
        ),
        Format::Exr => write_exr(floats, out, path),
        Format::Hdr => {
            let data: Vec<f32> = floats
                .color
                .iter()
                .flat_map(|p| [p[0], p[1], p[2]])
                .map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 })
                .collect();
            let img = image::Rgb32FImage::from_raw(frame.width(), frame.height(), data)
                .ok_or_else(|| {
                    image_error(path, "framebuffer size does not match its pixels".into())
                })?;
            DynamicImage::ImageRgb32F(img)
                .write_to(out, image::ImageFormat::Hdr)
                .map_err(|e| map_image_error(path, e))
        }
    }
}

/// Linear f32 RGBA as OpenEXR, its blocks compressed and written in order
/// on the calling thread, so the same frame gives the same file bytes on
/// every run (image-rs's writer compresses blocks in parallel and writes
/// them as they finish).
fn write_exr<W: Write + Seek>(frame: &Framebuffer, out: &mut W, path: &Path) -> Result<()> {
    use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let color = &frame.color;
    Image::from_channels(
        (w, h),
        SpecificChannels::rgba(|p: Vec2<usize>| {
            let [r, g, b, a] = color[p.flat_index_for_size(Vec2(w, h))];
            (r, g, b, a)
        }),
    )
    .write()
    .non_parallel()
    .to_buffered(out)
    .map_err(|e| image_error(path, e.to_string()))
}

/// Writes `layers` — (name, frame) pairs of one size, the frames' linear
/// f32 RGBA — as one OpenEXR file with a layer of that name each (its
/// channels `NAME.R`, `NAME.G`, `NAME.B`, `NAME.A`), written in order on
/// the calling thread as [`save`]'s EXR is. The extension of `path` is not
/// checked.
pub fn save_exr_layers(path: &Path, layers: &[(&str, &Framebuffer)]) -> Result<()> {
    use exr::prelude::{
        Encoding, Image, ImageAttributes, IntegerBounds, Layer, LayerAttributes, SpecificChannels,
        Vec2, WritableImage,
    };
    let Some((_, first)) = layers.first() else {
        return Err(Error::Invalid {
            what: "EXR layers",
            message: format!("{}: no layer to write", path.display()),
        });
    };
    let (w, h) = (first.width() as usize, first.height() as usize);
    if let Some((name, _)) = layers
        .iter()
        .find(|(_, f)| (f.width() as usize, f.height() as usize) != (w, h))
    {
        return Err(Error::Invalid {
            what: "EXR layers",
            message: format!("{}: layer {name} is not {w}x{h}", path.display()),
        });
    }
    let made: Vec<_> = layers
        .iter()
        .map(|&(name, frame)| {
            let color = &frame.color;
            Layer::new(
                (w, h),
                LayerAttributes::named(name),
                Encoding::FAST_LOSSLESS,
                SpecificChannels::rgba(move |p: Vec2<usize>| {
                    let [r, g, b, a] = color[p.flat_index_for_size(Vec2(w, h))];
                    (r, g, b, a)
                }),
            )
        })
        .collect();
    let attributes = ImageAttributes::new(IntegerBounds::from_dimensions((w, h)));
    let file = File::create(path).map_err(|e| Error::io(path, e))?;
    let mut out = BufWriter::new(file);
    Image::from_layers(attributes, made)
        .write()
        .non_parallel()
        .to_buffered(&mut out)
        .map_err(|e| image_error(path, e.to_string()))?;
    out.flush().map_err(|e| Error::io(path, e))
}

/// Writes 8-bit RGBA pixels (row 0 at the top) as a PNG: RGB when every alpha
/// is 255. The extension of `path` is not checked.
pub fn save_rgba8(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    let file = File::create(path).map_err(|e| Error::io(path, e))?;
    let mut out = BufWriter::new(file);
    write_png(&mut out, path, width, height, rgba)?;
    out.flush().map_err(|e| Error::io(path, e))
}

/// The bytes of the PNG [`save_rgba8`] writes (a batch job's files, hashed
/// and written by the caller).
pub fn encode_rgba8(width: u32, height: u32, rgba: &[u8]) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    write_png(&mut out, Path::new("<memory>"), width, height, rgba)?;
    Ok(out)
}

/// 8-bit RGBA pixels as a PNG into `out` (RGB when every alpha is 255).
fn write_png<W: Write>(
    out: &mut W,
    path: &Path,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> Result<()> {
    if rgba.len() != width as usize * height as usize * 4 {
        return Err(image_error(
            path,
            format!("{} bytes are not {width}x{height} RGBA pixels", rgba.len()),
        ));
    }
    let opaque = rgba.chunks_exact(4).all(|p| p[3] == 255);
    let enc = image::codecs::png::PngEncoder::new(out);
    let result = if opaque {
        let rgb: Vec<u8> = rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        enc.write_image(&rgb, width, height, ExtendedColorType::Rgb8)
    } else {
        enc.write_image(rgba, width, height, ExtendedColorType::Rgba8)
    };
    result.map_err(|e| map_image_error(path, e))
}

/// Reads any image the image crate decodes as 8-bit RGBA (row 0 at the top):
/// (width, height, pixels). Images without alpha get alpha 255.
pub fn load_rgba8(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    let reader = image::ImageReader::open(path).map_err(|e| Error::io(path, e))?;
    let reader = reader
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?;
    let img = reader
        .decode()
        .map_err(|e| map_image_error(path, e))?
        .to_rgba8();
    Ok((img.width(), img.height(), img.into_raw()))
}

fn image_error(path: &Path, message: String) -> Error {
    Error::Image {
        path: path.to_path_buf(),
        message,
    }
}

fn map_image_error(path: &Path, e: ImageError) -> Error {
    match e {
        ImageError::IoError(io) => Error::io(path, io),
        other => image_error(path, other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("gloss-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn format_by_extension() {
        assert_eq!(Format::from_path(Path::new("a.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::from_path(Path::new("a.exr")).unwrap(), Format::Exr);
        assert_eq!(Format::from_path(Path::new("a.hdr")).unwrap(), Format::Hdr);
        let e = Format::from_path(Path::new("a.jpg"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("a.jpg") && e.contains(".jpg"), "{e}");
        assert!(Format::from_path(Path::new("noext")).is_err());
    }

    #[test]
    fn png_round_trip_rgb_and_rgba() {
        let rgba = vec![1u8, 2, 3, 255, 4, 5, 6, 255];
        let p = temp("opaque.png");
        save_rgba8(&p, 2, 1, &rgba).unwrap();
        assert_eq!(load_rgba8(&p).unwrap(), (2, 1, rgba));
        // Alpha 0 keeps its RGB.
        let rgba = vec![1u8, 2, 3, 0, 4, 5, 6, 255];
        let p = temp("alpha.png");
        save_rgba8(&p, 1, 2, &rgba).unwrap();
        assert_eq!(load_rgba8(&p).unwrap(), (1, 2, rgba));
        assert!(save_rgba8(&p, 3, 3, &[0; 4]).is_err());
    }

    #[test]
    fn exr_keeps_linear_floats() {
        let mut fb = Framebuffer::new(3, 2, [0.25, 2.5, -0.5, 1.0]).unwrap();
        fb.color[4] = [0.125, 0.0, 7.0, 0.5];
        let p = temp("frame.exr");
        save(&fb, &p, Encoding::Srgb).unwrap();
        let img = image::open(&p).unwrap().into_rgba32f();
        assert_eq!(img.dimensions(), (3, 2));
        for (a, b) in img.pixels().zip(&fb.color) {
            assert_eq!(&a.0, b);
        }
        let h = temp("frame.hdr");
        save(&fb, &h, Encoding::Srgb).unwrap();
        assert_eq!(image::open(&h).unwrap().into_rgb32f().dimensions(), (3, 2));
    }

    /// A frame written as EXR twice gives the same file, byte for byte, on
    /// a frame big enough for many compressed blocks (which a parallel
    /// writer would order by completion); and its pixels read back exactly.
    #[test]
    fn exr_files_are_byte_stable() {
        let (w, h) = (257u32, 181u32);
        let mut fb = Framebuffer::new(w, h, [0.0; 4]).unwrap();
        for (i, c) in fb.color.iter_mut().enumerate() {
            let x = i as f32;
            *c = [(x * 0.37).sin(), (x * 0.011).cos() * 3.0, x / 1e4, 1.0];
        }
        let (a, b) = (temp("stable_a.exr"), temp("stable_b.exr"));
        save(&fb, &a, Encoding::Srgb).unwrap();
        save(&fb, &b, Encoding::Srgb).unwrap();
        let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert!(ba.len() > 1000);
        assert!(ba == bb, "two writes of one frame differ");
        let img = image::open(&a).unwrap().into_rgba32f();
        assert_eq!(img.dimensions(), (w, h));
        for (p, c) in img.pixels().zip(&fb.color) {
            assert_eq!(p.0.map(f32::to_bits), c.map(f32::to_bits));
        }
    }

    #[test]
    fn errors_name_the_file() {
        let e = load_rgba8(Path::new("/nonexistent/x.png")).unwrap_err();
        assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("/nonexistent/x.png"));
        let p = temp("garbage.png");
        std::fs::write(&p, b"not a png").unwrap();
        assert!(matches!(load_rgba8(&p).unwrap_err(), Error::Image { .. }));
        let fb = Framebuffer::new(1, 1, [0.0; 4]).unwrap();
        assert!(matches!(
            save(&fb, Path::new("/nonexistent/dir/x.exr"), Encoding::Srgb).unwrap_err(),
            Error::Io { .. }
        ));
    }

    /// Two frames into one EXR: two layers by those names, each with its
    /// own R, G, B, A read back exactly; frames of two sizes, or none, are
    /// refused naming the file.
    #[test]
    fn exr_layers_keep_their_names_and_values() {
        use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
        let mut a = Framebuffer::new(3, 2, [0.0; 4]).unwrap();
        let mut b = Framebuffer::new(3, 2, [0.0; 4]).unwrap();
        for (i, (p, q)) in a.color.iter_mut().zip(&mut b.color).enumerate() {
            *p = [i as f32, 0.5, -1.0, 1.0];
            *q = [0.25, i as f32 * 2.0, 7.0, 0.0];
        }
        let path = temp("layers.exr");
        save_exr_layers(&path, &[("depth", &a), ("normal", &b)]).unwrap();
        let image = read_all_flat_layers_from_file(&path).unwrap();
        let names: Vec<String> = image
            .layer_data
            .iter()
            .map(|l| l.attributes.layer_name.as_ref().unwrap().to_string())
            .collect();
        assert_eq!(names, ["depth", "normal"]);
        for (layer, frame) in image.layer_data.iter().zip([&a, &b]) {
            for channel in &layer.channel_data.list {
                let k = match channel.name.to_string().as_str() {
                    "R" => 0,
                    "G" => 1,
                    "B" => 2,
                    "A" => 3,
                    other => panic!("channel {other}"),
                };
                let FlatSamples::F32(values) = &channel.sample_data else {
                    panic!("f32 samples");
                };
                let want: Vec<f32> = frame.color.iter().map(|p| p[k]).collect();
                assert_eq!(values, &want, "channel {k}");
            }
        }
        let small = Framebuffer::new(1, 1, [0.0; 4]).unwrap();
        let e = save_exr_layers(&path, &[("a", &a), ("b", &small)]).unwrap_err();
        assert!(e.to_string().contains("layer b is not 3x2"), "{e}");
        let e = save_exr_layers(&path, &[]).unwrap_err();
        assert!(e.to_string().contains("layers.exr"), "{e}");
    }
}
