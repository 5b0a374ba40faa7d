//! Environment maps (conventions §10): an image on an intermediate surface at
//! infinity, looked up by direction alone.
//!
//! - [`CubeMap`]: six square faces in OpenGL order +x, −x, +y, −y, +z, −z,
//!   each with its own mip chain, oriented as the OpenGL cube map (the face
//!   table of [`crate::mapping::cube_face_uv`]; ties between axes go to z,
//!   then y, then x). Built from six images ([`load_cube_faces`](crate::image::load_cube_faces), named
//!   by one of [`FACE_SCHEMES`]), from one cross-layout
//!   image ([`CubeMap::from_cross`]) or from six rendered views.
//! - [`Environment::Sphere`]: a latitude-longitude image (u the azimuth,
//!   v the elevation, as the sphere S-map of conventions §7), from a file
//!   or rendered from a procedural pattern (the sky of
//!   [`Procedural::Sky`](super::procedural::Procedural::Sky)).
//! - [`Environment::Cylinder`]: the cylinder S-map at infinity; directions
//!   beyond its rims (or along the axis) miss.
//!
//! **Filtering is seamless across cube faces** (GL_TEXTURE_CUBE_MAP_SEAMLESS,
//! GL 4.5 §8.13.1): a bilinear footprint that leaves a face takes the texels
//! of the adjacent face — found by turning the outside texel's centre into a
//! direction and choosing the face again — and at a cube corner, where the
//! fourth texel does not exist, it is the average of the other three (so a
//! lookup exactly at a corner is the mean of the three faces' corner texels).
//! The level of detail comes from the derivatives of the face coordinates
//! (the direction's derivatives through the chosen face's projection
//! Jacobian, [`face_coords`], in f32), as for a 2D texture of the face's
//! size. Magnification nearest/linear and the six GL
//! minification filters are honoured; anisotropic and EWA act as trilinear
//! on cube maps (their footprints do not cross faces).

use glam::{DVec3, Vec2, Vec3};

use super::sampler::{floor_f32, floor_index, frac_of, lerp4, LevelPick};
use super::{Level, Sampler, TexCoord, Texture};
use crate::error::{Error, Result};
use crate::mapping::{self, Surface};

use crate::simd::{lane, Vec3x4};

/// Six square faces of equal size, OpenGL order, each with its mip chain.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeMap {
    faces: [Texture; 6],
}

/// An environment: what a reflected (or background) view ray sees.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// A cube map, looked up by the dominant axis of the direction (conventions §10).
    Cube(CubeMap),
    /// Latitude-longitude image.
    Sphere(Texture),
    /// Cylinder image (u around the axis y, v up it; seen within 45° of the horizon).
    Cylinder(Texture),
}

/// The naming schemes of six face files that
/// [`load_cube_faces`](crate::image::load_cube_faces) recognises, each in
/// the face order +x, −x, +y, −y, +z, −z (matched without regard to case).
/// The last is the one OpenGL tutorials ship: right = +x, left = −x,
/// top = +y, bottom = −y, front = +z, back = −z, the order in which they
/// load the faces into `GL_TEXTURE_CUBE_MAP_POSITIVE_X + i`.
pub const FACE_SCHEMES: [[&str; 6]; 4] = [
    ["px", "nx", "py", "ny", "pz", "nz"],
    ["posx", "negx", "posy", "negy", "posz", "negz"],
    ["+x", "-x", "+y", "-y", "+z", "-z"],
    ["right", "left", "top", "bottom", "front", "back"],
];

/// The short name of each face (+x … −z), as messages and the scene
/// file's `cube = { px = …, … }` table name them.
pub const FACE_NAMES: [&str; 6] = FACE_SCHEMES[0];

impl CubeMap {
    /// A cube map from six textures (+x, −x, +y, −y, +z, −z); every face must
    /// be square and of the same size.
    pub fn new(faces: [Texture; 6]) -> Result<CubeMap> {
        // By the images' sizes, so that stand-ins (Texture::stand_in) of
        // faces that differ are refused as the faces would be.
        let n = faces[0].image_size().0;
        for (k, f) in faces.iter().enumerate() {
            let (w, h) = f.image_size();
            if w != h || w != n {
                return Err(Error::Invalid {
                    what: "cube map",
                    message: format!(
                        "face {} is {w}x{h}; every face must be square and {n}x{n} like face {}",
                        FACE_NAMES[k], FACE_NAMES[0]
                    ),
                });
            }
        }
        Ok(CubeMap { faces })
    }

