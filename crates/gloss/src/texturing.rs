//! Stage 7b — texturing in the pixel pass: per pixel, the texture coordinate
//! with its screen-space derivatives, then the filtered texture colour.
//!
//! Input: a rasterised triangle's barycentric planes (`q_j`, linear in screen
//! space, perspective-correct or not — see [`crate::raster`]), the triangle's
//! three vertices in object space (position, normal, uv), a material's
//! [`TextureMap`] and the eye in object space. Output: linear RGB per pixel,
//! which the shading pass multiplies into the lighting (conventions §5):
//! colour = tex_kd ⊙ (emission + ambient + diffuse) + tex_ks ⊙ specular.
//!
//! **Derivatives are analytic** (conventions §8 allows 2×2 quads or analytic): with
//! D = Σ q_j and β_j = q_j / D, any attribute a = Σ β_j a_j has
//! ∂a/∂x = Σ_j (∂q_j/∂x)(a_j − a) / D exactly, since the q_j are planes. So
//! the level of detail is that of the exact footprint at each pixel, not one
//! per 2×2 quad (llvmpipe's choice), and it is the same for every pixel
//! wherever the triangle lies on the screen or in a tile.
//!
//! - [`TexCoords::Uv`]: u, v and their derivatives from the vertex uvs.
//! - [`TexCoords::TwoPart`]: the object point p, its normal n and their
//!   derivatives are interpolated the same way; (u, v) is the two-part
//!   mapping of (p, n) and its derivatives are one-pixel differences of the
//!   mapping along the exact dp/dx, dp/dy (forward, or backward where the
//!   forward neighbour misses or lands on another box face). On the cylinder
//!   and the sphere the difference of u is taken modulo 1
//!   ([`crate::mapping::wrap_du`]), so the u seam gets the footprint of its
//!   neighbours and shows no line of coarse mip levels.
//! - The box with `box_blend > 0` under O-map 3 mixes the three axis
//!   projections with [`crate::mapping::box_weights`], each sampled with its
//!   own derivatives.
//!
//! A two-part mapping that misses gives the material's `miss_color`. The
//! normal is the interpolated vertex normal, or the face normal where the mesh
//! has none (constant shading); it is never flipped for back faces, so a
//! two-sided surface shows the same texture from both sides.
//!
//! The per-pixel functions ([`sample`], [`perturbed_normal`], [`reflected`])
//! are scalar f32 (the mapping itself in f64) and are the reference; their
//! four-pixel versions ([`uv_lanes_run`], [`uv_run`], [`bumped_lanes`],
//! [`reflected_lanes`]) do the same operations in the same order in four
//! lanes, so each pixel gets the same bits either way. Nothing depends on
//! the tile or thread, so textured frames keep the same bytes for every
//! thread count.

use glam::{Mat3, Vec2, Vec3, Vec4};

use crate::mapping::{self, MapHit, OMapping, Surface, TwoPart};
use crate::model::{BumpMap, BumpSpace, NormalMap, TexCoords, TextureMap};
use crate::raster::RasterTri;
use crate::shade::Viewer;
use crate::simd::{self, Vec3x4};
use crate::texture::env::Environment;
use crate::texture::{MinFilter, Sampler, TexCoord};

/// One triangle's vertices in object space.
#[derive(Clone, Copy, Debug)]
pub struct TriVertices {
    pub p: [Vec3; 3],
    pub n: [Vec3; 3],
    pub uv: [Vec2; 3],
}

/// The barycentric planes at one pixel: the numerators q_j and their
/// screen derivatives.
#[derive(Clone, Copy, Debug)]
pub struct PixelPlanes {
    pub q: [f32; 3],
    pub dx: [f32; 3],
    pub dy: [f32; 3],
}

impl PixelPlanes {
    /// The planes of `tri` at pixel offset (fx, fy) from its origin, in the
    /// same arithmetic order as the renderer's interpolation.
    #[inline]
    pub fn at(tri: &RasterTri, fx: f32, fy: f32) -> PixelPlanes {
        let q = tri.q.map(|p| p.c + p.dx * fx + p.dy * fy);
        PixelPlanes {
            q,
            dx: tri.q.map(|p| p.dx),
            dy: tri.q.map(|p| p.dy),
        }
    }

    /// Σ β_j a_j with its screen derivatives (∂/∂x, ∂/∂y).
    #[inline]
    pub fn interpolate<T>(&self, a: &[T; 3]) -> (T, T, T)
    where
        T: Copy
            + std::ops::Mul<f32, Output = T>
            + std::ops::Add<Output = T>
            + std::ops::Sub<Output = T>,
    {
        let inv = 1.0 / (self.q[0] + self.q[1] + self.q[2]);
        let v = (a[0] * self.q[0] + a[1] * self.q[1] + a[2] * self.q[2]) * inv;
        let d = |g: &[f32; 3]| ((a[0] - v) * g[0] + (a[1] - v) * g[1] + (a[2] - v) * g[2]) * inv;
        (v, d(&self.dx), d(&self.dy))
    }
}

/// The texture coordinate (after the map's scale and offset) at a pixel, or
/// `None` where a two-part mapping misses. For a blended box projection the
/// dominant projection alone (see [`sample`] for the blend).
pub fn tex_coord(
    map: &TextureMap,
    tri: &TriVertices,
    px: &PixelPlanes,
    eye: Viewer,
) -> Option<TexCoord> {
    let tc = match map.coords {
        TexCoords::Uv => {
            let (uv, dx, dy) = px.interpolate(&tri.uv);
            TexCoord {
                uv,
                duv_dx: dx,
                duv_dy: dy,
            }
        }
        TexCoords::TwoPart {
            ref mapping,
            centroid,
        } => two_part(mapping, centroid, tri, px, eye)?,
    };
    Some(scaled(map, tc))
}

/// The filtered texture colour (linear RGB) at a pixel, or `miss` where the
/// mapping finds no point.
pub fn sample(
    map: &TextureMap,
    miss: Vec3,
    tri: &TriVertices,
    px: &PixelPlanes,
    eye: Viewer,
) -> Vec3 {
    if let TexCoords::TwoPart {
        ref mapping,
        centroid: _,
    } = map.coords
    {
        if mapping.surface == Surface::Box
            && mapping.via == OMapping::SurfaceNormal
            && mapping.box_blend > 0.0
        {
            return blended_box(map, mapping, miss, tri, px);
        }
    }
    match tex_coord(map, tri, px, eye) {
        Some(tc) => rgb(map.texture.sample_tc(map.sampler, &tc)),
        None => miss,
    }
}

/// Four pixels' texture coordinates and their screen derivatives, after
/// the map's scale, rotation and offset (lane k of each array is pixel k).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UvLanes {
    pub u: [f32; 4],
    pub v: [f32; 4],
    /// ∂u/∂x, ∂v/∂x.
    pub dx: ([f32; 4], [f32; 4]),
    /// ∂u/∂y, ∂v/∂y.
    pub dy: ([f32; 4], [f32; 4]),
}

/// Whether [`uv_run`] and [`uv_lanes_run`] cover `map`: uv coordinates and
/// a filter that needs λ alone (not anisotropic or EWA, which use the whole
/// footprint).
pub fn four_wide(map: &TextureMap) -> bool {
    matches!(map.coords, TexCoords::Uv)
        && !matches!(map.sampler.min, MinFilter::Anisotropic | MinFilter::Ewa)
}

