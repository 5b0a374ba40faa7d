//! `gloss gallery -o DIR`: the lecture's figures regenerated (issue 14 §5).
//! Writes `DIR/index.html` and, beside it, every picture with the file that
//! made it: a scene file rendered by `gloss render`'s own code
//! ([`render_cmd::run`], given the same words a user types), so that
//! `gloss render DIR/x.toml -o x.png` gives the gallery's `x.png` byte for
//! byte; a texture's mip chain by `gloss mipmaps`' own code. The figures,
//! their captions and their scenes are [`figures`]; the page is [`page`].
//!
//! Needs no file but the optional photographs of the environment-mapping
//! figure (`--photos`); without them that figure says it left them out and
//! why.

mod figures;
mod page;

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Parser};
use gloss::{ColorSpace, Error, Limits, Result};

use crate::mipmaps_cmd::{self, MipmapsArgs};
use crate::render_cmd::{self, RenderArgs};
use figures::{Figure, Source};

#[derive(Args, Debug)]
pub struct GalleryArgs {
    /// Output folder (created if missing): index.html and, beside it, every picture with the
    /// scene file that made it.
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// The six photographs of the environment-mapping figure: a folder of cube faces named as
    /// a scene's `cube` folder is (px … nz, +x … -z, right … back) [default:
    /// ../shared/assets/envmaps/cube_humus_magnum_512 beside the checkout, or under
    /// $GLOSS_ASSETS, when it is there; else the figure says it left them out].
    #[arg(long, value_name = "DIR")]
    pub photos: Option<PathBuf>,
    /// The photographs are stored upside-down (the ground at the top of each face): flip each
    /// face top to bottom [default: on for the default photographs, which are stored so].
    #[arg(long)]
    pub flip_photos: bool,
}

/// Where the photographs come from, or why there are none.
pub enum Photos {
    Found { dir: PathBuf, flip: bool },
    Missing(String),
}

/// A picture the page shows: its file (relative to the output folder), a
/// label, alt text, the command that made it (run in the output folder),
/// the scene file and the other files it reads, and the size the page
/// shows it at (`pixelated`: enlarged pixel for pixel, to see the pixels).
pub struct Picture {
    pub file: String,
    pub label: String,
    pub alt: String,
    pub command: String,
    pub inputs: Vec<String>,
    pub shown: (u32, u32),
    pub pixelated: bool,
}

/// How the page shows a picture.
#[derive(Clone, Copy, Debug)]
pub enum Scale {
    /// At its own size.
    Natural,
    /// Enlarged this many times, each pixel a square.
    Pixels(u32),
    /// Scaled to this width.
    Width(u32),
    /// At its own size, or enlarged pixel for pixel (a whole number of
    /// times) to at least this width.
    AtLeast(u32),
}

impl Scale {
    /// The size the page shows a `w`×`h` picture at, and whether pixelated.
    fn apply(self, (w, h): (u32, u32)) -> ((u32, u32), bool) {
        match self {
            Scale::Natural => ((w, h), false),
            Scale::Pixels(k) => ((w * k, h * k), true),
            Scale::Width(s) => ((s, (h * s).div_ceil(w.max(1))), false),
            Scale::AtLeast(s) if w >= s => ((w, h), false),
            Scale::AtLeast(s) => Scale::Pixels(s.div_ceil(w.max(1))).apply((w, h)),
        }
    }
}

/// The first byte (red) of pixel (`x`, `y`) of the picture at `path`.
fn probe(path: &Path, x: u32, y: u32) -> Result<u8> {
    let (w, h, rgba) = gloss::output::load_rgba8(path)?;
    let at = (x < w && y < h).then(|| ((y * w + x) * 4) as usize);
    at.and_then(|i| rgba.get(i).copied())
        .ok_or_else(|| Error::Image {
            path: path.to_path_buf(),
            message: format!("pixel ({x}, {y}) is outside the {w}x{h} picture"),
        })
}

