//! Alpha masks (conventions §2, "Alpha masks"): a cut-out is cut per
//! sample at the texture's own alpha, the shared obj2gltf box renders with
//! its holes, a mask casts the shadow of its cut-out, and the keys and
//! loaders say what they read.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use gloss::scene_file::{from_str, Format};
use gloss::{
    AlphaMode, Camera, Cull, Encoding, Interpolation, Light, MagFilter, Material, MinFilter,
    Object, Projection, RenderSettings, Renderer, Sampler, Scene, Shading, Texture, TextureMap,
};

use crate::common::{test_output_dir, uv_quad};

/// A 2 × 2 quad facing the camera, its texture's alpha 0 left of u = 0.3
/// and 1 from there on (nearest filtering: the edge is where u crosses 0.3).
fn cut_quad(mode: AlphaMode) -> Object {
    let w = 256;
    let texels: Vec<f32> = (0..w)
        .flat_map(|i| {
            let a = if (i as f32 + 0.5) / (w as f32) < 0.3 {
                0.0
            } else {
                1.0
            };
            [1.0, 1.0, 1.0, a]
        })
        .collect();
    let texture = Texture::from_rgba_f32(w, 1, &texels).unwrap();
    let sampler = Sampler {
        min: MinFilter::Nearest,
        mag: MagFilter::Nearest,
        ..Sampler::default()
    };
    Object {
        name: "cut".into(),
        mesh: Arc::new(uv_quad(2.0, 2.0)),
        world_from_object: Mat4::IDENTITY,
        materials: vec![Material {
            ka: Vec3::ONE,
            kd: Vec3::ZERO,
            ks: Vec3::ZERO,
            diffuse_map: Some(TextureMap::uv(Arc::new(texture), sampler)),
            alpha_mode: mode,
            ..Material::default()
        }],
        shading: Shading::Phong,
        cull: Cull::Back,
        interpolation: Interpolation::Perspective,
    }
}

fn front_view(objects: Vec<Object>, samples: u32) -> Scene {
    Scene {
        settings: RenderSettings {
            width: 64,
            height: 64,
            background: [0.0, 0.0, 0.0, 1.0],
            encoding: Encoding::Linear,
            samples,
            ..RenderSettings::default()
        },
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Orthographic { height: 2.0 },
            near: 0.1,
            far: 10.0,
        },
        lights: vec![Light::Ambient { color: Vec3::ONE }],
        objects,
    }
}

#[test]
fn a_mask_cuts_each_sample_at_the_textures_alpha() {
    // The cut at u = 0.3 is at x = 0.3 · 64 = 19.2 pixels: columns 0–18 are
    // holes, 20–63 surface, and column 19 is cut inside the pixel.
    let r = Renderer::new(2).unwrap();
    let column = |f: &gloss::Framebuffer, x: usize| -> Vec<f32> {
        (0..64).map(|y| f.color[y * 64 + x][0]).collect()
    };
    let opaque = r
        .render(&front_view(vec![cut_quad(AlphaMode::Opaque)], 1))
        .unwrap();
    assert!(
        opaque.color.iter().all(|c| c[0] == 1.0),
        "opaque: the whole quad"
    );
    let masked = |samples| {
        r.render(&front_view(
            vec![cut_quad(AlphaMode::Mask { cutoff: 0.5 })],
            samples,
        ))
        .unwrap()
    };
    let one = masked(1);
    for x in 0..64 {
        let want = if x < 19 { 0.0 } else { 1.0 };
        assert!(
            column(&one, x).iter().all(|&v| v == want),
            "1 sample, column {x}"
        );
    }
    // Four samples: the standard pattern's x offsets are −2/16, 6/16, −6/16
    // and 2/16 of a pixel, so in column 19 only the sample at 19.125 lies
    // left of the cut: 3 of 4 samples keep the surface.
    let four = masked(4);
    for x in 0..64 {
        let want = match x {
            0..=18 => 0.0,
            19 => 0.75,
            _ => 1.0,
        };
        assert!(
            column(&four, x).iter().all(|&v| (v - want).abs() < 1e-6),
            "4 samples, column {x}: {:?}",
            &column(&four, x)[..4]
        );
    }
    // A cutoff above every alpha cuts everything; 0 keeps everything.
    let all = r
        .render(&front_view(
            vec![cut_quad(AlphaMode::Mask { cutoff: 0.0 })],
            1,
        ))
        .unwrap();
    assert!(all.color.iter().all(|c| c[0] == 1.0));
    let none = r
        .render(&front_view(
            vec![cut_quad(AlphaMode::Mask { cutoff: 1.01 })],
            1,
        ))
        .unwrap();
    assert!(none.color.iter().all(|c| c[0] == 0.0));
}

