//! The diagnostic passes (docs/passes.md) against known answers: a plane
//! at a known distance (depth, uv, facing, geometric normal), a sphere
//! whose normals are known everywhere, and the ids of two objects.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use gloss::{
    Camera, Cull, Encoding, Interpolation, Light, Material, Object, PassImage, PassKind,
    Projection, RenderSettings, Renderer, Scene, Shading, Shape,
};

const W: u32 = 120;
const H: u32 = 90;
const FOV: f32 = 40.0;

fn object(name: &str, shape: Shape, cull: Cull) -> Object {
    Object {
        name: name.into(),
        mesh: Arc::new(shape.mesh()),
        world_from_object: Mat4::IDENTITY,
        materials: vec![Material::default()],
        shading: Shading::Phong,
        cull,
        interpolation: Interpolation::Perspective,
    }
}

fn scene(eye: Vec3, up: Vec3, objects: Vec<Object>) -> Scene {
    Scene {
        settings: RenderSettings {
            width: W,
            height: H,
            background: [0.0; 4],
            threads: 1,
            encoding: Encoding::Linear,
            ..RenderSettings::default()
        },
        camera: Camera {
            eye,
            target: Vec3::ZERO,
            up,
            projection: Projection::Perspective { fov_y_deg: FOV },
            near: 0.5,
            far: 20.0,
        },
        lights: vec![Light::Directional {
            direction: Vec3::new(0.0, -1.0, -1.0),
            color: Vec3::ONE,
            shadow: None,
        }],
        objects,
    }
}

fn passes(scene: &Scene, kinds: &[PassKind]) -> Vec<PassImage> {
    Renderer::new(1)
        .unwrap()
        .passes(scene, kinds)
        .expect("passes")
}

/// The plane y = 0, 20 wide, seen from 5 above (or below).
fn plane_scene(from_below: bool) -> Scene {
    let plane = Shape::Plane {
        size: 20.0,
        subdivisions: 4,
    };
    let y = if from_below { -5.0 } else { 5.0 };
    scene(
        Vec3::new(0.0, y, 0.0),
        Vec3::new(0.0, 0.0, -1.0),
        vec![object("plane", plane, Cull::None)],
    )
}

/// Seen from 5 above, every pixel of the plane is 5 from the camera plane,
/// its uv is the analytic one of the point the pixel centre's ray meets
/// (u along +x, v along −z), its triangle's normal is +y and its front
/// faces the camera; the barycentrics sum to 1.
#[test]
fn a_plane_at_a_known_distance() {
    use PassKind::*;
    let kinds = [Depth, Uv, GeometricNormal, Normal, Facing, Barycentric];
    let images = passes(&plane_scene(false), &kinds);
    let t = (FOV.to_radians() / 2.0).tan();
    let aspect = W as f32 / H as f32;
    let mut covered = 0;
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            let px = |k: usize| images[k].values.color[i];
            assert_eq!(px(0)[3], 1.0, "pixel ({x}, {y}) sees the plane");
            covered += 1;
            assert!(
                (px(0)[0] - 5.0).abs() < 1e-4,
                "depth {:?} at ({x}, {y})",
                px(0)
            );
            // The pixel centre's ray meets y = 0 at (wx, 0, wz).
            let ndc_x = (x as f32 + 0.5) / W as f32 * 2.0 - 1.0;
            let ndc_y = 1.0 - (y as f32 + 0.5) / H as f32 * 2.0;
            let (wx, wz) = (ndc_x * aspect * t * 5.0, -ndc_y * t * 5.0);
            let (u, v) = (wx / 20.0 + 0.5, 0.5 - wz / 20.0);
            assert!(
                (px(1)[0] - u).abs() < 1e-4 && (px(1)[1] - v).abs() < 1e-4,
                "uv {:?}, want ({u}, {v}) at ({x}, {y})",
                px(1)
            );
            for k in [2, 3] {
                let n = Vec3::new(px(k)[0], px(k)[1], px(k)[2]);
                assert!((n - Vec3::Y).length() < 1e-5, "{:?} normal {n}", kinds[k]);
            }
            assert_eq!(px(4), [1.0, 1.0, 1.0, 1.0], "front at ({x}, {y})");
            let b = px(5);
            assert!(
                (b[0] + b[1] + b[2] - 1.0).abs() < 1e-5,
                "barycentrics {b:?}"
            );
            assert!(b[..3].iter().all(|&c| c > -1e-5), "inside: {b:?}");
        }
    }
    assert_eq!(covered, W * H);
}

