//! Stage 6 — shading: the Phong lighting model (conventions §4) and the three ways
//! of spreading it over a surface (conventions §5).
//!
//! Input: a point, its unit normal, the viewer, a material and the lights, all
//! in world space. Output: linear RGB, split into the part a diffuse texture
//! multiplies (emission + ambient + diffuse) and the part it does not
//! (specular), so that constant and Gouraud shading can carry both terms.
//! Everything is f32 and branch-light; the same function serves the vertex
//! stage (Gouraud), the per-polygon pass (constant) and the pixel pass (Phong).

use glam::Vec3;

pub mod batch;
pub mod shadow;

use std::sync::Arc;

use crate::model::{Light, LightingModel, Material};
use shadow::ShadowMap;

/// A light made ready for shading: directions normalised, ambient lights summed apart.
#[derive(Clone, Copy, Debug)]
pub enum ShadeLight {
    /// A directional light (conventions §4).
    Directional {
        /// The unit vector L, towards the light (zero for a zero direction).
        to_light: Vec3,
        /// `Il`: linear RGB × intensity.
        color: Vec3,
    },
    /// A point light, as [`Light::Point`].
    Point {
        /// World position.
        position: Vec3,
        /// `Il`: linear RGB × intensity.
        color: Vec3,
        /// `[c, l, q]` of `1 / (c + l·d + q·d²)`.
        attenuation: [f32; 3],
    },
    /// A spot light, as [`Light::Spot`]: a point light times the cone's
    /// falloff.
    Spot {
        /// World position.
        position: Vec3,
        /// `Il`: linear RGB × intensity.
        color: Vec3,
        /// `[c, l, q]` of `1 / (c + l·d + q·d²)`.
        attenuation: [f32; 3],
        /// The unit axis the cone points along.
        axis: Vec3,
        /// cos of the outer half-angle, and 1 / (cos inner − cos outer).
        cos_outer: f32,
        inv_span: f32,
    },
}

/// The cone falloff of a spot light at a point whose direction from the
/// light makes cos θ = `cos` with the axis: smoothstep from the outer cone
/// (0) to the inner one (1), t²(3 − 2t) with t = clamp((cos θ − cos outer)
/// / (cos inner − cos outer), 0, 1) (conventions §4).
#[inline(always)]
pub fn spot_falloff(cos: f32, cos_outer: f32, inv_span: f32) -> f32 {
    let t = ((cos - cos_outer) * inv_span).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The lights of a scene, ready for [`lighting`].
#[derive(Clone, Debug, Default)]
pub struct LightSet {
    /// `Ia`: the sum of the ambient lights.
    pub ambient: Vec3,
    /// The directional, point and spot lights, in scene order.
    pub lights: Vec<ShadeLight>,
    /// `shadows[i]`: the shadow map of `lights[i]`, if it casts shadows.
    pub shadows: Vec<Option<Arc<ShadowMap>>>,
}

impl LightSet {
    /// The scene's lights: ambient ones summed into `ambient`, the others
    /// made ready in order, with `maps[i]` the shadow map of `lights[i]`
    /// (missing entries: no shadows).
    pub fn with_shadows(lights: &[Light], maps: &[Option<Arc<ShadowMap>>]) -> LightSet {
        let mut set = LightSet::default();
        for (i, l) in lights.iter().enumerate() {
            if !matches!(l, Light::Ambient { .. }) {
                set.shadows.push(maps.get(i).cloned().flatten());
            }
            match *l {
                Light::Ambient { color } => set.ambient += color,
                Light::Directional {
                    direction, color, ..
                } => set.lights.push(ShadeLight::Directional {
                    to_light: (-direction).normalize_or_zero(),
                    color,
                }),
                Light::Point {
                    position,
                    color,
                    attenuation,
                    ..
                } => set.lights.push(ShadeLight::Point {
                    position,
                    color,
                    attenuation,
                }),
                Light::Spot {
                    position,
                    direction,
                    color,
                    attenuation,
                    inner_deg,
                    outer_deg,
                    ..
                } => {
                    // In f64, then f32: the cone's two cosines.
                    let (ci, co) = (
                        crate::math::cos((inner_deg as f64).to_radians()),
                        crate::math::cos((outer_deg as f64).to_radians()),
                    );
                    set.lights.push(ShadeLight::Spot {
                        position,
                        color,
                        attenuation,
                        axis: direction.normalize_or_zero(),
                        cos_outer: co as f32,
                        inv_span: (1.0 / (ci - co).max(1e-9)) as f32,
                    })
                }
            }
        }
        set
    }
}

/// Where the viewer is: a point (perspective) or a direction (orthographic,
/// the eye at infinity, so V is the same for every point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viewer {
    /// The eye point E (perspective).
    At(Vec3),
    /// Unit vector from the scene towards the viewer.
    Towards(Vec3),
}

