//! Value types of the command line: image sizes, shading and encoding names,
//! comma lists. Each parser rejects what the library would reject, so that a
//! bad value is a usage error naming the value, before any work is done.

use clap::ValueEnum;
use gloss::Framebuffer;
use gloss::{Encoding, Shading, ToneMap};
use gloss::{MagFilter, MinFilter, Sampler, Texture};
use gloss_llvmpipe::{BenchMode, BenchTris};

/// `WxH`, both sides in 1..=[`Framebuffer::MAX_SIDE`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    pub width: u32,
    pub height: u32,
}

/// clap value parser of [`Size`].
pub fn parse_size(s: &str) -> Result<Size, String> {
    let (w, h) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT, e.g. 800x600"))?;
    let side = |v: &str, name: &str| {
        v.trim()
            .parse::<u64>()
            .map_err(|_| format!("{name} '{v}' is not a whole number"))
    };
    let (width, height) = (side(w, "width")?, side(h, "height")?);
    if width == 0 || height == 0 {
        return Err(format!("{width}x{height}: both sides must be at least 1"));
    }
    let max = Framebuffer::MAX_SIDE as u64;
    if width > max || height > max {
        return Err(format!(
            "{width}x{height}: the largest side allowed is {max}"
        ));
    }
    Ok(Size {
        width: width as u32,
        height: height as u32,
    })
}

/// `--shading`: overrides every object's shading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShadingArg {
    /// Once per polygon (flat shading).
    #[value(alias = "flat")]
    Constant,
    /// Per vertex, colours interpolated.
    Gouraud,
    /// Per pixel, normals interpolated.
    Phong,
}

impl From<ShadingArg> for Shading {
    fn from(s: ShadingArg) -> Shading {
        match s {
            ShadingArg::Constant => Shading::Constant,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
        }
    }
}

/// `--encoding`: how linear colour becomes 8-bit PNG values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EncodingArg {
    /// The sRGB transfer function.
    Srgb,
    /// The linear values, clamped and rounded.
    Linear,
}

impl From<EncodingArg> for Encoding {
    fn from(e: EncodingArg) -> Encoding {
        match e {
            EncodingArg::Srgb => Encoding::Srgb,
            EncodingArg::Linear => Encoding::Linear,
        }
    }
}

/// `--tone-map`: the tone curve of 8-bit output (docs/scene-format.md, `[render] tone_map`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ToneMapArg {
    /// No curve: values above 1 are clipped.
    None,
    /// c / (1 + c) per channel.
    Reinhard,
    /// Hill's ACES filmic fit.
    Aces,
    /// AgX (Wrensch's minimal fit).
    Agx,
}

impl From<ToneMapArg> for ToneMap {
    fn from(t: ToneMapArg) -> ToneMap {
        match t {
            ToneMapArg::None => ToneMap::None,
            ToneMapArg::Reinhard => ToneMap::Reinhard,
            ToneMapArg::Aces => ToneMap::Aces,
            ToneMapArg::Agx => ToneMap::Agx,
        }
    }
}

/// `on` or `off` (also true/false, yes/no, 1/0).
pub fn parse_on_off(s: &str) -> Result<bool, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "on" | "true" | "yes" | "1" => Ok(true),
        "off" | "false" | "no" | "0" => Ok(false),
        _ => Err(format!("'{s}' is neither on nor off")),
    }
}

/// `--pass NAME`: a diagnostic pass (docs/passes.md).
pub fn parse_pass(s: &str) -> Result<gloss::PassKind, String> {
    let name = s.trim().to_ascii_lowercase().replace('-', "_");
    gloss::PassKind::from_name(&name).ok_or_else(|| {
        let names: Vec<&str> = gloss::PassKind::ALL.iter().map(|p| p.name()).collect();
        format!("unknown pass '{s}' (one of {})", names.join(", "))
    })
}

/// `--samples N`: 1, 2, 4, 8 or 16.
pub fn parse_samples(s: &str) -> Result<u32, String> {
    match s.trim().parse::<u32>() {
        Ok(n) if [1, 2, 4, 8, 16].contains(&n) => Ok(n),
        _ => Err(format!("'{s}' is not a sample count: use 1, 2, 4, 8 or 16")),
    }
}

/// `--exposure STOPS`: a finite number within ±64.
pub fn parse_exposure(s: &str) -> Result<f32, String> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of stops"))?;
    if (-64.0..=64.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{s} is outside -64 to 64 stops"))
    }
}

