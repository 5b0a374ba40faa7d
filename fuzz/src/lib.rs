//! The checks behind every fuzz target (docs/robustness.md, "Fuzzing").
//!
//! Each function takes the fuzzer's bytes, feeds them to one reader of the
//! library (or to the whole pipeline) and panics only where the library
//! broke a promise: a panic inside the library, an error without its file
//! (and, for scene files, without line and column), a loaded mesh that does
//! not validate, a frame with a value that is not finite, or a frame that
//! differs between one and two threads. An error for bad input is the
//! expected answer and is not a finding.
//!
//! The same file is compiled into the library's ordinary test suite
//! (`crates/gloss/tests/suite/fuzz_regressions.rs`, with `#[path]`), which
//! replays the committed corpus and every regression through these very
//! checks on the stable toolchain; so it uses nothing but `gloss`,
//! `arbitrary` and the standard library.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use arbitrary::{Result as ArbResult, Unstructured};
use glam::{Mat4, Quat, Vec2, Vec3};
use gloss::resolve::Memory;
use gloss::scene_file::{self, Format, LoadedScene, MeshSource, SceneDescription};
use gloss::{
    AlphaMode, BlendOrder, BumpMap, BumpSpace, Camera, ColorSpace, CubeMap, Cull, Encoding,
    EnvCombine, EnvSource, Environment, Error, Framebuffer, Interpolation, Light, LightingModel,
    Limits, MagFilter, Material, Mesh, MinFilter, NormalMap, OMapping, Object, Projection,
    Reflection, RenderSettings, Renderer, Sampler, Scene, Shading, Shadow, ShadowFilter, Shape,
    Surface, TexCoords, Texture, TextureMap, ToneMap, Wrap,
};

// ------------------------------------------------------------ bounds

/// What a fuzzed input may make the library decode: small, so that one
/// input takes milliseconds and a few MB. (Scenes are also held to the
/// scene-wide memory budget, docs/robustness.md "Budgets"; these bounds
/// keep each input fast.)
pub const FUZZ_LIMITS: Limits = Limits {
    max_width: 512,
    max_height: 512,
    max_bytes: 8 << 20,
    headers_only: false,
    memory_left: None,
};

/// Most triangles a fuzzed scene may build or render.
const MAX_FUZZ_TRIANGLES: u64 = 1 << 17;

/// The largest frame side, shadow map side and scene-made cube face the
/// scene targets render at (a scene asking for more is rendered smaller).
const MAX_FUZZ_SIDE: u32 = 16;
const MAX_FUZZ_SHADOW: u32 = 64;

fn clamp_limits(l: Limits) -> Limits {
    Limits {
        max_width: l.max_width.min(FUZZ_LIMITS.max_width),
        max_height: l.max_height.min(FUZZ_LIMITS.max_height),
        max_bytes: l.max_bytes.min(FUZZ_LIMITS.max_bytes),
        headers_only: l.headers_only,
        memory_left: l.memory_left,
    }
}

/// The triangles a built-in shape will have (an upper bound).
fn shape_triangles(s: &Shape) -> u64 {
    let seg = |n: u32| n.clamp(3, 4096) as u64;
    match *s {
        Shape::Teapot { level } => 64 * (level.clamp(1, 256) as u64).pow(2),
        Shape::UvSphere {
            segments, rings, ..
        } => 2 * seg(segments) * rings.clamp(2, 4096) as u64,
        Shape::Icosphere { subdivisions, .. } => 20 * 4u64.pow(subdivisions.min(8)),
        Shape::Cube { .. } => 12,
        Shape::Cylinder { segments, .. } | Shape::Cone { segments, .. } => 4 * seg(segments),
        Shape::Torus {
            segments_major,
            segments_minor,
            ..
        } => 2 * seg(segments_major) * seg(segments_minor),
        Shape::Plane { subdivisions, .. } => 2 * (subdivisions.clamp(1, 4096) as u64).pow(2),
    }
}

// ------------------------------------------------------------ fixtures

/// The folder the fuzzed scene file stands in (in memory).
pub const SCENE_DIR: &str = "scene";

fn png(w: u32, h: u32, seed: u32) -> Vec<u8> {
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    for j in 0..h {
        for i in 0..w {
            let c = if (i + j + seed) % 2 == 0 { 220 } else { 30 };
            rgba.extend_from_slice(&[c, (i * 40 + seed * 17) as u8, (j * 50) as u8, 255]);
        }
    }
    gloss::output::encode_rgba8(w, h, &rgba).expect("a small PNG")
}