/// The coordinates of a run of `len` pixels of one triangle under a
/// uv-mapped map, four pixels at a time: `f(k, lanes)` for k = 0, 4, 8, …,
/// lane l being pixel k + l at `PixelPlanes::at(raster, fx0 + k + l, fy)`
/// (lanes past the run are computed and meant to be ignored). Bit for bit
/// [`tex_coord`]'s uv and derivatives (the planes, the interpolation, the
/// scale, rotation and offset in the scalar code's operations and order).
/// Only for `TexCoords::Uv` maps (others: not called).
#[inline(always)]
pub fn uv_lanes_run(
    map: &TextureMap,
    tri: &TriVertices,
    raster: &RasterTri,
    (fx0, fy): (f32, f32),
    len: usize,
    mut f: impl FnMut(usize, &UvLanes),
) {
    let rot = rotation(map);
    crate::raster::for_run_planes(raster, fx0, fy, len, |k, q, inv| {
        f(k, &uv_lanes(map, rot, &tri.uv, raster, q, inv))
    });
}

/// [`uv_lanes_run`]'s work for one group of four pixels whose planes `q`
/// (at the pixels, as `PixelPlanes::at` computes them) and `inv` = 1/Σq are
/// known — the renderer shares them with the Phong interpolation; `rot` is
/// [`rotation`]`(map)`.
#[inline(always)]
pub fn uv_lanes(
    map: &TextureMap,
    rot: Option<Vec2>,
    uv: &[Vec2; 3],
    raster: &RasterTri,
    q: [wide::f32x4; 3],
    inv: wide::f32x4,
) -> UvLanes {
    use wide::f32x4;
    debug_assert!(matches!(map.coords, TexCoords::Uv));
    let sp = |x: f32| f32x4::splat(x);
    let (sx, sy) = (sp(map.scale.x), sp(map.scale.y));
    let (ox, oy) = (sp(map.offset.x), sp(map.offset.y));
    let (gx, gy) = (raster.q.map(|p| p.dx), raster.q.map(|p| p.dy));
    // PixelPlanes::interpolate, per component.
    let comp = |c: usize| {
        let a = uv.map(|a| sp(a[c]));
        let v = (a[0] * q[0] + a[1] * q[1] + a[2] * q[2]) * inv;
        let d = |g: [f32; 3]| {
            ((a[0] - v) * sp(g[0]) + (a[1] - v) * sp(g[1]) + (a[2] - v) * sp(g[2])) * inv
        };
        (v, d(gx), d(gy))
    };
    let ((u, dux, duy), (v, dvx, dvy)) = (comp(0), comp(1));
    // `scaled`: uv · scale, rotated, + offset; derivatives · scale, rotated.
    let (u, v, dux, dvx, duy, dvy) = if let Some(r) = rot {
        let rotate = |x: f32x4, y: f32x4| (sp(r.x) * x - sp(r.y) * y, sp(r.y) * x + sp(r.x) * y);
        let (u, v) = rotate(u * sx, v * sy);
        let (dux, dvx) = rotate(dux * sx, dvx * sy);
        let (duy, dvy) = rotate(duy * sx, dvy * sy);
        (u + ox, v + oy, dux, dvx, duy, dvy)
    } else {
        (
            u * sx + ox,
            v * sy + oy,
            dux * sx,
            dvx * sy,
            duy * sx,
            dvy * sy,
        )
    };
    let arr = |x: f32x4| x.to_array();
    UvLanes {
        u: arr(u),
        v: arr(v),
        dx: (arr(dux), arr(dvx)),
        dy: (arr(duy), arr(dvy)),
    }
}

/// The map's rotation as (cos, sin), `None` for none (as `scaled` takes it).
#[inline]
pub fn rotation(map: &TextureMap) -> Option<Vec2> {
    (map.rotation != 0.0).then(|| Vec2::from_angle(map.rotation))
}

/// The filtered colours (RGBA) of four pixels' coordinates: lane k is
/// `map.texture.sample_tc(map.sampler, tc_k)` bit for bit, for maps that
/// [`four_wide`] accepts.
#[inline(always)]
pub fn sample_lanes(map: &TextureMap, c: &UvLanes) -> [[f32; 4]; 4] {
    let tex = &map.texture;
    let lambda = crate::texture::lod4(c.dx, c.dy, tex.width(), tex.height(), map.sampler.lod_bias);
    tex.sample4(&map.sampler, c.u, c.v, lambda)
}

/// The filtered colours of a run of pixels of one triangle under a
/// uv-mapped map, four pixels at a time: `out[k]` is, bit for bit,
/// [`sample`] at `PixelPlanes::at(raster, fx0 + k, fy)` ([`uv_lanes_run`]
/// then [`sample_lanes`]; see [`crate::texture::quad`]). Returns `false`,
/// writing nothing, for maps that [`four_wide`] refuses; the caller then
/// samples pixel by pixel.
pub fn uv_run(
    map: &TextureMap,
    tri: &TriVertices,
    raster: &RasterTri,
    fx: (f32, f32),
    out: &mut [Vec3],
) -> bool {
    if !four_wide(map) {
        return false;
    }
    uv_lanes_run(map, tri, raster, fx, out.len(), |k, lanes| {
        let c = sample_lanes(map, lanes);
        for (o, c) in out[k..].iter_mut().zip(c) {
            *o = rgb(c);
        }
    });
    true
}

/// A triangle in world space, for per-pixel normals and reflections.
#[derive(Clone, Copy, Debug)]
pub struct WorldTri {
    pub p: [Vec3; 3],
    /// Vertex normals (world), flipped for a back face.
    pub n: [Vec3; 3],
    /// World tangents (xyz, w the handedness), when the mesh has them.
    pub t: Option<[Vec4; 3]>,
    /// `world_from_object`'s linear part: carries object-space tangent vectors.
    pub linear: Mat3,
}

/// Σ β_j a_j in the arithmetic order of the renderer's four-lane
/// interpolation (β_j = q_j · (1 / Σq), then ((a₀β₀ + a₁β₁) + a₂β₂) per
/// component), so a pixel gets the same bits on either path.
#[inline]
pub fn interpolate_exact(a: &[Vec3; 3], px: &PixelPlanes) -> Vec3 {
    let s = 1.0 / (px.q[0] + px.q[1] + px.q[2]);
    let b = px.q.map(|q| q * s);
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The shading normal of a pixel under a bump map and/or a normal map
/// (world space, not unit; `n` is the interpolated normal). Where a map
/// changes nothing (zero height differences, a miss, a degenerate frame) `n`
/// comes back unchanged, bit for bit.
pub fn perturbed_normal(
    bump: Option<&BumpMap>,
    normal_map: Option<&NormalMap>,
    obj: &TriVertices,
    w: &WorldTri,
    px: &PixelPlanes,
    eye: Viewer,
    n: Vec3,
) -> Vec3 {
    perturbed_normal_told(
        bump,
        normal_map,
        obj,
        w,
        px,
        eye,
        n,
        &mut Perturbation::default(),
    )
}

/// What [`perturbed_normal`] computed on the way (a pixel trace shows it,
/// docs/trace.md): the bump map's coordinate, its three height taps h,
/// h(u + 1 texel), h(v + 1 texel), the differences, the surface's P_u and
/// P_v, the tangent frame; the normal map's texel and tangent-space normal.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Perturbation {
    /// The bump map's (u, v) and its three height taps.
    pub bump_uv: Option<Vec2>,
    pub heights: [f32; 3],
    /// h(u + 1 texel) − h and h(v + 1 texel) − h.
    pub du: f32,
    pub dv: f32,
    /// (P_u, P_v) of the map's coordinates (world).
    pub frame: Option<(Vec3, Vec3)>,
    /// The unit tangent and bitangent used (texel space, normal maps).
    pub tangents: Option<(Vec3, Vec3)>,
    /// The normal map's texel and its tangent-space normal.
    pub texel: Option<[f32; 4]>,
    pub tangent_normal: Option<Vec3>,
}