#[test]
fn a_mask_lets_what_is_behind_it_show() {
    // A red quad behind the cut one: the holes show red, the rest the front.
    let mut back = cut_quad(AlphaMode::Opaque);
    back.world_from_object = Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0));
    back.materials[0].diffuse_map = None;
    back.materials[0].ka = Vec3::new(1.0, 0.0, 0.0);
    let f = Renderer::new(1)
        .unwrap()
        .render(&front_view(
            vec![back, cut_quad(AlphaMode::Mask { cutoff: 0.5 })],
            1,
        ))
        .unwrap();
    assert_eq!(f.color[32 * 64 + 5], [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(f.color[32 * 64 + 40], [1.0, 1.0, 1.0, 1.0]);
}

/// The fraction of the box texture whose alpha × d (0.9) is below ½: the
/// part of each face a mask at 0.5 cuts away.
fn hole_fraction(dir: &std::path::Path) -> f64 {
    let img = image::open(dir.join("obj2gltf-specs/box-complex-material/diffuse.png"))
        .unwrap()
        .to_rgba8();
    let holes = img
        .pixels()
        .filter(|p| 0.9 * (p[3] as f64 / 255.0) < 0.5)
        .count();
    holes as f64 / (img.width() * img.height()) as f64
}

fn box_scene(dir: &std::path::Path, extra: &str, camera: &str, light: &str) -> Scene {
    let obj = dir.join("obj2gltf-specs/box-complex-material/box-complex-material.obj");
    let text = format!(
        "[render]\nwidth = 220\nheight = 220\nbackground = [0, 0.5, 1]\nencoding = \"linear\"\n\
         {camera}\n[[lights]]\ntype = \"ambient\"\nintensity = 0.25\n{light}\n\
         [[objects]]\nmesh = \"{}\"\n{extra}\n\
         [[objects]]\nmesh = {{ shape = \"plane\", size = 8 }}\ntransform = {{ translate = [0, -1.5, 0] }}\n\
         material = {{ ka = 1, kd = 1, ks = 0 }}\n",
        obj.display()
    );
    from_str(&text, Format::Toml, &test_output_dir().join("box.toml"))
        .unwrap()
        .scene
}

#[test]
fn the_obj2gltf_box_renders_with_its_holes() {
    let dir = assets_or_skip!("the_obj2gltf_box_renders_with_its_holes");
    let want = hole_fraction(&dir);
    assert!((0.2..0.3).contains(&want), "{want}");
    // Straight at the +z face (x, y in [−1, 1]: pixels 10–209), back faces
    // culled: through a hole the background (blue) shows (the floor is below).
    let camera = "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nprojection = \"orthographic\"\nheight = 2.2";
    let r = Renderer::new(2).unwrap();
    let holes = |extra: &str| {
        let f = r.render(&box_scene(&dir, extra, camera, "")).unwrap();
        let mut n = 0;
        for y in 10..210 {
            for x in 10..210 {
                if f.color[y * 220 + x][..3] == [0.0, 0.5, 1.0] {
                    n += 1;
                }
            }
        }
        (n as f64 / 40000.0, f)
    };
    let (opaque, _) = holes("");
    assert_eq!(opaque, 0.0, "without a mask the faces are whole");
    let (cut, f) = holes("alpha_mode = \"mask\"");
    if (cut - want).abs() > 0.01 {
        let png = test_output_dir().join("box-holes.png");
        gloss::output::save(&f, &png, Encoding::Srgb).unwrap();
        panic!(
            "{:.4} of the face is hole, the texture says {want:.4}; picture {}",
            cut,
            png.display()
        );
    }
}

#[test]
fn a_mask_casts_the_shadow_of_its_cut_out() {
    let dir = assets_or_skip!("a_mask_casts_the_shadow_of_its_cut_out");
    let want = hole_fraction(&dir);
    // Looking down at the floor from below the box (near plane at y = −1.2),
    // the sun straight down: the top and bottom faces' holes line up, so
    // the floor under the box is lit through that fraction of it.
    let camera = "[camera]\neye = [0, 10, 0]\ntarget = [0, 0, 0]\nup = [0, 0, -1]\n\
                  projection = \"orthographic\"\nheight = 2.2\nnear = 11.2\nfar = 12";
    let sun = "[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nshadows = true\nshadow_filter = \"hard\"";
    let r = Renderer::new(2).unwrap();
    let lit = |extra: &str| {
        let f = r.render(&box_scene(&dir, extra, camera, sun)).unwrap();
        let mut n = 0;
        for y in 10..210 {
            for x in 10..210 {
                // Lit floor: 0.25 + 1; in shadow: 0.25.
                if f.color[y * 220 + x][0] > 1.0 {
                    n += 1;
                }
            }
        }
        n as f64 / 40000.0
    };
    assert_eq!(lit(""), 0.0, "a whole box shadows its whole footprint");
    let through = lit("alpha_mode = \"mask\"");
    assert!(
        (through - want).abs() < 0.015,
        "{through:.4} of the footprint lit, the holes are {want:.4}"
    );
}

#[test]
fn alpha_keys_of_scene_files() {
    let parse = |object: &str| {
        gloss::scene_file::parse(
            &format!("[[objects]]\nmesh = {{ shape = \"cube\" }}\n{object}\n"),
            Format::Toml,
            std::path::Path::new("s.toml"),
        )
    };
    let d =
        parse("alpha_mode = \"mask\"\nalpha_cutoff = 0.25\nmaterial = { alpha = 0.6 }").unwrap();
    assert_eq!(
        d.objects[0].alpha_mode,
        Some(AlphaMode::Mask { cutoff: 0.25 })
    );
    assert_eq!(d.objects[0].material.as_ref().unwrap().alpha, 0.6);
    let d = parse("alpha_mode = \"blend\"").unwrap();
    assert_eq!(d.objects[0].alpha_mode, Some(AlphaMode::Blend));
    let d = parse("alpha_mode = \"mask\"").unwrap();
    assert_eq!(
        d.objects[0].alpha_mode,
        Some(AlphaMode::Mask { cutoff: 0.5 })
    );
    assert_eq!(parse("").unwrap().objects[0].alpha_mode, None);
    assert_eq!(Material::default().alpha, 1.0);
    assert_eq!(Material::default().alpha_mode, AlphaMode::Opaque);
    // The mode reaches every material of the built object.
    let loaded = from_str(
        "[[objects]]\nmesh = { shape = \"cube\" }\nalpha_mode = \"mask\"\nalpha_cutoff = 0.3\n",
        Format::Toml,
        std::path::Path::new("s.toml"),
    )
    .unwrap();
    assert!(loaded.scene.objects[0]
        .materials
        .iter()
        .all(|m| m.alpha_mode == AlphaMode::Mask { cutoff: 0.3 }));
    for (object, part) in [
        (
            "alpha_cutoff = 0.5",
            "3:16: objects[0].alpha_cutoff: has no effect without alpha_mode = \"mask\"",
        ),
        (
            "alpha_mode = \"opaque\"\nalpha_cutoff = 0.5",
            "has no effect without alpha_mode",
        ),
        (
            "alpha_mode = \"blend\"\nalpha_cutoff = 0.5",
            "has no effect without alpha_mode",
        ),
        ("alpha_mode = \"mak\"", "did you mean \"mask\""),
        (
            "alpha_mode = \"mask\"\nalpha_cutoff = 2",
            "must be between 0 and 1",
        ),
        (
            "material = { alpha = -0.1 }",
            "material.alpha: must be between 0 and 1",
        ),
    ] {
        let e = parse(object).unwrap_err().to_string();
        assert!(e.contains(part), "{object}: {e}");
    }
}

#[test]
fn mtl_d_and_tr_are_the_materials_alpha_with_a_warning_when_drawn_opaque() {
    let dir = crate::common::fresh_dir("suite", "mtl_alpha");
    std::fs::write(
        dir.join("m.mtl"),
        "newmtl a\nd 0.25\nnewmtl b\nTr 0.75\nnewmtl c\nd 0.5\nTr 0.9\nnewmtl e\nKd 1 1 1\n",
    )
    .unwrap();
    let mut obj = String::from("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    for m in ["a", "b", "c", "e"] {
        obj += &format!("usemtl {m}\nf 1 2 3\n");
    }
    std::fs::write(dir.join("m.obj"), obj).unwrap();
    let text = "[[objects]]\nmesh = \"m.obj\"\n";
    let loaded = from_str(text, Format::Toml, &dir.join("s.toml")).unwrap();
    let alphas: Vec<f32> = loaded.scene.objects[0]
        .materials
        .iter()
        .map(|m| m.alpha)
        .collect();
    // d, 1 − Tr, d over Tr, and opaque without either.
    assert_eq!(alphas, [0.25, 0.25, 0.5, 1.0]);
    let translucent = loaded
        .warnings
        .iter()
        .filter(|w| w.contains("is translucent") && w.contains("drawn opaque"))
        .count();
    assert_eq!(translucent, 3, "{:?}", loaded.warnings);
    // With a mode, no warning, and every slot masked.
    let loaded = from_str(
        &format!("{text}alpha_mode = \"mask\"\n"),
        Format::Toml,
        &dir.join("s.toml"),
    )
    .unwrap();
    assert!(loaded.warnings.iter().all(|w| !w.contains("translucent")));
    assert!(loaded.scene.objects[0]
        .materials
        .iter()
        .all(|m| matches!(m.alpha_mode, AlphaMode::Mask { .. })));
}

/// A quad of `size` at depth z facing the camera, of flat colour `c` (ambient
/// only) and opacity `alpha`, blended or opaque.
fn flat_quad(size: f32, z: f32, c: Vec3, alpha: f32, mode: AlphaMode) -> Object {
    Object {
        name: "quad".into(),
        mesh: Arc::new(uv_quad(size, size)),
        world_from_object: Mat4::from_translation(Vec3::new(0.0, 0.0, z)),
        materials: vec![Material {
            ka: c,
            kd: Vec3::ZERO,
            ks: Vec3::ZERO,
            alpha,
            alpha_mode: mode,
            ..Material::default()
        }],
        shading: Shading::Phong,
        cull: Cull::Back,
        interpolation: Interpolation::Perspective,
    }
}

fn blue_view(objects: Vec<Object>, samples: u32) -> Scene {
    let mut s = front_view(objects, samples);
    s.settings.background = [0.0, 0.0, 1.0, 1.0];
    s
}

#[test]
fn blending_lays_translucent_objects_back_to_front_over_the_opaque_ones() {
    let r = Renderer::new(2).unwrap();
    let at = |f: &gloss::Framebuffer, x: usize, y: usize| f.color[y * 64 + x];
    // White at α ¼ over an opaque red quad: ¼ white + ¾ red.
    let red = flat_quad(2.0, -1.0, Vec3::X, 1.0, AlphaMode::Opaque);
    let white = |a| flat_quad(1.0, 0.0, Vec3::ONE, a, AlphaMode::Blend);
    let f = r
        .render(&blue_view(vec![white(0.25), red.clone()], 1))
        .unwrap();
    assert_eq!(at(&f, 32, 32), [1.0, 0.25, 0.25, 1.0]);
    assert_eq!(
        at(&f, 2, 2),
        [1.0, 0.0, 0.0, 1.0],
        "red outside the white quad"
    );
    // The depth test is on: behind the opaque quad it is hidden.
    let behind = flat_quad(1.0, -2.0, Vec3::ONE, 0.25, AlphaMode::Blend);
    let f = r.render(&blue_view(vec![behind, red.clone()], 1)).unwrap();
    assert_eq!(at(&f, 32, 32), [1.0, 0.0, 0.0, 1.0]);
    // Two layers over the blue background: green at α ½ behind white at
    // α ¼ — (0, ½, ½), then ¼ + ¾ of that — whatever the scene order, and
    // neither writes the depth.
    let green = flat_quad(1.5, -0.5, Vec3::Y, 0.5, AlphaMode::Blend);
    let want = [0.25, 0.625, 0.625, 1.0];
    for objects in [
        vec![white(0.25), green.clone()],
        vec![green.clone(), white(0.25)],
    ] {
        let f = r.render(&blue_view(objects, 1)).unwrap();
        assert_eq!(at(&f, 32, 32), want);
        assert_eq!(
            f.depth[32 * 64 + 32],
            1.0,
            "blended surfaces write no depth"
        );
    }
    // α 0 leaves the picture as without the object; α 1 is the object.
    let f = r
        .render(&blue_view(vec![white(0.0), red.clone()], 1))
        .unwrap();
    assert_eq!(at(&f, 32, 32), [1.0, 0.0, 0.0, 1.0]);
    let f = r.render(&blue_view(vec![white(1.0), red], 1)).unwrap();
    assert_eq!(at(&f, 32, 32), [1.0, 1.0, 1.0, 1.0]);
}

#[test]
fn a_blended_mesh_has_no_seams_at_its_inner_edges() {
    // The quad's two triangles meet on its diagonal: with 4 samples, the
    // pixels the diagonal crosses are split between them, and each sample
    // still shows the surface once, so every pixel inside is the same.
    let r = Renderer::new(1).unwrap();
    let quad = flat_quad(1.5, 0.0, Vec3::ONE, 0.4, AlphaMode::Blend);
    let f = r.render(&blue_view(vec![quad], 4)).unwrap();
    let inside: Vec<[f32; 4]> = (14..50)
        .flat_map(|y| (14..50).map(move |x| (x, y)))
        .map(|(x, y)| f.color[y * 64 + x])
        .collect();
    let want = [0.4, 0.4, 1.0, 1.0];
    let worst = inside
        .iter()
        .map(|c| (0..4).map(|k| (c[k] - want[k]).abs()).fold(0.0, f32::max))
        .fold(0.0, f32::max);
    assert!(worst < 1e-6, "a pixel differs by {worst} from {want:?}");
    // And the same frame on more threads.
    let two = Renderer::new(2)
        .unwrap()
        .render(&blue_view(
            vec![flat_quad(1.5, 0.0, Vec3::ONE, 0.4, AlphaMode::Blend)],
            4,
        ))
        .unwrap();
    assert!(two.color == f.color);
}

#[test]
fn blend_order_triangles_shows_an_objects_far_side_through_its_near_side() {
    // One object of two parallel quads, z = 0 and z = −0.5, white at α ½,
    // over blue. By object only the nearest surface of each sample is
    // blended: ½ white + ½ blue. By triangle the far quad goes first, then
    // the near one over it: ¾ white + ¼ blue.
    let q = |z: f32| {
        [
            Vec3::new(-0.5, -0.5, z),
            Vec3::new(0.5, -0.5, z),
            Vec3::new(0.5, 0.5, z),
            Vec3::new(-0.5, 0.5, z),
        ]
    };
    let positions: Vec<Vec3> = q(0.0).into_iter().chain(q(-0.5)).collect();
    let mesh = gloss::Mesh::from_triangles(
        "two quads",
        positions,
        vec![Vec3::Z; 8],
        vec![glam::Vec2::ZERO; 8],
        vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]],
    )
    .unwrap();
    let mut object = flat_quad(1.0, 0.0, Vec3::ONE, 0.5, AlphaMode::Blend);
    object.mesh = Arc::new(mesh);
    let r = Renderer::new(2).unwrap();
    for (order, want) in [
        (gloss::BlendOrder::Objects, [0.5, 0.5, 1.0, 1.0]),
        (gloss::BlendOrder::Triangles, [0.75, 0.75, 1.0, 1.0]),
    ] {
        let mut s = blue_view(vec![object.clone()], 1);
        s.settings.blend_order = order;
        let f = r.render(&s).unwrap();
        assert_eq!(f.color[32 * 64 + 32], want, "{order:?}");
        assert_eq!(f.color[2 * 64 + 2], [0.0, 0.0, 1.0, 1.0], "{order:?}");
    }
    // The scene file's key.
    let d = gloss::scene_file::parse(
        "[render]\nblend_order = \"triangles\"\n",
        Format::Toml,
        std::path::Path::new("s.toml"),
    )
    .unwrap();
    assert_eq!(d.settings.blend_order, gloss::BlendOrder::Triangles);
    let e = gloss::scene_file::parse(
        "[render]\nblend_order = \"triangle\"\n",
        Format::Toml,
        std::path::Path::new("s.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("did you mean \"triangles\""), "{e}");
}