impl Viewer {
    /// The same viewer in another frame: `to_from_here` maps this viewer's
    /// frame to the new one (the eye as a point, the direction as a vector,
    /// renormalised). The renderer keeps the world viewer for lighting and
    /// an object-space one for two-part mappings.
    #[inline]
    pub fn transformed(&self, to_from_here: glam::Mat4) -> Viewer {
        match *self {
            Viewer::At(e) => Viewer::At(to_from_here.transform_point3(e)),
            Viewer::Towards(d) => {
                Viewer::Towards(to_from_here.transform_vector3(d).normalize_or_zero())
            }
        }
    }

    /// V at `p`: normalize(E − p), or the fixed direction (orthographic).
    #[inline(always)]
    pub fn v(&self, p: Vec3) -> Vec3 {
        match *self {
            Viewer::At(e) => (e - p).normalize_or_zero(),
            Viewer::Towards(d) => d,
        }
    }
}

/// The two halves of the lighting model at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lit {
    /// `ke + ka⊙Ia + Σ att·Il⊙kd·max(N·L, 0)` — what a diffuse texture multiplies.
    pub diffuse: Vec3,
    /// `Σ att·Il·ks·max(R·V, 0)^n·step(N·L)`.
    pub specular: Vec3,
}

impl Lit {
    /// D + S: the colour without textures.
    #[inline(always)]
    pub fn total(&self) -> Vec3 {
        self.diffuse + self.specular
    }
}

/// L and att of a light at `position` seen from `p`: the unit vector
/// towards it and 1 / (c + l·d + q·d²) (exactly 1/c when l = q = 0).
#[inline(always)]
fn towards_point(p: Vec3, position: Vec3, [c, lin, q]: [f32; 3]) -> (Vec3, f32) {
    let d = position - p;
    let dist = d.length();
    let att = if lin == 0.0 && q == 0.0 {
        1.0 / c
    } else {
        1.0 / (c + lin * dist + q * dist * dist)
    };
    (d / dist, att)
}

/// One light's share of [`lighting`] at a point (conventions §4): what a
/// pixel trace shows term by term, and what [`lighting`] sums.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightTerm {
    /// L: the unit vector towards the light.
    pub l: Vec3,
    /// att: 1 / (c + l·d + q·d²) of a point or spot light (1 for a
    /// directional one).
    pub attenuation: f32,
    /// The spot cone's falloff (1 for other lights).
    pub cone: f32,
    /// N·L.
    pub n_dot_l: f32,
    /// The fraction of the light the shadow map lets through (1 without
    /// one; not looked up where N·L ≤ 0).
    pub visibility: f32,
    /// Il as it reaches the point: colour × att × cone × visibility.
    pub il: Vec3,
    /// R = 2(N·L)N − L (Phong) or H = normalize(L + V) (Blinn); zero
    /// where N·L ≤ 0.
    pub r_or_h: Vec3,
    /// R·V (Phong) or N·H (Blinn); 0 where N·L ≤ 0.
    pub s: f32,
    /// Il·max(N·L, 0): what kd multiplies.
    pub diffuse: Vec3,
    /// Il·max(s, 0)^n·step(N·L): what ks multiplies.
    pub specular: Vec3,
}

