//! `gloss trace [SCENE] --pixel X,Y [--json]`: one pixel of the picture
//! `gloss render` would draw with the same options, explained step by step
//! (docs/trace.md) — as aligned text, or as JSON for tools.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;
use gloss::{Error, Renderer, Result};

use crate::args::parse_pixel;
use crate::scene_args::{self, Overrides, Warnings};

#[derive(Args, Debug)]
pub struct TraceArgs {
    /// Scene file (TOML, or JSON by its .json extension), or a model alone (OBJ, glTF .gltf/.glb)
    /// framed by a default camera and lights; the built-in teapot scene when omitted.
    pub scene: Option<PathBuf>,
    /// The pixel to explain: column X from the left, row Y from the top (may be given
    /// several times: each is traced in turn).
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel, required = true)]
    pub pixel: Vec<(u32, u32)>,
    /// Print the trace as JSON (docs/trace.md, "JSON"): one object, or an array of them
    /// for several pixels.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Treat every warning as an error: exit non-zero before tracing.
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub untrusted: scene_args::Untrusted,
}

pub fn run(a: TraceArgs) -> Result<()> {
    print!("{}", traced(&a)?);
    Ok(())
}

/// What `gloss trace` prints for `a`: the traces as text, or as JSON.
pub fn traced(a: &TraceArgs) -> Result<String> {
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
    warn.check("before tracing")?;
    let (w, h) = (scene.settings.width, scene.settings.height);
    if let Some((x, y)) = a.pixel.iter().find(|(x, y)| *x >= w || *y >= h) {
        return Err(Error::Invalid {
            what: "--pixel",
            message: format!(
                "{x},{y} is outside the {w}x{h} frame (columns 0-{}, rows 0-{})",
                w - 1,
                h - 1
            ),
        });
    }
    let traces = Renderer::new(scene.settings.threads)?.trace_pixels(&scene, &a.pixel)?;
    Ok(match (a.json, traces.as_slice()) {
        (true, [one]) => format!("{}\n", one.to_json()),
        (true, _) => {
            let all: Vec<String> = traces.iter().map(|t| t.to_json()).collect();
            format!("[\n{}\n]\n", all.join(",\n"))
        }
        (false, _) => {
            let all: Vec<String> = traces.iter().map(|t| t.to_text()).collect();
            all.join("\n")
        }
    })
}
