//! Stage 1 — the scene: plain data that says what to draw.
//!
//! Input: a scene file ([`file`](mod@file)), the library API, or (later) Python.
//! Output: a [`Scene`] — render settings, a camera, lights and objects — that
//! the renderer reads and never changes. Nothing here knows how a frame is
//! made; every value is already validated (sizes non-zero, finite numbers), so
//! the stages downstream need no checks of their own.

mod default;
mod diagnose;
mod edit;
mod framing;
mod shadow;

pub use crate::color::Encoding;
use crate::color::{DisplayTransform, ToneMap};
pub use crate::geometry::normals::{NormalOptions, NormalSource};
pub use default::default_scene;
pub use framing::Framing;
pub use shadow::{Shadow, ShadowFilter};

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use crate::geometry::Mesh;
use crate::mapping::TwoPart;
use crate::texture::env::Environment;
use crate::texture::{Sampler, Texture};

/// How the Phong lighting model is evaluated over a surface (conventions §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Shading {
    /// Once per polygon, at the average of its vertices, with its Newell normal.
    Constant,
    /// Per vertex with the vertex normal; colours interpolated.
    Gouraud,
    /// Per pixel with the interpolated, re-normalised normal.
    #[default]
    Phong,
}

/// The specular term of the lighting model (conventions §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum LightingModel {
    /// `ks · max(R·V, 0)^n`, R the reflected light direction.
    #[default]
    Phong,
    /// `ks · max(N·H, 0)^n`, H the half vector of L and V.
    Blinn,
}

/// Which faces are dropped before rasterisation (conventions §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Cull {
    /// Drop faces that are clockwise on screen.
    #[default]
    Back,
    /// Drop faces that are counter-clockwise on screen.
    Front,
    /// Draw both; a back face is lit with its normal flipped (two-sided).
    None,
}

/// How attributes are interpolated across a triangle (conventions §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Interpolation {
    /// Perspective-correct: a/w and 1/w are linear in screen space.
    #[default]
    Perspective,
    /// Plain screen-space linear interpolation (the lecture's formulas).
    Screen,
}

/// Frame-wide settings. The default is 800 × 600 on a near-black
/// background, sRGB output, one bounce.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Frame width in pixels, 1 to [`MAX_FRAME_SIDE`](crate::limit::MAX_FRAME_SIDE).
    pub width: u32,
    /// Frame height in pixels, 1 to [`MAX_FRAME_SIDE`](crate::limit::MAX_FRAME_SIDE).
    pub height: u32,
    /// Linear RGBA written where nothing is drawn.
    pub background: [f32; 4],
    /// Worker threads for the caller to give [`Renderer::new`](crate::Renderer::new)
    /// (the scene file's `threads`); 0 = one per core. The renderer does not read it.
    pub threads: usize,
    /// How the frame is to be written to 8 bits (the scene file's `encoding`),
    /// for the caller to pass to [`Framebuffer::to_rgba8`](crate::Framebuffer::to_rgba8)
    /// or [`output::save`](crate::output::save); the renderer does not read it.
    pub encoding: Encoding,
    /// Stops of exposure before the tone curve (the scene file's `exposure`,
    /// default 0); for 8-bit output, like `encoding` ([`RenderSettings::display`]).
    pub exposure: f32,
    /// The tone curve of 8-bit output (`tone_map`, default none).
    pub tone_map: ToneMap,
    /// Whether EXR and HDR output are exposed and tone-mapped too
    /// (`tone_map_floats`, default false: they stay the linear frame).
    pub tone_map_floats: bool,
    /// Multisampling: coverage and depth per sample at the standard
    /// positions of 1, 2, 4, 8 or 16 samples, shading once per pixel and
    /// triangle (the scene file's `samples`; conventions §2). 0 (the
    /// default) means "not chosen": the renderer then takes 1, while
    /// `gloss render` and `gloss.render` take 4 ([`RenderSettings::DEFAULT_PICTURE_SAMPLES`]).
    pub samples: u32,
    /// Supersampling: the frame is rendered k×k times larger and each block
    /// of k×k pixels averaged in linear light (the scene file's
    /// `supersample`, 1 – 8, default 1 = off); the exact anti-aliasing
    /// reference (conventions §2).
    pub supersample: u32,
    /// Drawn where nothing else is, looked up along each pixel's view ray
    /// (instead of the flat `background`; its alpha is 1).
    pub environment: Option<Arc<Environment>>,
    /// Environment maps made from the scene ([`EnvSource::Scene`]): how many
    /// times reflections of reflections are rendered; 1 (the default) makes
    /// each map once, with the other reflective objects in it unreflecting.
    pub bounces: u32,
    /// How blended surfaces are ordered (the scene file's `blend_order`,
    /// default by object; conventions §2, "Blending").
    pub blend_order: BlendOrder,
}