/// [`perturbed_normal`], recording its steps in `told`.
#[allow(clippy::too_many_arguments)]
pub fn perturbed_normal_told(
    bump: Option<&BumpMap>,
    normal_map: Option<&NormalMap>,
    obj: &TriVertices,
    w: &WorldTri,
    px: &PixelPlanes,
    eye: Viewer,
    n: Vec3,
    told: &mut Perturbation,
) -> Vec3 {
    let mut n = n;
    if let Some(b) = bump {
        n = bumped(b, obj, w, px, eye, n, told);
    }
    if let Some(m) = normal_map {
        n = normal_mapped(m, obj, w, px, eye, n, told);
    }
    n
}

/// (P_u, P_v) in world space for `map`'s coordinates at this pixel: per
/// triangle from the (transformed) vertex uvs, or from the two-part
/// mapping's screen Jacobian. `None` where degenerate.
fn surface_frame(
    map: &TextureMap,
    tc: &TexCoord,
    obj: &TriVertices,
    w: &WorldTri,
    px: &PixelPlanes,
) -> Option<(Vec3, Vec3)> {
    let (pu, pv) = match map.coords {
        TexCoords::Uv => {
            let lin = |uv: Vec2| {
                let s = uv * map.scale;
                if map.rotation == 0.0 {
                    s
                } else {
                    Vec2::from_angle(map.rotation).rotate(s)
                }
            };
            let uv = obj.uv.map(lin);
            let (e1, e2) = (w.p[1] - w.p[0], w.p[2] - w.p[0]);
            let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
            let det = d1.x * d2.y - d2.x * d1.y;
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            ((e1 * d2.y - e2 * d1.y) / det, (e2 * d1.x - e1 * d2.x) / det)
        }
        TexCoords::TwoPart { .. } => {
            // [P_u P_v] = [∂p/∂x ∂p/∂y] · J⁻¹, J = ∂(u, v)/∂(x, y).
            let (_, dpx, dpy) = px.interpolate(&obj.p);
            let (a, b) = (tc.duv_dx, tc.duv_dy);
            let det = a.x * b.y - b.x * a.y;
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            let pu = (dpx * b.y - dpy * a.y) / det;
            let pv = (dpy * a.x - dpx * b.x) / det;
            (w.linear * pu, w.linear * pv)
        }
    };
    (pu.is_finite() && pv.is_finite()).then_some((pu, pv))
}

/// Unit tangent and bitangent orthogonal to the unit normal `nn`: from the
/// mesh's tangents where it has them, else from P_u (the bitangent on the
/// side of P_v).
fn tangent_frame(
    w: &WorldTri,
    px: &PixelPlanes,
    nn: Vec3,
    frame: Option<(Vec3, Vec3)>,
) -> Option<(Vec3, Vec3)> {
    let (t, sign) = if let Some(t) = w.t {
        let (ti, _, _) = px.interpolate(&t.map(|t| t.truncate()));
        (ti, if t[0].w < 0.0 { -1.0 } else { 1.0 })
    } else {
        let (pu, pv) = frame?;
        (
            pu,
            if pu.cross(pv).dot(nn) < 0.0 {
                -1.0
            } else {
                1.0
            },
        )
    };
    let t = (t - nn * nn.dot(t)).try_normalize()?;
    Some((t, sign * nn.cross(t)))
}

/// (P_u, P_v) of a uv-mapped map on one triangle (the same for all its
/// pixels), as the bump and normal maps use it; `None` where degenerate.
pub fn uv_frame(map: &TextureMap, obj: &TriVertices, w: &WorldTri) -> Option<(Vec3, Vec3)> {
    debug_assert!(matches!(map.coords, TexCoords::Uv));
    let unused = PixelPlanes {
        q: [1.0; 3],
        dx: [0.0; 3],
        dy: [0.0; 3],
    };
    surface_frame(map, &TexCoord::default(), obj, w, &unused)
}

/// The bump-mapped normals of four pixels of one triangle (world space,
/// not unit), bit for bit what [`perturbed_normal`] gives each with the
/// bump map alone: `n` are the interpolated normals, `q` and `inv` the
/// pixels' planes and 1/Σq (as [`uv_lanes`] takes them), `frame` is
/// [`uv_frame`] of the triangle (read only in the `Surface` space and, as
/// the tangent, in the `Texel` space of a mesh without tangents). Only for maps that [`four_wide`] accepts.
/// Every step is the scalar one in the same order (glam's formulas for
/// dot, cross, length and normalisation, f32 division where it divides);
/// the cases where the scalar code returns `n` unchanged are decided per
/// lane from the same values.
/// (The renderer runs the three steps itself, [`bump_lookups`], the taps
/// four or eight lanes at a time and [`bumped_from_taps`]; this is their
/// composition on four lanes, which the tests hold to the scalar code.)
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn bumped_lanes(
    b: &BumpMap,
    rot: Option<Vec2>,
    obj: &TriVertices,
    w: &WorldTri,
    raster: &RasterTri,
    frame: Option<(Vec3, Vec3)>,
    planes: ([wide::f32x4; 3], wide::f32x4),
    n: [[f32; 4]; 3],
) -> [[f32; 4]; 3] {
    let [u, v, lambda] = bump_lookups(b, rot, &obj.uv, raster, planes);
    let taps = b
        .map
        .texture
        .sample4_taps3_red(&b.map.sampler, u, v, bump_offsets(b), lambda);
    bumped_from_taps(b, w, frame, planes, n, taps)
}

/// [`bumped_lanes`]' first step: the height map's texture coordinates u,
/// v and λ at four pixels, for the taps.
#[inline(always)]
pub fn bump_lookups(
    b: &BumpMap,
    rot: Option<Vec2>,
    uv: &[Vec2; 3],
    raster: &RasterTri,
    (q, inv): ([wide::f32x4; 3], wide::f32x4),
) -> [[f32; 4]; 3] {
    let tc = uv_lanes(&b.map, rot, uv, raster, q, inv);
    let tex = &b.map.texture;
    let lambda = crate::texture::lod4(
        tc.dx,
        tc.dy,
        tex.width(),
        tex.height(),
        b.map.sampler.lod_bias,
    );
    [tc.u, tc.v, lambda]
}

/// The offsets of the height taps uv, uv + (1/W, 0), uv + (0, 1/H) (added
/// as Vec2s).
#[inline(always)]
pub fn bump_offsets(b: &BumpMap) -> (f32, f32) {
    let tex = &b.map.texture;
    (1.0 / tex.width() as f32, 1.0 / tex.height() as f32)
}