    /// Side of the faces' level 0.
    pub fn size(&self) -> u32 {
        self.faces[0].width()
    }

    /// Face `k` (OpenGL order).
    pub fn face(&self, k: usize) -> &Texture {
        &self.faces[k]
    }

    /// Cuts a cross-layout image into faces: a horizontal cross (4:3, the
    /// middle row −x, +z, +x, −z, with +y above and −y below +z) or a
    /// vertical cross (3:4, the middle column +y, +z, −y, −z top to bottom,
    /// −x left and +x right of +z, the −z face upside down as such crosses
    /// store it). The faces are used as cut (the +y face's top edge meets −z,
    /// its bottom edge +z), which is the OpenGL orientation of every face.
    pub fn from_cross(cross: &Texture) -> Result<CubeMap> {
        let (w, h) = cross.image_size();
        let base = cross.level(0).expect("level 0");
        let cut = |col: u32, row: u32, n: u32, flip: bool| -> Result<Texture> {
            if cross.stands_in_for().is_some() {
                return Ok(Texture::stand_in(n, n));
            }
            let mut data = Vec::with_capacity((n * n * 4) as usize);
            for j in 0..n {
                for i in 0..n {
                    let (x, y) = if flip {
                        (col * n + n - 1 - i, row * n + n - 1 - j)
                    } else {
                        (col * n + i, row * n + j)
                    };
                    data.extend_from_slice(&base.texel(x, y));
                }
            }
            Texture::from_rgba_f32(n, n, &data)
        };
        let faces = if w * 3 == h * 4 && w % 4 == 0 {
            let n = w / 4;
            // (column, row) of +x, −x, +y, −y, +z, −z.
            [
                cut(2, 1, n, false)?,
                cut(0, 1, n, false)?,
                cut(1, 0, n, false)?,
                cut(1, 2, n, false)?,
                cut(1, 1, n, false)?,
                cut(3, 1, n, false)?,
            ]
        } else if h * 3 == w * 4 && h % 4 == 0 {
            let n = w / 3;
            [
                cut(2, 1, n, false)?,
                cut(0, 1, n, false)?,
                cut(1, 0, n, false)?,
                cut(1, 2, n, false)?,
                cut(1, 1, n, false)?,
                cut(1, 3, n, true)?,
            ]
        } else {
            return Err(Error::Invalid {
                what: "cube map",
                message: format!(
                    "a {w}x{h} image is not a cross layout (4:3 horizontal or 3:4 vertical, sides a multiple of 4 and 3)"
                ),
            });
        };
        CubeMap::new(faces)
    }

    /// The filtered colour seen along `dir` (need not be unit) with the
    /// direction's screen derivatives `ddx`, `ddy` (zero: magnification).
    pub fn sample(&self, s: &Sampler, dir: Vec3, ddx: Vec3, ddy: Vec3) -> [f32; 4] {
        let (face, tc) = face_coords(dir, ddx, ddy);
        let uv = tc.uv;
        let n = self.size();
        let lambda = super::lod(&tc, n, n, s.lod_bias);
        let f = face as usize;
        let q = self.faces[0].levels() - 1;
        let level = |k: usize| self.faces[f].level(k).expect("level");
        // The sampler's mip rule; bilinear texels are filtered across the
        // face edges (seamless), nearest ones are not.
        let p = LevelPick::of(s, q, lambda);
        let one = |k: usize| {
            if p.linear {
                self.seamless_bilinear(f, k, uv)
            } else {
                nearest_face(level(k), uv)
            }
        };
        if p.blend {
            lerp4(one(p.a), one(p.b), p.f)
        } else {
            one(p.a)
        }
    }

