//! Drawing on 8-bit RGBA pictures, for contact sheets and plots: filled
//! rectangles, one-pixel outlines and anti-aliased polylines. Everything
//! is clipped to the picture; the same call gives the same bytes.

use image::{Rgba, RgbaImage};

/// Fills `w`×`h` pixels from (`x`, `y`) with `rgb`, opaque.
pub fn fill_rect(img: &mut RgbaImage, (x, y): (i64, i64), (w, h): (i64, i64), rgb: [u8; 3]) {
    let x_range = x.max(0)..(x + w).min(img.width() as i64);
    for py in y.max(0)..(y + h).min(img.height() as i64) {
        for px in x_range.clone() {
            img.put_pixel(px as u32, py as u32, Rgba([rgb[0], rgb[1], rgb[2], 255]));
        }
    }
}

/// A one-pixel frame just outside the `w`×`h` rectangle at (`x`, `y`), so
/// that the rectangle's own pixels are left as they are.
pub fn outline_rect(img: &mut RgbaImage, (x, y): (i64, i64), (w, h): (i64, i64), rgb: [u8; 3]) {
    fill_rect(img, (x - 1, y - 1), (w + 2, 1), rgb);
    fill_rect(img, (x - 1, y + h), (w + 2, 1), rgb);
    fill_rect(img, (x - 1, y), (1, h), rgb);
    fill_rect(img, (x + w, y), (1, h), rgb);
}

/// A polyline through `points` (pixel coordinates, (0, 0) the top-left
/// corner of the top-left pixel), `width` pixels wide, in `rgb`: each
/// pixel is covered by how far its centre lies inside the nearest segment
/// (one pixel of soft edge), and blended once however many segments
/// reach it.
pub fn polyline(img: &mut RgbaImage, points: &[(f64, f64)], width: f64, rgb: [u8; 3]) {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let mut cover = vec![0.0f64; (w * h) as usize];
    let reach = width / 2.0 + 1.0;
    let segments = points.windows(2).map(|s| (s[0], s[1]));
    let single = points
        .first()
        .map(|&p| (p, p))
        .filter(|_| points.len() == 1);
    for (a, b) in segments.chain(single) {
        let x0 = ((a.0.min(b.0) - reach).floor() as i64).max(0);
        let x1 = ((a.0.max(b.0) + reach).ceil() as i64).min(w - 1);
        let y0 = ((a.1.min(b.1) - reach).floor() as i64).max(0);
        let y1 = ((a.1.max(b.1) + reach).ceil() as i64).min(h - 1);
        for py in y0..=y1 {
            for px in x0..=x1 {
                let d = distance_to_segment((px as f64 + 0.5, py as f64 + 0.5), a, b);
                let c = (width / 2.0 + 0.5 - d).clamp(0.0, 1.0);
                let slot = &mut cover[(py * w + px) as usize];
                *slot = slot.max(c);
            }
        }
    }
    for (i, c) in cover.into_iter().enumerate() {
        if c > 0.0 {
            let p = img.get_pixel_mut((i as i64 % w) as u32, (i as i64 / w) as u32);
            let a = (c * 255.0).round() as u32;
            for k in 0..3 {
                p[k] = ((rgb[k] as u32 * a + p[k] as u32 * (255 - a) + 127) / 255) as u8;
            }
        }
    }
}

/// The distance from `p` to the segment from `a` to `b`.
fn distance_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = match len2 > 0.0 {
        true => (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0),
        false => 0.0,
    };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const WHITE: Rgba<u8> = Rgba([255, 255, 255, 255]);

    #[test]
    fn outlines_surround_the_rectangle_and_are_clipped() {
        let mut img = RgbaImage::from_pixel(6, 5, WHITE);
        outline_rect(&mut img, (1, 1), (3, 2), [0, 0, 0]);
        let dark: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|p| p.2[0] == 0)
            .map(|p| (p.0, p.1))
            .collect();
        assert_eq!(dark.len(), 5 * 4 - 3 * 2, "{dark:?}");
        assert!(dark.contains(&(0, 0)) && dark.contains(&(4, 3)));
        assert!(!dark.contains(&(1, 1)), "the rectangle itself is untouched");
        outline_rect(&mut img, (-3, -3), (100, 100), [0, 0, 0]); // no panic
    }

    #[test]
    fn a_horizontal_line_covers_its_row() {
        let mut img = RgbaImage::from_pixel(10, 5, WHITE);
        polyline(&mut img, &[(0.0, 2.5), (10.0, 2.5)], 1.0, [0, 0, 0]);
        for x in 0..10 {
            assert_eq!(img.get_pixel(x, 2)[0], 0, "on the line");
            assert_eq!(img.get_pixel(x, 0)[0], 255, "two pixels away");
        }
        // A point alone is a dot.
        let mut img = RgbaImage::from_pixel(5, 5, WHITE);
        polyline(&mut img, &[(2.5, 2.5)], 2.0, [0, 0, 0]);
        assert_eq!(img.get_pixel(2, 2)[0], 0);
        assert_eq!(img.get_pixel(0, 0)[0], 255);
    }
}
