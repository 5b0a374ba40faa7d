//! `gloss profile [SCENE] --row Y | --column X | --line X0,Y0,X1,Y1 -o
//! plot.png|plot.svg`: the intensity along a line of pixels of the
//! rendered frame, as a plot (plot.rs) and as numbers (`--csv`), one
//! curve per render with `--vary` (vary.rs): constant, Gouraud and Phong
//! shading across the same polygon edges, for the lecture's Mach bands.
//!
//! The intensity is by default the linear luminance Y = 0.2126 R + 0.7152
//! G + 0.0722 B of the frame's linear colour (as rendered, before exposure
//! and the tone curve: what the lighting model computed), or with
//! `--channel` one of R, G, B or all three; with `--encoded`, the 8-bit
//! values the PNG holds instead (after exposure, tone curve and encoding;
//! their luminance is then the same weighted sum of the 8-bit values,
//! luma). docs/profile.md is the user's guide.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use gloss::{Error, Result};

use crate::args::{parse_size, Size};
use crate::plot::{self, Curve, Plot};
use crate::scene_args::{check_parent_dir, Overrides};
use crate::vary;

use crate::{plot_png, plot_svg};

#[derive(Args, Debug)]
#[command(group = clap::ArgGroup::new("along").required(true).args(["row", "column", "line"]))]
pub struct ProfileArgs {
    /// Scene file (TOML, or JSON by its .json extension), or a model alone (OBJ, glTF .gltf/.glb)
    /// framed by a default camera and lights; the built-in teapot scene when omitted.
    pub scene: Option<PathBuf>,
    /// The plot: .png, or .svg (text).
    #[arg(short, long, value_name = "FILE", required_unless_present = "csv")]
    pub output: Option<PathBuf>,
    /// The pixels of row Y (0 at the top), left to right.
    #[arg(long, value_name = "Y")]
    pub row: Option<u32>,
    /// The pixels of column X (0 at the left), top to bottom.
    #[arg(long, value_name = "X")]
    pub column: Option<u32>,
    /// The pixels of the line from (X0, Y0) to (X1, Y1), one per step along its longer side.
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_line)]
    pub line: Option<[u32; 4]>,
    /// Which intensity: the luminance of the colour, or its R, G or B, or all three.
    #[arg(long, value_enum, default_value_t = Channel::Luminance)]
    pub channel: Channel,
    /// The 8-bit values of the PNG picture (0-255, after exposure, tone curve and encoding)
    /// instead of the linear colour.
    #[arg(long)]
    pub encoded: bool,
    /// A key and its values, a curve each, as `gloss compare --vary` (e.g.
    /// shading=constant,gouraud,phong). May be given several times: a curve per combination.
    #[arg(long = "vary", value_name = "KEY=V1,V2,…", allow_hyphen_values = true)]
    pub vary: Vec<String>,
    /// Also write the numbers as CSV to this file (`-`: to stdout): a row per pixel, its
    /// position along the line, x, y and a column per curve.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// The plot's size in pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "800x450")]
    pub plot_size: Size,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Treat every warning as an error, as `gloss render --strict`.
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub untrusted: crate::scene_args::Untrusted,
}

/// `--channel`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Channel {
    /// 0.2126 R + 0.7152 G + 0.0722 B.
    Luminance,
    R,
    G,
    B,
    /// R, G and B, a curve each.
    Rgb,
}

impl Channel {
    /// The channels plotted and the name of each.
    fn parts(self) -> &'static [(Part, &'static str)] {
        match self {
            Channel::Luminance => &[(Part::Luminance, "Y")],
            Channel::R => &[(Part::Rgb(0), "R")],
            Channel::G => &[(Part::Rgb(1), "G")],
            Channel::B => &[(Part::Rgb(2), "B")],
            Channel::Rgb => &[
                (Part::Rgb(0), "R"),
                (Part::Rgb(1), "G"),
                (Part::Rgb(2), "B"),
            ],
        }
    }
}

/// One number of a pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Luminance,
    Rgb(usize),
}

/// The Rec. 709 (sRGB primaries) luminance weights.
const LUMINANCE: [f32; 3] = [0.2126, 0.7152, 0.0722];

impl Part {
    fn of(self, c: [f32; 3]) -> f32 {
        match self {
            Part::Luminance => LUMINANCE[0] * c[0] + LUMINANCE[1] * c[1] + LUMINANCE[2] * c[2],
            Part::Rgb(k) => c[k],
        }
    }
}

