//! The four-pixel paths (uv textures through the tile queue and run by run,
//! bump maps, reflections: `Renderer::with_four_wide`) give frames
//! byte-identical to the scalar per-pixel reference, on a scene that uses
//! every branch of them — Phong, Gouraud and constant shading, diffuse and
//! specular maps with scale and offset (rotation: the unit tests of
//! `texturing`), every wrap mode, a
//! non-power-of-two texture, both bump spaces with and without mesh
//! tangents, reflections of a map made from the scene, and maps the fast
//! paths leave to the scalar code (two-part, anisotropic) beside them (the
//! llvmpipe benchmark scenes are checked the same way in gloss-llvmpipe). Each object is
//! checked to be on screen, so a scene that draws nothing cannot pass.

use gloss::scene_file::{from_str, Format};
use gloss::Scene;
use gloss::{Framebuffer, Renderer};

const SCENE: &str = r#"
[render]
width = 240
height = 160
background = [0.1, 0.1, 0.12]
bounces = 1

[camera]
eye = [0, 2.5, 8]
target = [0, 0.6, 0]
fov = 40

[[lights]]
type = "ambient"
intensity = 0.2

[[lights]]
type = "point"
position = [-4, 5, 4]
intensity = 0.9

[[objects]]
name = "phong torus"
mesh = { shape = "torus", major = 0.8, minor = 0.3, segments_major = 48, segments_minor = 24 }
transform = { translate = [-2.2, 1.6, 0], rotate = [60, 0, 0] }
material = { kd = 0.9, ks = 0.5, shininess = 32 }
texture = { procedural = "uv_grid", size = [96, 40], scale = [3, 2], offset = [0.1, 0.2], wrap = ["repeat", "mirror"], lod_bias = 0.3 }
specular_texture = { procedural = "checker", size = 64, wrap = "clamp", scale = [1.5, 1.5] }

[[objects]]
name = "gouraud sphere"
mesh = { shape = "uv_sphere", segments = 32, rings = 16 }
transform = { translate = [0, 1.6, 0], scale = 0.8 }
shading = "gouraud"
material = { kd = 0.9, ks = 0.4, shininess = 16 }
texture = { procedural = "bricks", size = 128 }

[[objects]]
name = "constant cube"
mesh = { shape = "cube", size = 1.1 }
transform = { translate = [2.2, 1.6, 0], rotate = [20, 30, 0] }
shading = "constant"
material = { kd = 0.9 }
texture = { procedural = "checker", size = 32, filter = "linear_mipmap_nearest" }

[[objects]]
name = "texel bump"
mesh = { shape = "uv_sphere", segments = 48, rings = 24 }
transform = { translate = [-2.2, -0.2, 0], scale = 0.9 }
material = { kd = [0.8, 0.6, 0.4], ks = 0.4, shininess = 32 }
texture = { procedural = "marble", size = 128 }

[objects.bump]
procedural = "lecture_bump"
size = 128
strength = 2.0
space = "texel"
scale = [2, 1]

[[objects]]
name = "surface bump"
mesh = { shape = "torus", major = 0.7, minor = 0.3, segments_major = 48, segments_minor = 24 }
transform = { translate = [0, -0.2, 0], rotate = [70, 0, 0] }
material = { kd = 0.8, ks = 0.3, shininess = 24 }

[objects.bump]
procedural = "perlin"
size = 96
strength = 0.02
offset = [0.3, 0.1]

[[objects]]
name = "mirror"
mesh = { shape = "uv_sphere", segments = 48, rings = 24 }
transform = { translate = [2.2, -0.2, 0], scale = 0.9 }
material = { kd = 0.1, ks = 0.5, shininess = 64 }
reflection = { environment = "scene", face_size = 32, reflectivity = 0.8, combine = "mix" }

[[objects]]
name = "two-part and anisotropic"
mesh = { shape = "plane", size = 8 }
transform = { translate = [0, -1.2, 0] }
material = { kd = 0.8, ks = 0.2 }
texture = { procedural = "checker", size = 64, filter = "anisotropic", mapping = { surface = "plane", via = "normal" } }
"#;

fn scene() -> Scene {
    let loaded = from_str(SCENE, Format::Toml, std::path::Path::new("four_wide.toml"))
        .expect("the scene reads");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    loaded.scene
}

fn render(scene: &Scene, four_wide: bool) -> Framebuffer {
    Renderer::new(2)
        .unwrap()
        .with_four_wide(four_wide)
        .render(scene)
        .expect("renders")
}

/// Pixels where the two frames differ (colour or depth bits).
fn differing(a: &Framebuffer, b: &Framebuffer) -> usize {
    let bits = |f: &Framebuffer| -> Vec<u32> {
        f.color
            .iter()
            .flat_map(|p| p.map(f32::to_bits))
            .chain(f.depth.iter().map(|d| d.to_bits()))
            .collect()
    };
    let (a, b) = (bits(a), bits(b));
    a.iter().zip(&b).filter(|(x, y)| x != y).count()
}

#[test]
fn four_wide_paths_give_the_reference_frame() {
    let scene = scene();
    let fast = render(&scene, true);
    let reference = render(&scene, false);
    assert_eq!(differing(&fast, &reference), 0, "frames differ");
    // Every object shows: its own colour differs from the frame rendered
    // without it somewhere.
    for k in 0..scene.objects.len() {
        let mut without = scene.clone();
        let name = without.objects.remove(k).name;
        let changed = differing(&render(&without, true), &fast);
        assert!(changed > 100, "object '{name}' covers {changed} pixels");
    }
}

/// Every instruction set this CPU has gives the baseline's frame, with the
/// four-pixel paths and without, on the scene of every branch, at one
/// sample and at four.
#[test]
fn every_instruction_set_gives_the_baseline_frame() {
    let mut scenes = vec![("every branch", scene())];
    let mut msaa = scene();
    msaa.settings.samples = 4;
    scenes.push(("every branch, 4 samples", msaa));
    let mut frames: Vec<Vec<Framebuffer>> = Vec::new();
    crate::common::on_each_isa(|_| {
        frames.push(
            scenes
                .iter()
                .flat_map(|(_, s)| [render(s, true), render(s, false)])
                .collect(),
        );
    });
    let isas = gloss::Isa::available();
    assert_eq!(frames.len(), isas.len());
    for (isa, got) in isas.iter().zip(&frames).skip(1) {
        for (k, (frame, base)) in got.iter().zip(&frames[0]).enumerate() {
            let (name, _) = &scenes[k / 2];
            let n = differing(frame, base);
            assert_eq!(
                n,
                0,
                "{isa}: {name} (four-wide {}) differs in {n} values",
                k % 2 == 0
            );
        }
    }
}
