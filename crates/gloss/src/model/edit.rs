//! Whole-scene edits that the command line's overrides and the Python
//! package's keyword arguments share: one shading mode for every object,
//! one filter for every texture lookup, shadows on or off for every light
//! (the camera that frames everything is in `framing.rs`).

use super::{Light, Scene, Shading};
use crate::texture::{MagFilter, MinFilter};

impl Scene {
    /// Sets every object's shading mode. Returns how many objects have bump
    /// or normal maps that now have no effect (they act in Phong shading
    /// only), for a caller that warns about it.
    pub fn set_shading(&mut self, shading: Shading) -> usize {
        let mut unused = 0;
        for o in &mut self.objects {
            o.shading = shading;
            let mapped = o
                .materials
                .iter()
                .any(|m| m.bump.is_some() || m.normal_map.is_some());
            unused += usize::from(mapped && shading != Shading::Phong);
        }
        unused
    }

    /// Turns shadows on (`true`: every directional, point and spot light
    /// without shadow settings gets [`Shadow::default`](super::Shadow::default); the others keep
    /// theirs) or off (`false`: none casts). Returns how many lights can
    /// cast shadows (0: the override does nothing).
    pub fn set_shadows(&mut self, on: bool) -> usize {
        let mut n = 0;
        for l in &mut self.lights {
            let shadow = match l {
                Light::Directional { shadow, .. }
                | Light::Point { shadow, .. }
                | Light::Spot { shadow, .. } => shadow,
                Light::Ambient { .. } => continue,
            };
            n += 1;
            *shadow = if on {
                Some(shadow.unwrap_or_default())
            } else {
                None
            };
        }
        n
    }

    /// Sets the minification filter, the magnification filter and the
    /// largest anisotropy (each where given) of every texture lookup of every
    /// material: diffuse, specular, bump and normal maps, and reflected
    /// environments. Returns how many lookups there are (0: the scene has
    /// no textures, so the override does nothing).
    pub fn set_texture_filter(
        &mut self,
        min: Option<MinFilter>,
        mag: Option<MagFilter>,
        max_anisotropy: Option<f32>,
    ) -> usize {
        let mut n = 0;
        for o in &mut self.objects {
            for m in &mut o.materials {
                let maps = [&mut m.diffuse_map, &mut m.specular_map]
                    .into_iter()
                    .flatten()
                    .map(|t| &mut t.sampler);
                let bump = m.bump.as_mut().map(|b| &mut b.map.sampler);
                let normal = m.normal_map.as_mut().map(|b| &mut b.map.sampler);
                let env = m.reflection.as_mut().map(|r| &mut r.sampler);
                for sampler in maps.chain(bump).chain(normal).chain(env) {
                    if let Some(f) = min {
                        sampler.min = f;
                    }
                    if let Some(f) = mag {
                        sampler.mag = f;
                    }
                    if let Some(a) = max_anisotropy {
                        sampler.max_anisotropy = a;
                    }
                    n += 1;
                }
            }
        }
        n
    }
}
