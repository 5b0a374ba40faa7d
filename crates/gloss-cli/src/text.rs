//! Text for the labels of contact sheets and plots, in the font shipped
//! with the command (DejaVu Sans, `fonts/DejaVuSans.ttf`, its licence in
//! `fonts/LICENSE-DejaVu.txt`), rasterised by ab_glyph.
//!
//! Sizes are pixels per em, as CSS's `font-size` (so the SVG plots, which
//! name the font and size, show the same text where the viewer has the
//! font); a line is the font's ascent plus descent, 1.164 em for DejaVu.
//!
//! A string becomes a coverage mask (one byte a pixel, 0 = none, 255 =
//! full), laid out on one line with the font's advances and kerning, its
//! top the line's top (the font's ascent above the baseline); the mask is
//! then blended onto an RGBA8 image in one colour. The same string at the
//! same size gives the same bytes on every run (no hinting, no system
//! font, no cache).

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use image::{GrayImage, RgbaImage};

/// The font file, embedded in the binary.
static FONT_FILE: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    // The embedded file is fixed at build time and tested (tests below):
    // no user input reaches this.
    FONT.get_or_init(|| {
        FontRef::try_from_slice(FONT_FILE).expect("the embedded DejaVu Sans parses")
    })
}

/// ab_glyph's scale (a line's height in pixels) of `size` pixels per em.
fn scale(size: f32) -> PxScale {
    let f = font();
    let per_em = f.units_per_em().unwrap_or(f.height_unscaled());
    PxScale::from(size * f.height_unscaled() / per_em)
}

/// The font's ascent above the baseline at `size` px per em.
pub fn ascent(size: f32) -> f32 {
    font().as_scaled(scale(size)).ascent()
}

/// The height of a line at `size` px per em: ascent plus descent.
pub fn line_height(size: f32) -> f32 {
    font().as_scaled(scale(size)).height()
}

/// Each glyph of `text` at `size` px and the x of its origin; then the
/// caret after the last one (the string's advance width).
fn layout(text: &str, size: f32) -> (Vec<(GlyphId, f32)>, f32) {
    let f = font().as_scaled(scale(size));
    let (mut glyphs, mut caret, mut prev) = (Vec::new(), 0.0f32, None);
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        glyphs.push((id, caret));
        caret += f.h_advance(id);
        prev = Some(id);
    }
    (glyphs, caret)
}

/// The advance width of `text` at `size` px.
pub fn width(text: &str, size: f32) -> f32 {
    layout(text, size).1
}

/// `text` at `size` px as a coverage mask, as wide as its advance (rounded
/// up) and a line high; the glyphs' origin is the mask's left edge, their
/// baseline [`ascent`] below its top. Ink outside the mask is cut off.
pub fn mask(text: &str, size: f32) -> GrayImage {
    let (glyphs, advance) = layout(text, size);
    let (w, h) = (
        advance.ceil().max(1.0) as u32,
        line_height(size).ceil().max(1.0) as u32,
    );
    let mut m = GrayImage::new(w, h);
    let base = ascent(size);
    for (id, x) in glyphs {
        let glyph = id.with_scale_and_position(scale(size), point(x, base));
        let Some(outline) = font().outline_glyph(glyph) else {
            continue; // a space
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, c| {
            let (px, py) = (b.min.x as i64 + gx as i64, b.min.y as i64 + gy as i64);
            if px >= 0 && py >= 0 && (px as u32) < w && (py as u32) < h {
                let p = m.get_pixel_mut(px as u32, py as u32);
                // Neighbouring glyphs may overlap: their coverage adds.
                let add = (c.clamp(0.0, 1.0) * 255.0).round() as u16;
                p[0] = (p[0] as u16 + add).min(255) as u8;
            }
        });
    }
    m
}