/// The order translucent surfaces are blended in (conventions §2, "Blending").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum BlendOrder {
    /// Objects back to front by their bounds' centres; within an object the
    /// nearest surface of each sample.
    #[default]
    Objects,
    /// Every blended triangle back to front by its centroid, each over the
    /// ones behind it (an object's far side shows through its near side);
    /// slower: one pass per triangle and tile.
    Triangles,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 800,
            height: 600,
            background: [0.05, 0.05, 0.06, 1.0],
            threads: 0,
            encoding: Encoding::Srgb,
            exposure: 0.0,
            tone_map: ToneMap::None,
            tone_map_floats: false,
            samples: 0,
            supersample: 1,
            environment: None,
            bounces: 1,
            blend_order: BlendOrder::Objects,
        }
    }
}

impl RenderSettings {
    /// The sample count of `gloss render` and `gloss.render` when the scene
    /// does not choose one: the anti-aliased picture people expect.
    pub const DEFAULT_PICTURE_SAMPLES: u32 = 4;

    /// The sample count the renderer uses: `samples`, or 1 when it is 0.
    pub fn samples_or_one(&self) -> u32 {
        self.samples.max(1)
    }

    /// How this scene's frame becomes display values: `exposure`,
    /// `tone_map` and `encoding` (and `tone_map_floats`), for
    /// [`Framebuffer::to_rgba8`](crate::Framebuffer::to_rgba8) and
    /// [`output::save`](crate::output::save).
    pub fn display(&self) -> DisplayTransform {
        DisplayTransform {
            exposure: self.exposure,
            tone_map: self.tone_map,
            encoding: self.encoding,
            floats_too: self.tone_map_floats,
        }
    }
}

/// The camera's projection (conventions §1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// A pinhole camera at `eye`.
    Perspective {
        /// Vertical field of view in degrees, in (0, 180).
        fov_y_deg: f32,
    },
    /// Parallel projection; the eye is at infinity along `eye − target`.
    Orthographic {
        /// Vertical extent of the view in world units, > 0 (the horizontal
        /// one is `height · width / height` of the frame).
        height: f32,
    },
}