/// `X0,Y0,X1,Y1` in whole pixels.
fn parse_line(s: &str) -> std::result::Result<[u32; 4], String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|t| t.trim().parse::<u32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("'{s}' is not X0,Y0,X1,Y1 in whole pixels"))?;
    v.try_into()
        .map_err(|_| format!("'{s}' is not four numbers X0,Y0,X1,Y1"))
}

/// The pixels of a profile and what they are, in words.
#[derive(Debug)]
struct Line {
    /// Position along the line (pixels from its start), x, y.
    pixels: Vec<(f64, u32, u32)>,
    /// "row 300" …
    name: String,
    /// The x axis's label.
    axis: String,
}

impl Line {
    /// The line `a` asks for in a `w`×`h` frame, or an error when it leaves
    /// it. A row or a column is the line from one edge of the frame to the other.
    fn new(a: &ProfileArgs, (w, h): (u32, u32)) -> std::result::Result<Line, String> {
        let (ends, given, name, axis) = match (a.row, a.column, a.line) {
            (Some(y), ..) => (
                [0, y, w - 1, y],
                format!("--row {y}"),
                format!("row {y}"),
                format!("x along row {y} (pixels)"),
            ),
            (_, Some(x), _) => (
                [x, 0, x, h - 1],
                format!("--column {x}"),
                format!("column {x}"),
                format!("y along column {x} (pixels)"),
            ),
            (.., l) => {
                let [x0, y0, x1, y1] = l.unwrap_or_default();
                (
                    [x0, y0, x1, y1],
                    format!("--line {x0},{y0},{x1},{y1}"),
                    format!("the line ({x0}, {y0})-({x1}, {y1})"),
                    format!("distance along the line from ({x0}, {y0}) (pixels)"),
                )
            }
        };
        let [x0, y0, x1, y1] = ends;
        if x0.max(x1) >= w || y0.max(y1) >= h {
            return Err(format!("{given} is outside the {w}x{h} frame"));
        }
        Ok(Line {
            pixels: walk(ends),
            name,
            axis,
        })
    }
}

/// The pixels from (x0, y0) to (x1, y1), both included, one per step along
/// the longer side, the other coordinate rounded (halves away from zero),
/// each with its distance from the start: exactly the step number along a
/// row or a column.
fn walk([x0, y0, x1, y1]: [u32; 4]) -> Vec<(f64, u32, u32)> {
    let (dx, dy) = (x1 as f64 - x0 as f64, y1 as f64 - y0 as f64);
    let steps = dx.abs().max(dy.abs());
    (0..=steps as u32)
        .map(|i| {
            let (ox, oy) = match steps > 0.0 {
                true => (i as f64 * dx / steps, i as f64 * dy / steps),
                false => (0.0, 0.0),
            };
            let (x, y) = ((x0 as f64 + ox).round(), (y0 as f64 + oy).round());
            (ox.hypot(oy), x as u32, y as u32)
        })
        .collect()
}

fn line_error(message: String) -> Error {
    Error::Invalid {
        what: "profile line",
        message,
    }
}

/// One curve's numbers: its label and a value per pixel of the line.
struct Series {
    label: String,
    values: Vec<f32>,
}