/// Seen from below (nothing culled), the plane shows its back: facing −1
/// and both normals turned to the camera, −y.
#[test]
fn a_plane_seen_from_behind() {
    use PassKind::*;
    let images = passes(&plane_scene(true), &[Facing, GeometricNormal, Normal]);
    for i in 0..(W * H) as usize {
        assert_eq!(images[0].values.color[i], [-1.0, -1.0, -1.0, 1.0]);
        for k in [1, 2] {
            let c = images[k].values.color[i];
            assert!((Vec3::new(c[0], c[1], c[2]) + Vec3::Y).length() < 1e-5);
        }
    }
    // The viewable picture: red where the back is seen.
    let shown = images[0].display();
    assert_eq!(shown.color[0], [0.9, 0.15, 0.1, 1.0]);
}

/// The unit sphere seen from 4 away: wherever the pixel centre's ray meets
/// the true sphere, the shading normal is within 1° of the sphere's normal
/// there (the mesh is a 96 × 48 UV sphere) and the facet's within 4°; the
/// pixels where the ray misses it by a margin show nothing.
#[test]
fn sphere_normals_match_the_analytic_ones() {
    let sphere = Shape::UvSphere {
        radius: 1.0,
        segments: 96,
        rings: 48,
    };
    let eye = Vec3::new(0.0, 0.0, 4.0);
    let s = scene(eye, Vec3::Y, vec![object("sphere", sphere, Cull::Back)]);
    let images = passes(&s, &[PassKind::Normal, PassKind::GeometricNormal]);
    let t = (FOV.to_radians() / 2.0).tan();
    let aspect = W as f32 / H as f32;
    let (mut hits, mut misses) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            let ndc_x = (x as f32 + 0.5) / W as f32 * 2.0 - 1.0;
            let ndc_y = 1.0 - (y as f32 + 0.5) / H as f32 * 2.0;
            let dir = Vec3::new(ndc_x * aspect * t, ndc_y * t, -1.0).normalize();
            // |eye + s·dir| = 1: s² + 2 s (eye·dir) + |eye|² − 1 = 0.
            let b = eye.dot(dir);
            let disc = b * b - (eye.length_squared() - 1.0);
            let seen = images[0].values.color[i][3] > 0.0;
            if disc < 0.0 {
                // The mesh lies inside the sphere: a missing ray misses it.
                assert!(!seen, "({x}, {y}) outside the sphere shows it");
                misses += 1;
                continue;
            }
            if disc < 0.05 || !seen {
                continue; // the silhouette, where the facets cut the sphere
            }
            let want = (eye + dir * (-b - disc.sqrt())).normalize();
            for (k, degrees) in [(0, 1.0f32), (1, 4.0)] {
                let c = images[k].values.color[i];
                let n = Vec3::new(c[0], c[1], c[2]);
                assert!(
                    n.dot(want) > degrees.to_radians().cos(),
                    "pass {k} at ({x}, {y}): {n} against {want}"
                );
            }
            hits += 1;
        }
    }
    assert!(hits > 2000 && misses > 2000, "{hits} hits, {misses} misses");
}

/// Two objects: each pixel's ids name the object seen, a triangle of its
/// mesh and that triangle's polygon; the passes ignore the scene's
/// sample count.
#[test]
fn triangle_ids_name_the_object_triangle_and_polygon() {
    let cube = Shape::Cube { size: 1.0 };
    let sphere = Shape::UvSphere {
        radius: 0.5,
        segments: 16,
        rings: 8,
    };
    let mut left = object("cube", cube, Cull::Back);
    left.world_from_object = Mat4::from_translation(Vec3::new(-1.0, 0.0, 0.0));
    let mut right = object("sphere", sphere, Cull::Back);
    right.world_from_object = Mat4::from_translation(Vec3::new(1.0, 0.0, 0.0));
    let mut s = scene(Vec3::new(0.0, 0.0, 5.0), Vec3::Y, vec![left, right]);
    let ids = passes(&s, &[PassKind::TriangleId]).remove(0);
    let (mut cube_px, mut sphere_px) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let c = ids.values.color[(y * W + x) as usize];
            if c[3] == 0.0 {
                continue;
            }
            let (o, t, p) = (c[0] as usize, c[1] as usize, c[2] as u32);
            let mesh = &s.objects[o].mesh;
            assert!(t < mesh.triangles.len(), "triangle {t} of object {o}");
            assert_eq!(mesh.triangle_polygon[t], p, "the polygon of triangle {t}");
            match (o, x < W / 2) {
                (0, true) => cube_px += 1,
                (1, false) => sphere_px += 1,
                _ => panic!("object {o} at ({x}, {y})"),
            }
        }
    }
    assert!(cube_px > 300 && sphere_px > 300, "{cube_px}, {sphere_px}");
    // The cube's faces are one polygon each: 6 polygons, 12 triangles.
    assert_eq!(s.objects[0].mesh.polygons.len(), 6);
    s.settings.samples = 4;
    let again = passes(&s, &[PassKind::TriangleId]).remove(0);
    assert_eq!(again.values.color, ids.values.color);
}