/// The project's small test files (crates/gloss/tests/data/scenes) and a
/// few made here, under the names the project's scenes use: what a fuzzed
/// scene's references find.
fn fixtures() -> &'static Memory {
    static FILES: OnceLock<Memory> = OnceLock::new();
    FILES.get_or_init(|| {
        let mut m = Memory::new();
        let d = |name: &str| PathBuf::from(SCENE_DIR).join(name);
        m.insert(d("tri.obj"), &include_bytes!("../../crates/gloss/tests/data/scenes/tri.obj")[..]);
        m.insert(d("tri.mtl"), &include_bytes!("../../crates/gloss/tests/data/scenes/tri.mtl")[..]);
        m.insert(d("tri.gltf"), &include_bytes!("../../crates/gloss/tests/data/scenes/tri.gltf")[..]);
        let checker = &include_bytes!("../../crates/gloss/tests/data/scenes/checker.png")[..];
        for name in ["checker.png", "wood.png", "n.png", "bump.png"] {
            m.insert(d(name), checker);
        }
        m.insert(d("sky.png"), png(8, 4, 1));
        m.insert(d("cross.png"), png(8, 6, 2));
        m.insert(d("vcross.png"), png(6, 8, 3));
        for (k, face) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
            m.insert(d(&format!("sky/{face}.png")), png(4, 4, k as u32));
        }
        // A textured quad with an MTL of every map kind.
        m.insert(
            d("quad.obj"),
            &b"mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
vn 0 0 1\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"[..],
        );
        m.insert(
            d("quad.mtl"),
            &b"newmtl m\nKd 0.8 0.8 0.8\nKs 0.2 0.2 0.2\nNs 16\nmap_Kd -s 2 2 1 checker.png\n\
map_Ks wood.png\nbump -bm 0.5 bump.png\nnorm n.png\n"[..],
        );
        m
    })
}

/// A renderer of one thread and one of two, made once per process.
fn renderers() -> &'static (Renderer, Renderer) {
    static R: OnceLock<(Renderer, Renderer)> = OnceLock::new();
    R.get_or_init(|| {
        (
            Renderer::new(1).expect("1 thread"),
            Renderer::new(2).expect("2 threads"),
        )
    })
}

// ------------------------------------------------------------ checks shared

/// An error must name what it is about: `name` (a path, as given) appears
/// in its message.
fn check_error_names(e: &Error, name: &str) {
    let text = e.to_string();
    assert!(!text.trim().is_empty(), "an empty error message: {e:?}");
    if matches!(e, Error::Cancelled) {
        panic!("a load was cancelled with nobody cancelling it");
    }
    assert!(
        text.contains(name),
        "the error does not name {name}: {text}"
    );
}

/// A scene-file error starts with `file:line:column:`.
fn check_scene_error(e: &Error, file: &str) {
    let text = e.to_string();
    let rest = text
        .strip_prefix(file)
        .and_then(|r| r.strip_prefix(':'))
        .unwrap_or_else(|| panic!("the error does not start with {file}: {text}"));
    let mut parts = rest.splitn(3, ':');
    let line = parts.next().unwrap_or("");
    let col = parts.next().unwrap_or("");
    assert!(
        line.parse::<usize>().is_ok_and(|l| l >= 1) && col.parse::<usize>().is_ok_and(|c| c >= 1),
        "the error has no line:column after {file}: {text}"
    );
}

fn check_mesh(m: &Mesh, what: &str) {
    if let Err(e) = m.validate() {
        panic!("{what}: the loader returned an invalid mesh: {e}");
    }
}

fn check_frame(f: &Framebuffer, what: &str) {
    for (k, p) in f.color.iter().enumerate() {
        assert!(
            p.iter().all(|c| c.is_finite()),
            "{what}: pixel {k} is {p:?}"
        );
    }
    for (k, d) in f.depth.iter().enumerate() {
        assert!(!d.is_nan(), "{what}: depth {k} is NaN");
    }
}

fn check_texture(t: &Texture, what: &str) {
    for (k, l) in t.all_levels().iter().enumerate() {
        for j in 0..l.height() {
            for i in 0..l.width() {
                let c = l.texel(i, j);
                assert!(
                    c.iter().all(|v| v.is_finite()),
                    "{what}: level {k} texel ({i}, {j}) is {c:?}"
                );
            }
        }
    }
}

fn check_loaded(l: &LoadedScene, what: &str) {
    assert_eq!(l.sources.len(), l.scene.objects.len(), "{what}: sources");
    for o in &l.scene.objects {
        check_mesh(&o.mesh, what);
        assert!(
            !o.materials.is_empty(),
            "{what}: object {} has no material",
            o.name
        );
    }
}