pub fn run(a: ProfileArgs) -> Result<()> {
    let format = a.output.as_deref().map(PlotFormat::from_path).transpose()?;
    for path in a
        .output
        .iter()
        .chain(a.csv.iter().filter(|p| p.as_os_str() != "-"))
    {
        check_parent_dir(path)?;
    }
    let varies: Vec<vary::Vary> = a
        .vary
        .iter()
        .map(|s| vary::parse(s))
        .collect::<Result<_>>()?;
    let variants = vary::variants(&a.overrides, &varies)?;
    vary::check_scene_keys(a.scene.as_deref(), &variants)?;
    // Every render the same size, so that one line runs through them all.
    let size = std::cell::Cell::new(None::<(u32, u32)>);
    let before = |scene: &gloss::Scene| {
        let this = (scene.settings.width, scene.settings.height);
        match size.get() {
            Some(first) if first != this => Err(line_error(format!(
                "the renders are {}x{} and {}x{}: a profile compares renders of one size",
                first.0, first.1, this.0, this.1
            ))),
            _ => {
                size.set(Some(this));
                Line::new(&a, this).map(drop).map_err(line_error)
            }
        }
    };
    let colours = vary::render_all(
        a.scene.as_deref(),
        &variants,
        (a.strict, a.untrusted),
        before,
        |f, d| {
            let line = Line::new(&a, (f.width(), f.height())).map_err(line_error)?;
            Ok(colours(f, d, &line, a.encoded))
        },
    )?;
    let line = Line::new(&a, size.get().unwrap_or_default()).map_err(line_error)?;
    let mut series = Vec::new();
    for (v, along) in variants.iter().zip(&colours) {
        for &(part, name) in a.channel.parts() {
            let mut label = v.labels.join(", ");
            if a.channel == Channel::Rgb || label.is_empty() {
                label = format!("{label} {name}").trim().to_string();
            }
            let values = along.iter().map(|&c| part.of(c)).collect();
            series.push(Series { label, values });
        }
    }
    if let Some(csv) = &a.csv {
        write_csv(csv, &line, &series)?;
    }
    let (Some(out), Some(format)) = (&a.output, format) else {
        return Ok(());
    };
    let plot = Plot {
        title: format!("{}, {}", scene_name(a.scene.as_deref()), line.name),
        x_label: line.axis.clone(),
        y_label: y_label(a.channel, a.encoded),
        curves: curves(&line, &series, a.channel),
        size: (a.plot_size.width, a.plot_size.height),
        y_range: a.encoded.then_some((0.0, 255.0)),
    };
    let shapes = plot::shapes(&plot);
    match format {
        PlotFormat::Svg => {
            let svg = plot_svg::render(&shapes, plot.size);
            std::fs::write(out, svg).map_err(|e| Error::io(out, e))?
        }
        PlotFormat::Png => {
            let img = plot_png::render(&shapes, plot.size);
            gloss::output::save_rgba8(out, img.width(), img.height(), img.as_raw())?
        }
    }
    if a.csv.as_deref() != Some(Path::new("-")) {
        println!(
            "{}: {} curve(s) of {} pixels, {}",
            out.display(),
            series.len(),
            line.pixels.len(),
            plot.title
        );
    }
    Ok(())
}

/// The plot's file format, by the extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PlotFormat {
    Png,
    Svg,
}

impl PlotFormat {
    fn from_path(path: &Path) -> Result<PlotFormat> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(PlotFormat::Png),
            Some("svg") => Ok(PlotFormat::Svg),
            _ => Err(Error::Invalid {
                what: "output",
                message: format!("{}: a plot is written as .png or .svg", path.display()),
            }),
        }
    }
}

/// The colour of each pixel of `line` in `frame`: linear, or the 8-bit
/// values of its picture through `display`.
fn colours(
    frame: &gloss::Framebuffer,
    display: gloss::DisplayTransform,
    line: &Line,
    encoded: bool,
) -> Vec<[f32; 3]> {
    let bytes = encoded.then(|| frame.to_rgba8(display));
    let width = frame.width() as usize;
    line.pixels
        .iter()
        .map(|&(_, x, y)| match &bytes {
            Some(b) => {
                let i = 4 * (y as usize * width + x as usize);
                [b[i] as f32, b[i + 1] as f32, b[i + 2] as f32]
            }
            None => {
                let p = frame.pixel(x, y);
                [p[0], p[1], p[2]]
            }
        })
        .collect()
}

/// The curves of `series`, coloured: red, green and blue for the channels
/// of one render, else the palette in order.
fn curves(line: &Line, series: &[Series], channel: Channel) -> Vec<Curve> {
    let rgb_of_one = channel == Channel::Rgb && series.len() == 3;
    series
        .iter()
        .enumerate()
        .map(|(k, s)| Curve {
            label: s.label.clone(),
            colour: match rgb_of_one {
                true => [[214, 39, 40], [44, 160, 44], [31, 90, 200]][k],
                false => plot::PALETTE[k % plot::PALETTE.len()],
            },
            points: line
                .pixels
                .iter()
                .zip(&s.values)
                .map(|(p, &v)| (p.0, v as f64))
                .collect(),
        })
        .collect()
}

/// The y axis's label.
fn y_label(channel: Channel, encoded: bool) -> String {
    let what = match (channel, encoded) {
        (Channel::Luminance, false) => "linear luminance Y = 0.2126 R + 0.7152 G + 0.0722 B",
        (Channel::Luminance, true) => "luma of the 8-bit values, 0.2126 R + 0.7152 G + 0.0722 B",
        (Channel::R, _) => "R",
        (Channel::G, _) => "G",
        (Channel::B, _) => "B",
        (Channel::Rgb, _) => "R, G and B",
    };
    match (channel, encoded) {
        (Channel::Luminance, _) => what.to_string(),
        (_, false) => format!("linear {what}"),
        (_, true) => format!("8-bit {what} (0-255)"),
    }
}

