//! The contact sheet of `gloss compare`: rendered pictures in a grid on a
//! white sheet, each column headed by its label, each row (with a second
//! key) labelled on the left, and optionally under each picture a zoomed
//! inset of one rectangle of it (nearest-neighbour, whole pixels made
//! squares), the rectangle outlined in the picture.
//!
//! Layout (docs/compare.md), in pixels: every slot is as large as the
//! largest picture, which sits at its top-left; around and between slots
//! [`PAD`]; above the first row a band [`HEADER`] high for the column
//! labels; with row labels, a band on the left as wide as the widest of
//! them plus [`PAD`]. With a zoom of W×H pixels, magnified k times (the
//! largest whole k that fits the slot, at least 1), each slot is followed
//! by [`PAD`] and an inset band H·k high. So a sheet of n columns and m
//! rows of w×h pictures is `left + PAD + n·(w + PAD)` wide and
//! `HEADER + m·(h + inset + PAD)` high. Pictures keep their bytes exactly,
//! except for the outline around the zoom rectangle.

use image::{GrayImage, Rgba, RgbaImage};

use crate::draw::outline_rect;
use crate::text;

/// Margin around and between slots.
pub const PAD: u32 = 10;
/// Height of the band of column labels.
pub const HEADER: u32 = 30;
/// Size of the labels' text; a label wider than its slot is made smaller.
pub const LABEL_PX: f32 = 15.0;
const SMALLEST_LABEL_PX: f32 = 8.0;
const PAPER: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [32, 32, 32];
/// The zoom rectangle's outline and the inset's frame.
const ZOOM: [u8; 3] = [255, 128, 0];

/// A rectangle of pixels: `--zoom X,Y,W,H`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x: u32,
    pub y: u32,
    pub w: u32,
    pub h: u32,
}

impl Rect {
    /// `X,Y,W,H`: whole numbers, W and H at least 1.
    pub fn parse(s: &str) -> Result<Rect, String> {
        let v: Vec<u32> = s
            .split(',')
            .map(|t| t.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("'{s}' is not X,Y,W,H in whole pixels, e.g. 100,80,40,30"))?;
        match v[..] {
            [x, y, w, h] if w > 0 && h > 0 => Ok(Rect { x, y, w, h }),
            [_, _, _, _] => Err(format!("'{s}': the width and height must be at least 1")),
            _ => Err(format!("'{s}' is not four numbers X,Y,W,H")),
        }
    }

    /// An error unless the rectangle lies within a `w`×`h` picture.
    pub fn check_inside(&self, w: u32, h: u32) -> Result<(), String> {
        let inside =
            self.x as u64 + self.w as u64 <= w as u64 && self.y as u64 + self.h as u64 <= h as u64;
        match inside {
            true => Ok(()),
            false => Err(format!(
                "{},{},{},{} reaches outside the {w}x{h} picture (x + W <= {w}, y + H <= {h})",
                self.x, self.y, self.w, self.h
            )),
        }
    }
}

/// What a sheet shows.
pub struct Sheet<'a> {
    /// One label per column.
    pub columns: &'a [String],
    /// One label per row; empty for a single row without labels.
    pub rows: &'a [String],
    /// The pictures, row after row.
    pub cells: &'a [RgbaImage],
    pub zoom: Option<Rect>,
}

/// Where everything of a sheet goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    columns: u32,
    rows: u32,
    slot: (u32, u32),
    /// Width of the row labels' band (0 without row labels).
    left: u32,
    /// The zoom's magnification (0 without a zoom).
    k: u32,
}

impl Layout {
    /// The layout of `sheet`, its slots as large as its largest picture.
    pub fn of(sheet: &Sheet) -> Layout {
        let slot = sheet
            .cells
            .iter()
            .fold((1, 1), |(w, h), c| (w.max(c.width()), h.max(c.height())));
        Layout::new(sheet.columns, sheet.rows, slot, sheet.zoom)
    }

    /// The layout of a sheet with these labels and `slot`-sized pictures.
    pub fn new(
        columns: &[String],
        rows: &[String],
        slot: (u32, u32),
        zoom: Option<Rect>,
    ) -> Layout {
        let widest = rows
            .iter()
            .map(|r| text::width(r, LABEL_PX).ceil() as u32)
            .max();
        let k = zoom.map_or(0, |z| (slot.0 / z.w).min(slot.1 / z.h).max(1));
        Layout {
            columns: columns.len() as u32,
            rows: rows.len().max(1) as u32,
            slot,
            left: widest.map_or(0, |w| w + PAD),
            k,
        }
    }

    /// The inset band under each slot, [`PAD`] included (0 without a zoom).
    fn inset_band(&self, zoom: Option<Rect>) -> u32 {
        zoom.map_or(0, |z| PAD + z.h * self.k)
    }

    /// The sheet's width and height.
    pub fn size(&self, zoom: Option<Rect>) -> (u64, u64) {
        let w = self.left as u64 + PAD as u64 + self.columns as u64 * (self.slot.0 + PAD) as u64;
        let row = (self.slot.1 + self.inset_band(zoom) + PAD) as u64;
        (w, HEADER as u64 + self.rows as u64 * row)
    }

    /// The top-left corner of the picture in column `i`, row `j`.
    pub fn origin(&self, i: u32, j: u32, zoom: Option<Rect>) -> (u32, u32) {
        let x = self.left + PAD + i * (self.slot.0 + PAD);
        let y = HEADER + j * (self.slot.1 + self.inset_band(zoom) + PAD);
        (x, y)
    }
}

