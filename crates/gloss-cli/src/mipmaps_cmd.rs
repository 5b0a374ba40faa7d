//! `gloss mipmaps TEXTURE -o DIR`: every level of a texture's mip chain as a
//! PNG, plus a contact sheet of all levels side by side, so the chain can be
//! looked at rather than read about. TEXTURE is an image file (decoded from
//! sRGB unless `--linear`) or a procedural texture (`--procedural NAME`,
//! rendered at `--size`). Levels are built in linear light by the library
//! (conventions §8) and written sRGB-encoded.

use std::path::PathBuf;

use clap::Args;
use gloss::procedural::Procedural;
use gloss::{ColorSpace, Limits, Texture};
use gloss::{Error, Result};

#[derive(Args, Debug)]
pub struct MipmapsArgs {
    /// Texture image (PNG, JPEG, TGA, BMP, HDR, EXR); omit with --procedural.
    #[arg(required_unless_present = "procedural")]
    pub texture: Option<PathBuf>,
    /// Output folder (created if missing): level_00_WxH.png … and levels.png.
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// A procedural texture by name instead of a file (checker, uv_grid, wood, …).
    #[arg(long, value_name = "NAME", conflicts_with = "texture")]
    pub procedural: Option<String>,
    /// Size of the procedural texture's base level (square).
    #[arg(long, default_value_t = 256, value_name = "N")]
    pub size: u32,
    /// The file holds data (height, normal): no sRGB decoding.
    #[arg(long)]
    pub linear: bool,
}

/// The files [`write`] made: every level, level 0 first, and the contact
/// sheet (none when it would be larger than 2^26 pixels).
pub struct Written {
    pub levels: Vec<PathBuf>,
    pub sheet: Option<PathBuf>,
}

/// The file name of level `k` (`w`×`h`) in the output folder.
pub fn level_file_name(k: usize, w: u32, h: u32) -> String {
    format!("level_{k:02}_{w}x{h}.png")
}

pub fn run(a: MipmapsArgs) -> Result<()> {
    write(&a).map(|_| ())
}

/// Writes the levels and the contact sheet of `a` (as `gloss mipmaps`
/// does, printing each file) and returns their paths.
pub fn write(a: &MipmapsArgs) -> Result<Written> {
    let tex: Texture = match (&a.procedural, &a.texture) {
        (Some(name), _) => {
            // The bounds a scene's procedural texture has (`texture_limits`' defaults).
            Limits::default().check_made(name, a.size, a.size)?;
            Procedural::from_name(name)?.to_texture(a.size, a.size)?
        }
        (None, Some(path)) => {
            let space = if a.linear {
                ColorSpace::Linear
            } else {
                ColorSpace::Srgb
            };
            gloss::image::load(path, space, &Limits::default())?
        }
        (None, None) => {
            return Err(Error::Invalid {
                what: "arguments",
                message: "give a TEXTURE or --procedural NAME".into(),
            })
        }
    };
    std::fs::create_dir_all(&a.output).map_err(|e| Error::Io {
        path: a.output.clone(),
        source: e,
    })?;
    // The contact sheet: levels left to right, top-aligned, 4 px apart, on grey.
    let gap = 4u32;
    let sheet_w: u32 = tex
        .all_levels()
        .iter()
        .map(|l| l.width() + gap)
        .sum::<u32>()
        + gap;
    let sheet_h = tex.height() + 2 * gap;
    let sheet_pixels = sheet_w as u64 * sheet_h as u64;
    let mut sheet = if sheet_pixels <= 1 << 26 {
        vec![[48u8, 48, 52, 255]; sheet_pixels as usize]
    } else {
        Vec::new()
    };
    let mut x0 = gap;
    let mut written = Written {
        levels: Vec::new(),
        sheet: None,
    };
    println!("{} levels", tex.levels());
    for k in 0..tex.levels() {
        let Some((w, h, rgba)) = tex.level_rgba8_srgb(k) else {
            continue;
        };
        let path = a.output.join(level_file_name(k, w, h));
        gloss::output::save_rgba8(&path, w, h, &rgba)?;
        println!("  level {k:2}: {w:5} x {h:<5} {}", path.display());
        written.levels.push(path);
        if !sheet.is_empty() {
            for j in 0..h {
                for i in 0..w {
                    let s = ((j + gap) * sheet_w + x0 + i) as usize;
                    let t = ((j * w + i) * 4) as usize;
                    sheet[s] = [rgba[t], rgba[t + 1], rgba[t + 2], 255];
                }
            }
        }
        x0 += w + gap;
    }
    if !sheet.is_empty() {
        let path = a.output.join("levels.png");
        let bytes: Vec<u8> = sheet.iter().flatten().copied().collect();
        gloss::output::save_rgba8(&path, sheet_w, sheet_h, &bytes)?;
        println!("contact sheet: {}", path.display());
        written.sheet = Some(path);
    }
    Ok(written)
}