/// A look-at camera (conventions §1), in world space. The default looks
/// from (0, 1, 5) at the origin, +y up, 45° field of view, near 0.1, far 100.
///
/// ```
/// use gloss::{Camera, Projection};
/// use glam::{Vec3, Vec4};
///
/// let camera = Camera {
///     eye: Vec3::new(0.0, 0.0, 5.0),
///     target: Vec3::ZERO,
///     projection: Projection::Perspective { fov_y_deg: 90.0 },
///     near: 1.0,
///     far: 10.0,
///     ..Camera::default()
/// };
/// // The camera looks along −z of the view frame: the target is 5 in front.
/// let target = camera.view_from_world() * Vec4::new(0.0, 0.0, 0.0, 1.0);
/// assert!((target - Vec4::new(0.0, 0.0, -5.0, 1.0)).length() < 1e-6);
/// // A point on the near plane lands at NDC z = −1 (depth 0), the far plane at +1.
/// let clip = camera.clip_from_view(1.0);
/// let near = clip * Vec4::new(0.0, 0.0, -1.0, 1.0);
/// let far = clip * Vec4::new(0.0, 0.0, -10.0, 1.0);
/// assert!((near.z / near.w + 1.0).abs() < 1e-6 && (far.z / far.w - 1.0).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The eye point, world space.
    pub eye: Vec3,
    /// The point looked at; must differ from `eye`.
    pub target: Vec3,
    /// The up direction (need not be unit, must not be along `target − eye`).
    pub up: Vec3,
    /// Perspective or orthographic, with its extent.
    pub projection: Projection,
    /// Distance from the eye to the near clipping plane along the view
    /// direction: > 0 for a perspective camera, any value for an orthographic one.
    pub near: f32,
    /// Distance to the far clipping plane; must be greater than `near`.
    pub far: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 1.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 45.0 },
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// `view_from_world`: the OpenGL look-at matrix (camera looks along −z).
    pub fn view_from_world(&self) -> Mat4 {
        let f = (self.target - self.eye).normalize();
        let s = f.cross(self.up).normalize();
        let u = s.cross(f);
        Mat4::from_cols(
            glam::Vec4::new(s.x, u.x, -f.x, 0.0),
            glam::Vec4::new(s.y, u.y, -f.y, 0.0),
            glam::Vec4::new(s.z, u.z, -f.z, 0.0),
            glam::Vec4::new(-s.dot(self.eye), -u.dot(self.eye), f.dot(self.eye), 1.0),
        )
    }

    /// `clip_from_view`: the OpenGL projection matrix for `aspect` = width / height.
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        let (n, f) = (self.near, self.far);
        match self.projection {
            Projection::Perspective { fov_y_deg } => {
                let t = 1.0 / crate::math::tan(fov_y_deg.to_radians() * 0.5);
                Mat4::from_cols(
                    glam::Vec4::new(t / aspect, 0.0, 0.0, 0.0),
                    glam::Vec4::new(0.0, t, 0.0, 0.0),
                    glam::Vec4::new(0.0, 0.0, (f + n) / (n - f), -1.0),
                    glam::Vec4::new(0.0, 0.0, 2.0 * f * n / (n - f), 0.0),
                )
            }
            Projection::Orthographic { height } => {
                let h = height * 0.5;
                let w = h * aspect;
                Mat4::from_cols(
                    glam::Vec4::new(1.0 / w, 0.0, 0.0, 0.0),
                    glam::Vec4::new(0.0, 1.0 / h, 0.0, 0.0),
                    glam::Vec4::new(0.0, 0.0, 2.0 / (n - f), 0.0),
                    glam::Vec4::new(0.0, 0.0, (f + n) / (n - f), 1.0),
                )
            }
        }
    }
}