    /// Four lookups, the directions and their differentials as lanes
    /// (`[x, y, z]`, each four lanes wide): lane k is
    /// `self.sample(s, dir_k, ddx_k, ddy_k)`, bit for bit. When the four lanes share a face, their face coordinates are
    /// computed together (the expressions of the scalar lookup) and, where
    /// every footprint lies inside the face, the four trilinear lookups run
    /// together ([`Texture::sample4_inside`]); otherwise lane by lane.
    pub fn sample4(&self, s: &Sampler, dir: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> [[f32; 4]; 4] {
        if let Some(face) = shared_face(dir) {
            if let Some(c) = self.sample4_on(s, face, dir, ddx, ddy) {
                return c;
            }
        }
        std::array::from_fn(|k| self.sample(s, lane(dir, k), lane(ddx, k), lane(ddy, k)))
    }

    /// [`CubeMap::sample4`] of four directions on `face`: `None` where a
    /// lane's major component is not positive (zero or NaN) or a footprint
    /// leaves the face.
    #[inline(always)]
    fn sample4_on(
        &self,
        s: &Sampler,
        face: u8,
        dir: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
    ) -> Option<[[f32; 4]; 4]> {
        let [u, v, lambda] = self.face_coords4(s, face, dir, ddx, ddy)?;
        self.faces[face as usize].sample4_inside(s, u, v, lambda)
    }

    /// The RGB of eight lookups, lanes 0–3 the directions and differentials
    /// `lo` (`[dir, ddx, ddy]`, as [`CubeMap::sample4`] takes them) and
    /// lanes 4–7 `hi`: lane k of plane c is channel c of `self.sample`, bit
    /// for bit. `None` unless the eight share a face and every footprint
    /// lies inside it (and the eight-lane kernel takes them,
    /// `Texture::sample8_rgb_inside`).
    pub fn sample8_rgb(
        &self,
        s: &Sampler,
        lo: [&Vec3x4; 3],
        hi: [&Vec3x4; 3],
    ) -> Option<[[f32; 8]; 3]> {
        let face = shared_face(lo[0]).filter(|&f| shared_face(hi[0]) == Some(f))?;
        let a = self.face_coords4(s, face, lo[0], lo[1], lo[2])?;
        let b = self.face_coords4(s, face, hi[0], hi[1], hi[2])?;
        let mut lanes = [[0f32; 8]; 3];
        for (c, l) in lanes.iter_mut().enumerate() {
            l[..4].copy_from_slice(&a[c]);
            l[4..].copy_from_slice(&b[c]);
        }
        let [u, v, lambda] = &lanes;
        self.faces[face as usize].sample8_rgb_inside(s, u, v, lambda)
    }

    /// The face coordinates (u, v) and λ of four directions on `face`
    /// (the scalar lookup's expressions, four lanes): `None` where a lane's
    /// major component is not positive (zero or NaN).
    #[inline(always)]
    fn face_coords4(
        &self,
        s: &Sampler,
        face: u8,
        dir: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
    ) -> Option<[[f32; 4]; 3]> {
        use wide::f32x4;
        let f = face as usize;
        let axis = f / 2;
        let ma = dir[axis].abs();
        if !ma.simd_gt(f32x4::ZERO).all() {
            return None;
        }
        let (s_axis, s_neg, t_axis, t_neg) = mapping::CUBE_FACE_AXES[f];
        let pick = |v: &Vec3x4, axis: usize, neg: bool| {
            let x = v[axis];
            if neg {
                -x
            } else {
                x
            }
        };
        let half = f32x4::splat(0.5);
        let a = pick(dir, s_axis, s_neg) / ma;
        let b = pick(dir, t_axis, t_neg) / ma;
        let h = half / ma;
        let d = |dd: &Vec3x4| {
            let dma = pick(dd, axis, f % 2 == 1);
            (
                ((pick(dd, s_axis, s_neg) - a * dma) * h).to_array(),
                (-((pick(dd, t_axis, t_neg) - b * dma) * h)).to_array(),
            )
        };
        let n = self.size();
        let lambda = super::lod4(d(ddx), d(ddy), n, n, s.lod_bias);
        let u = (a + f32x4::ONE) * half;
        let v = f32x4::ONE - (b + f32x4::ONE) * half;
        Some([u.to_array(), v.to_array(), lambda])
    }

    /// GL linear on level `k` of face `f` around `uv`, taking texels across
    /// the face edges from the neighbouring faces.
    fn seamless_bilinear(&self, f: usize, k: usize, uv: Vec2) -> [f32; 4] {
        let l = self.faces[f].level(k).expect("level");
        let n = l.width() as i64;
        let x = uv.x * n as f32 - 0.5;
        let y = (1.0 - uv.y) * n as f32 - 0.5;
        let (i0, j0) = (floor_index(x), floor_index(y));
        let a = frac(x);
        let b = frac(y);
        let lerp = |t: [[f32; 4]; 4]| -> [f32; 4] {
            std::array::from_fn(|c| {
                let top = t[0][c] + a * (t[1][c] - t[0][c]);
                let bottom = t[2][c] + a * (t[3][c] - t[2][c]);
                top + b * (bottom - top)
            })
        };
        // Most footprints lie inside the face: its four texels directly.
        if i0 >= 0 && j0 >= 0 && i0 + 1 < n && j0 + 1 < n {
            let (i, j) = (i0 as u32, j0 as u32);
            return lerp([
                l.texel(i, j),
                l.texel(i + 1, j),
                l.texel(i, j + 1),
                l.texel(i + 1, j + 1),
            ]);
        }
        let mut t = [
            self.texel(f, k, i0, j0),
            self.texel(f, k, i0 + 1, j0),
            self.texel(f, k, i0, j0 + 1),
            self.texel(f, k, i0 + 1, j0 + 1),
        ];
        // At a cube corner one of the four does not exist: the mean of the others.
        if let Some(missing) = t.iter().position(Option::is_none) {
            let mut sum = [0f32; 4];
            for v in t.iter().flatten() {
                for c in 0..4 {
                    sum[c] += v[c];
                }
            }
            t[missing] = Some(sum.map(|v| v / 3.0));
        }
        lerp(t.map(|v| v.unwrap_or([0.0; 4])))
    }

    /// Texel (i, j) of level k of face f, where i or j may be one beyond the
    /// face: then the adjacent face's texel; `None` beyond a corner.
    fn texel(&self, f: usize, k: usize, i: i64, j: i64) -> Option<[f32; 4]> {
        let l = self.faces[f].level(k).expect("level");
        let n = l.width() as i64;
        let inside = |v: i64| (0..n).contains(&v);
        match (inside(i), inside(j)) {
            (true, true) => Some(l.texel(i as u32, j as u32)),
            (false, false) => None,
            _ => {
                let (g, ig, jg) = across_edge(f, n, i, j);
                let lg = self.faces[g].level(k).expect("level");
                Some(lg.texel(ig as u32, jg as u32))
            }
        }
    }
}

/// One texel coordinate of the neighbouring face across an edge, in terms
/// of the position `t` along the edge on an n × n face.
#[derive(Clone, Copy, Debug, PartialEq)]
enum EdgeCoord {
    Along,
    Reversed,
    First,
    Last,
}

/// Texel (i, j) one beyond an edge of face f (exactly one of i, j outside
/// [0, n)): the face it lies on and its texel there. The cube's edges join
/// texel rows to texel rows, so this is a table of the 24 face sides
/// ([`edge_table`]), exact for every size.
fn across_edge(f: usize, n: i64, i: i64, j: i64) -> (usize, i64, i64) {
    let (side, t) = match (i < 0, i >= n, j < 0) {
        (true, _, _) => (0, j),
        (_, true, _) => (1, j),
        (_, _, true) => (2, i),
        _ => (3, i),
    };
    let (g, ci, cj) = edge_table()[f][side];
    let at = |c: EdgeCoord| match c {
        EdgeCoord::Along => t,
        EdgeCoord::Reversed => n - 1 - t,
        EdgeCoord::First => 0,
        EdgeCoord::Last => n - 1,
    };
    (g, at(ci), at(cj))
}

/// Per face and side (i = −1, i = n, j = −1, j = n): the neighbouring face
/// and how its texel coordinates follow from the position along the edge.
/// Found once from the geometry ([`edge_by_direction`]: the outside texel's
/// centre turned into a direction, its face chosen again) on 8 × 8 faces.
fn edge_table() -> &'static [[(usize, EdgeCoord, EdgeCoord); 4]; 6] {
    static TABLE: std::sync::OnceLock<[[(usize, EdgeCoord, EdgeCoord); 4]; 6]> =
        std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        const N: i64 = 8;
        // At t = 1 the coordinate along the edge is 1 or N − 2; the other 0 or N − 1.
        let coord = |v: i64| match v {
            1 => EdgeCoord::Along,
            v if v == N - 2 => EdgeCoord::Reversed,
            0 => EdgeCoord::First,
            _ => EdgeCoord::Last,
        };
        std::array::from_fn(|f| {
            std::array::from_fn(|side| {
                let (i, j) = [(-1, 1), (N, 1), (1, -1), (1, N)][side];
                let (g, ig, jg) = edge_by_direction(f, N, i, j);
                (g, coord(ig), coord(jg))
            })
        })
    })
}