/// A picture file's width and height, from its header.
fn picture_size(path: &Path) -> Result<(u32, u32)> {
    image::image_dimensions(path).map_err(|e| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// One figure as written: the figure and its pictures, in order.
pub struct Made<'a> {
    pub figure: &'a Figure,
    pub pictures: Vec<Picture>,
}

pub fn run(a: GalleryArgs) -> Result<()> {
    let start = Instant::now();
    let dir = a.output.clone();
    if dir.is_file() {
        return Err(Error::Io {
            path: dir,
            source: std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "is a file; the gallery needs a folder",
            ),
        });
    }
    let photos = find_photos(&a)?;
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let all = figures::all(&photos);
    let mut made = Vec::new();
    for figure in &all {
        let mut pictures = Vec::new();
        for source in &figure.sources {
            pictures.extend(produce(source, &dir, &photos)?);
        }
        made.push(Made { figure, pictures });
    }
    let index = dir.join("index.html");
    let html = page::html(&made, &dir)?;
    std::fs::write(&index, html).map_err(|e| Error::io(&index, e))?;
    let count: usize = made.iter().map(|m| m.pictures.len()).sum();
    println!(
        "{}: {} figure(s), {count} picture(s), made in {:.1} s",
        index.display(),
        made.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--photos`, checked; else the shared photographs when they are there.
fn find_photos(a: &GalleryArgs) -> Result<Photos> {
    if let Some(dir) = &a.photos {
        // A folder the user named must hold six faces: an error otherwise.
        if !dir.is_dir() {
            return Err(Error::Invalid {
                what: "--photos",
                message: format!(
                    "{}: no such folder (give a folder of six cube faces)",
                    dir.display()
                ),
            });
        }
        gloss::image::load_cube_faces(dir, ColorSpace::Srgb, &Limits::default())?;
        return Ok(Photos::Found {
            dir: dir.clone(),
            flip: a.flip_photos,
        });
    }
    let dir = default_photos();
    if dir.is_dir() {
        return Ok(Photos::Found { dir, flip: true });
    }
    Ok(Photos::Missing(format!(
        "the photographs were not found at {} (the shared assets beside the checkout, or \
         $GLOSS_ASSETS); give --photos DIR, a folder of six cube faces",
        dir.display()
    )))
}

/// `$GLOSS_ASSETS/envmaps/cube_humus_magnum_512`, else that folder of the
/// shared assets beside the checkout this command was built from.
fn default_photos() -> PathBuf {
    let assets = std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/assets"
            ))
        });
    assets.join("envmaps/cube_humus_magnum_512")
}

/// Makes what `source` says in `dir` and returns the pictures it gives.
fn produce(source: &Source, dir: &Path, photos: &Photos) -> Result<Vec<Picture>> {
    match source {
        Source::File { name, text } => {
            write_text(&dir.join(name), text)?;
            Ok(Vec::new())
        }
        Source::Render(r) => {
            let scene = format!("{}.toml", r.stem);
            let file = format!("{}.png", r.stem);
            write_text(&dir.join(&scene), &r.text)?;
            let words = ["render", &scene, "-o", &file];
            render_cmd::run(parse::<RenderArgs>(&words, &[1, 3], dir)?)?;
            let mut label = r.label.clone();
            for &(x, y) in &r.probes {
                label.push_str(&format!(
                    "; pixel ({x}, {y}) = {}",
                    probe(&dir.join(&file), x, y)?
                ));
            }
            let command = format!("gloss {}", words.join(" "));
            let mut inputs = vec![scene];
            inputs.extend(r.inputs.iter().cloned());
            let (shown, pixelated) = r.scale.apply(picture_size(&dir.join(&file))?);
            Ok(vec![Picture {
                command,
                file,
                label,
                alt: r.alt.clone(),
                inputs,
                shown,
                pixelated,
            }])
        }
        Source::Mipmaps(m) => {
            let size = m.size.to_string();
            let words = [
                "mipmaps",
                "--procedural",
                m.procedural,
                "--size",
                &size,
                "-o",
                m.dir,
            ];
            let written = mipmaps_cmd::write(&parse::<MipmapsArgs>(&words, &[6], dir)?)?;
            let shown = if m.all_levels {
                written.levels.len()
            } else {
                1
            };
            let command = format!("gloss {}", words.join(" "));
            let mut pictures = Vec::new();
            for (k, path) in written.levels[..shown].iter().enumerate() {
                let name = path.file_name().unwrap_or_default().to_string_lossy();
                let file = format!("{}/{name}", m.dir);
                let (w, h) = picture_size(path)?;
                let (shown, pixelated) = m.scale.apply((w, h));
                let mut label = match m.all_levels {
                    true => format!("level {k}: {w}×{h}"),
                    false => format!("{}, {w}×{h}", m.label),
                };
                if shown.0 > w {
                    label.push_str(&format!(" (shown {}×)", shown.0 / w));
                }
                pictures.push(Picture {
                    label,
                    alt: format!("{}, level {k} of its mip chain: {w} by {h} texels", m.alt),
                    command: command.clone(),
                    file,
                    inputs: Vec::new(),
                    shown,
                    pixelated,
                });
            }
            Ok(pictures)
        }
        Source::Photos => match photos {
            Photos::Found { dir: from, flip } => copy_photos(from, *flip, dir),
            Photos::Missing(_) => Ok(Vec::new()),
        },
    }
}

/// The command-line words of a `gloss` subcommand, parsed by that
/// subcommand's own parser, with the words at `paths` (file names relative
/// to the folder where the page says to run the command) taken in `dir`.
fn parse<A: Args>(words: &[&str], paths: &[usize], dir: &Path) -> Result<A> {
    #[derive(Parser)]
    struct Line<A: Args> {
        #[command(flatten)]
        args: A,
    }
    let full = words.iter().enumerate().map(|(k, w)| match k {
        0 => OsString::from(format!("gloss {w}")),
        k if paths.contains(&k) => dir.join(w).into_os_string(),
        _ => OsString::from(w),
    });
    Line::<A>::try_parse_from(full)
        .map(|l| l.args)
        .map_err(|e| Error::Invalid {
            what: "gallery",
            message: format!("gloss {}: {e}", words.join(" ")),
        })
}

/// The photographs as PNG files `photos/px.png` … `photos/nz.png` (the
/// names a scene's `cube = "photos/"` finds), flipped top to bottom when
/// `flip`; each face decoded by the library, under its default limits.
fn copy_photos(from: &Path, flip: bool, dir: &Path) -> Result<Vec<Picture>> {
    let cube = gloss::image::load_cube_faces(from, ColorSpace::Srgb, &Limits::default())?;
    let out = dir.join("photos");
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let mut pictures = Vec::new();
    for (k, name) in gloss::image::FACE_SCHEMES[0].iter().enumerate() {
        let Some((w, h, mut rgba)) = cube.face(k).level_rgba8_srgb(0) else {
            continue;
        };
        if flip {
            let row = w as usize * 4;
            let rows: Vec<&[u8]> = rgba.chunks_exact(row).rev().collect();
            rgba = rows.concat();
        }
        let file = format!("photos/{name}.png");
        gloss::output::save_rgba8(&dir.join(&file), w, h, &rgba)?;
        let (shown, pixelated) = Scale::Width(96).apply((w, h));
        pictures.push(Picture {
            alt: format!("the photograph of the cube face {name}"),
            label: name.to_string(),
            command: match flip {
                true => format!("face {name} of {}, flipped top to bottom", from.display()),
                false => format!("face {name} of {}", from.display()),
            },
            file,
            inputs: Vec::new(),
            shown,
            pixelated,
        });
    }
    Ok(pictures)
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}
