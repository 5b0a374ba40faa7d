//! The built-in default scene, so that `gloss render` needs no files: the
//! Utah teapot on a plane, lit by a key light (casting shadows), a fill
//! light and some ambient.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::geometry::normals;
use crate::geometry::shapes::Shape;
use crate::model::{
    Camera, Cull, Interpolation, Light, LightingModel, Material, NormalOptions, NormalSource,
    Object, Projection, RenderSettings, Scene, Shading, Shadow,
};

/// The default scene at `width` × `height`: the Utah teapot on an 8 × 8
/// floor, an ambient light, a point light casting shadows and a
/// directional fill light, Phong shading.
/// Refuses the sizes [`Framebuffer::new`](crate::Framebuffer::new) refuses.
pub fn default_scene(width: u32, height: u32) -> crate::error::Result<Scene> {
    // The same size checks as the framebuffer's, before any work is done.
    crate::limits::check_frame_size(width, height)?;
    let smooth = NormalOptions {
        source: NormalSource::File,
        crease_deg: None,
    };
    let teapot = normals::apply(&Shape::Teapot { level: 10 }.mesh(), smooth);
    let plane = normals::apply(
        &Shape::Plane {
            size: 8.0,
            subdivisions: 1,
        }
        .mesh(),
        smooth,
    );
    let porcelain = Material {
        name: "porcelain".into(),
        ka: Vec3::new(0.9, 0.35, 0.25) * 0.15,
        kd: Vec3::new(0.9, 0.35, 0.25),
        ks: Vec3::splat(0.6),
        shininess: 48.0,
        emission: Vec3::ZERO,
        model: LightingModel::Phong,
        ..Material::default()
    };
    let floor = Material {
        name: "floor".into(),
        ka: Vec3::splat(0.5) * 0.15,
        kd: Vec3::new(0.45, 0.5, 0.55),
        ks: Vec3::splat(0.1),
        shininess: 8.0,
        emission: Vec3::ZERO,
        model: LightingModel::Phong,
        ..Material::default()
    };
    let object = |name: &str, mesh, m: Material| Object {
        name: name.into(),
        mesh: Arc::new(mesh),
        world_from_object: Mat4::IDENTITY,
        materials: vec![m],
        shading: Shading::Phong,
        cull: Cull::Back,
        interpolation: Interpolation::Perspective,
    };
    Ok(Scene {
        settings: RenderSettings {
            width,
            height,
            background: [0.06, 0.07, 0.09, 1.0],
            threads: 0,
            ..RenderSettings::default()
        },
        camera: Camera {
            eye: Vec3::new(3.2, 2.6, 4.6),
            target: Vec3::new(0.0, 0.65, 0.0),
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 35.0 },
            near: 0.1,
            far: 50.0,
        },
        lights: vec![
            Light::Ambient {
                color: Vec3::splat(1.0),
            },
            Light::Point {
                position: Vec3::new(4.0, 6.0, 3.0),
                color: Vec3::new(1.0, 0.96, 0.9) * 0.9,
                attenuation: [1.0, 0.0, 0.0],
                shadow: Some(Shadow::default()),
            },
            Light::Directional {
                direction: Vec3::new(1.0, -0.4, -1.0),
                color: Vec3::new(0.55, 0.65, 0.9) * 0.45,
                shadow: None,
            },
        ],
        objects: vec![
            object("teapot", teapot, porcelain),
            object("floor", plane, floor),
        ],
    })
}