/// The plane of [`plane_scene`] with a 1024² texture on it (uv-mapped).
fn textured_plane(from: Vec3, up: Vec3) -> Scene {
    let mut s = plane_scene(false);
    s.camera.eye = from;
    s.camera.up = up;
    let texels = vec![255u8; 1024 * 1024 * 4];
    let texture = gloss::Texture::from_rgba8(1024, 1024, &texels, gloss::ColorSpace::Srgb).unwrap();
    s.objects[0].materials[0].diffuse_map = Some(gloss::TextureMap::uv(
        Arc::new(texture),
        gloss::Sampler::default(),
    ));
    s
}

/// Seen straight from above, the plane's footprint is the same at every
/// pixel: a pixel spans 2·tan(fov/2)·5 / H world units, 1024/20
/// texels each, so λ = log2 of that, the texel density is 2^λ and the
/// footprint is square (anisotropy 1). Tilted away, λ and the anisotropy
/// grow with the distance up the picture; an untextured plane has none.
#[test]
fn texture_footprints_on_a_plane_match_their_formulas() {
    use PassKind::*;
    let kinds = [MipLevel, TexelDensity, Anisotropy];
    let above = passes(&textured_plane(Vec3::new(0.0, 5.0, 0.0), -Vec3::Z), &kinds);
    let t = (FOV.to_radians() / 2.0).tan();
    let texels = (2.0 * t * 5.0 / H as f32) * 1024.0 / 20.0;
    for i in (0..(W * H) as usize).step_by(7) {
        let [level, density, aniso] = [0, 1, 2].map(|k| above[k].values.color[i]);
        assert!(
            (density[0] - texels).abs() < 1e-3 * texels,
            "{density:?} vs {texels}"
        );
        assert!((level[0] - texels.log2()).abs() < 1e-3, "{level:?}");
        assert!((aniso[0] - 1.0).abs() < 1e-3, "{aniso:?}");
        assert_eq!(level[3], 1.0);
    }
    assert!(
        texels.log2() > 1.0,
        "the test needs minification: λ = {}",
        texels.log2()
    );
    // From a low angle: farther up the picture (smaller y), more texels
    // per pixel and a longer footprint.
    let low = passes(
        &textured_plane(Vec3::new(0.0, 1.0, 6.0), Vec3::Y),
        &[TexelDensity, Anisotropy],
    );
    let column = |k: usize, y: u32| low[k].values.color[(y * W + W / 2) as usize];
    let (near, far) = (H - 2, H / 2 + 4);
    assert_eq!((column(0, near)[3], column(0, far)[3]), (1.0, 1.0));
    assert!(column(0, far)[0] > 2.0 * column(0, near)[0]);
    assert!(column(1, far)[0] > column(1, near)[0] && column(1, near)[0] > 1.5);
    // Without a texture: nothing to measure.
    let bare = passes(&plane_scene(false), &[MipLevel]).remove(0);
    assert!(bare.values.color.iter().all(|c| c[3] == 0.0));
}

/// A cube face-on: the polygon wireframe draws its front face's outline and
/// nothing inside (one quad), the triangle wireframe also the diagonal that
/// splits it; elsewhere both are the picture's own 8-bit values.
#[test]
fn wireframes_draw_polygon_or_triangle_edges_over_the_picture() {
    use PassKind::*;
    let cube = Shape::Cube { size: 2.0 };
    let s = scene(
        Vec3::new(0.0, 0.0, 6.0),
        Vec3::Y,
        vec![object("cube", cube, Cull::Back)],
    );
    let images = passes(&s, &[Wireframe, TriangleWireframe, TriangleId]);
    let picture = Renderer::new(1).unwrap().render(&s).unwrap();
    let codes = picture.to_rgba8(s.settings.display());
    let amber = [1.0, 0.75, 0.1, 1.0];
    // The face's pixels, and those at least two pixels inside it.
    let face = |x: u32, y: u32| images[2].values.color[(y * W + x) as usize][3] == 1.0;
    let inside = |x: u32, y: u32| {
        (x.saturating_sub(2)..=x + 2)
            .all(|i| (y.saturating_sub(2)..=y + 2).all(|j| i < W && j < H && face(i, j)))
    };
    let (mut outline, mut diagonal) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            let [polys, tris] = [0, 1].map(|k| images[k].values.color[i]);
            if polys == amber {
                assert!(
                    !inside(x, y),
                    "a polygon edge inside the face at ({x}, {y})"
                );
                outline += 1;
            } else {
                let want = [0, 1, 2, 3].map(|k| codes[i * 4 + k] as f32 / 255.0);
                assert_eq!(polys, [want[0], want[1], want[2], 1.0], "({x}, {y})");
            }
            if tris == amber && inside(x, y) {
                diagonal += 1;
            }
            if polys == amber {
                assert_eq!(tris, amber, "every polygon edge is a triangle edge");
            }
        }
    }
    assert!(outline > 100, "{outline} outline pixels");
    assert!(diagonal > 20, "{diagonal} diagonal pixels");
}

