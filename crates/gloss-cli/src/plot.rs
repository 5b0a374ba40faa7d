//! A line plot of curves (`gloss profile`), laid out once as shapes —
//! filled rectangles, polylines, text — which plot_png.rs rasterises and
//! plot_svg.rs writes as SVG, so both files show the same plot.
//!
//! Layout: the plotting frame leaves [`MARGIN`] around it for the title
//! (top), the y axis's label and tick labels (left) and the x axis's
//! (bottom); ticks fall on "nice" numbers (1, 2 or 5 times a power of ten,
//! about six to an axis) with light grid lines; the x range is the data's,
//! the y range runs from min(0, lowest value) up to the tick at or above
//! the highest value (or is fixed, as 0–255 for 8-bit values); the legend
//! is in the frame's top right corner.

/// Pixels left of, right of, above and below the plotting frame.
pub const MARGIN: (f64, f64, f64, f64) = (72.0, 20.0, 40.0, 52.0);
/// The curves' colours, in order (then again from the first).
pub const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
];
const INK: [u8; 3] = [32, 32, 32];
const GRID: [u8; 3] = [225, 225, 225];
const PAPER: [u8; 3] = [255, 255, 255];

/// One curve: its legend label, colour and points (x, y) in data units.
pub struct Curve {
    pub label: String,
    pub colour: [u8; 3],
    pub points: Vec<(f64, f64)>,
}

/// What a plot shows.
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// A fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
}

/// How a text is placed on its anchor point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    Start,
    Middle,
    End,
}

/// What a plot is drawn with; coordinates in pixels from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Rect {
        at: (f64, f64),
        size: (f64, f64),
        fill: [u8; 3],
    },
    Polyline {
        /// What it is, for SVG's `class`: curve, axis, grid, tick or legend.
        class: &'static str,
        points: Vec<(f64, f64)>,
        colour: [u8; 3],
        width: f64,
    },
    Text {
        text: String,
        /// The anchor: along the text by `align`, on its baseline.
        at: (f64, f64),
        size: f32,
        colour: [u8; 3],
        align: Align,
        /// Turned a quarter anticlockwise about the anchor (reads upwards).
        upright: bool,
    },
}

/// An axis: its range and ticks.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub min: f64,
    pub max: f64,
    pub ticks: Vec<f64>,
    /// Decimals of the tick labels.
    decimals: usize,
}

impl Axis {
    /// Ticks at multiples of a nice step within `min..=max`; with `round_up`
    /// the maximum is moved up to the next tick.
    pub fn new(min: f64, max: f64, round_up: bool) -> Axis {
        let max = if max > min { max } else { min + 1.0 };
        let step = nice_step((max - min) / 6.0);
        let max = match round_up {
            true => (max / step - 1e-9).ceil() * step,
            false => max,
        };
        let first = (min / step - 1e-9).ceil() as i64;
        let last = (max / step + 1e-9).floor() as i64;
        let ticks = (first..=last).map(|k| k as f64 * step).collect();
        // The fewest decimals that write the step exactly.
        let decimals = (0..12)
            .find(|&d| {
                let scaled = step * 10f64.powi(d as i32);
                (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
            })
            .unwrap_or(12);
        Axis {
            min,
            max,
            ticks,
            decimals,
        }
    }

    /// A tick's label, with as many decimals as the step needs.
    pub fn label(&self, t: f64) -> String {
        let s = format!("{:.*}", self.decimals, t);
        match s
            .trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            true => s.trim_start_matches('-').to_string(),
            false => s,
        }
    }

    /// `v` as a share of the range, 0 at min and 1 at max.
    fn share(&self, v: f64) -> f64 {
        (v - self.min) / (self.max - self.min)
    }
}

/// 1, 2 or 5 times a power of ten, the smallest at or above `raw`.
fn nice_step(raw: f64) -> f64 {
    let raw = if raw > 0.0 && raw.is_finite() {
        raw
    } else {
        1.0
    };
    let mag = 10f64.powi(raw.log10().floor() as i32);
    let norm = raw / mag;
    let m = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|&m| m >= norm - 1e-9)
        .unwrap_or(10.0);
    m * mag
}

