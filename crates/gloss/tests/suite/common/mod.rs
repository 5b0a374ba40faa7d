//! Helpers shared by the integration tests: a seeded PRNG, test meshes built
//! here (independent of `geometry::shapes`), scene builders, clip-space
//! helpers that mirror conventions §1–2 in f64, and an f64 evaluation of the Phong
//! lighting model of conventions §4.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use glam::{DVec3, Mat4, Vec2, Vec3, Vec4};
use gloss::testing::raster::{SetupMode, NO_TRIANGLE};
use gloss::Mesh;
use gloss::{
    Camera, Cull, Interpolation, Light, LightingModel, Material, Object, Projection,
    RenderSettings, Scene, Shading,
};

// ---------------------------------------------------------------- randomness

/// SplitMix64: small, seeded, good enough for test inputs.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    pub fn rangef(&mut self, lo: f32, hi: f32) -> f32 {
        self.range(lo as f64, hi as f64) as f32
    }
    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    /// A uniformly distributed unit vector.
    pub fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.rangef(-1.0, 1.0),
                self.rangef(-1.0, 1.0),
                self.rangef(-1.0, 1.0),
            );
            let l = v.length_squared();
            if l > 1e-3 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }
}

// ---------------------------------------------------------------- meshes

/// A welded unit icosphere: `subdivisions` times split every triangle in
/// four, midpoints pushed to the sphere. Counter-clockwise from outside.
pub fn icosphere(subdivisions: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ];
    let mut pos: Vec<DVec3> = raw
        .iter()
        .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
        .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let mut m = |i: u32, j: u32| -> u32 {
                let key = (i.min(j), i.max(j));
                *mid.entry(key).or_insert_with(|| {
                    pos.push(((pos[i as usize] + pos[j as usize]) * 0.5).normalize());
                    (pos.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    // Counter-clockwise seen from outside.
    for t in tris.iter_mut() {
        let [a, b, c] = t.map(|i| pos[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            t.swap(1, 2);
        }
    }
    (pos.iter().map(|p| p.as_vec3()).collect(), tris)
}

/// A sphere mesh of `radius` with exact analytic normals (the unit
/// positions), each triangle its own polygon.
pub fn sphere_mesh(radius: f32, subdivisions: u32) -> Mesh {
    let (pos, tris) = icosphere(subdivisions);
    let normals = pos.clone();
    let positions = pos.iter().map(|p| *p * radius).collect();
    Mesh::from_triangles("test-sphere", positions, normals, Vec::new(), tris).unwrap()
}

/// A square in the plane z = 0, facing +z, corners at ±half, normals +z.
pub fn square_mesh(half: f32) -> Mesh {
    let positions = vec![
        Vec3::new(-half, -half, 0.0),
        Vec3::new(half, -half, 0.0),
        Vec3::new(half, half, 0.0),
        Vec3::new(-half, half, 0.0),
    ];
    let normals = vec![Vec3::Z; 4];
    let uvs = vec![Vec2::ZERO; 4];
    Mesh::from_triangles(
        "test-square",
        positions,
        normals,
        uvs,
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap()
}

/// `n` random triangles in the box [−r, r]³ around `centre`, each with its
/// own three vertices and random unit vertex normals.
pub fn triangle_soup(rng: &mut Rng, n: usize, centre: Vec3, r: f32) -> Mesh {
    let mut positions = Vec::with_capacity(3 * n);
    let mut normals = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let c = centre + Vec3::new(rng.rangef(-r, r), rng.rangef(-r, r), rng.rangef(-r, r));
        let s = rng.rangef(0.05, 0.6) * r;
        for _ in 0..3 {
            positions.push(c + rng.unit() * s);
            normals.push(rng.unit());
        }
    }
    let tris = (0..n as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Mesh::from_triangles("test-soup", positions, normals, Vec::new(), tris).unwrap()
}

// ---------------------------------------------------------------- scenes

pub fn object(mesh: Mesh, material: Material, shading: Shading, cull: Cull) -> Object {
    Object {
        name: mesh.name.clone(),
        mesh: Arc::new(mesh),
        world_from_object: Mat4::IDENTITY,
        materials: vec![material],
        shading,
        cull,
        interpolation: Interpolation::Perspective,
    }
}

/// Turns every light's shadows off.
pub fn without_shadows(scene: &mut Scene) {
    for l in &mut scene.lights {
        match l {
            Light::Directional { shadow, .. }
            | Light::Point { shadow, .. }
            | Light::Spot { shadow, .. } => *shadow = None,
            Light::Ambient { .. } => {}
        }
    }
}

pub fn scene(
    width: u32,
    height: u32,
    camera: Camera,
    lights: Vec<Light>,
    objects: Vec<Object>,
) -> Scene {
    Scene {
        settings: RenderSettings {
            width,
            height,
            background: [0.0, 0.0, 0.0, 1.0],
            threads: 0,
            ..RenderSettings::default()
        },
        camera,
        lights,
        objects,
    }
}

pub fn perspective_camera(eye: Vec3, target: Vec3, fov_y_deg: f32) -> Camera {
    Camera {
        eye,
        target,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg },
        near: 0.1,
        far: 100.0,
    }
}

/// `clip_from_world` exactly as the renderer computes it.
pub fn clip_from_world(cam: &Camera, width: u32, height: u32) -> Mat4 {
    cam.clip_from_view(width as f32 / height as f32) * cam.view_from_world()
}

/// The clip-space triangles of an object, computed as the vertex stage does.
pub fn clip_triangles(o: &Object, clip_from_world: Mat4) -> Vec<[Vec4; 3]> {
    let m = clip_from_world * o.world_from_object;
    let clip: Vec<Vec4> = o.mesh.positions.iter().map(|p| m * p.extend(1.0)).collect();
    o.mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| clip[i as usize]))
        .collect()
}

pub fn mode(cull: Cull, interpolation: Interpolation) -> SetupMode {
    SetupMode {
        cull,
        interpolation,
    }
}

pub const NONE: u32 = NO_TRIANGLE;

// ---------------------------------------------------------------- clip space

/// Clip position of pixel-space point (px, py) (y down) at NDC depth z,
/// multiplied by w (so that the divide gives back (px, py)).
pub fn px_clip(px: f64, py: f64, z: f64, w: f64, width: u32, height: u32) -> Vec4 {
    let x = 2.0 * px / width as f64 - 1.0;
    let y = 1.0 - 2.0 * py / height as f64;
    Vec4::new((x * w) as f32, (y * w) as f32, (z * w) as f32, w as f32)
}

/// Screen position in pixels (y down) of a clip vertex, in f64 (conventions §1).
pub fn screen(c: Vec4, width: u32, height: u32) -> (f64, f64) {
    let iw = 1.0 / c.w as f64;
    (
        (c.x as f64 * iw + 1.0) * 0.5 * width as f64,
        (1.0 - c.y as f64 * iw) * 0.5 * height as f64,
    )
}

/// The same, snapped to 1/256 pixel (conventions §2), in pixels.
pub fn snapped(c: Vec4, width: u32, height: u32) -> (f64, f64) {
    let (x, y) = screen(c, width, height);
    ((x * 256.0).round() / 256.0, (y * 256.0).round() / 256.0)
}

/// Screen-space barycentrics of (x, y) in the triangle p (f64).
pub fn screen_bary(p: [(f64, f64); 3], x: f64, y: f64) -> [f64; 3] {
    let area = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[2].0 - p[0].0) * (p[1].1 - p[0].1);
    let e = |a: (f64, f64), b: (f64, f64)| (b.0 - a.0) * (y - a.1) - (x - a.0) * (b.1 - a.1);
    [
        e(p[1], p[2]) / area,
        e(p[2], p[0]) / area,
        e(p[0], p[1]) / area,
    ]
}

/// Is the pixel-space point (x, y) (in NDC through `ndc`) on the visible part
/// of the clip-space triangle `t`? Exact homogeneous test in f64: solve for
/// the point of the triangle's plane on the pixel's ray, then ask that it is
/// inside the triangle, in front of the eye (w > 0) and between the near and
/// far planes (−w ≤ z ≤ w). None when the system is singular.
pub fn visible_at(t: &[Vec4; 3], ndc_x: f64, ndc_y: f64) -> Option<bool> {
    let c = t.map(|v| [v.x as f64, v.y as f64, v.z as f64, v.w as f64]);
    // Σλ_k (x_k − X w_k) = 0, Σλ_k (y_k − Y w_k) = 0, Σλ_k = 1.
    let m = [
        [
            c[0][0] - ndc_x * c[0][3],
            c[1][0] - ndc_x * c[1][3],
            c[2][0] - ndc_x * c[2][3],
        ],
        [
            c[0][1] - ndc_y * c[0][3],
            c[1][1] - ndc_y * c[1][3],
            c[2][1] - ndc_y * c[2][3],
        ],
        [1.0, 1.0, 1.0],
    ];
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(m);
    let scale = m[0]
        .iter()
        .chain(m[1].iter())
        .fold(0f64, |a, v| a.max(v.abs()));
    if d.abs() <= 1e-300 || d.abs() < scale * scale * 1e-12 {
        return None;
    }
    let mut lam = [0f64; 3];
    for k in 0..3 {
        let mut mk = m;
        for r in 0..3 {
            mk[r][k] = if r == 2 { 1.0 } else { 0.0 };
        }
        lam[k] = det(mk) / d;
    }
    let w: f64 = (0..3).map(|k| lam[k] * c[k][3]).sum();
    let z: f64 = (0..3).map(|k| lam[k] * c[k][2]).sum();
    Some(lam.iter().all(|&l| l >= 0.0) && w > 0.0 && z + w >= 0.0 && w - z >= 0.0)
}

/// Expected coverage of pixel (x, y) by clip triangle `t`: Some(inside) when
/// the answer is the same over a square of ±`margin` pixels around the
/// centre (so snapping and rounding cannot change it), else None.
pub fn certain_coverage(
    t: &[Vec4; 3],
    x: u32,
    y: u32,
    width: u32,
    height: u32,
    margin: f64,
) -> Option<bool> {
    let mut answer = None;
    for (dx, dy) in [
        (0.0, 0.0),
        (-1.0, -1.0),
        (1.0, -1.0),
        (-1.0, 1.0),
        (1.0, 1.0),
    ] {
        let px = x as f64 + 0.5 + dx * margin;
        let py = y as f64 + 0.5 + dy * margin;
        let v = visible_at(
            t,
            2.0 * px / width as f64 - 1.0,
            1.0 - 2.0 * py / height as f64,
        )?;
        match answer {
            None => answer = Some(v),
            Some(a) if a != v => return None,
            _ => {}
        }
    }
    answer
}

// ---------------------------------------------------------------- lighting in f64

pub fn d3(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// conventions §4 in f64: I = ke + ka⊙Ia + Σ att·Il⊙[kd·max(N·L,0) + ks·max(R·V,0)^n·step(N·L)].
pub fn phong_f64(p: DVec3, n: DVec3, eye: DVec3, m: &Material, lights: &[Light]) -> DVec3 {
    let v = (eye - p).normalize();
    let mut out = d3(m.emission);
    for l in lights {
        let (to_light, il) = match *l {
            Light::Ambient { color } => {
                out += d3(m.ka) * d3(color);
                continue;
            }
            Light::Directional {
                direction, color, ..
            } => ((-d3(direction)).normalize(), d3(color)),
            Light::Point {
                position,
                color,
                attenuation: [c, lin, q],
                ..
            } => {
                let d = d3(position) - p;
                let dist = d.length();
                let att = 1.0 / (c as f64 + lin as f64 * dist + q as f64 * dist * dist);
                (d / dist, d3(color) * att)
            }
            Light::Spot {
                position,
                direction,
                color,
                attenuation: [c, lin, q],
                inner_deg,
                outer_deg,
                ..
            } => {
                let d = d3(position) - p;
                let dist = d.length();
                let att = 1.0 / (c as f64 + lin as f64 * dist + q as f64 * dist * dist);
                let l = d / dist;
                let (ci, co) = (
                    (inner_deg as f64).to_radians().cos(),
                    (outer_deg as f64).to_radians().cos(),
                );
                let t = ((-l.dot(d3(direction).normalize()) - co) / (ci - co)).clamp(0.0, 1.0);
                (l, d3(color) * att * (t * t * (3.0 - 2.0 * t)))
            }
        };
        let ndl = n.dot(to_light);
        if ndl <= 0.0 {
            continue;
        }
        let s = match m.model {
            LightingModel::Phong => (2.0 * ndl * n - to_light).dot(v),
            LightingModel::Blinn => n.dot((to_light + v).normalize()),
        };
        let spec = if s > 0.0 {
            s.powf(m.shininess as f64)
        } else {
            0.0
        };
        out += il * (d3(m.kd) * ndl + d3(m.ks) * spec);
    }
    out
}

// ---------------------------------------------------------------- output

/// `target/test-output/`, created on demand.
pub fn test_output_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let dir = target.join("test-output");
    std::fs::create_dir_all(&dir).expect("create target/test-output");
    dir.canonicalize().unwrap_or(dir)
}

// ------------------------------------------------ texturing and scene files

/// A quad in the plane z = 0, facing +z, `w × h` world units centred on the
/// origin, uv (0, 0) at the bottom left and (1, 1) at the top right.
pub fn uv_quad(w: f32, h: f32) -> Mesh {
    let (x, y) = (w / 2.0, h / 2.0);
    Mesh::from_triangles(
        "quad",
        vec![
            Vec3::new(-x, -y, 0.0),
            Vec3::new(x, -y, 0.0),
            Vec3::new(x, y, 0.0),
            Vec3::new(-x, y, 0.0),
        ],
        vec![Vec3::Z; 4],
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap()
}

/// An orthographic camera at +z looking down −z that shows `height` world
/// units vertically.
pub fn ortho_camera(height: f32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 5.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: Projection::Orthographic { height },
        near: 0.1,
        far: 100.0,
    }
}

/// A fresh, empty folder for one test, named after the test binary and the
/// test.
pub fn fresh_dir(binary: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gloss-{binary}-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The scene's object called `name`.
pub fn object_named<'a>(scene: &'a Scene, name: &str) -> &'a Object {
    scene
        .objects
        .iter()
        .find(|o| o.name == name)
        .unwrap_or_else(|| panic!("no object {name}"))
}