/// A light source; `color` is already multiplied by the intensity (conventions §4: `Il`).
///
/// ```
/// use gloss::Light;
/// use glam::Vec3;
///
/// let lights = [
///     Light::Ambient { color: Vec3::splat(0.1) },
///     // Sunlight travelling down and away from the viewer.
///     Light::Directional { direction: Vec3::new(0.0, -1.0, -1.0), color: Vec3::ONE, shadow: None },
///     // A lamp whose light falls off as 1 / (1 + 0.1·d²), casting shadows.
///     Light::Point {
///         position: Vec3::new(0.0, 3.0, 0.0),
///         color: Vec3::new(1.0, 0.9, 0.8) * 2.0,
///         attenuation: [1.0, 0.0, 0.1],
///         shadow: Some(gloss::Shadow::default()),
///     },
/// ];
/// assert!(matches!(lights[2], Light::Point { attenuation: [c, _, _], .. } if c == 1.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Adds `color` to the ambient light `Ia`.
    Ambient {
        /// Linear RGB × intensity.
        color: Vec3,
    },
    /// Light travelling along `direction` (world space, need not be unit).
    Directional {
        /// The way the light travels (L = normalize(−direction)).
        direction: Vec3,
        /// Linear RGB × intensity.
        color: Vec3,
        /// Shadows from an orthographic shadow map, or none.
        shadow: Option<Shadow>,
    },
    /// A point light with attenuation `1 / (c + l·d + q·d²)`.
    Point {
        /// World position.
        position: Vec3,
        /// Linear RGB × intensity.
        color: Vec3,
        /// `[c, l, q]`, d the distance in world units; `[1, 0, 0]` is none.
        attenuation: [f32; 3],
        /// Shadows from a cube shadow map around the light, or none.
        shadow: Option<Shadow>,
    },
    /// A spot light: a point light whose light falls off from the cone of
    /// half-angle `inner_deg` around `direction` to nothing at
    /// `outer_deg` (conventions §4, "Spot lights").
    Spot {
        /// World position.
        position: Vec3,
        /// The way the cone points (world space, need not be unit).
        direction: Vec3,
        /// Linear RGB × intensity.
        color: Vec3,
        /// `[c, l, q]` as for [`Light::Point`].
        attenuation: [f32; 3],
        /// Half-angle of the full-strength cone, degrees, 0 ≤ inner < outer.
        inner_deg: f32,
        /// Half-angle where the light ends, degrees, ≤ 90.
        outer_deg: f32,
        /// Shadows as a point light's, or none.
        shadow: Option<Shadow>,
    },
}

/// The coefficients of the Phong model (conventions §4) for one surface.
/// Colours are linear RGB. The default is grey plastic: ka = 0.1, kd = 0.7,
/// ks = 0.3, n = 32, no emission, Phong highlights, no maps.
///
/// ```
/// use gloss::{LightingModel, Material};
/// use glam::Vec3;
///
/// let red = Material {
///     name: "red".into(),
///     kd: Vec3::new(0.8, 0.1, 0.1),
///     shininess: 64.0,
///     model: LightingModel::Blinn,
///     ..Material::default()
/// };
/// assert_eq!(red.ks, Vec3::splat(0.3));
/// assert!(red.diffuse_map.is_none() && red.reflection.is_none());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// A label (an MTL's `newmtl`, a glTF material's or the scene object's
    /// name); the renderer does not read it.
    pub name: String,
    /// Ambient reflectance ka, multiplies `Ia`.
    pub ka: Vec3,
    /// Diffuse reflectance kd.
    pub kd: Vec3,
    /// Specular reflectance ks.
    pub ks: Vec3,
    /// The specular exponent n.
    pub shininess: f32,
    /// Emitted light ke, added unlit (part of the diffuse half, conventions §5).
    pub emission: Vec3,
    /// Phong's R·V or Blinn's N·H highlight.
    pub model: LightingModel,
    /// Multiplies the diffuse half of the lighting (emission + ambient +
    /// diffuse) per pixel in every shading mode (conventions §5): `map_Kd`, the
    /// scene's `texture`.
    pub diffuse_map: Option<TextureMap>,
    /// Multiplies the specular term per pixel (`map_Ks`): its RGB scales ks.
    pub specular_map: Option<TextureMap>,
    /// Linear RGB a mapped texture gives where its two-part mapping finds no
    /// point on the intermediate surface (conventions §7).
    pub miss_color: Vec3,
    /// A height map that tilts the shading normal (conventions §9, Blinn).
    pub bump: Option<BumpMap>,
    /// A tangent-space normal map (conventions §9).
    pub normal_map: Option<NormalMap>,
    /// An environment reflected along the view ray's mirror direction
    /// (conventions §10).
    pub reflection: Option<Reflection>,
    /// Opacity α in [0, 1] (MTL `d`, 1 − `Tr`; glTF base colour alpha),
    /// multiplied by the diffuse map's alpha where there is one; read only
    /// by [`AlphaMode::Mask`] and [`AlphaMode::Blend`] (default 1).
    pub alpha: f32,
    /// Whether α cuts the surface out (default opaque: α is ignored).
    pub alpha_mode: AlphaMode,
}