/// The plot's axes: x over the data, y from min(0, lowest) to the tick at
/// or above the highest, or the fixed range.
pub fn axes(plot: &Plot) -> (Axis, Axis) {
    let all = plot.curves.iter().flat_map(|c| c.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, f64::NEG_INFINITY);
    for &(x, y) in all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    let y = match plot.y_range {
        Some((lo, hi)) => Axis::new(lo, hi, false),
        None => Axis::new(y0, if y1.is_finite() { y1 } else { 1.0 }, true),
    };
    (Axis::new(x0, x1, false), y)
}

/// The plot as shapes, back to front.
pub fn shapes(plot: &Plot) -> Vec<Shape> {
    let (w, h) = (plot.size.0 as f64, plot.size.1 as f64);
    let (left, right, top, bottom) = MARGIN;
    let (fx, fy, fw, fh) = (
        left,
        top,
        (w - left - right).max(1.0),
        (h - top - bottom).max(1.0),
    );
    let (xa, ya) = axes(plot);
    let to_px = |(x, y): (f64, f64)| (fx + xa.share(x) * fw, fy + fh - ya.share(y) * fh);
    let line = |class, points: Vec<(f64, f64)>, colour, width| Shape::Polyline {
        class,
        points,
        colour,
        width,
    };
    let text = |text: String, at, size, align| Shape::Text {
        text,
        at,
        size,
        colour: INK,
        align,
        upright: false,
    };
    let mut out = vec![Shape::Rect {
        at: (0.0, 0.0),
        size: (w, h),
        fill: PAPER,
    }];
    for &t in &xa.ticks {
        let (px, _) = to_px((t, ya.min));
        out.push(line("grid", vec![(px, fy), (px, fy + fh)], GRID, 1.0));
        out.push(line(
            "tick",
            vec![(px, fy + fh), (px, fy + fh + 5.0)],
            INK,
            1.0,
        ));
        out.push(text(xa.label(t), (px, fy + fh + 19.0), 12.0, Align::Middle));
    }
    for &t in &ya.ticks {
        let (_, py) = to_px((xa.min, t));
        out.push(line("grid", vec![(fx, py), (fx + fw, py)], GRID, 1.0));
        out.push(line("tick", vec![(fx - 5.0, py), (fx, py)], INK, 1.0));
        out.push(text(ya.label(t), (fx - 8.0, py + 4.0), 12.0, Align::End));
    }
    let frame = vec![
        (fx, fy),
        (fx + fw, fy),
        (fx + fw, fy + fh),
        (fx, fy + fh),
        (fx, fy),
    ];
    out.push(line("axis", frame, INK, 1.0));
    let mut drawn = Vec::new();
    for c in &plot.curves {
        let points: Vec<(f64, f64)> = c.points.iter().map(|&p| to_px(p)).collect();
        drawn.extend_from_slice(&points);
        out.push(line("curve", points, c.colour, 1.5));
    }
    out.push(text(plot.title.clone(), (fx, 24.0), 15.0, Align::Start));
    out.push(text(
        plot.x_label.clone(),
        (fx + fw / 2.0, h - 12.0),
        13.0,
        Align::Middle,
    ));
    out.push(Shape::Text {
        text: plot.y_label.clone(),
        at: (22.0, fy + fh / 2.0),
        size: 13.0,
        colour: INK,
        align: Align::Middle,
        upright: true,
    });
    legend(plot, (fx, fy, fw, fh), &drawn, &mut out);
    out
}