/// Makes a loaded scene cheap to render: a frame of at most 16 × 16,
/// shadow maps and scene-made cube faces of at most 64, two bounces;
/// `None` when it has too many triangles for one input.
fn shrink(mut scene: Scene) -> Option<Scene> {
    let tris: u64 = scene
        .objects
        .iter()
        .map(|o| o.mesh.triangles.len() as u64)
        .sum();
    if tris > MAX_FUZZ_TRIANGLES {
        return None;
    }
    let s = &mut scene.settings;
    s.width = s.width.min(MAX_FUZZ_SIDE);
    s.height = s.height.min(MAX_FUZZ_SIDE);
    s.samples = s.samples.min(4);
    s.supersample = s.supersample.min(2);
    s.bounces = s.bounces.min(2);
    for l in &mut scene.lights {
        let cube = matches!(l, Light::Point { .. } | Light::Spot { .. });
        if let Light::Directional {
            shadow: Some(sh), ..
        }
        | Light::Point {
            shadow: Some(sh), ..
        }
        | Light::Spot {
            shadow: Some(sh), ..
        } = l
        {
            sh.resolution = sh.resolution_or_default(cube).min(MAX_FUZZ_SHADOW);
        }
    }
    for o in &mut scene.objects {
        for m in &mut o.materials {
            if let Some(Reflection {
                source: EnvSource::Scene { face_size },
                ..
            }) = &mut m.reflection
            {
                *face_size = (*face_size).min(MAX_FUZZ_SIDE);
            }
        }
    }
    Some(scene)
}

/// Renders on one thread; the frame must be all finite, or the error
/// must say something.
fn render_once(scene: &Scene, what: &str) {
    match renderers().0.render(scene) {
        Ok(f) => check_frame(&f, what),
        Err(e) => assert!(!e.to_string().trim().is_empty(), "{what}: an empty error"),
    }
}

// ------------------------------------------------------------ scene files

/// Builds a parsed scene through the fixtures, if it asks for little.
fn build_small(desc: SceneDescription, files: &Memory, name: &str) -> Option<LoadedScene> {
    let mut desc = desc;
    if desc.objects.len() > 256 {
        return None;
    }
    let mut tris = 0;
    for o in &desc.objects {
        if let MeshSource::Shape(s) = &o.mesh {
            tris += shape_triangles(s);
        }
    }
    if tris > MAX_FUZZ_TRIANGLES {
        return None;
    }
    desc.texture_limits = clamp_limits(desc.texture_limits);
    match desc.build_in(files) {
        Ok(l) => {
            check_loaded(&l, name);
            Some(l)
        }
        Err(e) => {
            check_scene_error(&e, name);
            None
        }
    }
}

/// Any bytes as a scene file in `format`: parsed; if it parses, built
/// through the in-memory fixtures (so references resolve without the
/// disk) and, if small, rendered at no more than 16 × 16.
pub fn scene_file(data: &[u8], format: Format) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let name = match format {
        Format::Toml => "scene/fuzz.toml",
        Format::Json => "scene/fuzz.json",
    };
    let desc = match scene_file::parse(text, format, Path::new(name)) {
        Ok(d) => d,
        Err(e) => return check_scene_error(&e, name),
    };
    if let Some(loaded) = build_small(desc, fixtures(), name) {
        if let Some(scene) = shrink(loaded.scene) {
            render_once(&scene, name);
        }
    }
}

// ------------------------------------------------------------ OBJ and MTL

/// Any bytes as an OBJ file, with the fixtures beside it (its `mtllib`
/// and maps may name them): an error naming the file, or a valid mesh.
pub fn obj(data: &[u8]) {
    let mut files = fixtures().clone();
    files.insert("scene/fuzz.obj", data.to_vec());
    match gloss::obj::load_in(&files, Path::new("scene/fuzz.obj")) {
        Ok(o) => check_mesh(&o.mesh, "fuzz.obj"),
        Err(e) => check_error_names(&e, "fuzz.obj"),
    }
}

/// Any bytes as the MTL library of a fixed OBJ (two faces, two
/// materials), loaded with the OBJ and then built as a scene object, so
/// the maps it names are decoded (they resolve to the fixtures).
pub fn mtl(data: &[u8]) {
    let mut files = fixtures().clone();
    files.insert("scene/fuzz.mtl", data.to_vec());
    files.insert(
        "scene/m.obj",
        &b"mtllib fuzz.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n\
usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 2/2 4/4 3/3\n"[..],
    );
    match gloss::obj::load_in(&files, Path::new("scene/m.obj")) {
        Ok(o) => check_mesh(&o.mesh, "m.obj"),
        Err(e) => {
            check_error_names(&e, "scene/");
            return;
        }
    }
    let text = "[render]\nwidth = 8\nheight = 8\n[[lights]]\ntype = \"directional\"\n\
direction = [0, 0, -1]\n[[objects]]\nmesh = \"m.obj\"\n";
    let name = "scene/mtl.toml";
    let desc = scene_file::parse(text, Format::Toml, Path::new(name)).expect("the fixed scene");
    if let Some(l) = build_small(desc, &files, name) {
        if let Some(scene) = shrink(l.scene) {
            render_once(&scene, name);
        }
    }
}