/// [`bumped_lanes`]' last step: the normals from the red of the three
/// height taps `taps` of each pixel (at the offsets of [`bump_offsets`]).
#[inline(always)]
pub fn bumped_from_taps(
    b: &BumpMap,
    w: &WorldTri,
    frame: Option<(Vec3, Vec3)>,
    (q, inv): ([wide::f32x4; 3], wide::f32x4),
    n: [[f32; 4]; 3],
    taps: [[f32; 4]; 3],
) -> [[f32; 4]; 3] {
    use wide::f32x4;
    let sp = f32x4::splat;
    let tex = &b.map.texture;
    let (tw, th) = (tex.width() as f32, tex.height() as f32);
    let [h0, hu, hv] = taps.map(f32x4::from);
    let (du, dv) = (hu - h0, hv - h0);
    let nv: Vec3x4 = n.map(f32x4::from);
    // The unit normal n · (1/|n|), kept where 1/|n| is finite and > 0.
    let len = simd::dot(&nv, &nv).sqrt();
    let rcp_m = f32x4::ONE / len;
    let nn: Vec3x4 = nv.map(|c| c * rcp_m);
    let k = b.strength;
    let (out, ok_frame): (Vec3x4, f32x4) = match b.space {
        BumpSpace::Surface => {
            let Some((pu, pv)) = frame else { return n };
            let area = pu.cross(pv).length();
            if area == 0.0 || !area.is_finite() {
                return n;
            }
            let (pu, pv): (Vec3x4, Vec3x4) = (pu.to_array().map(sp), pv.to_array().map(sp));
            let (hu, hv) = (du * sp(tw), dv * sp(th));
            let (a, c) = (simd::cross(&nn, &pv), simd::cross(&nn, &pu));
            let f = (len * sp(k)) / sp(area);
            let out = std::array::from_fn(|i| nv[i] + (a[i] * hu - c[i] * hv) * f);
            (out, f32x4::splat(f32::from_bits(u32::MAX)))
        }
        BumpSpace::Texel => {
            // tangent_frame: the interpolated tangent (or P_u), orthogonalised.
            let (t, sign): (Vec3x4, f32x4) = if let Some(t) = w.t {
                let a = t.map(|t| t.truncate());
                let ti = std::array::from_fn(|i| {
                    (sp(a[0][i]) * q[0] + sp(a[1][i]) * q[1] + sp(a[2][i]) * q[2]) * inv
                });
                (ti, sp(if t[0].w < 0.0 { -1.0 } else { 1.0 }))
            } else {
                let Some((pu, pv)) = frame else { return n };
                let side = pu.cross(pv).to_array().map(sp);
                let d = simd::dot(&side, &nn).to_array();
                let sign = f32x4::from(d.map(|d| if d < 0.0 { -1.0 } else { 1.0 }));
                (pu.to_array().map(sp), sign)
            };
            let d = simd::dot(&nn, &t);
            let tt: Vec3x4 = std::array::from_fn(|i| t[i] - nn[i] * d);
            let rcp_t = f32x4::ONE / simd::dot(&tt, &tt).sqrt();
            let tn: Vec3x4 = tt.map(|c| c * rcp_t);
            let bt = simd::cross(&nn, &tn).map(|c| sign * c);
            let f = len * sp(k);
            let out = std::array::from_fn(|i| nv[i] - (tn[i] * du + bt[i] * dv) * f);
            (
                out,
                rcp_t.simd_gt(f32x4::ZERO) & rcp_t.simd_lt(sp(f32::INFINITY)),
            )
        }
    };
    // Where the scalar code returns n: zero or non-finite slopes, a normal
    // that does not normalise, a degenerate frame, a non-finite result.
    let valid = |r: f32x4| r.simd_gt(f32x4::ZERO) & r.simd_lt(sp(f32::INFINITY));
    let flat =
        (du.simd_eq(f32x4::ZERO) & dv.simd_eq(f32x4::ZERO)) | !(du.is_finite() & dv.is_finite());
    let keep = !flat
        & valid(rcp_m)
        & ok_frame
        & out[0].is_finite()
        & out[1].is_finite()
        & out[2].is_finite();
    let nv: Vec3x4 = n.map(f32x4::from);
    std::array::from_fn(|i| ((out[i] & keep) | (nv[i] & !keep)).to_array())
}

fn bumped(
    b: &BumpMap,
    obj: &TriVertices,
    w: &WorldTri,
    px: &PixelPlanes,
    eye: Viewer,
    n: Vec3,
    told: &mut Perturbation,
) -> Vec3 {
    let Some(tc) = tex_coord(&b.map, obj, px, eye) else {
        return n;
    };
    told.bump_uv = Some(tc.uv);
    let tex = &b.map.texture;
    let (tw, th) = (tex.width() as f32, tex.height() as f32);
    // The three taps share the footprint, so λ is computed once; through
    // `sample` at that λ each tap is bit for bit what `sample_tc` gives
    // (anisotropic and EWA filters use the whole footprint: `sample_tc`).
    let s = b.map.sampler;
    let whole_footprint = matches!(s.min, MinFilter::Anisotropic | MinFilter::Ewa);
    let lambda = crate::texture::lod(&tc, tex.width(), tex.height(), s.lod_bias);
    // Forward differences over one level-0 texel of the height map as
    // filtered at this pixel's level of detail (every tap with the pixel's
    // footprint): far away the taps read a coarse, smooth level, so the
    // slopes are those of the blurred heights and a bumpy surface flattens
    // instead of sparkling. du, dv are per level-0 texel.
    let taps = [
        Vec2::ZERO,
        Vec2::new(1.0 / tw, 0.0),
        Vec2::new(0.0, 1.0 / th),
    ];
    let [h0, hu, hv] = if whole_footprint {
        taps.map(|d| {
            tex.sample_tc(
                s,
                &TexCoord {
                    uv: tc.uv + d,
                    ..tc
                },
            )[0]
        })
    } else {
        // The three taps as three lanes of one four-wide lookup (the same
        // bits as three `sample` calls at λ).
        let uv = [0, 1, 2, 0].map(|k| tc.uv + taps[k]);
        let c = tex.sample4(&s, uv.map(|p| p.x), uv.map(|p| p.y), [lambda; 4]);
        [c[0][0], c[1][0], c[2][0]]
    };
    let du = hu - h0;
    let dv = hv - h0;
    (told.heights, told.du, told.dv) = ([h0, hu, hv], du, dv);
    if (du == 0.0 && dv == 0.0) || !(du.is_finite() && dv.is_finite()) {
        return n;
    }
    // The unit normal n · (1/|n|) (glam's `try_normalize`), keeping |n|.
    let len = n.length();
    let rcp = 1.0 / len;
    if !(rcp.is_finite() && rcp > 0.0) {
        return n;
    }
    let nn = n * rcp;
    let frame = surface_frame(&b.map, &tc, obj, w, px);
    told.frame = frame;
    let k = b.strength;
    let out = match b.space {
        BumpSpace::Surface => {
            let Some((pu, pv)) = frame else { return n };
            let area = pu.cross(pv).length();
            if area == 0.0 || !area.is_finite() {
                return n;
            }
            // h_u, h_v per unit of u and v.
            let (hu, hv) = (du * tw, dv * th);
            n + (nn.cross(pv) * hu - nn.cross(pu) * hv) * (len * k / area)
        }
        BumpSpace::Texel => {
            let Some((t, bt)) = tangent_frame(w, px, nn, frame) else {
                return n;
            };
            told.tangents = Some((t, bt));
            n - (t * du + bt * dv) * (len * k)
        }
    };
    if out.is_finite() {
        out
    } else {
        n
    }
}