/// [`LightTerm`] of `light` (with its shadow map) at point `p`, unit
/// normal `n`, towards the viewer `v`.
#[inline(always)]
pub fn light_term(
    p: Vec3,
    n: Vec3,
    v: Vec3,
    m: &Material,
    light: &ShadeLight,
    shadow: Option<&ShadowMap>,
) -> LightTerm {
    // L, the light's colour Il and the attenuation att.
    let (l, il, attenuation, cone) = match *light {
        ShadeLight::Directional { to_light, color } => (to_light, color, 1.0, 1.0),
        ShadeLight::Point {
            position,
            color,
            attenuation,
        } => {
            let (l, att) = towards_point(p, position, attenuation);
            (l, color * att, att, 1.0)
        }
        ShadeLight::Spot {
            position,
            color,
            attenuation,
            axis,
            cos_outer,
            inv_span,
        } => {
            let (l, att) = towards_point(p, position, attenuation);
            let cone = spot_falloff(-l.dot(axis), cos_outer, inv_span);
            (l, color * (att * cone), att, cone)
        }
    };
    let n_dot_l = n.dot(l);
    let mut t = LightTerm {
        l,
        attenuation,
        cone,
        n_dot_l,
        visibility: 1.0,
        il,
        ..LightTerm::default()
    };
    if n_dot_l > 0.0 {
        // The fraction of the light that reaches p (conventions §4, "Shadows").
        if let Some(map) = shadow {
            t.visibility = map.visibility(p, n);
            t.il = il * t.visibility;
        }
        t.diffuse = t.il * n_dot_l;
        // The specular term only where the light reaches the surface: step(N·L).
        (t.r_or_h, t.s) = match m.model {
            // R = 2 (N·L) N − L.
            LightingModel::Phong => {
                let r = 2.0 * n_dot_l * n - l;
                (r, r.dot(v))
            }
            // H = normalize(L + V).
            LightingModel::Blinn => {
                let h = (l + v).normalize_or_zero();
                (h, n.dot(h))
            }
        };
        if t.s > 0.0 {
            t.specular = t.il * crate::math::powf(t.s, m.shininess);
        }
    }
    t
}

/// Evaluates conventions §4 at point `p` with unit normal `n`: the sum of
/// each light's [`light_term`], in scene order.
///
/// Emission is part of `diffuse`: a diffuse texture tints it with the ambient
/// and diffuse terms (OpenGL's modulate with a separate specular colour).
#[inline]
pub fn lighting(p: Vec3, n: Vec3, viewer: &Viewer, m: &Material, lights: &LightSet) -> Lit {
    lighting_told(p, n, viewer, m, lights, |_, _| {})
}

/// [`lighting`], handing each light's term to `told` (with the light's
/// place in `lights.lights`) as it is summed: what a pixel trace shows.
#[inline(always)]
pub fn lighting_told(
    p: Vec3,
    n: Vec3,
    viewer: &Viewer,
    m: &Material,
    lights: &LightSet,
    mut told: impl FnMut(usize, &LightTerm),
) -> Lit {
    let v = viewer.v(p);
    let mut diff = Vec3::ZERO;
    let mut spec = Vec3::ZERO;
    for (k, (light, shadow)) in lights.lights.iter().zip(&lights.shadows).enumerate() {
        let t = light_term(p, n, v, m, light, shadow.as_deref());
        told(k, &t);
        if t.n_dot_l > 0.0 {
            diff += t.diffuse;
            if t.s > 0.0 {
                spec += t.specular;
            }
        }
    }
    lit_of(m, lights.ambient, diff, spec)
}

/// The model's two halves from the sums of the lights' terms:
/// D = ke + ka⊙Ia + kd⊙Σ diffuse, S = ks⊙Σ specular.
#[inline(always)]
fn lit_of(m: &Material, ambient: Vec3, diff: Vec3, spec: Vec3) -> Lit {
    Lit {
        diffuse: m.emission + m.ka * ambient + m.kd * diff,
        specular: m.ks * spec,
    }
}