// ------------------------------------------------------------ glTF and GLB

/// The `uri`s of a glTF JSON's `buffers` and `images`, if it is JSON.
fn gltf_uris(json: &[u8]) -> (Vec<String>, Vec<String>) {
    let uris = |v: &serde_json::Value, key: &str| -> Vec<String> {
        v.get(key)
            .and_then(|a| a.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|b| b.get("uri")?.as_str().map(str::to_string))
                    .filter(|u| !u.starts_with("data:"))
                    .take(8)
                    .collect()
            })
            .unwrap_or_default()
    };
    match serde_json::from_slice::<serde_json::Value>(json) {
        Ok(v) => (uris(&v, "buffers"), uris(&v, "images")),
        Err(_) => (Vec::new(), Vec::new()),
    }
}

fn check_gltf(files: &Memory, path: &str) {
    match gloss::gltf::load_in(files, Path::new(path), &FUZZ_LIMITS) {
        Ok(g) => {
            for o in &g.objects {
                check_mesh(&o.mesh, path);
                assert!(
                    !o.materials.is_empty(),
                    "{path}: an object without a material"
                );
            }
        }
        Err(e) => check_error_names(&e, path),
    }
}

/// Input: a glTF JSON, then (after the first NUL byte, if any) the bytes
/// of its buffers. Every relative buffer `uri` it names holds those
/// bytes, every image `uri` a small PNG, all in a `resolve::Memory`.
pub fn gltf(data: &[u8]) {
    let (json, bin) = match data.iter().position(|&b| b == 0) {
        Some(k) => (&data[..k], &data[k + 1..]),
        None => (data, &[][..]),
    };
    let mut files = Memory::new();
    files.insert("model/fuzz.gltf", json.to_vec());
    let (buffers, images) = gltf_uris(json);
    let bin: Arc<[u8]> = bin.into();
    for u in buffers {
        files.insert(Path::new("model").join(u), bin.clone());
    }
    let picture: Arc<[u8]> = png(4, 4, 0).into();
    for u in images {
        files.insert(Path::new("model").join(u), picture.clone());
    }
    check_gltf(&files, "model/fuzz.gltf");
}

/// Any bytes as a GLB file (header, JSON chunk, BIN chunk), alone.
pub fn glb(data: &[u8]) {
    let mut files = Memory::new();
    files.insert("model/fuzz.glb", data.to_vec());
    check_gltf(&files, "model/fuzz.glb");
}

// ------------------------------------------------------------ images

/// Any bytes as an image file, each format the library decodes (chosen
/// by content, else by the extension) in both colour spaces, under
/// [`FUZZ_LIMITS`]: an error naming the file, or a texture whose every
/// texel is finite and within the limits.
pub fn image(data: &[u8]) {
    let mut files = Memory::new();
    for ext in ["png", "jpg", "tga", "hdr", "exr", "bmp"] {
        files.insert(format!("img/fuzz.{ext}"), data.to_vec());
    }
    for (k, ext) in ["png", "jpg", "tga", "hdr", "exr", "bmp"]
        .iter()
        .enumerate()
    {
        let name = format!("img/fuzz.{ext}");
        // A format known by its content decodes the same under every
        // name: both colour spaces under the first, one under the others
        // (where only content no format claims, such as TGA's, differs).
        let spaces: &[ColorSpace] = if k == 0 {
            &[ColorSpace::Srgb, ColorSpace::Linear]
        } else {
            &[ColorSpace::Srgb]
        };
        for &space in spaces {
            match gloss::image::load_in(&files, Path::new(&name), space, &FUZZ_LIMITS) {
                Ok(t) => {
                    let (w, h) = t.image_size();
                    assert!(w <= FUZZ_LIMITS.max_width && h <= FUZZ_LIMITS.max_height);
                    check_texture(&t, &name);
                }
                Err(e) => check_error_names(&e, &name),
            }
        }
    }
    match gloss::image::load_from_memory(
        data,
        Path::new("<memory>"),
        ColorSpace::Srgb,
        &FUZZ_LIMITS,
    ) {
        Ok(t) => check_texture(&t, "<memory>"),
        Err(e) => check_error_names(&e, "<memory>"),
    }
}

// ------------------------------------------------------------ environments

