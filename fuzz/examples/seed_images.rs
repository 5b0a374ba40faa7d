//! Writes small images of every format and pixel layout the library
//! decodes (PNG 8/16-bit grey, grey+alpha, RGB, RGBA; JPEG; TGA; BMP;
//! Radiance HDR; OpenEXR) into the folder given: seeds for the `image`
//! and `environment` targets (scripts/fuzz seed; docs/robustness.md,
//! "Fuzzing"). The sizes include the 4:3 and 3:4 of a cross and the 2:1
//! of a panorama.

use image::{DynamicImage, ImageFormat, Rgba32FImage, RgbaImage};

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).expect("a folder"));
    std::fs::create_dir_all(&dir).expect("the folder");
    for (w, h) in [(1, 1), (4, 4), (8, 6), (6, 8), (8, 4), (16, 16)] {
        let rgba = RgbaImage::from_fn(w, h, |i, j| {
            image::Rgba([
                (i * 37 + j * 11) as u8,
                (i * 90) as u8,
                (j * 70) as u8,
                (128 + i * j) as u8,
            ])
        });
        let float = Rgba32FImage::from_fn(w, h, |i, j| {
            image::Rgba([i as f32 * 0.5, j as f32 * 0.25, 2.0, 1.0])
        });
        let img = DynamicImage::ImageRgba8(rgba);
        let hdr = DynamicImage::ImageRgba32F(float);
        let name = |what: &str, ext: &str| dir.join(format!("{what}_{w}x{h}.{ext}"));
        let save = |im: DynamicImage, what: &str, ext: &str, f: ImageFormat| {
            im.save_with_format(name(what, ext), f).expect("an image");
        };
        save(img.clone(), "rgba8", "png", ImageFormat::Png);
        save(
            DynamicImage::ImageRgb8(img.to_rgb8()),
            "rgb8",
            "png",
            ImageFormat::Png,
        );
        save(
            DynamicImage::ImageLuma8(img.to_luma8()),
            "l8",
            "png",
            ImageFormat::Png,
        );
        save(
            DynamicImage::ImageLumaA8(img.to_luma_alpha8()),
            "la8",
            "png",
            ImageFormat::Png,
        );
        save(
            DynamicImage::ImageRgba16(img.to_rgba16()),
            "rgba16",
            "png",
            ImageFormat::Png,
        );
        save(
            DynamicImage::ImageLuma16(img.to_luma16()),
            "l16",
            "png",
            ImageFormat::Png,
        );
        save(
            DynamicImage::ImageRgb8(img.to_rgb8()),
            "rgb8",
            "jpg",
            ImageFormat::Jpeg,
        );
        save(
            DynamicImage::ImageLuma8(img.to_luma8()),
            "l8",
            "jpg",
            ImageFormat::Jpeg,
        );
        save(img.clone(), "rgba8", "tga", ImageFormat::Tga);
        save(
            DynamicImage::ImageLuma8(img.to_luma8()),
            "l8",
            "tga",
            ImageFormat::Tga,
        );
        save(img.clone(), "rgba8", "bmp", ImageFormat::Bmp);
        save(
            DynamicImage::ImageRgb8(img.to_rgb8()),
            "rgb8",
            "bmp",
            ImageFormat::Bmp,
        );
        save(
            DynamicImage::ImageRgb32F(hdr.to_rgb32f()),
            "rgb32f",
            "hdr",
            ImageFormat::Hdr,
        );
        save(hdr.clone(), "rgba32f", "exr", ImageFormat::OpenExr);
        save(
            DynamicImage::ImageRgb32F(hdr.to_rgb32f()),
            "rgb32f",
            "exr",
            ImageFormat::OpenExr,
        );
    }
}