/// What a material's opacity does (conventions §2, "Alpha masks").
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AlphaMode {
    /// α is ignored: the surface is drawn wherever it covers.
    #[default]
    Opaque,
    /// Cut-out: a sample is drawn only where α ≥ `cutoff`, α evaluated at
    /// the sample itself, so with multisampling a mask's edge is
    /// anti-aliased like a triangle's (glTF `MASK`, `alphaCutoff`).
    Mask {
        /// The threshold in [0, 1] (glTF's default 0.5).
        cutoff: f32,
    },
    /// Translucent: drawn after the opaque surfaces, over them, with weight
    /// α (conventions §2, "Blending"): objects back to front, the depth
    /// test against the opaque surfaces on and no depth written (glTF
    /// `BLEND`).
    Blend,
}

/// Bump mapping (conventions §9): the height h is the red channel of `map` (a
/// data texture: linear), filtered at the pixel's level of detail; its
/// derivatives are forward differences over one level-0 texel of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct BumpMap {
    /// The height map and how it is looked up.
    pub map: TextureMap,
    /// k: what one unit of h means, per [`BumpMap::space`].
    pub strength: f32,
    /// What `strength` measures.
    pub space: BumpSpace,
}

/// What a bump map's strength k measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum BumpSpace {
    /// Blinn's displacement (conventions §9): the surface moves k·h along its
    /// normal, in world units, so the tilt follows the surface's own size:
    /// N' = normalize(N + k·(h_u·(N × P_v) − h_v·(N × P_u)) / |N|),
    /// P_u = ∂P/∂u, P_v = ∂P/∂v.
    #[default]
    Surface,
    /// A slope per texel, independent of the object's size (what real-time
    /// shaders and the llvmpipe benchmark do):
    /// N' = normalize(N − k·(Δ_u h·T + Δ_v h·B)), Δ the differences over
    /// one level-0 texel, T and B the unit tangent and bitangent.
    Texel,
}

/// A tangent-space normal map: RGB in [0, 1] means a normal in [−1, 1]³
/// (x along the tangent, y along the bitangent, z along the normal); x and
/// y are scaled by `scale` (glTF's `normalTexture.scale`).
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMap {
    /// The normal map (a data texture: linear) and how it is looked up.
    pub map: TextureMap,
    /// The factor s on the map's x and y; 1 leaves them as stored.
    pub scale: f32,
}

/// How the environment colour E joins the lit colour C = D + S (D the
/// diffuse half, textured; S the specular term), with reflectivity ρ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum EnvCombine {
    /// C = D + S + ρ ⊙ E: the reflection adds to the specular term (conventions §10).
    #[default]
    Add,
    /// C = (1 − ρ) ⊙ (D + S) + ρ ⊙ E: ρ = 1 is a perfect mirror.
    Mix,
    /// C = (D + S) ⊙ ((1 − ρ) + ρ ⊙ E): the environment tints the surface.
    Multiply,
}

/// Where a reflected environment comes from.
#[derive(Clone, Debug)]
pub enum EnvSource {
    /// A given map: a cube (six images or a cross), a sphere (latitude-
    /// longitude) or a cylinder image.
    Map(Arc<Environment>),
    /// A cube map rendered from the scene itself: six 90° views of
    /// `face_size`² pixels from the object's centre, without the object
    /// (conventions §10).
    Scene {
        /// Side of each face in pixels.
        face_size: u32,
    },
}

impl PartialEq for EnvSource {
    fn eq(&self, o: &EnvSource) -> bool {
        match (self, o) {
            (EnvSource::Map(a), EnvSource::Map(b)) => Arc::ptr_eq(a, b),
            (EnvSource::Scene { face_size: a }, EnvSource::Scene { face_size: b }) => a == b,
            _ => false,
        }
    }
}

/// Environment mapping on a material (conventions §10).
#[derive(Clone, Debug, PartialEq)]
pub struct Reflection {
    /// The environment that is reflected.
    pub source: EnvSource,
    /// How it is filtered (conventions §10: anisotropic and EWA act as
    /// trilinear on cube maps).
    pub sampler: Sampler,
    /// ρ, per channel.
    pub reflectivity: Vec3,
    /// How E joins the lit colour.
    pub combine: EnvCombine,
}