/// |Gouraud − Phong| is the difference of the two frames rendered apart;
/// it vanishes on a plane under a directional light without highlights
/// (every vertex and every pixel gets the same colour) and shows on a
/// coarse sphere's specular highlight, which Gouraud's vertices miss.
#[test]
fn gouraud_vs_phong_is_the_difference_of_the_two_frames() {
    let mut flat = plane_scene(false);
    flat.objects[0].materials[0].ks = Vec3::ZERO;
    let d = passes(&flat, &[PassKind::GouraudVsPhong]).remove(0);
    assert!(d
        .values
        .color
        .iter()
        .all(|c| c[..3].iter().all(|&v| v < 1e-6) && c[3] == 1.0));

    let sphere = Shape::UvSphere {
        radius: 1.0,
        segments: 12,
        rings: 6,
    };
    let mut s = scene(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::Y,
        vec![object("ball", sphere, Cull::Back)],
    );
    s.objects[0].materials[0].ks = Vec3::splat(0.8);
    s.objects[0].materials[0].shininess = 40.0;
    s.lights = vec![Light::Directional {
        direction: Vec3::new(-0.3, -0.3, -1.0),
        color: Vec3::ONE,
        shadow: None,
    }];
    let d = passes(&s, &[PassKind::GouraudVsPhong]).remove(0);
    let frame = |mode| {
        let mut m = s.clone();
        m.set_shading(mode);
        Renderer::new(1).unwrap().render(&m).unwrap()
    };
    let (g, p) = (frame(Shading::Gouraud), frame(Shading::Phong));
    let mut largest = 0.0f32;
    for (i, c) in d.values.color.iter().enumerate() {
        for (k, &v) in c[..3].iter().enumerate() {
            assert_eq!(v, (g.color[i][k] - p.color[i][k]).abs(), "pixel {i}");
            largest = largest.max(v);
        }
    }
    assert!(largest > 0.1, "the highlight differs by {largest}");
}

/// Each ramp pass's legend is the mapping its picture was coloured by: a
/// pixel holding a tick's value is displayed in the legend's colour at
/// that tick (the depth legend spans the pixels' own range).
#[test]
fn legends_are_the_display_mapping() {
    use gloss::Framebuffer;
    let cases: [(PassKind, &[f32]); 4] = [
        (
            PassKind::MipLevel,
            &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0],
        ),
        (PassKind::TexelDensity, &[1.0 / 16.0, 0.25, 1.0, 4.0, 16.0]),
        (PassKind::Anisotropy, &[1.0, 2.0, 4.0, 8.0, 16.0]),
        (
            PassKind::GouraudVsPhong,
            &[0.0, 0.0625, 0.125, 0.1875, 0.25],
        ),
    ];
    for (kind, values) in cases {
        let mut fb = Framebuffer::new(values.len() as u32, 1, [0.0; 4]).unwrap();
        for (p, &v) in fb.color.iter_mut().zip(values) {
            *p = [v, v, v, 1.0];
        }
        let image = PassImage { kind, values: fb };
        let legend = image.legend().expect("a ramp pass has a legend");
        assert_eq!(legend.ticks.len(), values.len(), "{kind:?}");
        let shown = image.display();
        for ((t, _), c) in legend.ticks.iter().zip(&shown.color) {
            let want = legend.colour(*t);
            for k in 0..3 {
                assert!(
                    (c[k] - want[k]).abs() < 1e-5,
                    "{kind:?} at t = {t}: {c:?} vs {want:?}"
                );
            }
        }
    }
    // Depth: white at the nearest pixel's value, black at the farthest.
    let mut fb = Framebuffer::new(2, 1, [0.0; 4]).unwrap();
    fb.color = vec![[2.0, 2.0, 2.0, 1.0], [5.0, 5.0, 5.0, 1.0]];
    let image = PassImage {
        kind: PassKind::Depth,
        values: fb,
    };
    let legend = image.legend().unwrap();
    assert_eq!(
        legend.ticks,
        vec![(0.0, "2.000".to_string()), (1.0, "5.000".to_string())]
    );
    assert_eq!(legend.colour(0.0), [1.0; 3]);
    assert_eq!(image.display().color[0][..3], [1.0; 3]);
    assert_eq!(image.display().color[1][..3], [0.0; 3]);
    assert!(PassImage {
        kind: PassKind::Facing,
        values: image.values.clone()
    }
    .legend()
    .is_none());
}