/// Directions all around, with zero, small and huge derivatives.
fn env_directions() -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for x in [-1.0f32, 0.0, 0.5, 1.0] {
        for y in [-1.0f32, 0.0, 0.7, 1.0] {
            for z in [-1.0f32, 0.0, 1.0] {
                for d in [0.0f32, 0.01, 1e6] {
                    out.push((Vec3::new(x, y, z), Vec3::new(d, 0.0, d)));
                }
            }
        }
    }
    out
}

fn check_environment(env: &Environment, what: &str) {
    let samplers = [
        Sampler::default(),
        Sampler {
            mag: MagFilter::Nearest,
            min: MinFilter::Nearest,
            wrap_u: Wrap::Clamp,
            wrap_v: Wrap::Mirror,
            ..Sampler::default()
        },
    ];
    for s in &samplers {
        for (dir, d) in env_directions() {
            if let Some(c) = env.sample(s, dir, d, Vec3::new(0.0, d.x, d.z)) {
                assert!(c.is_finite(), "{what}: looking along {dir} gives {c}");
            }
        }
    }
}

/// Any bytes as the image(s) of an environment, each way a scene file
/// makes one: the six faces of a cube (`cube = "faces/"`, every face
/// these bytes), a cross (`cross`), a latitude-longitude panorama
/// (`sphere`) and a cylinder one (`cylinder`); each built through a
/// `resolve::Memory`, looked up all around and drawn as a 4 × 4
/// background.
pub fn environment(data: &[u8]) {
    let bytes: Arc<[u8]> = data.into();
    let mut files = Memory::new();
    for face in ["px", "nx", "py", "ny", "pz", "nz"] {
        files.insert(format!("env/faces/{face}.png"), bytes.clone());
    }
    files.insert("env/picture.png", bytes.clone());
    for key in [
        "cube = \"faces/\"",
        "cross = \"picture.png\"",
        "sphere = \"picture.png\"",
        "cylinder = \"picture.png\"",
    ] {
        let text = format!(
            "[render]\nwidth = 4\nheight = 4\nenvironment = {{ {key} }}\n\
texture_limits = {{ max_width = 512, max_height = 512, max_bytes = 8388608 }}\n"
        );
        let name = "env/scene.toml";
        let desc =
            scene_file::parse(&text, Format::Toml, Path::new(name)).expect("the fixed scene");
        let Some(loaded) = build_small(desc, &files, name) else {
            continue;
        };
        let env = loaded
            .scene
            .settings
            .environment
            .clone()
            .expect("an environment");
        check_environment(&env, &key);
        render_once(&loaded.scene, &key);
    }
}

// ------------------------------------------------------------ random scenes

/// A float of any kind: mostly ordinary, sometimes NaN, ±∞, huge, tiny,
/// −0 or any bit pattern.
fn wild(u: &mut Unstructured) -> ArbResult<f32> {
    Ok(match u.int_in_range(0u8..=31)? {
        0 => f32::NAN,
        1 => f32::INFINITY,
        2 => f32::NEG_INFINITY,
        3 => f32::MAX,
        4 => -1e30,
        5 => 1e-30,
        6 => -0.0,
        7 => f32::from_bits(u.arbitrary()?),
        8 => 1e7,
        _ => tame(u, 4.0)?,
    })
}

/// An ordinary number in [−r, r].
fn tame(u: &mut Unstructured, r: f32) -> ArbResult<f32> {
    Ok(u.int_in_range(-1000i32..=1000)? as f32 / 1000.0 * r)
}

/// A number a scene file would take for a colour or a factor: [0, r].
fn amount(u: &mut Unstructured, r: f32) -> ArbResult<f32> {
    Ok(u.int_in_range(0u32..=1000)? as f32 / 1000.0 * r)
}

fn wild3(u: &mut Unstructured) -> ArbResult<Vec3> {
    Ok(Vec3::new(wild(u)?, wild(u)?, wild(u)?))
}

fn tame3(u: &mut Unstructured, r: f32) -> ArbResult<Vec3> {
    Ok(Vec3::new(tame(u, r)?, tame(u, r)?, tame(u, r)?))
}

fn colour(u: &mut Unstructured, r: f32) -> ArbResult<Vec3> {
    Ok(Vec3::new(amount(u, r)?, amount(u, r)?, amount(u, r)?))
}

fn sampler(u: &mut Unstructured) -> ArbResult<Sampler> {
    Ok(Sampler {
        mag: *u.choose(&[MagFilter::Nearest, MagFilter::Linear])?,
        min: *u.choose(&MinFilter::EVERY)?,
        wrap_u: *u.choose(&[Wrap::Repeat, Wrap::Clamp, Wrap::Mirror])?,
        wrap_v: *u.choose(&[Wrap::Repeat, Wrap::Clamp, Wrap::Mirror])?,
        lod_bias: tame(u, 8.0)?,
        max_anisotropy: 1.0 + amount(u, 63.0)?,
    })
}

