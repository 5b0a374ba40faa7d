//! One lookup told step by step (docs/trace.md, "Textures"): the level of
//! detail, the levels and their weights, the texels and their bilinear
//! weights, the anisotropic probes or the EWA ellipse — from the same
//! plans the filters follow ([`LevelPick`], [`bilinear_taps`],
//! [`aniso_plan`], [`ewa_plan`]) — and the filtered colour, which is
//! [`Texture::sample_tc`]'s own.

use glam::Vec2;

use super::aniso::{aniso_plan, ewa_levels, ewa_plan};
use super::sampler::{
    bilinear_taps, lod, nearest_index, scale_factors_sq, BilinearTaps, LevelPick,
};
use super::{MinFilter, Sampler, TexCoord, Texture};

/// A lookup of [`Texture::explain`].
#[derive(Clone, Debug, PartialEq)]
pub struct Lookup {
    /// The coordinate and its screen derivatives.
    pub tc: TexCoord,
    /// ρ_x, ρ_y: level-0 texels per pixel along screen x and y.
    pub rho: (f32, f32),
    /// λ = log2 max(ρ_x, ρ_y) + bias.
    pub lambda: f32,
    /// Which filter ran: "magnification (linear)", "linear_mipmap_linear", …
    pub filter: &'static str,
    /// The levels read, with their weights (summing to 1) and, for
    /// nearest and bilinear reads, their texels.
    pub levels: Vec<LevelRead>,
    /// The anisotropic filter's probes: (count, λ′ of each, where they look).
    pub probes: Option<(u32, f32, Vec<Vec2>)>,
    /// The EWA ellipse: major and minor axes in level-0 texels, and ℓ.
    pub ellipse: Option<(Vec2, Vec2, f32)>,
    /// The filtered RGBA (linear).
    pub color: [f32; 4],
}

/// One level a lookup reads.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelRead {
    /// The level, its size, and its weight in the result.
    pub level: usize,
    /// Its size in texels.
    pub size: (u32, u32),
    /// Its weight.
    pub weight: f32,
    /// (column, row, weight, texel) of each texel read (empty for the
    /// anisotropic probes and the EWA ellipse, which read many).
    pub texels: Vec<(u32, u32, f32, [f32; 4])>,
}

impl Texture {
    /// The lookup [`Texture::sample_tc`] makes at `tc`, told step by step;
    /// its `color` is that lookup's result, bit for bit.
    pub fn explain(&self, sampler: Sampler, tc: &TexCoord) -> Lookup {
        let (rx, ry) = scale_factors_sq(tc, self.width(), self.height());
        let lambda = lod(tc, self.width(), self.height(), sampler.lod_bias);
        let q = self.levels() - 1;
        let mut out = Lookup {
            tc: *tc,
            rho: (rx.sqrt(), ry.sqrt()),
            lambda,
            filter: filter_name(&sampler, lambda),
            levels: Vec::new(),
            probes: None,
            ellipse: None,
            color: self.sample_tc(sampler, tc),
        };
        let minifies = !(lambda.is_nan() || lambda <= 0.0 || lambda == f32::INFINITY);
        match sampler.min {
            MinFilter::Anisotropic if minifies => {
                if let Some(plan) = aniso_plan(self, &sampler, tc) {
                    let at = (0..plan.count).map(|i| plan.probe(tc.uv, i)).collect();
                    out.probes = Some((plan.count, plan.lambda, at));
                    // Each probe is trilinear at λ′ clamped to [0, q].
                    let l = plan.lambda.clamp(0.0, q as f32);
                    let pick = LevelPick::of(&trilinear(), q, l);
                    out.levels = self.reads(&sampler, tc.uv, pick, false);
                    return out;
                }
            }
            MinFilter::Ewa if minifies => {
                if let Some(plan) = ewa_plan(self, &sampler, tc) {
                    out.ellipse = Some((plan.a, plan.b, plan.ell));
                    let (k0, k1, f) = ewa_levels(plan.ell, q);
                    let read = |k: usize, weight: f32| LevelRead {
                        level: k,
                        size: self.size_of(k),
                        weight,
                        texels: Vec::new(),
                    };
                    out.levels = match f > 0.0 {
                        true => vec![read(k0, 1.0 - f), read(k1, f)],
                        false => vec![read(k0, 1.0)],
                    };
                    return out;
                }
            }
            _ => {}
        }
        let pick = LevelPick::of(&sampler, q, lambda);
        out.levels = self.reads(&sampler, tc.uv, pick, true);
        out
    }

    /// The levels of one nearest / bilinear / blended pick, with the
    /// texels each reads when `texels`.
    fn reads(&self, s: &Sampler, uv: Vec2, p: LevelPick, texels: bool) -> Vec<LevelRead> {
        let one = |k: usize, weight: f32| {
            let l = &self.all_levels()[k];
            let texels = match (texels, p.linear) {
                (false, _) => Vec::new(),
                (true, true) => {
                    let BilinearTaps { i, j, a, b } = bilinear_taps(l, s, uv);
                    vec![
                        (i.0, j.0, (1.0 - a) * (1.0 - b), l.texel(i.0, j.0)),
                        (i.1, j.0, a * (1.0 - b), l.texel(i.1, j.0)),
                        (i.0, j.1, (1.0 - a) * b, l.texel(i.0, j.1)),
                        (i.1, j.1, a * b, l.texel(i.1, j.1)),
                    ]
                }
                (true, false) => {
                    let (i, j) = nearest_index(l, s, uv);
                    vec![(i, j, 1.0, l.texel(i, j))]
                }
            };
            LevelRead {
                level: k,
                size: self.size_of(k),
                weight,
                texels,
            }
        };
        match p.blend && p.b != p.a {
            true => vec![one(p.a, 1.0 - p.f), one(p.b, p.f)],
            false => vec![one(p.a, 1.0)],
        }
    }

    fn size_of(&self, k: usize) -> (u32, u32) {
        let l = &self.all_levels()[k];
        (l.width(), l.height())
    }
}

/// The sampler a probe of the anisotropic filter reads with.
fn trilinear() -> Sampler {
    Sampler {
        min: MinFilter::LinearMipmapLinear,
        ..Sampler::default()
    }
}

/// The filter that runs at λ, as the scene file names it.
fn filter_name(s: &Sampler, lambda: f32) -> &'static str {
    if lambda.is_nan() || lambda <= 0.0 {
        return match s.mag {
            super::MagFilter::Nearest => "magnification (nearest)",
            super::MagFilter::Linear => "magnification (linear)",
        };
    }
    match s.min {
        MinFilter::Nearest => "nearest",
        MinFilter::Linear => "linear",
        MinFilter::NearestMipmapNearest => "nearest_mipmap_nearest",
        MinFilter::LinearMipmapNearest => "linear_mipmap_nearest",
        MinFilter::NearestMipmapLinear => "nearest_mipmap_linear",
        MinFilter::LinearMipmapLinear => "linear_mipmap_linear",
        MinFilter::Anisotropic => "anisotropic",
        MinFilter::Ewa => "ewa",
    }
}