fn normal_mapped(
    m: &NormalMap,
    obj: &TriVertices,
    w: &WorldTri,
    px: &PixelPlanes,
    eye: Viewer,
    n: Vec3,
    told: &mut Perturbation,
) -> Vec3 {
    let Some(tc) = tex_coord(&m.map, obj, px, eye) else {
        return n;
    };
    let c = m.map.texture.sample_tc(m.map.sampler, &tc);
    let t = Vec3::new(
        (2.0 * c[0] - 1.0) * m.scale,
        (2.0 * c[1] - 1.0) * m.scale,
        2.0 * c[2] - 1.0,
    );
    (told.texel, told.tangent_normal) = (Some(c), Some(t));
    let Some(nn) = n.try_normalize() else {
        return n;
    };
    let frame = surface_frame(&m.map, &tc, obj, w, px);
    told.frame = frame;
    let Some((tt, bt)) = tangent_frame(w, px, nn, frame) else {
        return n;
    };
    told.tangents = Some((tt, bt));
    let out = tt * t.x + bt * t.y + nn * t.z;
    out.try_normalize().unwrap_or(n)
}

/// The environment seen in the mirror direction of the view ray at world
/// point `p` with normal `n` (conventions §10, O-map 4 at infinity):
/// r = I − 2(n̂·I)n̂, I = normalize(p − E). The derivatives of r for the
/// level of detail are analytic, as pbrt takes its ray differentials: along
/// a screen step with position change ∂p and normal change ∂n (the
/// interpolated position's and normal's exact screen derivatives),
/// ∂I = (∂p − I(I·∂p))/|p − E|, ∂n̂ = (∂n − n̂(n̂·∂n))/|n| and
/// ∂r = ∂I − 2((n̂·I)∂n̂ + (∂n̂·I + n̂·∂I)n̂) (∂I = 0 for an orthographic
/// viewer). `None` where a cylinder environment has nothing.
#[allow(clippy::too_many_arguments)]
pub fn reflected(
    env: &Environment,
    sampler: &Sampler,
    viewer: &Viewer,
    p: Vec3,
    n: Vec3,
    dp: (Vec3, Vec3),
    dn: (Vec3, Vec3),
) -> Option<Vec3> {
    let [r0, rx, ry] = mirror(viewer, p, n, dp, dn);
    env.sample(sampler, r0, rx, ry)
}

/// The mirror direction r of [`reflected`] and its screen derivatives
/// (∂r/∂x, ∂r/∂y), by the formulas there.
pub fn mirror(
    viewer: &Viewer,
    p: Vec3,
    n: Vec3,
    (dpx, dpy): (Vec3, Vec3),
    (dnx, dny): (Vec3, Vec3),
) -> [Vec3; 3] {
    // glam's `normalize_or_zero` and the reciprocal length it used (zero
    // where it gave zero).
    let unit = |v: Vec3| {
        let rcp = 1.0 / v.dot(v).sqrt();
        if rcp.is_finite() && rcp > 0.0 {
            (v * rcp, rcp)
        } else {
            (Vec3::ZERO, 0.0)
        }
    };
    let (v, ri) = match *viewer {
        Viewer::At(e) => unit(e - p),
        Viewer::Towards(d) => (d, 0.0),
    };
    let i = -v;
    let (nn, rn) = unit(n);
    let d = nn.dot(i);
    let r0 = i - nn * (2.0 * d);
    let dr = |dp: Vec3, dn: Vec3| {
        let di = (dp - i * i.dot(dp)) * ri;
        let dnn = (dn - nn * nn.dot(dn)) * rn;
        let dd = dnn.dot(i) + nn.dot(di);
        di - (dnn * d + nn * dd) * 2.0
    };
    [r0, dr(dpx, dnx), dr(dpy, dny)]
}

/// glam's `normalize_or_zero`, four lanes: v · (1/|v|) where that
/// reciprocal is finite and positive, else zero; with that reciprocal
/// (zero where the vector is).
#[inline(always)]
fn unit4(v: &Vec3x4) -> (Vec3x4, wide::f32x4) {
    use wide::f32x4;
    let rcp = f32x4::ONE / simd::dot(v, v).sqrt();
    // Finite and > 0: 0 < rcp < ∞ (false for NaN).
    let keep = rcp.simd_gt(f32x4::ZERO) & rcp.simd_lt(f32x4::splat(f32::INFINITY));
    (v.map(|c| (c * rcp) & keep), rcp & keep)
}

/// The per-triangle sums of [`world_derivatives`] for [`reflected_lanes`]:
/// Σ pᵢ ∂qᵢ and Σ nᵢ ∂qᵢ along x and y, and Σ ∂qᵢ along x and y.
#[derive(Clone, Copy, Debug)]
pub struct MirrorSums {
    p: [Vec3; 2],
    n: [Vec3; 2],
    g: [f32; 2],
}

impl MirrorSums {
    /// The sums of triangle `w` rasterised as `raster`, made once per run.
    #[inline(always)]
    pub fn new(w: &WorldTri, raster: &RasterTri) -> MirrorSums {
        let (gx, gy) = (raster.q.map(|p| p.dx), raster.q.map(|p| p.dy));
        let sum = |a: &[Vec3; 3], g: [f32; 3]| a[0] * g[0] + a[1] * g[1] + a[2] * g[2];
        MirrorSums {
            p: [sum(&w.p, gx), sum(&w.p, gy)],
            n: [sum(&w.n, gx), sum(&w.n, gy)],
            g: [gx[0] + gx[1] + gx[2], gy[0] + gy[1] + gy[2]],
        }
    }
}

/// The mirror directions of four pixels of one triangle and their
/// derivatives along x and y, bit for bit what [`reflected`] passes to the
/// environment for each (with [`world_derivatives`]): `pos` and `n` are the
/// pixels' interpolated position and normal (as [`interpolate_exact`]),
/// `inv` their 1/Σq, `sums` the triangle's. Returns (r₀, ∂r/∂x, ∂r/∂y) as
/// lanes.
#[inline(always)]
pub fn reflected_lanes(
    viewer: &Viewer,
    sums: &MirrorSums,
    inv: wide::f32x4,
    pos: [[f32; 4]; 3],
    n: [[f32; 4]; 3],
) -> [[[f32; 4]; 3]; 3] {
    use wide::f32x4;
    let sp = f32x4::splat;
    let (p, n): (Vec3x4, Vec3x4) = (pos.map(f32x4::from), n.map(f32x4::from));
    // world_derivatives: (Σ aᵢ gᵢ − a·Σ gᵢ)·inv.
    let deriv = |sum: Vec3, v: &Vec3x4, gs: f32| -> Vec3x4 {
        std::array::from_fn(|k| (sp(sum[k]) - v[k] * sp(gs)) * inv)
    };
    let [gx, gy] = sums.g;
    let (dpx, dpy) = (deriv(sums.p[0], &p, gx), deriv(sums.p[1], &p, gy));
    let (dnx, dny) = (deriv(sums.n[0], &n, gx), deriv(sums.n[1], &n, gy));
    let (v, ri) = match *viewer {
        Viewer::At(e) => unit4(&std::array::from_fn(|k| sp(e[k]) - p[k])),
        Viewer::Towards(d) => (d.to_array().map(sp), f32x4::ZERO),
    };
    let i: Vec3x4 = v.map(|c| -c);
    let (nn, rn) = unit4(&n);
    let d = simd::dot(&nn, &i);
    let d2 = sp(2.0) * d;
    let r0: Vec3x4 = std::array::from_fn(|k| i[k] - nn[k] * d2);
    let dr = |dp: &Vec3x4, dn: &Vec3x4| -> [[f32; 4]; 3] {
        let (idp, ndn) = (simd::dot(&i, dp), simd::dot(&nn, dn));
        let di: Vec3x4 = std::array::from_fn(|k| (dp[k] - i[k] * idp) * ri);
        let dnn: Vec3x4 = std::array::from_fn(|k| (dn[k] - nn[k] * ndn) * rn);
        let dd = simd::dot(&dnn, &i) + simd::dot(&nn, &di);
        std::array::from_fn(|k| (di[k] - (dnn[k] * d + nn[k] * dd) * sp(2.0)).to_array())
    };
    [r0.map(|c| c.to_array()), dr(&dpx, &dnx), dr(&dpy, &dny)]
}