fn texture(u: &mut Unstructured) -> ArbResult<Arc<Texture>> {
    let w = u.int_in_range(1u32..=8)?;
    let h = u.int_in_range(1u32..=8)?;
    let mut data = Vec::with_capacity((w * h * 4) as usize);
    for _ in 0..w * h * 4 {
        data.push(amount(u, 2.0)?);
    }
    Ok(Arc::new(
        Texture::from_rgba_f32(w, h, &data).expect("a small finite texture"),
    ))
}

fn texture_map(u: &mut Unstructured, mesh: &Mesh) -> ArbResult<TextureMap> {
    let coords = if u.ratio(1, 2)? {
        TexCoords::Uv
    } else {
        let surface = *u.choose(&[
            Surface::Plane,
            Surface::Cylinder,
            Surface::Sphere,
            Surface::Box,
        ])?;
        let via = *u.choose(&[
            OMapping::Normal,
            OMapping::Centroid,
            OMapping::SurfaceNormal,
            OMapping::Reflection,
        ])?;
        TexCoords::fit(surface, via, mesh).unwrap_or(TexCoords::Uv)
    };
    Ok(TextureMap {
        texture: texture(u)?,
        sampler: sampler(u)?,
        coords,
        scale: Vec2::new(tame(u, 8.0)?, tame(u, 8.0)?),
        offset: Vec2::new(tame(u, 2.0)?, tame(u, 2.0)?),
        rotation: tame(u, 360.0)?,
    })
}

fn environment_of(u: &mut Unstructured) -> ArbResult<Arc<Environment>> {
    Ok(Arc::new(match u.int_in_range(0u8..=2)? {
        0 => {
            let n = u.int_in_range(1u32..=4)?;
            let mut faces = Vec::new();
            for _ in 0..6 {
                let mut data = Vec::new();
                for _ in 0..n * n * 4 {
                    data.push(amount(u, 2.0)?);
                }
                faces.push(Texture::from_rgba_f32(n, n, &data).expect("a face"));
            }
            Environment::Cube(CubeMap::new(faces.try_into().expect("six")).expect("square faces"))
        }
        1 => Environment::Sphere((*texture(u)?).clone()),
        _ => Environment::Cylinder((*texture(u)?).clone()),
    }))
}

fn random_mesh(u: &mut Unstructured) -> ArbResult<Mesh> {
    let n = u.int_in_range(0usize..=12)?;
    let mut positions = Vec::with_capacity(n);
    for _ in 0..n {
        positions.push(if u.ratio(1, 4)? {
            wild3(u)?
        } else {
            tame3(u, 2.0)?
        });
    }
    let normals = if u.ratio(1, 2)? {
        (0..n).map(|_| wild3(u)).collect::<ArbResult<_>>()?
    } else {
        Vec::new()
    };
    let uvs = if u.ratio(1, 2)? {
        (0..n)
            .map(|_| Ok(Vec2::new(wild(u)?, wild(u)?)))
            .collect::<ArbResult<_>>()?
    } else {
        Vec::new()
    };
    let t = u.int_in_range(0usize..=10)?;
    let mut triangles = Vec::with_capacity(t);
    for _ in 0..t {
        let mut tri = [0u32; 3];
        for c in &mut tri {
            *c = u.int_in_range(0u32..=n.max(1) as u32 - 1)?;
        }
        triangles.push(tri);
    }
    let mesh = Mesh::from_triangles("fuzz", positions.clone(), normals, uvs, triangles.clone());
    // A mesh the library refuses (non-unit normals, …) is tried again
    // without the parts it refused, so the renderer still gets geometry.
    Ok(match mesh {
        Ok(m) => m,
        Err(_) => {
            match Mesh::from_triangles("fuzz", positions, Vec::new(), Vec::new(), triangles) {
                Ok(m) => m,
                Err(_) => {
                    Mesh::from_triangles("fuzz", Vec::new(), Vec::new(), Vec::new(), Vec::new())
                        .expect("an empty mesh")
                }
            }
        }
    })
}