/// The parts of a scene-file error; panics on any other error.
pub fn scene_error(e: gloss::Error) -> (PathBuf, usize, usize, String) {
    match e {
        gloss::Error::Scene {
            file,
            line,
            column,
            message,
        } => (file, line, column, message),
        other => panic!("expected a scene error, got {other}"),
    }
}

// ------------------------------------------------------------ shared assets

/// Where the shared third-party assets are looked for: `GLOSS_ASSETS`, else
/// `../shared/assets` beside the checkout.
pub fn assets_path() -> PathBuf {
    std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/assets"
            ))
        })
}

/// The shared assets folder, if it is there.
pub fn assets_dir() -> Option<PathBuf> {
    let dir = assets_path();
    dir.is_dir().then_some(dir)
}

/// The assets folder, or print why test `$test` is skipped and return.
#[macro_export]
macro_rules! assets_or_skip {
    ($test:expr) => {
        match $crate::common::assets_dir() {
            Some(dir) => dir,
            None => {
                println!(
                    "SKIPPED: {} because the test assets ({}) are missing (set GLOSS_ASSETS)",
                    $test,
                    $crate::common::assets_path().display()
                );
                return;
            }
        }
    };
}

/// A one-quad mesh whose single MTL material is `mtl`, with uvs or without.
pub fn quad_with(mtl: gloss::MtlMaterial, uvs: bool) -> Mesh {
    let uv = if uvs {
        vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]
    } else {
        Vec::new()
    };
    let m = Mesh::from_triangles(
        "quad",
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        Vec::new(),
        uv,
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    edit(m, |p| p.materials = vec![mtl])
}

