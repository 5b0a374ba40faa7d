//! The scale under a false-colour pass picture (docs/passes.md, "Legends"):
//! a band below the pass with the pass's colour scale as a bar, its ticks
//! labelled, and its title — drawn from the library's [`gloss::Legend`],
//! the same mapping the pass's picture was coloured by.

use image::RgbaImage;

use crate::draw::fill_rect;
use crate::text;

/// The band's height in pixels, and its text size (px per em).
const BAND: u32 = 46;
const TEXT: f32 = 11.0;
const MARGIN: i64 = 8;

/// `pass` (its picture, `width`×`height` RGBA8) with the band of `legend`
/// below it.
pub fn with_legend(pass: &[u8], width: u32, height: u32, legend: &gloss::Legend) -> RgbaImage {
    let mut img = RgbaImage::new(width, height + BAND);
    img.as_mut()[..pass.len()].copy_from_slice(pass);
    let top = height as i64;
    fill_rect(
        &mut img,
        (0, top),
        (width as i64, BAND as i64),
        [32, 32, 36],
    );
    let ink = [230, 230, 230];
    text::blend(
        &mut img,
        &text::mask(&legend.title, TEXT),
        MARGIN,
        top + 3,
        ink,
    );
    // The bar: one column per pixel from the low end to the high.
    let (x0, x1) = (MARGIN, width as i64 - MARGIN);
    let bar_top = top + 18;
    let span = (x1 - x0).max(1);
    for x in x0..x1 {
        let t = (x - x0) as f32 / (span - 1).max(1) as f32;
        let c = legend
            .colour(t)
            .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
        fill_rect(&mut img, (x, bar_top), (1, 10), c);
    }
    // Ticks and their labels, centred on the tick, kept inside the band;
    // a label that would overlap the one before it is left out.
    let mut free_from = i64::MIN;
    for (t, label) in &legend.ticks {
        let x = x0 + (t * (span - 1) as f32).round() as i64;
        fill_rect(&mut img, (x, bar_top + 10), (1, 3), ink);
        let w = text::width(label, TEXT).ceil() as i64;
        // The end labels start at (or end at) their tick, the others centre on it.
        let lx = match *t {
            t if t <= 0.0 => x,
            t if t >= 1.0 => x + 1 - w,
            _ => x - w / 2,
        }
        .clamp(0, (width as i64 - w).max(0));
        if lx < free_from {
            continue;
        }
        text::blend(&mut img, &text::mask(label, TEXT), lx, bar_top + 13, ink);
        free_from = lx + w + 4;
    }
    img
}