/// [`across_edge`] from the geometry: the outside texel's centre as a
/// direction, then its face and texel.
fn edge_by_direction(f: usize, n: i64, i: i64, j: i64) -> (usize, i64, i64) {
    let sc = 2.0 * (i as f64 + 0.5) / n as f64 - 1.0;
    let tc = 2.0 * (j as f64 + 0.5) / n as f64 - 1.0;
    let d = face_direction(f, sc, tc);
    let (g, uv) = mapping::cube_face_uv(d.as_vec3());
    let ig = ((uv.x as f64 * n as f64).floor() as i64).clamp(0, n - 1);
    let jg = (((1.0 - uv.y as f64) * n as f64).floor() as i64).clamp(0, n - 1);
    (g as usize, ig, jg)
}

/// The direction of face coordinates (sc, tc) ∈ [−1, 1]² (tc counted from
/// the face image's top row) on face f: the inverse of the GL face table.
pub fn face_direction(f: usize, sc: f64, tc: f64) -> DVec3 {
    match f {
        0 => DVec3::new(1.0, -tc, -sc),
        1 => DVec3::new(-1.0, -tc, sc),
        2 => DVec3::new(sc, 1.0, tc),
        3 => DVec3::new(sc, -1.0, -tc),
        4 => DVec3::new(sc, -tc, 1.0),
        _ => DVec3::new(-sc, -tc, -1.0),
    }
}