/// `m` changed by `f` and checked again (a mesh cannot be changed in place).
pub fn edit(m: Mesh, f: impl FnOnce(&mut gloss::MeshParts)) -> Mesh {
    let mut p = m.into_parts();
    f(&mut p);
    Mesh::new(p).unwrap()
}

/// CRC-32 (PNG's, ISO-HDLC) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A valid 2×2 PNG whose IHDR is rewritten to declare `w × h`, CRC fixed.
pub fn png_declaring(path: &std::path::Path, w: u32, h: u32) {
    let small = path.with_extension("small.png");
    gloss::output::save_rgba8(&small, 2, 2, &[200; 16]).unwrap();
    let mut b = std::fs::read(&small).unwrap();
    // Signature (8), length (4), "IHDR" at 12..16, width 16..20, height 20..24,
    // then depth, colour type, compression, filter, interlace, CRC at 29..33.
    assert_eq!(&b[12..16], b"IHDR");
    b[16..20].copy_from_slice(&w.to_be_bytes());
    b[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&b[12..29]);
    b[29..33].copy_from_slice(&crc.to_be_bytes());
    std::fs::write(path, &b).unwrap();
}

// ---------------------------------------------------------- instruction sets

/// Runs `f` once with each instruction set this CPU has made the process's
/// ([`gloss::Isa::set_active`]), narrowest first, and then returns to the
/// widest. A lock keeps two such tests from switching under each other
/// (tests that do not switch may run on either: the bits are the same).
/// Says on stderr which sets it could not run here.
pub fn on_each_isa(mut f: impl FnMut(gloss::Isa)) {
    static SWITCH: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _held = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    for isa in gloss::Isa::ALL {
        if !isa.supported() {
            eprintln!("skipped {isa}: this CPU does not have it");
            continue;
        }
        isa.set_active().unwrap();
        f(isa);
        assert_eq!(
            gloss::Isa::active(),
            isa,
            "something switched the set meanwhile"
        );
    }
    gloss::Isa::best().set_active().unwrap();
}