/// Blends `colour` onto `img` through `mask` placed with its top-left at
/// (`x`, `y`) (parts outside `img` are cut off), in the 8-bit values.
pub fn blend(img: &mut RgbaImage, mask: &GrayImage, x: i64, y: i64, colour: [u8; 3]) {
    for (mx, my, c) in mask.enumerate_pixels() {
        let (px, py) = (x + mx as i64, y + my as i64);
        if c[0] == 0 || px < 0 || py < 0 || px >= img.width() as i64 || py >= img.height() as i64 {
            continue;
        }
        let a = c[0] as u32;
        let p = img.get_pixel_mut(px as u32, py as u32);
        for k in 0..3 {
            p[k] = ((colour[k] as u32 * a + p[k] as u32 * (255 - a) + 127) / 255) as u8;
        }
        p[3] = p[3].max(c[0]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_is_dejavu_sans() {
        let f = font();
        assert!(f.glyph_count() > 5000, "{}", f.glyph_count());
        assert_ne!(f.glyph_id('A'), f.glyph_id('B'));
        assert_eq!(
            f.glyph_id('\u{10FFFF}'),
            GlyphId(0),
            "unmapped: the .notdef glyph"
        );
    }

    #[test]
    fn width_scales_with_size_and_grows_with_text() {
        let (w16, w32) = (width("shading=phong", 16.0), width("shading=phong", 32.0));
        assert!((w32 - 2.0 * w16).abs() < 1e-3, "{w16} {w32}");
        assert!(width("phong", 16.0) < width("gouraud", 16.0));
        assert_eq!(width("", 16.0), 0.0);
        // DejaVu Sans (as FreeType reads it): 2048 units per em, 'M' advances 1767 units,
        // a line (ascent 1901 plus descent 483) is 2384 units high.
        let m = width("M", 20.0);
        assert!((m - 20.0 * 1767.0 / 2048.0).abs() < 1e-3, "{m}");
        assert!((line_height(20.0) - 20.0 * 2384.0 / 2048.0).abs() < 1e-3);
        assert!((ascent(20.0) - 20.0 * 1901.0 / 2048.0).abs() < 1e-3);
        // Kerned: "AV" is 2671 units (FreeType's answer), 131 less than A and V apart.
        assert!((width("AV", 2048.0) - 2671.0).abs() < 1e-2);
        assert!((width("A", 2048.0) + width("V", 2048.0) - 2802.0).abs() < 1e-2);
    }

    #[test]
    fn masks_are_deterministic_and_inked_where_the_glyphs_are() {
        let a = mask("Gouraud 123", 18.0);
        assert_eq!(a, mask("Gouraud 123", 18.0));
        assert_eq!(a.height(), (18.0f32 * 2384.0 / 2048.0).ceil() as u32);
        assert_eq!(a.width(), width("Gouraud 123", 18.0).ceil() as u32);
        let ink = |m: &GrayImage| m.pixels().map(|p| p[0] as u64).sum::<u64>();
        assert!(ink(&a) > 0);
        assert!(ink(&mask("WWW", 18.0)) > ink(&mask("iii", 18.0)));
        assert_eq!(ink(&mask("   ", 18.0)), 0);
        // An underscore sits below the baseline, a macron above the x-height.
        let row_of_ink = |m: &GrayImage| {
            (0..m.height()).find(|&y| (0..m.width()).any(|x| m.get_pixel(x, y)[0] > 0))
        };
        assert!(row_of_ink(&mask("_", 18.0)).unwrap() as f32 > ascent(18.0));
        assert!((row_of_ink(&mask("T", 18.0)).unwrap() as f32) < ascent(18.0) / 2.0);
    }

    #[test]
    fn blending_full_coverage_gives_the_colour_and_none_leaves_the_image() {
        let mut img = RgbaImage::from_pixel(4, 1, image::Rgba([200, 100, 0, 255]));
        let m = GrayImage::from_raw(3, 1, vec![255, 0, 128]).unwrap();
        blend(&mut img, &m, 1, 0, [0, 0, 255]);
        assert_eq!(
            img.get_pixel(0, 0).0,
            [200, 100, 0, 255],
            "outside the mask"
        );
        assert_eq!(img.get_pixel(1, 0).0, [0, 0, 255, 255]);
        assert_eq!(img.get_pixel(2, 0).0, [200, 100, 0, 255], "no coverage");
        assert_eq!(img.get_pixel(3, 0).0, [100, 50, 128, 255], "half");
        blend(&mut img, &m, -10, 5, [0, 0, 0]); // wholly outside: nothing, no panic
    }
}
