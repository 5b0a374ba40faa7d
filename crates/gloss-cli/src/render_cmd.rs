//! `gloss render [SCENE] -o OUT`: load (or build the default scene), apply the
//! command-line overrides, render, write the file by its extension — each
//! slow step on a worker thread while the main thread shows its progress
//! (`progress.rs`: only on a terminal, only after a second).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use gloss::output::{self, Format};
use gloss::{Renderer, Result, Scene};

use crate::args::parse_pass;
use crate::legend;
use crate::progress::{self, Status};
use crate::scene_args::{self, check_parent_dir, Overrides, Warnings};

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene file (TOML, or JSON by its .json extension), or a model alone (OBJ, glTF .gltf/.glb)
    /// framed by a default camera and lights; the built-in teapot scene when omitted.
    pub scene: Option<PathBuf>,
    /// Output image; the format follows the extension: .png (8-bit), .exr (linear float), .hdr.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Also write a diagnostic pass beside the picture, as OUTPUT's name with `.NAME` before the
    /// extension (a PNG made viewable, or HDR values; with an EXR output all passes go into
    /// OUTPUT's name with `.passes.exr`, a layer each): depth, normal, geometric_normal, uv,
    /// barycentric, triangle_id, facing, mip_level, texel_density, anisotropy, wireframe,
    /// triangle_wireframe, gouraud_vs_phong (docs/passes.md). May be given several times.
    #[arg(long = "pass", value_name = "NAME", value_parser = parse_pass)]
    pub passes: Vec<gloss::PassKind>,
    /// Treat every warning as an error: exit non-zero (before rendering for the scene's
    /// warnings, without writing the picture for a frame in which nothing was drawn).
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub untrusted: scene_args::Untrusted,
}

pub fn run(a: RenderArgs) -> Result<()> {
    // Fail before rendering on what would fail after it.
    let format = Format::from_path(&a.output)?;
    check_parent_dir(&a.output)?;

    let show = std::io::stderr().is_terminal();
    let mut warn = Warnings::new(a.strict);
    let scene = scene_args::prepare(
        a.scene.as_deref(),
        &a.overrides,
        &[],
        &mut warn,
        show,
        a.untrusted.sandbox,
    )?;
    warn.check("before rendering")?;

    let renderer = Renderer::new(scene.settings.threads)?;
    let start = Instant::now();
    let writing = Status {
        what: format!("writing {}", a.output.display()),
        counts: None,
    };
    // A PNG wants the 8-bit pixels alone (the passes render frames of their
    // own): the tile pass encodes them, the same bytes without the float
    // frame (conventions §3, "Fused resolve"). EXR and HDR want the floats.
    let (size, elapsed) = if format == Format::Png {
        let picture = scene_args::render_rgba8(&renderer, &scene, &mut warn, show)?;
        let elapsed = start.elapsed();
        let (w, h) = (picture.width(), picture.height());
        progress::run(
            show,
            || writing.clone(),
            || output::save_rgba8(&a.output, w, h, &picture.rgba),
        )?;
        ((w, h), elapsed)
    } else {
        let frame = scene_args::render(&renderer, &scene, &mut warn, show)?;
        let elapsed = start.elapsed();
        progress::run(
            show,
            || writing.clone(),
            || output::save(&frame, &a.output, scene.settings.display()),
        )?;
        ((frame.width(), frame.height()), elapsed)
    };
    println!(
        "{}: {}x{}, {} object(s), rendered in {:.1} ms",
        a.output.display(),
        size.0,
        size.1,
        scene.objects.len(),
        elapsed.as_secs_f64() * 1e3
    );
    write_passes(&renderer, &scene, &a.output, &a.passes)
}

/// The `--pass` images beside `output`: for a PNG each its own viewable
/// picture with linear 8-bit values (`out.png` → `out.depth.png`), for an
/// HDR each its values (`out.depth.hdr`), for an EXR all their values in
/// one file, a layer per pass (`out.exr` → `out.passes.exr`).
fn write_passes(
    renderer: &Renderer,
    scene: &Scene,
    output: &Path,
    kinds: &[gloss::PassKind],
) -> Result<()> {
    if kinds.is_empty() {
        return Ok(());
    }
    let format = Format::from_path(output)?;
    let images = renderer.passes(scene, kinds)?;
    if format == Format::Exr {
        let path = pass_path(output, "passes");
        let layers: Vec<(&str, &gloss::Framebuffer)> =
            images.iter().map(|i| (i.kind.name(), &i.values)).collect();
        output::save_exr_layers(&path, &layers)?;
        let names: Vec<&str> = layers.iter().map(|l| l.0).collect();
        println!(
            "{}: the passes {}, a layer each",
            path.display(),
            names.join(", ")
        );
        return Ok(());
    }
    for image in images {
        let path = pass_path(output, image.kind.name());
        match (format, image.legend()) {
            (Format::Png, Some(legend)) => {
                let shown = image.display();
                let (w, h) = (shown.width(), shown.height());
                let rgba = shown.to_rgba8(gloss::Encoding::Linear);
                let img = legend::with_legend(&rgba, w, h, &legend);
                output::save_rgba8(&path, img.width(), img.height(), img.as_raw())?;
            }
            (Format::Png, None) => output::save(&image.display(), &path, gloss::Encoding::Linear)?,
            _ => output::save(&image.values, &path, gloss::Encoding::Linear)?,
        }
        println!("{}: the {} pass", path.display(), image.kind.name());
    }
    Ok(())
}

/// `dir/out.png` with pass `depth` → `dir/out.depth.png`.
fn pass_path(output: &Path, pass: &str) -> PathBuf {
    let stem = output.file_stem().unwrap_or_default().to_string_lossy();
    let name = match output.extension() {
        Some(ext) => format!("{stem}.{pass}.{}", ext.to_string_lossy()),
        None => format!("{stem}.{pass}"),
    };
    output.with_file_name(name)
}