/// The label at `LABEL_PX`, or smaller to fit `room` pixels.
fn label_mask(label: &str, room: u32) -> GrayImage {
    let w = text::width(label, LABEL_PX);
    let size = match w > room as f32 && w > 0.0 {
        true => (LABEL_PX * room as f32 / w).max(SMALLEST_LABEL_PX),
        false => LABEL_PX,
    };
    text::mask(label, size)
}

/// Draws the sheet (its size checked by the caller with [`Layout::size`]).
pub fn compose(sheet: &Sheet, layout: &Layout) -> RgbaImage {
    let (w, h) = layout.size(sheet.zoom);
    let mut img = RgbaImage::from_pixel(
        w as u32,
        h as u32,
        Rgba([PAPER[0], PAPER[1], PAPER[2], 255]),
    );
    let (sw, sh) = layout.slot;
    for (i, label) in sheet.columns.iter().enumerate() {
        let m = label_mask(label, sw);
        let (x, _) = layout.origin(i as u32, 0, sheet.zoom);
        let cx = x as i64 + (sw as i64 - m.width() as i64) / 2;
        text::blend(
            &mut img,
            &m,
            cx,
            (HEADER as i64 - m.height() as i64) / 2,
            INK,
        );
    }
    for (j, label) in sheet.rows.iter().enumerate() {
        let m = label_mask(label, layout.left.saturating_sub(PAD).max(1));
        let (_, y) = layout.origin(0, j as u32, sheet.zoom);
        let cy = y as i64 + (sh as i64 - m.height() as i64) / 2;
        text::blend(&mut img, &m, PAD as i64, cy, INK);
    }
    for (n, cell) in sheet.cells.iter().enumerate() {
        let (i, j) = (n as u32 % layout.columns, n as u32 / layout.columns);
        let (x, y) = layout.origin(i, j, sheet.zoom);
        let mut picture = cell.clone();
        if let Some(z) = sheet.zoom {
            let inset = magnify(cell, z, layout.k);
            outline_rect(
                &mut picture,
                (z.x as i64, z.y as i64),
                (z.w as i64, z.h as i64),
                ZOOM,
            );
            let ix = x as i64 + (sw as i64 - inset.width() as i64) / 2;
            let iy = (y + sh + PAD) as i64;
            image::imageops::replace(&mut img, &inset, ix, iy);
            let size = (inset.width() as i64, inset.height() as i64);
            outline_rect(&mut img, (ix, iy), size, ZOOM);
        }
        image::imageops::replace(&mut img, &picture, x as i64, y as i64);
    }
    img
}

/// The `r` rectangle of `img` with each pixel made a `k`×`k` square.
pub fn magnify(img: &RgbaImage, r: Rect, k: u32) -> RgbaImage {
    RgbaImage::from_fn(r.w * k, r.h * k, |x, y| {
        *img.get_pixel(r.x + x / k, r.y + y / k)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_parse_and_check() {
        assert_eq!(
            Rect::parse("1, 2,3,4"),
            Ok(Rect {
                x: 1,
                y: 2,
                w: 3,
                h: 4
            })
        );
        assert!(Rect::parse("1,2,3").unwrap_err().contains("four numbers"));
        assert!(Rect::parse("1,2,0,4").unwrap_err().contains("at least 1"));
        assert!(Rect::parse("-1,2,3,4")
            .unwrap_err()
            .contains("whole pixels"));
        let r = Rect::parse("10,10,5,5").unwrap();
        assert!(r.check_inside(15, 15).is_ok());
        assert!(r
            .check_inside(14, 15)
            .unwrap_err()
            .contains("outside the 14x15 picture"));
        let huge = Rect {
            x: u32::MAX,
            y: 0,
            w: u32::MAX,
            h: 1,
        };
        assert!(huge.check_inside(10, 10).is_err(), "no overflow");
    }

    #[test]
    fn the_layout_is_the_documented_one() {
        let cells = vec![RgbaImage::new(40, 30); 6];
        let (cols, rows) = (vec!["a".to_string(); 3], vec!["r".to_string(); 2]);
        let one = Sheet {
            columns: &cols,
            rows: &[],
            cells: &cells[..3],
            zoom: None,
        };
        let l = Layout::of(&one);
        assert_eq!(l.size(None), (10 + 3 * 50, 30 + 40));
        assert_eq!(l.origin(2, 0, None), (10 + 2 * 50, 30));
        let zoom = Some(Rect {
            x: 0,
            y: 0,
            w: 8,
            h: 10,
        });
        let two = Sheet {
            columns: &cols,
            rows: &rows,
            cells: &cells,
            zoom,
        };
        let l = Layout::of(&two);
        let left = text::width("r", LABEL_PX).ceil() as u64 + 10;
        // k = min(40 / 8, 30 / 10) = 3: insets 30 high.
        assert_eq!(
            l.size(zoom),
            (left + 10 + 3 * 50, 30 + 2 * (30 + 10 + 30 + 10))
        );
        assert_eq!(
            compose(&two, &l).dimensions(),
            (l.size(zoom).0 as u32, l.size(zoom).1 as u32)
        );
    }

    #[test]
    fn magnified_pixels_are_squares_of_the_originals() {
        let img = RgbaImage::from_fn(4, 4, |x, y| Rgba([x as u8, y as u8, 0, 255]));
        let m = magnify(
            &img,
            Rect {
                x: 1,
                y: 2,
                w: 2,
                h: 2,
            },
            3,
        );
        assert_eq!(m.dimensions(), (6, 6));
        assert_eq!(m.get_pixel(0, 0).0, [1, 2, 0, 255]);
        assert_eq!(m.get_pixel(2, 2).0, [1, 2, 0, 255]);
        assert_eq!(m.get_pixel(3, 5).0, [2, 3, 0, 255]);
    }
}