/// Where a texture's (u, v) come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TexCoords {
    /// The mesh's per-vertex uvs, interpolated like any attribute (a mesh
    /// without uvs reads (0, 0) everywhere; the scene loader refuses that).
    Uv,
    /// Two-part mapping (conventions §7), evaluated per pixel in object space from
    /// the interpolated position and normal; `centroid` is the object's
    /// (object space), read by O-map 2.
    TwoPart {
        /// The intermediate surface, its frame and the O-map.
        mapping: TwoPart,
        /// The object's centroid, object space.
        centroid: Vec3,
    },
}

impl TexCoords {
    /// Two-part mapping through `surface` by `via`, its frame fitted to the
    /// mesh's bounds (conventions §7: cylinder axis y) and the centroid the mesh's
    /// area-weighted one. Errors for an empty or degenerate mesh.
    pub fn fit(
        surface: crate::mapping::Surface,
        via: crate::mapping::OMapping,
        mesh: &Mesh,
    ) -> crate::error::Result<TexCoords> {
        let none = || crate::error::Error::Invalid {
            what: "mapping",
            message: format!(
                "mesh '{}' has no finite vertex to fit a mapping to",
                mesh.name
            ),
        };
        let (lo, hi) = mesh.bounds().ok_or_else(none)?;
        let centroid = mesh.centroid().ok_or_else(none)?;
        Ok(TexCoords::TwoPart {
            mapping: TwoPart::fit(surface, via, lo, hi)?,
            centroid,
        })
    }
}

/// A texture bound to a material property, with how it is looked up.
#[derive(Clone, Debug)]
pub struct TextureMap {
    /// The texels, shared; two maps are equal only when they share this `Arc`.
    pub texture: Arc<Texture>,
    /// Filters and wrap modes.
    pub sampler: Sampler,
    /// Where (u, v) come from.
    pub coords: TexCoords,
    /// The lookup is at R(rotation)·(uv ⊙ scale) + offset (MTL `-s` and
    /// `-o`, glTF's `KHR_texture_transform`), R the counter-clockwise
    /// rotation by `rotation` radians in Gloss's uv space (v up); the
    /// derivatives go through the same linear part, so the level of detail
    /// follows.
    pub scale: Vec2,
    /// Added after scaling and rotating (1 is a whole texture).
    pub offset: Vec2,
    /// Counter-clockwise, in radians.
    pub rotation: f32,
}

impl TextureMap {
    /// `texture` through the mesh's uvs with `sampler`, no scale or offset.
    pub fn uv(texture: Arc<Texture>, sampler: Sampler) -> TextureMap {
        TextureMap {
            texture,
            sampler,
            coords: TexCoords::Uv,
            scale: Vec2::ONE,
            offset: Vec2::ZERO,
            rotation: 0.0,
        }
    }
}

impl PartialEq for TextureMap {
    /// The same texture object (not equal texels) with equal settings.
    fn eq(&self, o: &TextureMap) -> bool {
        Arc::ptr_eq(&self.texture, &o.texture)
            && self.sampler == o.sampler
            && self.coords == o.coords
            && self.scale == o.scale
            && self.offset == o.offset
            && self.rotation == o.rotation
    }
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: "default".into(),
            ka: Vec3::splat(0.1),
            kd: Vec3::splat(0.7),
            ks: Vec3::splat(0.3),
            shininess: 32.0,
            emission: Vec3::ZERO,
            model: LightingModel::Phong,
            diffuse_map: None,
            specular_map: None,
            miss_color: Vec3::new(1.0, 0.0, 1.0),
            bump: None,
            normal_map: None,
            reflection: None,
            alpha: 1.0,
            alpha_mode: AlphaMode::Opaque,
        }
    }
}