fn nearest_face(l: &Level, uv: Vec2) -> [f32; 4] {
    let n = l.width() as i64;
    let i = floor_index(uv.x * n as f32).clamp(0, n - 1);
    let j = floor_index((1.0 - uv.y) * n as f32).clamp(0, n - 1);
    l.texel(i as u32, j as u32)
}

/// frac(x) in [0, 1] (0 for non-finite x): the sampler's own.
fn frac(x: f32) -> f32 {
    frac_of(x, floor_f32(x))
}

impl Environment {
    /// The colour seen along `dir` with its screen derivatives; `None` where
    /// a cylinder environment has nothing (beyond its rims).
    pub fn sample(&self, s: &Sampler, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Option<Vec3> {
        let c = match self {
            Environment::Cube(c) => c.sample(s, dir, ddx, ddy),
            Environment::Sphere(t) => sample_projected(t, Surface::Sphere, s, dir, ddx, ddy)?,
            Environment::Cylinder(t) => sample_projected(t, Surface::Cylinder, s, dir, ddx, ddy)?,
        };
        Some(Vec3::new(c[0], c[1], c[2]))
    }
}

impl Environment {
    /// Four lookups: lane k is `self.sample(s, dir_k, ddx_k, ddy_k)` of the
    /// lanes' vectors, bit for bit (cube maps four at a time where they can,
    /// [`CubeMap::sample4`]).
    pub fn sample4(
        &self,
        s: &Sampler,
        dir: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
    ) -> [Option<Vec3>; 4] {
        match self {
            Environment::Cube(c) => c
                .sample4(s, dir, ddx, ddy)
                .map(|c| Some(Vec3::new(c[0], c[1], c[2]))),
            _ => std::array::from_fn(|k| self.sample(s, lane(dir, k), lane(ddx, k), lane(ddy, k))),
        }
    }