/// The scene as the plot's title names it: its file name (the folders
/// would make the plot depend on where it was drawn).
fn scene_name(scene: Option<&Path>) -> String {
    scene.map_or_else(
        || "the built-in scene".to_string(),
        |p| match p.file_name() {
            Some(name) => name.to_string_lossy().into_owned(),
            None => p.display().to_string(),
        },
    )
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    match s.contains([',', '"', '\n']) {
        true => format!("\"{}\"", s.replace('"', "\"\"")),
        false => s.to_string(),
    }
}

/// The numbers as CSV: `position,x,y,LABEL…`, then a row per pixel.
fn write_csv(path: &Path, line: &Line, series: &[Series]) -> Result<()> {
    let mut out = String::from("position,x,y");
    for s in series {
        out.push(',');
        out.push_str(&field(&s.label));
    }
    out.push('\n');
    for (i, &(pos, x, y)) in line.pixels.iter().enumerate() {
        let _ = write!(out, "{pos},{x},{y}");
        for s in series {
            let _ = write!(out, ",{}", s.values[i]);
        }
        out.push('\n');
    }
    if path.as_os_str() == "-" {
        print!("{out}");
        Ok(())
    } else {
        std::fs::write(path, out).map_err(|e| Error::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(extra: &[&str]) -> ProfileArgs {
        use clap::Parser;
        #[derive(Parser)]
        struct Cli {
            #[command(flatten)]
            a: ProfileArgs,
        }
        let mut argv = vec!["gloss", "--csv", "-"];
        argv.extend_from_slice(extra);
        Cli::parse_from(argv).a
    }

    #[test]
    fn lines_run_through_the_pixels_asked_for() {
        let l = Line::new(&args(&["--row", "2"]), (4, 3)).unwrap();
        assert_eq!(
            l.pixels,
            [(0.0, 0, 2), (1.0, 1, 2), (2.0, 2, 2), (3.0, 3, 2)]
        );
        let l = Line::new(&args(&["--column", "1"]), (4, 3)).unwrap();
        assert_eq!(l.pixels, [(0.0, 1, 0), (1.0, 1, 1), (2.0, 1, 2)]);
        let l = Line::new(&args(&["--line", "0,0,3,3"]), (4, 4)).unwrap();
        let d = 2f64.sqrt();
        assert_eq!(l.pixels.len(), 4);
        assert_eq!((l.pixels[3].1, l.pixels[3].2), (3, 3));
        assert!((l.pixels[3].0 - 3.0 * d).abs() < 1e-12);
        // A shallow line: one pixel per column, y rounded.
        let l = Line::new(&args(&["--line", "4,0,0,2"]), (5, 3)).unwrap();
        let xy: Vec<(u32, u32)> = l.pixels.iter().map(|p| (p.1, p.2)).collect();
        assert_eq!(xy, [(4, 0), (3, 1), (2, 1), (1, 2), (0, 2)]);
        let e = Line::new(&args(&["--row", "3"]), (4, 3)).unwrap_err();
        assert!(e.contains("--row 3 is outside the 4x3 frame"), "{e}");
        let e = Line::new(&args(&["--line", "0,0,4,1"]), (4, 3)).unwrap_err();
        assert!(e.contains("--line 0,0,4,1"), "{e}");
        let e = Line::new(&args(&["--column", "4"]), (4, 3)).unwrap_err();
        assert!(e.contains("--column 4 is outside"), "{e}");
        // A point, and a row one pixel long: one pixel each.
        let l = Line::new(&args(&["--line", "1,1,1,1"]), (4, 3)).unwrap();
        assert_eq!(l.pixels, [(0.0, 1, 1)]);
        let l = Line::new(&args(&["--row", "0"]), (1, 3)).unwrap();
        assert_eq!(l.pixels, [(0.0, 0, 0)]);
        // Positions along a long row are the whole numbers, exactly.
        let l = Line::new(&args(&["--row", "0"]), (997, 3)).unwrap();
        assert!(l
            .pixels
            .iter()
            .enumerate()
            .all(|(i, p)| p.0 == i as f64 && p.1 == i as u32));
    }

    #[test]
    fn luminance_weights_the_channels() {
        assert_eq!(Part::Luminance.of([1.0, 1.0, 1.0]), 1.0);
        assert_eq!(Part::Luminance.of([0.0, 1.0, 0.0]), 0.7152);
        assert_eq!(Part::Rgb(2).of([0.1, 0.2, 0.3]), 0.3);
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(field("plain"), "plain");
    }
}