/// One thing to draw: a mesh with its placement and surface.
///
/// ```
/// use std::sync::Arc;
/// use gloss::{Cull, Interpolation, Material, Mesh, Object, Shading, Shape};
/// use glam::{Mat4, Vec3};
///
/// // A unit cube, raised by 0.5 so that it stands on y = 0.
/// let cube = Object {
///     name: "cube".into(),
///     mesh: Arc::new(Shape::Cube { size: 1.0 }.mesh()),
///     world_from_object: Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0)),
///     materials: vec![Material::default()],
///     shading: Shading::Phong,
///     cull: Cull::Back,
///     interpolation: Interpolation::Perspective,
/// };
/// assert_eq!(cube.mesh.triangles.len(), 12);
///
/// // A single triangle from code, seen from both sides, lit once (flat).
/// let mesh = Mesh::from_triangles(
///     "tri",
///     vec![Vec3::ZERO, Vec3::X, Vec3::Y],
///     vec![], // no normals: flat shading needs none
///     vec![],
///     vec![[0, 1, 2]],
/// )?;
/// let tri = Object {
///     name: "tri".into(),
///     mesh: Arc::new(mesh),
///     shading: Shading::Constant,
///     cull: Cull::None,
///     ..cube.clone()
/// };
/// assert_eq!(tri.mesh.triangles.len(), 1);
/// # Ok::<(), gloss::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Object {
    /// A name for messages.
    pub name: String,
    /// The mesh, in object space. Its vertex normals are used as they are;
    /// a mesh without normals gets averaged ones when it is first drawn
    /// (conventions §5; made once and kept with the mesh), except under
    /// constant shading, which needs none.
    pub mesh: Arc<Mesh>,
    /// Object space → world space (conventions §1); normals go through its
    /// inverse transpose.
    pub world_from_object: Mat4,
    /// Materials indexed by the mesh's `triangle_material` (a slot past the
    /// end takes the last); never empty.
    pub materials: Vec<Material>,
    /// Where the lighting model is evaluated.
    pub shading: Shading,
    /// Which faces are dropped.
    pub cull: Cull,
    /// How attributes are interpolated over a triangle.
    pub interpolation: Interpolation,
}

/// Everything one frame needs. The default is an empty 800 × 600 frame
/// with the default camera and no lights.
///
/// ```
/// use std::sync::Arc;
/// use gloss::{Cull, Interpolation, Light, Material, Object, Renderer, Scene, Shading, Shape};
/// use glam::{Mat4, Vec3};
///
/// let mut scene = Scene::default();
/// scene.settings.width = 64;
/// scene.settings.height = 48;
/// scene.camera.eye = Vec3::new(0.0, 0.0, 5.0);
/// // Light travelling along −z: straight onto the cube's +z face.
/// scene.lights.push(Light::Directional { direction: -Vec3::Z, color: Vec3::ONE, shadow: None });
/// scene.objects.push(Object {
///     name: "cube".into(),
///     mesh: Arc::new(Shape::Cube { size: 1.0 }.mesh()),
///     world_from_object: Mat4::IDENTITY,
///     materials: vec![Material { ks: Vec3::ZERO, ..Material::default() }],
///     shading: Shading::Phong,
///     cull: Cull::Back,
///     interpolation: Interpolation::Perspective,
/// });
///
/// let frame = Renderer::new(1)?.render(&scene)?;
/// // The corner shows the background; the middle the face, lit head-on: kd = 0.7.
/// assert_eq!(frame.pixel(0, 0), scene.settings.background);
/// let [r, g, b, a] = frame.pixel(32, 24);
/// assert!((r - 0.7).abs() < 1e-5 && g == r && b == r && a == 1.0);
/// # Ok::<(), gloss::Error>(())
/// ```
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Frame size, background and the other frame-wide settings.
    pub settings: RenderSettings,
    /// The view.
    pub camera: Camera,
    /// The lights, in any order.
    pub lights: Vec<Light>,
    /// What to draw; among equal depths the earlier object wins (conventions §2).
    pub objects: Vec<Object>,
}
