//! A plot's shapes (plot.rs) rasterised onto an 8-bit RGBA picture, the
//! text in the shipped font (text.rs).

use image::RgbaImage;

use crate::draw::{fill_rect, polyline};
use crate::plot::{Align, Shape};
use crate::text;

/// Draws `shapes` in order onto a `w`×`h` picture.
pub fn render(shapes: &[Shape], (w, h): (u32, u32)) -> RgbaImage {
    let mut img = RgbaImage::new(w, h);
    for s in shapes {
        match s {
            Shape::Rect { at, size, fill } => {
                let at = (at.0.round() as i64, at.1.round() as i64);
                fill_rect(
                    &mut img,
                    at,
                    (size.0.round() as i64, size.1.round() as i64),
                    *fill,
                );
            }
            Shape::Polyline {
                points,
                colour,
                width,
                ..
            } => polyline(&mut img, points, *width, *colour),
            Shape::Text {
                text: t,
                at,
                size,
                colour,
                align,
                upright,
            } => draw_text(&mut img, t, *at, *size, (*align, *upright), *colour),
        }
    }
    img
}

/// `t` on its anchor `at`: along the line by `align`, the baseline through
/// `at`; `upright` turns it a quarter anticlockwise about `at`.
fn draw_text(
    img: &mut RgbaImage,
    t: &str,
    at: (f64, f64),
    size: f32,
    (align, upright): (Align, bool),
    colour: [u8; 3],
) {
    let mask = text::mask(t, size);
    let (len, ascent) = (mask.width() as f64, text::ascent(size) as f64);
    let before = match align {
        Align::Start => 0.0,
        Align::Middle => len / 2.0,
        Align::End => len,
    };
    let (x, y, mask) = match upright {
        false => (at.0 - before, at.1 - ascent, mask),
        // Turned: the text's top faces left and it runs upwards from the anchor.
        true => (
            at.0 - ascent,
            at.1 - (len - before),
            image::imageops::rotate270(&mask),
        ),
    };
    text::blend(img, &mask, x.round() as i64, y.round() as i64, colour);
}
