//! What a light's shadows are made of (conventions §4, "Shadows"): plain
//! settings; the renderer turns them into shadow maps.

use glam::Vec3;

/// How a shadow map is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ShadowFilter {
    /// The nearest texel only: a hard edge, stepped at the map's texels.
    Hard,
    /// Percentage-closer filtering: the fraction of a `kernel` × `kernel`
    /// texel box, bilinearly weighted, that the light reaches.
    #[default]
    Pcf,
}

/// A light's shadow settings (the scene file's `shadows = true` and its
/// `shadow_*` keys). The biases are in texels of the map at the receiver:
/// a point is in shadow where the map holds something nearer to the light
/// than the receiver by more than `texel × (bias + slope_bias × tan θ)`,
/// θ the angle between the surface normal and the light's ray
/// (conventions §4, "Shadows").
///
/// ```
/// use gloss::{Light, Shadow, ShadowFilter};
/// use glam::Vec3;
///
/// let sun = Light::Directional {
///     direction: Vec3::new(0.3, -1.0, -0.2),
///     color: Vec3::ONE,
///     shadow: Some(Shadow { filter: ShadowFilter::Hard, ..Shadow::default() }),
/// };
/// assert!(matches!(sun, Light::Directional { shadow: Some(s), .. } if s.kernel == 3));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shadow {
    /// Constant depth bias, texels (default 1).
    pub bias: f32,
    /// Slope-scaled depth bias, texels per unit of tan θ (default 1; tan θ
    /// is taken at most [`Shadow::MAX_SLOPE`]).
    pub slope_bias: f32,
    /// Hard or percentage-closer (default PCF).
    pub filter: ShadowFilter,
    /// Side of the PCF box in texels, odd, 1 to [`Shadow::MAX_KERNEL`]
    /// (default 3); the hard filter ignores it.
    pub kernel: u32,
    /// Texels per side of the map (of each of a cube map's six faces for
    /// point and spot lights); 0 (the default) takes
    /// [`Shadow::DEFAULT_RESOLUTION`] or [`Shadow::DEFAULT_CUBE_RESOLUTION`].
    pub resolution: u32,
    /// For a directional light, the world box (min, max) the map covers
    /// across the light; `None` (the default) fits the map to the bounds of
    /// every object. Shadows are cast by everything between the light and
    /// the box, whatever this box.
    pub bounds: Option<(Vec3, Vec3)>,
}

impl Shadow {
    /// Largest PCF box side.
    pub const MAX_KERNEL: u32 = 15;
    /// The largest tan θ the biases and the receiver plane take (θ ≈ 89.4°):
    /// beyond it a surface is lit edge-on and its light is next to nothing.
    pub const MAX_SLOPE: f32 = 100.0;
    /// A directional light's map side when `resolution` is 0.
    pub const DEFAULT_RESOLUTION: u32 = 2048;
    /// A point or spot light's face side when `resolution` is 0.
    pub const DEFAULT_CUBE_RESOLUTION: u32 = 1024;

    /// The map side for a directional light (`cube` false) or a cube face.
    pub fn resolution_or_default(&self, cube: bool) -> u32 {
        match (self.resolution, cube) {
            (0, false) => Shadow::DEFAULT_RESOLUTION,
            (0, true) => Shadow::DEFAULT_CUBE_RESOLUTION,
            (r, _) => r,
        }
    }
}

impl Default for Shadow {
    fn default() -> Shadow {
        Shadow {
            bias: 1.0,
            slope_bias: 1.0,
            filter: ShadowFilter::Pcf,
            kernel: 3,
            resolution: 0,
            bounds: None,
        }
    }
}
