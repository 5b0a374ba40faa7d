//! Culling modes in every shading mode: `front` draws exactly the faces that
//! `back` drops, and every drawn back face is lit with its normal flipped.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use gloss::Renderer;
use gloss::Shape;
use gloss::{
    Camera, Cull, Encoding, Interpolation, Light, Material, Object, Projection, RenderSettings,
    Scene, Shading,
};

fn scene(cull: Cull, shading: Shading) -> Scene {
    let mesh = Shape::UvSphere {
        radius: 1.0,
        segments: 48,
        rings: 24,
    }
    .mesh();
    Scene {
        settings: RenderSettings {
            width: 96,
            height: 96,
            background: [0.0; 4],
            threads: 2,
            encoding: Encoding::Linear,
            ..RenderSettings::default()
        },
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 4.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 40.0 },
            near: 0.1,
            far: 10.0,
        },
        // Light from the camera: front faces lit, the far inner side lit only
        // once its normals are flipped towards the centre.
        lights: vec![Light::Directional {
            direction: Vec3::new(0.0, 0.0, -1.0),
            color: Vec3::ONE,
            shadow: None,
        }],
        objects: vec![Object {
            name: "sphere".into(),
            mesh: Arc::new(mesh),
            world_from_object: Mat4::IDENTITY,
            materials: vec![Material {
                ka: Vec3::ZERO,
                kd: Vec3::splat(0.8),
                ks: Vec3::ZERO,
                ..Material::default()
            }],
            shading,
            cull,
            interpolation: Interpolation::Perspective,
        }],
    }
}

#[test]
fn front_culling_draws_the_inside_lit_from_within() {
    let r = Renderer::new(2).unwrap();
    for shading in [Shading::Constant, Shading::Gouraud, Shading::Phong] {
        let back = r.render(&scene(Cull::Back, shading)).unwrap();
        let front = r.render(&scene(Cull::Front, shading)).unwrap();
        let none = r.render(&scene(Cull::None, shading)).unwrap();
        // The same silhouette whatever is culled.
        for i in 0..back.color.len() {
            let drawn = |f: &gloss::Framebuffer| f.color[i][3] > 0.0;
            assert_eq!(
                drawn(&back),
                drawn(&front),
                "{shading:?}: pixel {i} silhouette differs"
            );
            assert_eq!(
                drawn(&back),
                drawn(&none),
                "{shading:?}: pixel {i} silhouette differs"
            );
        }
        // With no culling the near (front) half wins the depth test.
        assert_eq!(
            back.color, none.color,
            "{shading:?}: cull none differs from cull back"
        );
        // The centre: the far inner wall, normal flipped to face the camera,
        // so N·L ≈ 1 and the colour ≈ kd (0.8); unflipped it would be black.
        let c = front.pixel(48, 48);
        assert!(
            (c[0] - 0.8).abs() < 0.02,
            "{shading:?}: inside centre {c:?}, expected about 0.8"
        );
        // And the inside is farther away than the outside.
        assert!(
            front.depth[48 * 96 + 48] > back.depth[48 * 96 + 48],
            "{shading:?}: inside not behind"
        );
    }
}

/// `Scene::culled_object_warnings` warns exactly when an object's every
/// triangle in front of the camera is dropped by its `cull`, as the frame
/// then shows (perspective and orthographic, both windings, both culls),
/// and `blank_frame_warning` when the frame is the background alone.
#[test]
fn an_object_culled_away_is_warned_as_the_frame_shows_it() {
    let card = |winding_ccw: bool| {
        let tris = if winding_ccw {
            [[0, 1, 2]]
        } else {
            [[0, 2, 1]]
        };
        let positions = vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        Arc::new(
            gloss::Mesh::from_triangles("card", positions, vec![], vec![], tris.to_vec()).unwrap(),
        )
    };
    let renderer = Renderer::new(1).unwrap();
    for projection in [
        Projection::Perspective { fov_y_deg: 40.0 },
        Projection::Orthographic { height: 3.0 },
    ] {
        for ccw in [true, false] {
            for cull in [Cull::Back, Cull::Front, Cull::None] {
                let mut s = scene(cull, Shading::Phong);
                s.camera.projection = projection;
                s.objects[0].mesh = card(ccw);
                let warned = s.culled_object_warnings();
                let frame = renderer.render(&s).unwrap();
                let drawn = frame.depth.iter().any(|&d| d < 1.0);
                let case = format!("{projection:?} ccw {ccw} {cull:?}: {warned:?}");
                assert_eq!(warned.is_empty(), drawn, "{case}");
                assert_eq!(s.blank_frame_warning(&frame).is_none(), drawn, "{case}");
                if !drawn {
                    assert!(warned[0].contains("all 1 of its triangles"), "{case}");
                }
            }
        }
    }
    // A card behind the camera is not "culled away": it is out of view.
    let mut s = scene(Cull::Back, Shading::Phong);
    s.objects[0].mesh = card(false);
    s.objects[0].world_from_object = Mat4::from_translation(Vec3::new(0.0, 0.0, 10.0));
    assert!(s.culled_object_warnings().is_empty());
}