fn material(u: &mut Unstructured, mesh: &Mesh) -> ArbResult<Material> {
    let mut m = Material {
        ka: colour(u, 1.0)?,
        kd: colour(u, 1.0)?,
        ks: colour(u, 1.0)?,
        shininess: amount(u, 256.0)?,
        emission: colour(u, 2.0)?,
        model: *u.choose(&[LightingModel::Phong, LightingModel::Blinn])?,
        miss_color: colour(u, 1.0)?,
        alpha: amount(u, 1.0)?,
        alpha_mode: match u.int_in_range(0u8..=2)? {
            0 => AlphaMode::Opaque,
            1 => AlphaMode::Mask {
                cutoff: amount(u, 1.0)?,
            },
            _ => AlphaMode::Blend,
        },
        ..Material::default()
    };
    if u.ratio(1, 2)? {
        m.diffuse_map = Some(texture_map(u, mesh)?);
    }
    if u.ratio(1, 4)? {
        m.specular_map = Some(texture_map(u, mesh)?);
    }
    if u.ratio(1, 3)? {
        m.bump = Some(BumpMap {
            map: texture_map(u, mesh)?,
            strength: tame(u, 4.0)?,
            space: *u.choose(&[BumpSpace::Surface, BumpSpace::Texel])?,
        });
    }
    if u.ratio(1, 4)? {
        m.normal_map = Some(NormalMap {
            map: texture_map(u, mesh)?,
            scale: tame(u, 2.0)?,
        });
    }
    if u.ratio(1, 3)? {
        m.reflection = Some(Reflection {
            source: if u.ratio(1, 2)? {
                EnvSource::Scene {
                    face_size: u.int_in_range(1u32..=8)?,
                }
            } else {
                EnvSource::Map(environment_of(u)?)
            },
            sampler: sampler(u)?,
            reflectivity: colour(u, 1.0)?,
            combine: *u.choose(&[EnvCombine::Add, EnvCombine::Mix, EnvCombine::Multiply])?,
        });
    }
    Ok(m)
}

fn shadow(u: &mut Unstructured) -> ArbResult<Option<Shadow>> {
    if !u.ratio(1, 3)? {
        return Ok(None);
    }
    Ok(Some(Shadow {
        bias: amount(u, 4.0)?,
        slope_bias: amount(u, 4.0)?,
        filter: *u.choose(&[ShadowFilter::Hard, ShadowFilter::Pcf])?,
        kernel: u.int_in_range(1u32..=7)?,
        resolution: u.int_in_range(1u32..=32)?,
        bounds: if u.ratio(1, 2)? {
            Some((wild3(u)?, wild3(u)?))
        } else {
            None
        },
    }))
}

fn light(u: &mut Unstructured) -> ArbResult<Light> {
    let attenuation = |u: &mut Unstructured| -> ArbResult<[f32; 3]> {
        Ok([amount(u, 2.0)?, amount(u, 1.0)?, amount(u, 1.0)?])
    };
    Ok(match u.int_in_range(0u8..=3)? {
        0 => Light::Ambient {
            color: colour(u, 1.0)?,
        },
        1 => Light::Directional {
            direction: wild3(u)?,
            color: colour(u, 2.0)?,
            shadow: shadow(u)?,
        },
        2 => Light::Point {
            position: wild3(u)?,
            color: colour(u, 2.0)?,
            attenuation: attenuation(u)?,
            shadow: shadow(u)?,
        },
        _ => {
            let inner = amount(u, 60.0)?;
            Light::Spot {
                position: wild3(u)?,
                direction: wild3(u)?,
                color: colour(u, 2.0)?,
                attenuation: attenuation(u)?,
                inner_deg: inner,
                outer_deg: inner + 0.5 + amount(u, 29.0)?,
                shadow: shadow(u)?,
            }
        }
    })
}

fn transform(u: &mut Unstructured) -> ArbResult<Mat4> {
    Ok(match u.int_in_range(0u8..=5)? {
        0 => Mat4::IDENTITY,
        1 => {
            let mut m = [0.0f32; 16];
            for v in &mut m {
                *v = wild(u)?;
            }
            Mat4::from_cols_array(&m)
        }
        _ => Mat4::from_scale_rotation_translation(
            Vec3::new(
                tame(u, 3.0)? + 0.01,
                tame(u, 3.0)? + 0.01,
                tame(u, 3.0)? + 0.01,
            ),
            Quat::from_euler(
                glam::EulerRot::XYZ,
                tame(u, 3.2)?,
                tame(u, 3.2)?,
                tame(u, 3.2)?,
            ),
            if u.ratio(1, 5)? {
                wild3(u)?
            } else {
                tame3(u, 3.0)?
            },
        ),
    })
}

fn camera(u: &mut Unstructured) -> ArbResult<Camera> {
    let pick = |u: &mut Unstructured, r: f32| -> ArbResult<f32> {
        if u.ratio(1, 6)? {
            wild(u)
        } else {
            tame(u, r)
        }
    };
    let eye = if u.ratio(1, 6)? {
        wild3(u)?
    } else {
        Vec3::new(0.0, 0.0, 4.0) + tame3(u, 3.0)?
    };
    Ok(Camera {
        eye,
        target: if u.ratio(1, 6)? {
            wild3(u)?
        } else {
            tame3(u, 1.0)?
        },
        up: if u.ratio(1, 6)? { wild3(u)? } else { Vec3::Y },
        projection: if u.ratio(1, 4)? {
            Projection::Orthographic {
                height: pick(u, 8.0)?,
            }
        } else {
            Projection::Perspective {
                fov_y_deg: 1.0 + amount(u, 178.0)?,
            }
        },
        near: if u.ratio(1, 6)? {
            wild(u)?
        } else {
            0.01 + amount(u, 1.0)?
        },
        far: if u.ratio(1, 6)? {
            wild(u)?
        } else {
            2.0 + amount(u, 100.0)?
        },
    })
}