/// `N,N,…`: exactly `n` finite numbers separated by commas (`what` names
/// them in the message).
fn numbers(s: &str, n: usize, what: &str) -> Result<Vec<f32>, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("'{s}' is not {what}"))?;
    if v.len() != n {
        return Err(format!("'{s}' is not {what}"));
    }
    Ok(v)
}

/// `--pixel X,Y`: a pixel's column and row (from the top left), whole numbers.
pub fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|t| t.trim().parse::<u32>().ok())
        .collect::<Option<_>>()
        .filter(|v: &Vec<u32>| v.len() == 2)
        .ok_or_else(|| format!("'{s}' is not a pixel X,Y (two whole numbers, column and row)"))?;
    Ok((v[0], v[1]))
}

/// `--eye`, `--target`, `--up`: `X,Y,Z` in world units.
pub fn parse_point(s: &str) -> Result<glam::Vec3, String> {
    let v = numbers(s, 3, "three numbers X,Y,Z")?;
    Ok(glam::Vec3::new(v[0], v[1], v[2]))
}

/// `--orbit AZIMUTH,ELEVATION`: degrees around from the front (+z, towards
/// +x) and above the horizontal (−90 to 90).
pub fn parse_orbit(s: &str) -> Result<(f32, f32), String> {
    let v = numbers(s, 2, "two numbers AZIMUTH,ELEVATION (degrees)")?;
    if !(-90.0..=90.0).contains(&v[1]) {
        return Err(format!("elevation {} is outside -90 to 90 degrees", v[1]));
    }
    Ok((v[0], v[1]))
}

/// `--fit F`: the share of the frame the model reaches, in (0, 1].
pub fn parse_fit(s: &str) -> Result<f32, String> {
    let v = numbers(s, 1, "a number in (0, 1]")?[0];
    if v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err(format!("{s} is not in (0, 1]"))
    }
}

/// `--fov DEG`: the vertical field of view, 1 to 170 degrees.
pub fn parse_fov(s: &str) -> Result<f32, String> {
    let v = numbers(s, 1, "a number of degrees")?[0];
    if (1.0..=170.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{s} is outside 1 to 170 degrees"))
    }
}

/// `--crease-angle DEG`: 0 to 180 degrees, as the scene file's `crease_angle`.
pub fn parse_crease(s: &str) -> Result<f32, String> {
    let v = numbers(s, 1, "a number of degrees")?[0];
    if (0.0..=180.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{s} is outside 0 to 180 degrees"))
    }
}

/// `--background R,G,B` or `R,G,B,A`: linear values ≥ 0, as the scene
/// file's `background` (alpha 1 when not given).
pub fn parse_background(s: &str) -> Result<[f32; 4], String> {
    let v = numbers(s, 3, "R,G,B").or_else(|_| numbers(s, 4, "R,G,B or R,G,B,A (linear, >= 0)"))?;
    if v.iter().any(|&x| x < 0.0) || v.get(3).is_some_and(|&a| a > 1.0) {
        return Err(format!("'{s}': colours are >= 0 and alpha is 0 to 1"));
    }
    Ok([v[0], v[1], v[2], v.get(3).copied().unwrap_or(1.0)])
}

/// `--view NAME`: one of the named views of [`gloss::Framing::VIEWS`].
pub fn parse_view(s: &str) -> Result<gloss::Framing, String> {
    gloss::Framing::view(s.trim()).ok_or_else(|| {
        let names: Vec<&str> = gloss::Framing::VIEWS.iter().map(|v| v.0).collect();
        format!("unknown view '{s}' (one of {})", names.join(", "))
    })
}

/// `--cull`: which faces every object drops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CullArg {
    /// Faces turned away from the camera.
    Back,
    /// Faces turned towards it.
    Front,
    /// None: both sides are drawn.
    None,
}

impl From<CullArg> for gloss::Cull {
    fn from(c: CullArg) -> gloss::Cull {
        match c {
            CullArg::Back => gloss::Cull::Back,
            CullArg::Front => gloss::Cull::Front,
            CullArg::None => gloss::Cull::None,
        }
    }
}

/// `--filter MODE`: a texture filter by its scene-file name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterArg {
    pub min: MinFilter,
    /// Set by `nearest` only.
    pub mag: Option<MagFilter>,
}

/// clap value parser of [`FilterArg`]: the names of the scene file's
/// `filter` key ([`gloss::scene_file::FILTERS`]), with "did you mean".
pub fn parse_filter(s: &str) -> Result<FilterArg, String> {
    gloss::scene_file::filter_from_name(s.trim())
        .map(|(min, mag)| FilterArg { min, mag })
        .map_err(|e| match e {
            gloss::Error::Invalid { message, .. } => message,
            other => other.to_string(),
        })
}