/// The legend in the corner of the frame (`frame`: x, y, width, height)
/// that hides the fewest curve points (`drawn`, in pixels), the top right
/// one when several tie: a line of each curve's colour and its label, on
/// white.
fn legend(plot: &Plot, frame: (f64, f64, f64, f64), drawn: &[(f64, f64)], out: &mut Vec<Shape>) {
    let labelled: Vec<&Curve> = plot.curves.iter().filter(|c| !c.label.is_empty()).collect();
    if labelled.is_empty() {
        return;
    }
    let widest = labelled
        .iter()
        .map(|c| crate::text::width(&c.label, 12.0) as f64)
        .fold(0.0, f64::max);
    let (row, swatch) = (18.0, 22.0);
    let (bw, bh) = (widest + swatch + 24.0, labelled.len() as f64 * row + 8.0);
    let (fx, fy, fw, fh) = frame;
    let corners = [
        (fx + fw - bw - 10.0, fy + 10.0),
        (fx + 10.0, fy + 10.0),
        (fx + fw - bw - 10.0, fy + fh - bh - 10.0),
        (fx + 10.0, fy + fh - bh - 10.0),
    ];
    let hidden = |&(x, y): &(f64, f64)| {
        drawn
            .iter()
            .filter(|p| (x..=x + bw).contains(&p.0) && (y..=y + bh).contains(&p.1))
            .count()
    };
    let (x, y) = corners.into_iter().min_by_key(hidden).unwrap_or(corners[0]);
    out.push(Shape::Rect {
        at: (x, y),
        size: (bw, bh),
        fill: PAPER,
    });
    let border = vec![(x, y), (x + bw, y), (x + bw, y + bh), (x, y + bh), (x, y)];
    out.push(Shape::Polyline {
        class: "legend",
        points: border,
        colour: [190, 190, 190],
        width: 1.0,
    });
    for (k, c) in labelled.iter().enumerate() {
        let cy = y + 4.0 + row * (k as f64 + 0.5);
        out.push(Shape::Polyline {
            class: "legend",
            points: vec![(x + 8.0, cy), (x + 8.0 + swatch, cy)],
            colour: c.colour,
            width: 2.0,
        });
        out.push(Shape::Text {
            text: c.label.clone(),
            at: (x + 16.0 + swatch, cy + 4.0),
            size: 12.0,
            colour: INK,
            align: Align::Start,
            upright: false,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_nice() {
        assert_eq!(nice_step(0.13), 0.2);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(42.5), 50.0);
        assert_eq!(nice_step(1.0), 1.0);
        assert_eq!(nice_step(0.0), 1.0);
    }

    #[test]
    fn axes_tick_their_range() {
        let a = Axis::new(0.0, 799.0, false);
        assert_eq!(a.ticks, [0.0, 200.0, 400.0, 600.0]);
        assert_eq!((a.min, a.max), (0.0, 799.0));
        let a = Axis::new(0.0, 0.83, true);
        assert_eq!(a.max, 1.0, "rounded up to the tick above");
        assert_eq!(a.ticks.len(), 6);
        assert_eq!(a.label(a.ticks[1]), "0.2");
        let a = Axis::new(-0.3, 0.3, false);
        assert_eq!(a.ticks.len(), 7);
        assert_eq!(a.label(0.0), "0.0");
        assert_eq!(a.label(-0.0), "0.0", "no minus zero");
        let a = Axis::new(0.0, 255.0, false);
        assert_eq!(a.ticks, [0.0, 50.0, 100.0, 150.0, 200.0, 250.0]);
        assert_eq!(a.label(50.0), "50");
        let flat = Axis::new(2.0, 2.0, true);
        assert!(flat.max > flat.min);
    }

    #[test]
    fn one_curve_polyline_each_and_the_points_inside_the_frame() {
        let curve = |label: &str, k: f64| Curve {
            label: label.to_string(),
            colour: PALETTE[0],
            points: (0..50).map(|i| (i as f64, k * i as f64)).collect(),
        };
        let plot = Plot {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            curves: vec![curve("a", 0.01), curve("b", 0.02)],
            size: (400, 300),
            y_range: None,
        };
        let shapes = shapes(&plot);
        let curves: Vec<&Vec<(f64, f64)>> = shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Polyline {
                    class: "curve",
                    points,
                    ..
                } => Some(points),
                _ => None,
            })
            .collect();
        assert_eq!(curves.len(), 2);
        let (l, r, t, b) = MARGIN;
        for &(x, y) in curves.iter().flat_map(|c| c.iter()) {
            assert!(
                (l..=400.0 - r).contains(&x) && (t..=300.0 - b).contains(&y),
                "{x},{y}"
            );
        }
        // The first point at the frame's bottom-left, the last at its right edge.
        assert_eq!(curves[0][0], (l, 300.0 - b));
        assert!((curves[1][49].0 - (400.0 - r)).abs() < 1e-9);
        let texts: Vec<&str> = shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Text { text, .. } => Some(text.as_str()),
                _ => None,
            })
            .collect();
        for want in ["t", "x", "y", "a", "b", "0", "1.0"] {
            assert!(texts.contains(&want), "{want} not in {texts:?}");
        }
    }
}