/// World-space screen derivatives of the interpolated positions and
/// normals, ((∂p/∂x, ∂p/∂y), (∂n/∂x, ∂n/∂y)): an attribute
/// a = Σ aᵢqᵢ / Σ qᵢ (its value as [`interpolate_exact`]) has
/// ∂a/∂x = (Σ aᵢ ∂qᵢ/∂x − a·Σ ∂qᵢ/∂x) / Σ qᵢ, and the same along y — the
/// sums are per triangle, so a pixel pays two products.
pub fn world_derivatives(w: &WorldTri, px: &PixelPlanes) -> ((Vec3, Vec3), (Vec3, Vec3)) {
    let inv = 1.0 / (px.q[0] + px.q[1] + px.q[2]);
    let d = |a: &[Vec3; 3], g: &[f32; 3]| {
        let v = interpolate_exact(a, px);
        let (sum, gs) = (a[0] * g[0] + a[1] * g[1] + a[2] * g[2], g[0] + g[1] + g[2]);
        (sum - v * gs) * inv
    };
    (
        (d(&w.p, &px.dx), d(&w.p, &px.dy)),
        (d(&w.n, &px.dx), d(&w.n, &px.dy)),
    )
}

#[inline]
fn rgb(c: [f32; 4]) -> Vec3 {
    Vec3::new(c[0], c[1], c[2])
}

#[inline]
fn scaled(map: &TextureMap, tc: TexCoord) -> TexCoord {
    if map.rotation == 0.0 {
        return TexCoord {
            uv: tc.uv * map.scale + map.offset,
            duv_dx: tc.duv_dx * map.scale,
            duv_dy: tc.duv_dy * map.scale,
        };
    }
    let r = Vec2::from_angle(map.rotation);
    TexCoord {
        uv: r.rotate(tc.uv * map.scale) + map.offset,
        duv_dx: r.rotate(tc.duv_dx * map.scale),
        duv_dy: r.rotate(tc.duv_dy * map.scale),
    }
}

/// The eye as a point for [`TwoPart::map`]: an orthographic viewer is put
/// far along its direction (10⁴ frame sizes), which makes the view ray
/// parallel to it to within f32 rounding.
#[inline]
fn eye_point(mapping: &TwoPart, p: Vec3, eye: Viewer) -> Vec3 {
    match eye {
        Viewer::At(e) => e,
        Viewer::Towards(d) => p + d * (1e4 * mapping.frame.size().max_element()),
    }
}

/// The difference of two mapped uvs, u modulo 1 on the periodic surfaces.
#[inline]
fn uv_delta(surface: Surface, to: Vec2, from: Vec2) -> Vec2 {
    let d = to - from;
    match surface {
        Surface::Cylinder | Surface::Sphere => Vec2::new(mapping::wrap_du(d.x), d.y),
        Surface::Plane | Surface::Box => d,
    }
}

/// The two-part mapping's hit at a pixel: the object point and normal it
/// maps and where the O-mapping's ray meets the S-surface (its `q` and
/// `uv`, before the map's scale and offset), as [`tex_coord`] finds them.
pub fn two_part_hit(
    mapping: &TwoPart,
    centroid: Vec3,
    tri: &TriVertices,
    px: &PixelPlanes,
    eye: Viewer,
) -> (Vec3, Vec3, Option<MapHit>) {
    let (p, _, _) = px.interpolate(&tri.p);
    let (n, _, _) = px.interpolate(&tri.n);
    (
        p,
        n,
        mapping.map(p, n, centroid, eye_point(mapping, p, eye)),
    )
}

fn two_part(
    mapping: &TwoPart,
    centroid: Vec3,
    tri: &TriVertices,
    px: &PixelPlanes,
    eye: Viewer,
) -> Option<TexCoord> {
    let (p, dpx, dpy) = px.interpolate(&tri.p);
    let (n, dnx, dny) = px.interpolate(&tri.n);
    let map_at = |p: Vec3, n: Vec3| mapping.map(p, n, centroid, eye_point(mapping, p, eye));
    let hit = map_at(p, n)?;
    let derivative = |dp: Vec3, dn: Vec3| -> Vec2 {
        let same = |h: &MapHit| h.face == hit.face;
        if let Some(h) = map_at(p + dp, n + dn).filter(same) {
            uv_delta(mapping.surface, h.uv, hit.uv)
        } else if let Some(h) = map_at(p - dp, n - dn).filter(same) {
            uv_delta(mapping.surface, hit.uv, h.uv)
        } else {
            Vec2::ZERO
        }
    };
    Some(TexCoord {
        uv: hit.uv,
        duv_dx: derivative(dpx, dnx),
        duv_dy: derivative(dpy, dny),
    })
}