    /// [`CubeMap::sample8_rgb`] for a cube map; `None` for the other
    /// environments.
    pub fn sample8_rgb(
        &self,
        s: &Sampler,
        lo: [&Vec3x4; 3],
        hi: [&Vec3x4; 3],
    ) -> Option<[[f32; 8]; 3]> {
        match self {
            Environment::Cube(c) => c.sample8_rgb(s, lo, hi),
            _ => None,
        }
    }
}

fn sample_projected(
    t: &Texture,
    surface: Surface,
    s: &Sampler,
    dir: Vec3,
    ddx: Vec3,
    ddy: Vec3,
) -> Option<[f32; 4]> {
    let uv = mapping::environment_uv(surface, dir)?;
    let d = |dd: Vec3| match mapping::environment_uv(surface, dir + dd) {
        Some(o) => Vec2::new(mapping::wrap_du(o.x - uv.x), o.y - uv.y),
        None => Vec2::ZERO,
    };
    let tc = TexCoord {
        uv,
        duv_dx: d(ddx),
        duv_dy: d(ddy),
    };
    Some(t.sample_tc(*s, &tc))
}

/// The face of four directions ([`mapping::cube_face`], the same choices
/// in four lanes) when they share it; `None` when they do not.
#[inline(always)]
fn shared_face(dir: &Vec3x4) -> Option<u8> {
    use wide::f32x4;
    let [x, y, z] = dir.map(|c| c.abs());
    // Ties to z, then y, then x.
    let zs = (z.simd_ge(x) & z.simd_ge(y)).to_bitmask();
    let ys = y.simd_ge(x).to_bitmask() & !zs & 0b1111;
    let axis = match (zs, ys) {
        (0b1111, _) => 2,
        (0, 0b1111) => 1,
        (0, 0) => 0,
        _ => return None,
    };
    // +0 counts as +.
    match dir[axis].simd_lt(f32x4::ZERO).to_bitmask() {
        0 => Some(2 * axis as u8),
        0b1111 => Some(2 * axis as u8 + 1),
        _ => None,
    }
}

/// The face of `dir` and its face coordinates in f32, for lookups: (u, v)
/// by the table of [`mapping::cube_face_uv`] — with a = sc/ma and
/// b = tc/ma, u = (a + 1)·½ and v = 1 − (b + 1)·½ — and their derivatives
/// along `ddx` and `ddy` through the projection's Jacobian at `dir`:
/// ∂u = (∂sc − a·∂ma)·h and ∂v = −((∂tc − b·∂ma)·h) with h = ½/ma, where
/// ∂sc, ∂tc and ∂ma are the face's components of the differential (the sign
/// of ma's axis taken off ∂ma). The exact first-order derivative on the
/// chosen face, as pbrt takes its ray differentials; a zero (or NaN)
/// direction gives face 4 at (0.5, 0.5) with zero derivatives. The four-lane
/// [`CubeMap::sample4`] evaluates the same expressions in the same order.
pub fn face_coords(dir: Vec3, ddx: Vec3, ddy: Vec3) -> (u8, TexCoord) {
    let face = mapping::cube_face(dir);
    let axis = face as usize / 2;
    let ma = dir[axis].abs();
    if ma.is_nan() || ma <= 0.0 {
        return (
            4,
            TexCoord {
                uv: Vec2::splat(0.5),
                ..TexCoord::default()
            },
        );
    }
    let (s_axis, s_neg, t_axis, t_neg) = mapping::CUBE_FACE_AXES[face as usize];
    let pick = |v: Vec3, axis: usize, neg: bool| if neg { -v[axis] } else { v[axis] };
    let ma_neg = face % 2 == 1;
    let a = pick(dir, s_axis, s_neg) / ma;
    let b = pick(dir, t_axis, t_neg) / ma;
    let h = 0.5 / ma;
    let d = |dd: Vec3| {
        let dma = pick(dd, axis, ma_neg);
        Vec2::new(
            (pick(dd, s_axis, s_neg) - a * dma) * h,
            -((pick(dd, t_axis, t_neg) - b * dma) * h),
        )
    };
    let tc = TexCoord {
        uv: Vec2::new((a + 1.0) * 0.5, 1.0 - (b + 1.0) * 0.5),
        duv_dx: d(ddx),
        duv_dy: d(ddy),
    };
    (face, tc)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(n: u32, c: [f32; 4]) -> Texture {
        Texture::from_rgba_f32(n, n, &c.repeat((n * n) as usize)).unwrap()
    }

    /// [`CubeMap::sample8_rgb`] where it answers: channel c of the scalar
    /// lookup in lane k, for eight neighbouring directions (most on one face
    /// and inside it) with differentials from magnification to far down the
    /// chain; and on AVX2 it answers.
    #[test]
    fn sample8_rgb_is_the_scalar_cube_lookup_bit_for_bit() {
        let mut x = 0x2468_ace0_1357_9bdfu64;
        let mut unit = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 40) as f32 / (1u64 << 24) as f32
        };
        // 8-bit faces (every channel b / 255), so the levels have mirrors.
        let faces = [0; 6].map(|_| {
            let data: Vec<u8> = (0..32 * 32 * 4).map(|_| (unit() * 256.0) as u8).collect();
            Texture::from_rgba8(32, 32, &data, crate::color::ColorSpace::Linear).unwrap()
        });
        let cube = CubeMap::new(faces).unwrap();
        let s = Sampler::default();
        let (mut answered, groups) = (0, 2000);
        for _ in 0..groups {
            let spread = [0.01, 0.2][(unit() * 2.0) as usize % 2];
            let step = [1e-4, 3e-3, 0.05][(unit() * 3.0) as usize % 3];
            let mut v3 = || Vec3::new(unit(), unit(), unit()) - 0.5;
            let c = v3() * 2.0;
            let dirs: [Vec3; 8] = std::array::from_fn(|_| c + v3() * spread);
            let ddx: [Vec3; 8] = std::array::from_fn(|_| v3() * step);
            let ddy: [Vec3; 8] = std::array::from_fn(|_| v3() * step);
            let lanes = |v: &[Vec3; 8], h: usize| -> Vec3x4 {
                std::array::from_fn(|i| wide::f32x4::from([0, 1, 2, 3].map(|k| v[4 * h + k][i])))
            };
            let (lo, hi) = (
                [lanes(&dirs, 0), lanes(&ddx, 0), lanes(&ddy, 0)],
                [lanes(&dirs, 1), lanes(&ddx, 1), lanes(&ddy, 1)],
            );
            let fast = cube.sample8_rgb(&s, [&lo[0], &lo[1], &lo[2]], [&hi[0], &hi[1], &hi[2]]);
            let Some(fast) = fast else { continue };
            for k in 0..8 {
                let slow = cube.sample(&s, dirs[k], ddx[k], ddy[k]);
                for c in 0..3 {
                    assert_eq!(
                        fast[c][k].to_bits(),
                        slow[c].to_bits(),
                        "lane {k} channel {c}: {:?} {:?} {:?}",
                        dirs[k],
                        ddx[k],
                        ddy[k]
                    );
                }
            }
            answered += 1;
        }
        if crate::simd::isa::Isa::active() == crate::simd::isa::Isa::Avx2 {
            assert!(answered > groups / 4, "{answered} of {groups} groups");
        }
    }

    #[test]
    fn face_direction_inverts_the_face_table() {
        for f in 0..6 {
            for (sc, tc) in [(0.3, -0.6), (-0.9, 0.2), (0.0, 0.0)] {
                let d = face_direction(f, sc, tc);
                let (g, uv) = mapping::cube_face_uv(d.as_vec3());
                assert_eq!(g as usize, f);
                let s = (sc + 1.0) / 2.0;
                let t = (tc + 1.0) / 2.0;
                assert!((uv.x as f64 - s).abs() < 1e-6 && (uv.y as f64 - (1.0 - t)).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn face_coords_are_the_face_table_with_its_jacobian() {
        // Known answers on +z at (0.3, 0.2, 1): u = (0.3 + 1)/2, v = 1 − (−0.2 + 1)/2.
        let dir = Vec3::new(0.3, 0.2, 1.0);
        let (f, tc) = face_coords(dir, Vec3::new(1e-3, 0.0, 0.0), Vec3::new(0.0, 0.0, 1e-3));
        assert_eq!(f, 4);
        assert!(
            (tc.uv - Vec2::new(0.65, 0.6)).abs().max_element() < 1e-7,
            "{tc:?}"
        );
        // u = (1 + x/z)/2 and v = (1 + y/z)/2 here: ∂u along x is ½·dx; along
        // z, ∂u = −½·(x/z²)·dz and ∂v = −½·(y/z²)·dz.
        assert!(
            (tc.duv_dx - Vec2::new(5e-4, 0.0)).abs().max_element() < 1e-10,
            "{tc:?}"
        );
        assert!(
            (tc.duv_dy - Vec2::new(-1.5e-4, -1e-4)).abs().max_element() < 1e-10,
            "{tc:?}"
        );
        // Every face: (u, v) is the mapping's face table, and the derivatives
        // are its one-sided differences to first order.
        let mut seed = 0x1234_5678_9abc_def1u64;
        let mut unit = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let mut seen = [0; 6];
        for _ in 0..3000 {
            let dir = Vec3::new(unit(), unit(), unit());
            let dd = Vec3::new(unit(), unit(), unit()) * 1e-3;
            let (f, tc) = face_coords(dir, dd, -dd);
            let (g, uv) = mapping::cube_face_uv(dir);
            assert_eq!(f, g);
            seen[f as usize] += 1;
            assert!((tc.uv - uv).abs().max_element() < 2e-7, "{dir} {tc:?} {uv}");
            let on = |d: DVec3| mapping::cube_face_uv_on(f, d);
            let (d, eps) = (dir.as_dvec3(), 1e-4);
            let fd = (on(d + dd.as_dvec3() * eps) - on(d)) / eps;
            let err = (fd - tc.duv_dx.as_dvec2()).abs().max_element();
            assert!(
                err < 1e-6 + 1e-2 * fd.abs().max_element(),
                "{dir} {dd}: {fd} vs {tc:?}"
            );
            assert_eq!(tc.duv_dy, -tc.duv_dx);
        }
        assert!(seen.iter().all(|&n| n > 300), "{seen:?}");
        // A zero direction: +z's centre, nothing changes.
        let (f, tc) = face_coords(Vec3::ZERO, Vec3::X, Vec3::Y);
        assert_eq!(
            (f, tc.uv, tc.duv_dx, tc.duv_dy),
            (4, Vec2::splat(0.5), Vec2::ZERO, Vec2::ZERO)
        );
    }

    #[test]
    fn the_edge_table_is_the_geometry_of_every_edge() {
        // Every texel one beyond every side of every face, for several
        // sizes: the table gives the texel the direction construction does.
        for n in [1i64, 2, 3, 5, 8, 64, 512] {
            for f in 0..6 {
                for t in 0..n {
                    for (i, j) in [(-1, t), (n, t), (t, -1), (t, n)] {
                        assert_eq!(
                            across_edge(f, n, i, j),
                            edge_by_direction(f, n, i, j),
                            "face {f}, n {n}, texel ({i}, {j})"
                        );
                    }
                }
            }
        }
        // Known answers: +x's right edge (i = n) is −z's left column, in
        // the same row; +y's top row (j = −1) is −z's top row, reversed.
        assert_eq!(across_edge(0, 4, 4, 1), (5, 0, 1));
        assert_eq!(across_edge(2, 4, 1, -1), (5, 2, 0));
    }

    #[test]
    fn a_corner_is_the_mean_of_three_faces() {
        let colors: [[f32; 4]; 6] =
            std::array::from_fn(|k| [k as f32 / 5.0, 0.5, 1.0 - k as f32 / 5.0, 1.0]);
        let cube = CubeMap::new(colors.map(|c| flat(4, c))).unwrap();
        let s = Sampler::default();
        // (1, 1, 1): the corner of +x, +y, +z.
        let got = cube.sample(&s, Vec3::ONE, Vec3::ZERO, Vec3::ZERO);
        for c in 0..3 {
            let want = (colors[0][c] + colors[2][c] + colors[4][c]) / 3.0;
            assert!((got[c] - want).abs() < 1e-6, "{got:?}");
        }
    }
}
