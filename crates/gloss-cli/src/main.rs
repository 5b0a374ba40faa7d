//! The `gloss` command: render a scene to an image, describe a scene,
//! benchmark the llvmpipe scenes, show a texture's mip chain, compare
//! renders on a contact sheet, plot the intensity along a line of pixels,
//! explain one pixel's colour and write the lecture's figures as a web page.
//!
//! Contract: every failure the user can cause (a missing or malformed file, a
//! bad size, an unknown name) ends with `error: <message>` on stderr and exit
//! code 1; usage errors (unknown options, bad values) are clap's, exit code 2.
//! The keys and values of `--vary` (compare, profile) are checked by the
//! command, since what a value means depends on its key and the scene: an
//! unknown key or a bad value is an `error:` naming it, exit code 1, as is a
//! zoom rectangle or profile line outside the frame.
//! Nothing the user types makes the command panic. Warnings from loading go to
//! stderr as `warning: <message>`; results go to stdout.

mod args;
mod batch_cmd;
mod bench_cmd;
mod compare_cmd;
mod cpu;
mod deadline;
mod draw;
mod gallery_cmd;
mod info_cmd;
mod lab_cmd;
mod legend;
mod mipmaps_cmd;
mod plot;
mod plot_png;
mod plot_svg;
mod profile_cmd;
mod progress;
mod render_cmd;
mod scene_args;
mod scenes;
mod sheet;
mod text;
mod trace_cmd;
mod vary;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Gloss: a fast, exact CPU renderer of classic shading and texturing.
#[derive(Parser, Debug)]
#[command(name = "gloss", version, about, propagate_version = true)]
struct Cli {
    /// The instruction set of the lane kernels: sse2 or avx2 (default: the widest this CPU has;
    /// also the variable GLOSS_ISA). The pictures are the same bytes on every one; only the time
    /// differs.
    #[arg(long, global = true, value_name = "ISA")]
    isa: Option<String>,
    /// Stop with an error once the command has run this long: seconds, or with a unit (250ms,
    /// 30s, 2min, 1h). A render stops at its next tile, a load at its next file, a batch job after
    /// cancelling the frames in flight (docs/robustness.md, "Time limit").
    #[arg(long, global = true, value_name = "DURATION", value_parser = deadline::parse)]
    time_limit: Option<std::time::Duration>,
    #[command(subcommand)]
    command: Command,
}

/// `--isa`, else `GLOSS_ISA`, made the process's instruction set.
fn choose_isa(flag: Option<&str>) -> gloss::Result<()> {
    let (name, from) = match flag {
        Some(n) => (n.to_string(), "--isa"),
        None => match std::env::var("GLOSS_ISA") {
            Ok(n) if !n.trim().is_empty() => (n, "GLOSS_ISA"),
            _ => return Ok(()),
        },
    };
    let set = gloss::Isa::parse(&name).and_then(gloss::Isa::set_active);
    set.map_err(|e| match e {
        gloss::Error::Invalid { what, message } => gloss::Error::Invalid {
            what,
            message: format!("{message} (from {from})"),
        },
        e => e,
    })
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene (or the built-in teapot scene) to an image.
    Render(render_cmd::RenderArgs),
    /// Describe what a scene contains: objects, lights, camera, settings, totals.
    Info(info_cmd::InfoArgs),
    /// Time the llvmpipe benchmark scenes and compare them with llvmpipe's frames.
    Bench(bench_cmd::BenchArgs),
    /// Write every mip level of a texture as a PNG, and a contact sheet of them all.
    Mipmaps(mipmaps_cmd::MipmapsArgs),
    /// Render a scene once per value of one or two keys, on a labelled contact sheet.
    Compare(compare_cmd::CompareArgs),
    /// Plot the intensity along a row, column or line of pixels, one curve per render.
    Profile(profile_cmd::ProfileArgs),
    /// Explain one pixel: its depth tests, triangle, barycentrics, lighting terms, texture
    /// lookups, resolve and bytes, with the formulas (docs/trace.md).
    Trace(trace_cmd::TraceArgs),
    /// Write the lecture's figures, re-rendered, as a web page: DIR/index.html, each picture
    /// beside the scene file that made it.
    Gallery(gallery_cmd::GalleryArgs),
    /// Serve the browser lab on this machine: the renderer in WebAssembly in a page where every
    /// knob of the lecture turns and a click on a pixel explains it (docs/lab.md).
    Lab(lab_cmd::LabArgs),
    /// Render every frame of a job file (inputs x views x a sweep of scene keys) on every core,
    /// resumable, with a manifest of hashes (docs/batch.md).
    Batch(batch_cmd::BatchArgs),
}

fn main() -> ExitCode {
    // Output piped into `head` and closed early ends the command quietly, as
    // for any Unix tool, instead of panicking on the failed write.
    #[cfg(unix)]
    // SAFETY: restoring the default action of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    if let Some(limit) = cli.time_limit {
        deadline::start(limit);
    }
    if let Err(e) = choose_isa(cli.isa.as_deref()) {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    let result = match cli.command {
        Command::Render(a) => render_cmd::run(a),
        Command::Info(a) => info_cmd::run(a),
        Command::Bench(a) => bench_cmd::run(a),
        Command::Mipmaps(a) => mipmaps_cmd::run(a),
        Command::Compare(a) => compare_cmd::run(a),
        Command::Profile(a) => profile_cmd::run(a),
        Command::Trace(a) => trace_cmd::run(a),
        Command::Gallery(a) => gallery_cmd::run(a),
        Command::Lab(a) => lab_cmd::run(a),
        Command::Batch(a) => batch_cmd::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // Ctrl-C, told as a shell tells a process ended by SIGINT.
        Err(gloss::Error::Cancelled) => {
            eprintln!("error: interrupted");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