/// A random small scene, every part of the model drawn from `u`.
pub fn random_scene(u: &mut Unstructured) -> ArbResult<Scene> {
    let settings = RenderSettings {
        width: u.int_in_range(1u32..=16)?,
        height: u.int_in_range(1u32..=16)?,
        background: [
            amount(u, 1.0)?,
            amount(u, 1.0)?,
            amount(u, 1.0)?,
            amount(u, 1.0)?,
        ],
        encoding: *u.choose(&[Encoding::Srgb, Encoding::Linear])?,
        exposure: tame(u, 4.0)?,
        tone_map: *u.choose(&[ToneMap::None, ToneMap::Reinhard, ToneMap::Aces])?,
        samples: *u.choose(&[0u32, 1, 2, 4, 8, 16])?,
        supersample: u.int_in_range(1u32..=2)?,
        environment: if u.ratio(1, 4)? {
            Some(environment_of(u)?)
        } else {
            None
        },
        bounces: u.int_in_range(1u32..=2)?,
        blend_order: *u.choose(&[BlendOrder::Objects, BlendOrder::Triangles])?,
        ..RenderSettings::default()
    };
    let lights = (0..u.int_in_range(0usize..=3)?)
        .map(|_| light(u))
        .collect::<ArbResult<Vec<_>>>()?;
    let mut objects = Vec::new();
    for k in 0..u.int_in_range(0usize..=3)? {
        let mesh = if u.ratio(1, 4)? {
            Shape::Cube {
                size: tame(u, 2.0)?,
            }
            .mesh()
        } else {
            random_mesh(u)?
        };
        let slots = u.int_in_range(1usize..=2)?;
        let materials = (0..slots)
            .map(|_| material(u, &mesh))
            .collect::<ArbResult<Vec<_>>>()?;
        objects.push(Object {
            name: format!("object {k}"),
            mesh: Arc::new(mesh),
            world_from_object: transform(u)?,
            materials,
            shading: *u.choose(&[Shading::Constant, Shading::Gouraud, Shading::Phong])?,
            cull: *u.choose(&[Cull::Back, Cull::Front, Cull::None])?,
            interpolation: *u.choose(&[Interpolation::Perspective, Interpolation::Screen])?,
        });
    }
    Ok(Scene {
        settings,
        camera: camera(u)?,
        lights,
        objects,
    })
}

/// Any bytes as a random scene ([`random_scene`]), rendered on one thread
/// and on two: the same answer (the same bytes, or the same error), and
/// every value of the frame finite.
pub fn render(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(scene) = random_scene(&mut u) else {
        return;
    };
    let (one, two) = renderers();
    match (one.render(&scene), two.render(&scene)) {
        (Ok(a), Ok(b)) => {
            check_frame(&a, "random scene");
            let bits = |f: &Framebuffer| -> Vec<u32> {
                f.color.iter().flatten().map(|c| c.to_bits()).collect()
            };
            assert!(
                bits(&a) == bits(&b),
                "1 and 2 threads give different frames"
            );
            let depth =
                |f: &Framebuffer| -> Vec<u32> { f.depth.iter().map(|d| d.to_bits()).collect() };
            assert!(
                depth(&a) == depth(&b),
                "1 and 2 threads give different depths"
            );
        }
        (Err(a), Err(b)) => {
            assert_eq!(
                a.to_string(),
                b.to_string(),
                "1 and 2 threads fail differently"
            );
            assert!(!a.to_string().trim().is_empty());
        }
        (a, b) => panic!(
            "1 thread gives {:?}, 2 threads {:?}",
            a.map(|_| "a frame"),
            b.map(|_| "a frame")
        ),
    }
}

/// Every target by name: what the corpus replay in the test suite calls.
pub const TARGETS: &[(&str, fn(&[u8]))] = &[
    ("scene_toml", |d| scene_file(d, Format::Toml)),
    ("scene_json", |d| scene_file(d, Format::Json)),
    ("obj", obj),
    ("mtl", mtl),
    ("gltf", gltf),
    ("glb", glb),
    ("image", image),
    ("environment", environment),
    ("render", render),
];