/// `--max-anisotropy N`: 1 to [`Sampler::MAX_ANISOTROPY`].
pub fn parse_anisotropy(s: &str) -> Result<f32, String> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if !(1.0..=Sampler::MAX_ANISOTROPY).contains(&v) {
        return Err(format!(
            "{v}: the maximum anisotropy must be between 1 and {}",
            Sampler::MAX_ANISOTROPY
        ));
    }
    Ok(v)
}

/// `--memory-limit SIZE`: bytes, or a number with a unit (`512MiB`,
/// `"1.5 GiB"`, `2GB`), as the scene file's `[render] memory_limit`.
pub fn parse_memory_limit(s: &str) -> Result<u64, String> {
    gloss::limit::parse_bytes(s)
}

/// `--max-texture-side N`: 1 to [`Texture::MAX_SIDE`].
pub fn parse_texture_side(s: &str) -> Result<u32, String> {
    let v: u64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a whole number"))?;
    if v == 0 || v > Texture::MAX_SIDE as u64 {
        return Err(format!(
            "{v}: a texture side limit must be between 1 and {}",
            Texture::MAX_SIDE
        ));
    }
    Ok(v as u32)
}

/// One item of `--modes flat,gouraud,phong`.
pub fn parse_mode(s: &str) -> Result<BenchMode, String> {
    let m = s.trim();
    BenchMode::from_name(&m.to_ascii_lowercase()).ok_or_else(|| {
        let known: Vec<&str> = BenchMode::ALL.iter().map(|m| m.name()).collect();
        format!(
            "unknown mode '{m}' (Gloss renders {} so far)",
            known.join(", ")
        )
    })
}

/// One item of `--tris 1k,100k,1M`.
pub fn parse_tris(s: &str) -> Result<BenchTris, String> {
    let t = s.trim();
    BenchTris::from_name(t).ok_or_else(|| {
        let known: Vec<&str> = BenchTris::EVERY.iter().map(|t| t.name()).collect();
        format!(
            "unknown triangle preset '{t}' (one of {})",
            known.join(", ")
        )
    })
}

/// One item of `--threads 1,2` (0 = one per core).
pub fn parse_threads(s: &str) -> Result<usize, String> {
    let t = s.trim();
    let n: usize = t
        .parse()
        .map_err(|_| format!("'{t}' is not a thread count"))?;
    let most = gloss::limit::MAX_THREADS;
    if n > most {
        return Err(format!("{n} threads: at most {most}"));
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(
            parse_size("800x600"),
            Ok(Size {
                width: 800,
                height: 600
            })
        );
        assert_eq!(
            parse_size("8X6"),
            Ok(Size {
                width: 8,
                height: 6
            })
        );
        assert!(parse_size("0x0").unwrap_err().contains("at least 1"));
        assert!(parse_size("100000x100000")
            .unwrap_err()
            .contains("largest side"));
        assert!(parse_size("99999999999999999999x1").is_err());
        assert!(parse_size("800").is_err());
        assert!(parse_size("-1x5").is_err());
    }

    #[test]
    fn texture_options() {
        assert_eq!(
            parse_filter("nearest"),
            Ok(FilterArg {
                min: MinFilter::Nearest,
                mag: Some(MagFilter::Nearest)
            })
        );
        assert_eq!(
            parse_filter("trilinear"),
            Ok(FilterArg {
                min: MinFilter::LinearMipmapLinear,
                mag: None
            })
        );
        let e = parse_filter("anisotropc").unwrap_err();
        assert!(e.contains("did you mean \"anisotropic\""), "{e}");
        assert_eq!(parse_anisotropy("8"), Ok(8.0));
        assert!(parse_anisotropy("0.5").is_err());
        assert!(parse_anisotropy("65").is_err());
        assert!(parse_anisotropy("NaN").is_err());
        assert_eq!(parse_texture_side("2048"), Ok(2048));
        assert!(parse_texture_side("0").is_err());
        assert!(parse_texture_side("70000").is_err());
    }

    #[test]
    fn list_items() {
        assert_eq!(parse_mode(" Phong"), Ok(BenchMode::Phong));
        assert!(parse_mode("bmup").unwrap_err().contains("bmup"));
        assert_eq!(parse_tris("1m"), Ok(BenchTris::M1));
        assert_eq!(parse_threads("2"), Ok(2));
        assert!(parse_threads("").is_err());
        assert!(parse_threads("two").is_err());
    }
}
