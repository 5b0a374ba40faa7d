//! Stage 1 — the scene: plain data that says what to draw.
//!
//! Input: a scene file ([`file`](mod@file)), the library API, or (later) Python.
//! Output: a [`Scene`] — render settings, a camera, lights and objects — that
//! the renderer reads and never changes. Nothing here knows how a frame is
//! made; every value is already validated (sizes non-zero, finite numbers), so
//! the stages downstream need no checks of their own.

mod default;

pub use crate::color::Encoding;
pub use crate::geometry::normals::{NormalOptions, NormalSource};
pub use default::default_scene;

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use crate::geometry::Mesh;
use crate::mapping::TwoPart;
use crate::texture::env::Environment;
use crate::texture::{Sampler, Texture};

/// How the Phong lighting model is evaluated over a surface (conventions §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Shading {
    /// Once per polygon, at its centroid, with the polygon's own normal.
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

/// Frame-wide settings.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Linear RGBA written where nothing is drawn.
    pub background: [f32; 4],
    /// Worker threads; 0 = one per core.
    pub threads: usize,
    pub encoding: Encoding,
    /// Drawn where nothing else is, looked up along each pixel's view ray
    /// (instead of the flat `background`; its alpha is 1).
    pub environment: Option<Arc<Environment>>,
    /// Environment maps made from the scene ([`EnvSource::Scene`]): how many
    /// times reflections of reflections are rendered; 1 (the default) makes
    /// each map once, with the other reflective objects in it unreflecting.
    pub bounces: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 800,
            height: 600,
            background: [0.05, 0.05, 0.06, 1.0],
            threads: 0,
            encoding: Encoding::Srgb,
            environment: None,
            bounces: 1,
        }
    }
}

/// The camera's projection (conventions §1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Vertical field of view in degrees.
    Perspective { fov_y_deg: f32 },
    /// Vertical extent of the view in world units.
    Orthographic { height: f32 },
}

/// A look-at camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub projection: Projection,
    pub near: f32,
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
                let t = 1.0 / (fov_y_deg.to_radians() * 0.5).tan();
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Adds `color` to the ambient light `Ia`.
    Ambient { color: Vec3 },
    /// Light travelling along `direction` (world space, need not be unit).
    Directional { direction: Vec3, color: Vec3 },
    /// A point light with attenuation `1 / (c + l·d + q·d²)`.
    Point {
        position: Vec3,
        color: Vec3,
        attenuation: [f32; 3],
    },
}

/// The coefficients of the Phong model (conventions §4) for one surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub ka: Vec3,
    pub kd: Vec3,
    pub ks: Vec3,
    pub shininess: f32,
    pub emission: Vec3,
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
}

/// Bump mapping (conventions §9): the height h is the red channel of `map` (a
/// data texture: linear), filtered at the pixel's level of detail; its
/// derivatives are forward differences over one level-0 texel of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct BumpMap {
    pub map: TextureMap,
    /// k: what one unit of h means, per [`BumpMap::space`].
    pub strength: f32,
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
    pub map: TextureMap,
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
    Scene { face_size: u32 },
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
    pub source: EnvSource,
    pub sampler: Sampler,
    /// ρ, per channel.
    pub reflectivity: Vec3,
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
    TwoPart { mapping: TwoPart, centroid: Vec3 },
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
    pub texture: Arc<Texture>,
    pub sampler: Sampler,
    pub coords: TexCoords,
    /// The lookup is at R(rotation)·(uv ⊙ scale) + offset (MTL `-s` and
    /// `-o`, glTF's `KHR_texture_transform`), R the counter-clockwise
    /// rotation by `rotation` radians in Gloss's uv space (v up); the
    /// derivatives go through the same linear part, so the level of detail
    /// follows.
    pub scale: Vec2,
    pub offset: Vec2,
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
        }
    }
}

/// One thing to draw: a mesh with its placement and surface.
#[derive(Clone, Debug)]
pub struct Object {
    pub name: String,
    /// Mesh whose vertex normals are final (see [`crate::geometry::normals`]).
    pub mesh: Arc<Mesh>,
    pub world_from_object: Mat4,
    /// Materials indexed by the mesh's `triangle_material`; never empty.
    pub materials: Vec<Material>,
    pub shading: Shading,
    pub cull: Cull,
    pub interpolation: Interpolation,
}

/// Everything one frame needs.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    pub settings: RenderSettings,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub objects: Vec<Object>,
}