/// Issue 13 §2: an opaque object's texture with transparent texels had its
/// alpha ignored without a word. A warning says so now (not for glTF,
/// whose OPAQUE mode is the file's own choice), and not when the texture
/// is opaque or the object asks for its alpha.
#[test]
fn an_ignored_texture_alpha_is_warned() {
    let png = |alpha: u8| {
        let img = image::RgbaImage::from_fn(2, 2, |x, _| {
            image::Rgba([200, 100, 50, if x == 0 { alpha } else { 255 }])
        });
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        bytes.into_inner()
    };
    let mut files = gloss::resolve::Memory::new();
    files.insert("s/cut.png", png(0));
    files.insert("s/solid.png", png(255));
    let load = |texture: &str, mode: &str| {
        let text = format!(
            "[[objects]]\nmesh = {{ shape = \"plane\" }}\n{mode}texture = {{ image = \"{texture}\" }}\n"
        );
        gloss::scene_file::from_str_in(
            &files,
            &text,
            gloss::scene_file::Format::Toml,
            "s/scene.toml".as_ref(),
        )
        .unwrap()
        .warnings
    };
    let w = load("cut.png", "");
    assert!(
        w.iter().any(
            |w| w.contains("objects[0].mesh: the diffuse texture of material")
                && w.contains("alpha is ignored")
        ),
        "{w:?}"
    );
    assert!(load("solid.png", "").is_empty());
    assert!(load("cut.png", "alpha_mode = \"mask\"\n").is_empty());
    assert!(load("cut.png", "alpha_mode = \"blend\"\n").is_empty());
}
