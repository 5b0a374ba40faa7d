//! `gloss compare [SCENE] --vary KEY=V1,V2,… [--vary KEY=…] -o sheet.png`:
//! the same scene rendered once per value of one key (a row) or of two
//! (a grid: the first key across, the second down), on a labelled contact
//! sheet (sheet.rs), with an optional zoomed inset per picture. Each
//! picture is exactly what `gloss render` writes with the same options
//! (vary.rs makes them, scene_args.rs renders them). docs/compare.md is
//! the user's guide.

use std::path::PathBuf;

use clap::Args;
use gloss::output::{self, Format};
use gloss::{Error, Framebuffer, Result};
use image::RgbaImage;

use crate::scene_args::{check_parent_dir, Overrides};
use crate::sheet::{self, Layout, Rect, Sheet};
use crate::vary;

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Scene file (TOML, or JSON by its .json extension), or a model alone (OBJ, glTF .gltf/.glb)
    /// framed by a default camera and lights; the built-in teapot scene when omitted.
    pub scene: Option<PathBuf>,
    /// The contact sheet, a PNG.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// A key and its values, a picture each: an option of `gloss render` by its long name
    /// (shading, samples, filter, tone-map, …) or a scene file's key path
    /// (objects.0.material.shininess); values separated by commas. Once for a row, twice for
    /// a grid (the first key across, the second down).
    #[arg(
        long = "vary",
        value_name = "KEY=V1,V2,…",
        required = true,
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// Under each picture, the pixels of this rectangle enlarged (nearest-neighbour), the
    /// rectangle outlined in the picture.
    #[arg(long, value_name = "X,Y,W,H", value_parser = Rect::parse)]
    pub zoom: Option<Rect>,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Treat every warning as an error, as `gloss render --strict`.
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub untrusted: crate::scene_args::Untrusted,
}

fn invalid(what: &'static str, message: String) -> Error {
    Error::Invalid { what, message }
}

pub fn run(a: CompareArgs) -> Result<()> {
    if Format::from_path(&a.output).ok() != Some(Format::Png) {
        return Err(invalid(
            "output",
            format!("{}: a contact sheet is a PNG (.png)", a.output.display()),
        ));
    }
    check_parent_dir(&a.output)?;
    let varies: Vec<vary::Vary> = a
        .vary
        .iter()
        .map(|s| vary::parse(s))
        .collect::<Result<_>>()?;
    if varies.len() > 2 {
        return Err(invalid(
            "--vary",
            format!(
                "{} keys given: a sheet shows one (a row) or two (a grid)",
                varies.len()
            ),
        ));
    }
    let zoom = a.zoom;
    let variants = vary::variants(&a.overrides, &varies)?;
    vary::check_scene_keys(a.scene.as_deref(), &variants)?;

    let columns: Vec<String> = (0..varies[0].len()).map(|k| varies[0].label(k)).collect();
    let rows: Vec<String> = varies
        .get(1)
        .map_or(Vec::new(), |v| (0..v.len()).map(|k| v.label(k)).collect());
    // Before each render: the zoom fits the picture, and a sheet of
    // pictures this size is within the limits.
    let before = |scene: &gloss::Scene| {
        let (w, h) = (scene.settings.width, scene.settings.height);
        zoom.map_or(Ok(()), |z| z.check_inside(w, h))
            .map_err(|m| invalid("--zoom", m))?;
        sheet_size(&Layout::new(&columns, &rows, (w, h), zoom), zoom).map(drop)
    };
    let cells = vary::render_all(
        a.scene.as_deref(),
        &variants,
        (a.strict, a.untrusted),
        before,
        |f, d| Ok(picture(f, d)),
    )?;
    let sheet = Sheet {
        columns: &columns,
        rows: &rows,
        cells: &cells,
        zoom,
    };
    let layout = Layout::of(&sheet);
    let (w, h) = sheet_size(&layout, zoom)?;
    let img = sheet::compose(&sheet, &layout);
    output::save_rgba8(&a.output, w, h, img.as_raw())?;
    println!(
        "{}: {}x{}, {} column(s) x {} row(s) of pictures",
        a.output.display(),
        w,
        h,
        columns.len(),
        rows.len().max(1)
    );
    for (n, v) in variants.iter().enumerate() {
        let (i, j) = ((n % columns.len()) as u32, (n / columns.len()) as u32);
        let (x, y) = layout.origin(i, j, zoom);
        let c = &cells[n];
        println!(
            "  {}: {}x{} at {x},{y}",
            v.labels.join(", "),
            c.width(),
            c.height()
        );
    }
    Ok(())
}

/// The width and height of a sheet laid out by `layout`, or an error when
/// it is larger than a frame may be.
fn sheet_size(layout: &Layout, zoom: Option<Rect>) -> Result<(u32, u32)> {
    let (w, h) = layout.size(zoom);
    let fits = u32::try_from(w).ok().zip(u32::try_from(h).ok());
    fits.filter(|&(w, h)| Framebuffer::check_size(w, h).is_ok())
        .ok_or_else(|| {
            Error::Limit(format!(
                "a contact sheet of {w}x{h} pixels: at most {} a side and {} pixels; use a \
                 smaller --size or fewer values",
                gloss::limit::MAX_FRAME_SIDE,
                gloss::limit::MAX_FRAME_PIXELS
            ))
        })
}

/// The frame's 8-bit picture, as `gloss render` writes it to a PNG.
fn picture(frame: &Framebuffer, display: gloss::DisplayTransform) -> RgbaImage {
    let bytes = frame.to_rgba8(display);
    RgbaImage::from_raw(frame.width(), frame.height(), bytes)
        .expect("to_rgba8 gives width x height RGBA pixels")
}