fn blended_box(
    map: &TextureMap,
    mapping: &TwoPart,
    miss: Vec3,
    tri: &TriVertices,
    px: &PixelPlanes,
) -> Vec3 {
    let (p, dpx, dpy) = px.interpolate(&tri.p);
    let (n, _, _) = px.interpolate(&tri.n);
    let here = mapping.box_projections(p, n);
    let right = mapping.box_projections(p + dpx, n);
    let down = mapping.box_projections(p + dpy, n);
    let mut c = Vec3::ZERO;
    for k in 0..3 {
        let (w, hit) = here[k];
        if w <= 0.0 {
            continue;
        }
        let Some(hit) = hit else {
            c += w * miss;
            continue;
        };
        let d = |other: Option<MapHit>| match other {
            Some(h) if h.face == hit.face => h.uv - hit.uv,
            _ => Vec2::ZERO,
        };
        let tc = scaled(
            map,
            TexCoord {
                uv: hit.uv,
                duv_dx: d(right[k].1),
                duv_dy: d(down[k].1),
            },
        );
        c += w * rgb(map.texture.sample_tc(map.sampler, &tc));
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::Plane;
    use crate::texture::{MagFilter, Texture, Wrap};
    use std::sync::Arc;

    /// A small xorshift generator of floats in [0, 1): the tests need many
    /// inputs, not quality.
    fn unit_rng(mut seed: u64) -> impl FnMut() -> f32 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    /// Three perspective planes (Σq varies across a run), slopes within
    /// ±slope/2.
    fn random_raster(unit: &mut impl FnMut() -> f32, slope: f32) -> RasterTri {
        let mut plane = || Plane {
            c: 0.5 + unit(),
            dx: (unit() - 0.5) * slope,
            dy: (unit() - 0.5) * slope,
        };
        RasterTri {
            q: [plane(), plane(), plane()],
            ..RasterTri::default()
        }
    }

    /// Four neighbouring pixels of a row, somewhere on `raster`.
    fn four_pixels(raster: &RasterTri, unit: &mut impl FnMut() -> f32) -> [PixelPlanes; 4] {
        let (fx0, fy) = ((unit() * 20.0).floor(), (unit() * 20.0).floor());
        std::array::from_fn(|l| PixelPlanes::at(raster, fx0 + l as f32, fy))
    }

    /// The pixels' planes as lanes and 1/Σq, as the renderer computes them.
    fn lanes_of(px: &[PixelPlanes; 4]) -> ([wide::f32x4; 3], wide::f32x4) {
        let q = [0, 1, 2].map(|j| wide::f32x4::from(px.map(|p| p.q[j])));
        (q, wide::f32x4::ONE / (q[0] + q[1] + q[2]))
    }

    #[test]
    fn bumped_lanes_are_the_per_pixel_normals_bit_for_bit() {
        use crate::model::{BumpMap, BumpSpace};
        use glam::{Mat3, Vec4};
        let mut unit = unit_rng(0x0bad_5eed_1234_5678u64);
        // Heights with flat patches (zero slopes keep n) and noise.
        let data: Vec<f32> = (0..32 * 32)
            .flat_map(|i| {
                let h = if (i / 32) % 8 < 2 { 0.5 } else { unit() };
                [h, h, h, 1.0]
            })
            .collect();
        let tex = Arc::new(Texture::from_rgba_f32(32, 32, &data).unwrap());
        let mut cases = 0;
        for space in [BumpSpace::Surface, BumpSpace::Texel] {
            for tangents in [false, true] {
                for rotation in [0.0, 0.4] {
                    let map = TextureMap {
                        scale: Vec2::new(2.0, 3.0),
                        rotation,
                        ..TextureMap::uv(tex.clone(), Sampler::default())
                    };
                    let b = BumpMap {
                        map,
                        strength: 0.7,
                        space,
                    };
                    for _ in 0..300 {
                        let mut v3 = || Vec3::new(unit(), unit(), unit()) - 0.5;
                        let w = WorldTri {
                            p: [v3() * 4.0, v3() * 4.0, v3() * 4.0],
                            n: [v3() + Vec3::Z, v3() + Vec3::Z, v3() + Vec3::Z],
                            t: tangents.then(|| {
                                let w = if unit() < 0.5 { -1.0 } else { 1.0 };
                                [0; 3].map(|_| Vec4::new(unit(), unit(), unit() - 0.5, w))
                            }),
                            linear: Mat3::IDENTITY,
                        };
                        let scale = [0.05, 1.0, 20.0][(unit() * 3.0) as usize % 3];
                        let mut uv = || Vec2::new(unit(), unit()) * scale;
                        let obj = TriVertices {
                            p: [Vec3::ZERO; 3],
                            n: [Vec3::ZERO; 3],
                            uv: [uv(), uv(), uv()],
                        };
                        let raster = random_raster(&mut unit, 0.05);
                        let px = four_pixels(&raster, &mut unit);
                        let n0: [Vec3; 4] = px.map(|px| interpolate_exact(&w.n, &px));
                        let n = [0, 1, 2].map(|i| n0.map(|n| n[i]));
                        let (q, inv) = lanes_of(&px);
                        let frame = uv_frame(&b.map, &obj, &w);
                        let rot = super::rotation(&b.map);
                        let fast = bumped_lanes(&b, rot, &obj, &w, &raster, frame, (q, inv), n);
                        for l in 0..4 {
                            let eye = Viewer::At(Vec3::Z);
                            let slow =
                                perturbed_normal(Some(&b), None, &obj, &w, &px[l], eye, n0[l]);
                            let f = Vec3::new(fast[0][l], fast[1][l], fast[2][l]);
                            assert_eq!(
                                f.to_array().map(f32::to_bits),
                                slow.to_array().map(f32::to_bits),
                                "{space:?} tangents {tangents} rot {rotation} lane {l}: {f} vs {slow}"
                            );
                            cases += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(cases, 2 * 2 * 2 * 300 * 4);
    }

    #[test]
    fn mirror_derivatives_are_those_of_the_mirror_direction() {
        // Known answer: eye on +z, a flat mirror facing it: r = +z; moving
        // the point sideways by ∂p turns I by ∂p/|p − E|, and r (I with its
        // z flipped) with it.
        let eye = Viewer::At(Vec3::new(0.0, 0.0, 4.0));
        let [r, rx, ry] = mirror(
            &eye,
            Vec3::ZERO,
            Vec3::Z * 3.0,
            (Vec3::X * 0.01, Vec3::ZERO),
            (Vec3::ZERO, Vec3::X * 0.03),
        );
        assert_eq!(r, Vec3::Z);
        assert!((rx - Vec3::new(0.0025, 0.0, 0.0)).length() < 1e-8, "{rx}");
        // Tilting n by ∂n/|n| = 0.01 about y turns r by twice that.
        assert!((ry - Vec3::new(0.02, 0.0, 0.0)).length() < 1e-8, "{ry}");
        // In general: first-order agreement with differences of r.
        let mut unit = unit_rng(0x0dd_ba11_5eed_0002u64);
        let mut v3 = || Vec3::new(unit(), unit(), unit()) - 0.5;
        for viewer in [
            Viewer::At(Vec3::new(0.3, 0.2, 6.0)),
            Viewer::Towards(Vec3::Z),
        ] {
            for _ in 0..2000 {
                let (p, n) = (v3(), v3() + Vec3::Z);
                let (dp, dn) = (v3() * 0.01, v3() * 0.01);
                let [r, rx, _] = mirror(&viewer, p, n, (dp, Vec3::ZERO), (dn, Vec3::ZERO));
                let at = |t: f64| {
                    let (p, n) = (
                        p.as_dvec3() + dp.as_dvec3() * t,
                        n.as_dvec3() + dn.as_dvec3() * t,
                    );
                    let i = match viewer {
                        Viewer::At(e) => (p - e.as_dvec3()).normalize(),
                        Viewer::Towards(d) => -d.as_dvec3(),
                    };
                    let nn = n.normalize();
                    i - nn * (2.0 * nn.dot(i))
                };
                assert!((at(0.0) - r.as_dvec3()).length() < 1e-6);
                let fd = (at(1e-4) - at(-1e-4)) / 2e-4;
                let err = (fd - rx.as_dvec3()).length();
                assert!(err < 1e-6 + 1e-4 * fd.length(), "{p} {n}: {fd} vs {rx}");
            }
        }
    }

    #[test]
    fn reflected_lanes_are_the_per_pixel_reflection_bit_for_bit() {
        use crate::texture::env::{CubeMap, Environment};
        use glam::Mat3;
        let mut unit = unit_rng(0x5eed_cafe_f00d_0001u64);
        let faces = [0; 6].map(|_| {
            let data: Vec<f32> = (0..16 * 16 * 4).map(|_| unit()).collect();
            Texture::from_rgba_f32(16, 16, &data).unwrap()
        });
        let cube = Environment::Cube(CubeMap::new(faces).unwrap());
        let sphere = {
            let data: Vec<f32> = (0..32 * 16 * 4).map(|_| unit()).collect();
            Environment::Sphere(Texture::from_rgba_f32(32, 16, &data).unwrap())
        };
        let (mut cases, mut together, mut minified) = (0, 0, [0; 3]);
        for env in [&cube, &sphere] {
            for viewer in [
                Viewer::At(Vec3::new(0.3, 0.2, 6.0)),
                Viewer::Towards(Vec3::Z),
            ] {
                for _ in 0..500 {
                    // Small triangles far from the eye (footprints inside one
                    // face, mostly) and big ones near it (across faces).
                    let size = if unit() < 0.5 { 0.05 } else { 3.0 };
                    let mut v3 = || Vec3::new(unit(), unit(), unit()) - 0.5;
                    let c = v3();
                    let w = WorldTri {
                        p: [c + v3() * size, c + v3() * size, c + v3() * size],
                        n: [v3() + Vec3::Z, v3() + Vec3::Z, v3() + Vec3::Z],
                        t: None,
                        linear: Mat3::IDENTITY,
                    };
                    // Gentle and steep planes: λ from magnification to the 1×1 level.
                    let slope = [0.02, 0.5, 8.0][(unit() * 3.0) as usize % 3];
                    let raster = random_raster(&mut unit, slope);
                    let px = four_pixels(&raster, &mut unit);
                    let pos0 = px.map(|px| interpolate_exact(&w.p, &px));
                    let n0 = px.map(|px| interpolate_exact(&w.n, &px));
                    let soa = |v: [Vec3; 4]| [0, 1, 2].map(|i| v.map(|v| v[i]));
                    let (_, inv) = lanes_of(&px);
                    let sums = MirrorSums::new(&w, &raster);
                    let [r0, rx, ry] = reflected_lanes(&viewer, &sums, inv, soa(pos0), soa(n0));
                    // A bias moves λ as far as the derivatives do.
                    let s = Sampler {
                        lod_bias: [0.0, 1.5, 3.0][(unit() * 3.0) as usize % 3],
                        ..Sampler::default()
                    };
                    let fast = env.sample4(
                        &s,
                        &simd::from_arrays(r0),
                        &simd::from_arrays(rx),
                        &simd::from_arrays(ry),
                    );
                    if let Environment::Cube(_) = env {
                        let at = |v: &[[f32; 4]; 3], l: usize| Vec3::new(v[0][l], v[1][l], v[2][l]);
                        let faces: [u8; 4] =
                            std::array::from_fn(|l| crate::mapping::cube_face_uv(at(&r0, l)).0);
                        together += faces.iter().all(|&f| f == faces[0]) as u32;
                        for l in 0..4 {
                            let (_, tc) = crate::texture::env::face_coords(
                                at(&r0, l),
                                at(&rx, l),
                                at(&ry, l),
                            );
                            let lambda = crate::texture::lod(&tc, 16, 16, s.lod_bias);
                            minified[(lambda > 0.5) as usize + (lambda > 2.5) as usize] += 1;
                        }
                    }
                    for l in 0..4 {
                        let dd = world_derivatives(&w, &px[l]);
                        let slow = reflected(env, &s, &viewer, pos0[l], n0[l], dd.0, dd.1);
                        let bits = |v: Option<Vec3>| v.map(|v| v.to_array().map(f32::to_bits));
                        assert_eq!(
                            bits(fast[l]),
                            bits(slow),
                            "lane {l}: {:?} vs {slow:?}",
                            fast[l]
                        );
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 2 * 2 * 500 * 4);
        // The four-wide cube path ran, not only its lane-by-lane fallback,
        // and at every kind of λ (magnified, a level or two down, far down).
        assert!(together > 300, "{together} groups on one face");
        assert!(
            minified.iter().all(|&n| n > 300),
            "λ ≤ 0.5, ≤ 2.5, above: {minified:?}"
        );
    }

    #[test]
    fn uv_run_is_the_per_pixel_sample_bit_for_bit() {
        let mut unit = unit_rng(0x2545_f491_4f6c_dd1du64);
        let data: Vec<f32> = (0..64 * 32 * 4).map(|_| unit()).collect();
        let tex = Arc::new(Texture::from_rgba_f32(64, 32, &data).unwrap());
        let mut runs = 0;
        for min in [
            MinFilter::LinearMipmapLinear,
            MinFilter::LinearMipmapNearest,
            MinFilter::NearestMipmapLinear,
            MinFilter::Linear,
        ] {
            for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                for rotation in [0.0, 0.7] {
                    let sampler = Sampler {
                        min,
                        mag: MagFilter::Linear,
                        wrap_u: wrap,
                        wrap_v: wrap,
                        lod_bias: 0.25,
                        ..Sampler::default()
                    };
                    let map = TextureMap {
                        scale: Vec2::new(3.0, 1.5),
                        offset: Vec2::new(0.1, -0.2),
                        rotation,
                        ..TextureMap::uv(tex.clone(), sampler)
                    };
                    for _ in 0..200 {
                        // Perspective planes (q varies over the run) at
                        // magnification and minification scales.
                        let scale = [0.01, 0.1, 1.0, 10.0][(unit() * 4.0) as usize % 4];
                        let raster = random_raster(&mut unit, 0.05);
                        let mut uv = || Vec2::new(unit() - 0.5, unit() - 0.5) * scale * 40.0;
                        let tv = TriVertices {
                            p: [Vec3::ZERO; 3],
                            n: [Vec3::Z; 3],
                            uv: [uv(), uv(), uv()],
                        };
                        let len = 1 + (unit() * 13.0) as usize;
                        let (fx0, fy) = ((unit() * 30.0).floor(), (unit() * 30.0).floor());
                        let mut fast = vec![Vec3::NAN; len];
                        assert!(uv_run(&map, &tv, &raster, (fx0, fy), &mut fast));
                        for (k, f) in fast.iter().enumerate() {
                            let px = PixelPlanes::at(&raster, fx0 + k as f32, fy);
                            let slow = sample(&map, Vec3::ZERO, &tv, &px, Viewer::At(Vec3::Z));
                            assert_eq!(
                                f.to_array().map(f32::to_bits),
                                slow.to_array().map(f32::to_bits),
                                "{min:?} {wrap:?} rot {rotation} pixel {k}: {f} vs {slow}"
                            );
                        }
                        runs += 1;
                    }
                }
            }
        }
        assert_eq!(runs, 4 * 3 * 2 * 200);
        // Maps the four-wide path does not cover say so and write nothing.
        let aniso = TextureMap::uv(
            tex,
            Sampler {
                min: MinFilter::Anisotropic,
                ..Sampler::default()
            },
        );
        let mut out = [Vec3::NAN; 3];
        let tv = TriVertices {
            p: [Vec3::ZERO; 3],
            n: [Vec3::Z; 3],
            uv: [Vec2::ZERO; 3],
        };
        assert!(!uv_run(
            &aniso,
            &tv,
            &RasterTri::default(),
            (0.0, 0.0),
            &mut out
        ));
        assert!(out.iter().all(|o| o.is_nan()));
    }

    #[test]
    fn analytic_derivatives_of_a_perspective_plane() {
        // q_0 = 1 + x, q_1 = 2, q_2 = 1 + y: a = Σ q_j a_j / Σ q_j.
        let px = PixelPlanes {
            q: [1.0, 2.0, 1.0],
            dx: [1.0, 0.0, 0.0],
            dy: [0.0, 0.0, 1.0],
        };
        let a = [Vec2::new(1.0, 0.0), Vec2::ZERO, Vec2::new(0.0, 1.0)];
        let (v, dx, dy) = px.interpolate(&a);
        // At x = y = 0: a = (1/4, 1/4); ∂a/∂x = ((1,0)·4 − (1,0)·1)/16 = (3/16, −1/16).
        assert!((v - Vec2::splat(0.25)).length() < 1e-7);
        assert!((dx - Vec2::new(3.0 / 16.0, -1.0 / 16.0)).length() < 1e-7);
        assert!((dy - Vec2::new(-1.0 / 16.0, 3.0 / 16.0)).length() < 1e-7);
        // Against a difference quotient of the exact function.
        let f = |x: f64, y: f64| {
            let d = 4.0 + x + y;
            ((1.0 + x) / d, (1.0 + y) / d)
        };
        let h = 1e-6;
        let num = ((f(h, 0.0).0 - f(-h, 0.0).0) / (2.0 * h)) as f32;
        assert!((num - dx.x).abs() < 1e-6);
    }
}
