//! The framing camera (conventions §1, "Framing"): every vertex inside the
//! filled share of the frame, the farthest-out one on its edge, from the
//! named views' directions.

use glam::{Mat4, Vec3, Vec4};
use gloss::{Framing, Object, Scene, Shape};

fn scene_of(shape: Shape, world_from_object: Mat4) -> Scene {
    let mut scene = gloss::default_scene(64, 48).unwrap();
    let mesh = std::sync::Arc::new(shape.mesh());
    let template = scene.objects[0].clone();
    scene.objects = vec![Object {
        mesh,
        world_from_object,
        ..template
    }];
    scene
}

/// The largest |x| and |y| in normalised device coordinates over the
/// scene's vertices, and whether all of them lie between near and far.
fn extent(scene: &Scene, aspect: f32) -> (f32, f32, bool) {
    let c = &scene.camera;
    let clip_from_world = c.clip_from_view(aspect) * c.view_from_world();
    let (mut x, mut y, mut inside) = (0.0f32, 0.0f32, true);
    for o in &scene.objects {
        for p in &o.mesh.positions {
            let w = o.world_from_object.transform_point3(*p);
            let q: Vec4 = clip_from_world * w.extend(1.0);
            inside &= q.w > 0.0 && q.z >= -q.w && q.z <= q.w;
            x = x.max((q.x / q.w).abs());
            y = y.max((q.y / q.w).abs());
        }
    }
    (x, y, inside)
}

#[test]
fn the_farthest_vertex_reaches_the_fill_and_every_vertex_is_in_view() {
    let shapes = [
        (Shape::Teapot { level: 4 }, Mat4::IDENTITY),
        (
            Shape::Cube { size: 2.0 },
            Mat4::from_scale_rotation_translation(
                Vec3::new(3.0, 0.5, 1.0),
                glam::Quat::from_rotation_y(0.4),
                Vec3::new(10.0, -2.0, 5.0),
            ),
        ),
        (
            Shape::Torus {
                major: 2.0,
                minor: 0.3,
                segments_major: 24,
                segments_minor: 8,
            },
            Mat4::IDENTITY,
        ),
    ];
    for (shape, m) in shapes {
        let mut scene = scene_of(shape.clone(), m);
        for aspect in [4.0 / 3.0, 0.5, 2.5] {
            for (name, _, _) in Framing::VIEWS {
                for fill in [0.8, 0.5, 1.0] {
                    let framing = Framing {
                        fill,
                        ..Framing::view(name).unwrap()
                    };
                    scene.camera = scene.frame(aspect, &framing);
                    let (x, y, inside) = extent(&scene, aspect);
                    assert!(inside, "{shape:?} {name}: a vertex outside near..far");
                    let reach = x.max(y);
                    assert!(
                        (reach - fill).abs() < 2e-3 && x <= fill + 2e-3 && y <= fill + 2e-3,
                        "{shape:?} from {name}, aspect {aspect}, fill {fill}: reaches x {x}, y {y}"
                    );
                }
            }
        }
    }
}

#[test]
fn named_views_look_along_their_axes() {
    let scene = scene_of(Shape::Cube { size: 2.0 }, Mat4::IDENTITY);
    let dir = |name: &str| {
        let c = scene.frame(1.0, &Framing::view(name).unwrap());
        ((c.eye - c.target).normalize(), c.up)
    };
    let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-5;
    assert!(close(dir("front").0, Vec3::Z));
    assert!(close(dir("back").0, -Vec3::Z));
    assert!(close(dir("right").0, Vec3::X));
    assert!(close(dir("left").0, -Vec3::X));
    // Straight down: the front (+z) at the bottom of the picture.
    let (d, up) = dir("top");
    assert!(close(d, Vec3::Y) && close(up, -Vec3::Z), "{d} {up}");
    let (d, up) = dir("bottom");
    assert!(close(d, -Vec3::Y) && close(up, Vec3::Z), "{d} {up}");
    assert!(close(dir("iso").0, Vec3::ONE.normalize()));
    // The default: a three-quarter view from the front right, above.
    let c = scene.framing_camera(1.0);
    let d = (c.eye - c.target).normalize();
    assert!(d.x > 0.4 && d.y > 0.3 && d.z > 0.6, "{d}");
    assert!(Framing::view("sideways").is_none());
}
