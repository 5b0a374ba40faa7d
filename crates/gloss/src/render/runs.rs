//! The pixel runs beyond plain lighting: textures, bump and normal maps,
//! reflections, scalar or four at a time, and the colour they finish with
//! (conventions §5, §9, §10).

use glam::Vec3;

use crate::model::{EnvCombine, Material, Shading};
use crate::raster::{for_run_planes, RasterTri};
use crate::shade::Lit;
use crate::simd::lane8::Lane8;
use crate::texturing::{self, PixelPlanes, TriVertices, WorldTri};

use super::prepare::*;
use super::scratch::*;

/// One run of tile pixels that show the same triangle: what every pixel
/// run reads, handed over as one value.
pub(super) struct Run<'a> {
    /// The frame being shaded.
    pub(super) fr: &'a Frame<'a>,
    /// The triangle's object.
    pub(super) p: &'a Prepared<'a>,
    /// Its material, and that material's index in [`Frame::materials`].
    pub(super) m: &'a Material,
    pub(super) material: u32,
    /// The triangle as set up, and its three vertex indices.
    pub(super) tri: &'a RasterTri,
    pub(super) vi: [u32; 3],
    /// The run's first pixel centre relative to the triangle's origin.
    pub(super) fx0: f32,
    pub(super) fy: f32,
    /// The run's pixels in the tile's buffers.
    pub(super) pixels: std::ops::Range<usize>,
}

/// The colour of pixel `i` of the tile from its lighting halves and the
/// run's texture and environment colours (conventions §5, §10).
#[inline]
pub(super) fn finish(m: &Material, extras: Extras, sc: &Maps, i: usize, lit: Lit) -> Vec3 {
    let c = if extras.textured {
        let d = if extras.diffuse_map {
            sc.kd[i] * lit.diffuse
        } else {
            lit.diffuse
        };
        let s = if extras.specular_map {
            sc.ks[i] * lit.specular
        } else {
            lit.specular
        };
        d + s
    } else {
        lit.total()
    };
    match (&m.reflection, extras.reflective) {
        (Some(r), true) => {
            let (e, rho) = (sc.env[i], r.reflectivity);
            match r.combine {
                EnvCombine::Add => c + rho * e,
                EnvCombine::Mix => (Vec3::ONE - rho) * c + rho * e,
                EnvCombine::Multiply => c * ((Vec3::ONE - rho) + rho * e),
            }
        }
        _ => c,
    }
}

/// [`finish`] for the eight pixels `targets` of a lighting group that share
/// material `m`, from their halves `d` and `sp` in lanes `F`: the texture
/// and environment colours gathered into lanes, then the operations of
/// `finish`, component by component, so each pixel has its bits.
#[inline(always)]
pub(super) fn finish8<F: Lane8>(
    m: &Material,
    extras: Extras,
    sc: &Maps,
    targets: &[u32],
    d: [F; 3],
    sp: [F; 3],
) -> [F; 3] {
    // A function, not a closure, so that it is inlined into the AVX2
    // callers and its lane loads with it (a closure was called, and
    // `F::from_array` with it, outside the AVX2 code: 3.5 % of the
    // texture 1k tile pass).
    #[inline(always)]
    fn gather8<F: Lane8>(v: &[Vec3], targets: &[u32]) -> [F; 3] {
        let mut a = [[0f32; 8]; 3];
        for (l, &t) in targets.iter().enumerate() {
            let c = v[t as usize];
            (a[0][l], a[1][l], a[2][l]) = (c.x, c.y, c.z);
        }
        let [r, g, b] = a;
        [F::from_array(r), F::from_array(g), F::from_array(b)]
    }
    let times = |a: [F; 3], b: [F; 3]| [a[0] * b[0], a[1] * b[1], a[2] * b[2]];
    let plus = |a: [F; 3], b: [F; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    let c = if extras.textured {
        let d = if extras.diffuse_map {
            times(gather8(sc.kd, targets), d)
        } else {
            d
        };
        let s = if extras.specular_map {
            times(gather8(sc.ks, targets), sp)
        } else {
            sp
        };
        plus(d, s)
    } else {
        plus(d, sp)
    };
    match (&m.reflection, extras.reflective) {
        (Some(r), true) => {
            let e = gather8(sc.env, targets);
            let rho = r.reflectivity.to_array().map(F::splat);
            let re = times(rho, e);
            let keep = rho.map(|r| F::splat(1.0) - r);
            match r.combine {
                EnvCombine::Add => plus(c, re),
                EnvCombine::Mix => plus(times(keep, c), re),
                EnvCombine::Multiply => times(c, plus(keep, re)),
            }
        }
        _ => c,
    }
}

/// Per pixel of a run whose material perturbs the normal or reflects:
/// the shading normal (bump and normal maps, Phong only), the environment
/// colour into `sc.env`, and for Phong the pixel's entry in the batch.
#[inline(never)]
pub(super) fn surface_run(r: &Run, sc: &mut TileScratch) {
    let (fr, p, m, material, tri, vi, (fx0, fy)) =
        (r.fr, r.p, r.m, r.material, r.tri, r.vi, (r.fx0, r.fy));
    let run = r.pixels.clone();
    let extras = fr.extras[material as usize];
    let w = world_tri(p, tri, vi);
    if fr.four_wide
        && p.object.shading == Shading::Phong
        && !extras.reflective
        && m.normal_map.is_none()
    {
        if let Some(b) = m.bump.as_ref().filter(|b| texturing::four_wide(&b.map)) {
            bump_run(r, b, &w, sc);
            return;
        }
    }
    if fr.four_wide
        && p.object.shading == Shading::Phong
        && extras.reflective
        && !extras.perturbed
        && m.reflection.is_some()
        && fr.envs[material as usize].is_some()
    {
        reflect_run(r, &w, sc);
        return;
    }
    let obj = tri_vertices(&p.mesh, vi);
    let env = fr.envs[material as usize].as_deref();
    // Constant shading reflects in the polygon's own normal.
    let face_normal = (p.object.shading == Shading::Constant).then(|| {
        let poly = p.mesh.polygons[p.mesh.triangle_polygon[tri.triangle as usize] as usize];
        let flip = if tri.back { -1.0 } else { 1.0 };
        p.transforms.world_from_object_normal * poly.normal * flip
    });
    let first = run.start;
    for (k, i) in run.enumerate() {
        let px = PixelPlanes::at(tri, fx0 + k as f32, fy);
        let pos = texturing::interpolate_exact(&w.p, &px);
        let mut n = face_normal.unwrap_or_else(|| texturing::interpolate_exact(&w.n, &px));
        if extras.perturbed {
            n = texturing::perturbed_normal(
                m.bump.as_ref(),
                m.normal_map.as_ref(),
                &obj,
                &w,
                &px,
                p.eye,
                n,
            );
        }
        if extras.reflective {
            let r = m.reflection.as_ref().expect("reflective");
            let (dp, dn) = texturing::world_derivatives(&w, &px);
            let dn = if face_normal.is_some() {
                (Vec3::ZERO, Vec3::ZERO)
            } else {
                dn
            };
            sc.env[i] = env
                .and_then(|e| texturing::reflected(e, &r.sampler, &fr.viewer, pos, n, dp, dn))
                .unwrap_or(m.miss_color);
        }
        if p.object.shading == Shading::Phong {
            sc.batch.push(pos, n, material, (first + k) as u32);
        }
    }
}

/// [`surface_run`] for a Phong run whose only per-pixel normal change is a
/// uv-mapped bump map: four pixels at a time ([`texturing::bumped_lanes`],
/// the same bits as the pixel-by-pixel path), into the batch.
#[inline(never)]
pub(super) fn bump_run(r: &Run, b: &crate::model::BumpMap, w: &WorldTri, sc: &mut TileScratch) {
    let (p, material, tri, vi, (fx0, fy)) = (r.p, r.material, r.tri, r.vi, (r.fx0, r.fy));
    let run = r.pixels.clone();
    // A uv-mapped bump map reads the uvs alone (and P_u, P_v per triangle).
    let obj = TriVertices {
        p: [Vec3::ZERO; 3],
        n: [Vec3::ZERO; 3],
        uv: mesh_uvs(&p.mesh, vi),
    };
    // P_u, P_v: for Blinn's displacement, or as the tangent without mesh
    // tangents (`bumped_lanes` reads it in no other case).
    let frame = if b.space == crate::model::BumpSpace::Surface || w.t.is_none() {
        texturing::uv_frame(&b.map, &obj, w)
    } else {
        None
    };
    let rot = texturing::rotation(&b.map);
    let (first, len) = (run.start as u32, run.len());
    let (tex, sampler, offsets) = (&b.map.texture, &b.map.sampler, texturing::bump_offsets(b));
    let batch = &mut sc.batch;
    // A group of four waits for the next, so that the height taps go
    // eight lanes at a time where the kernel takes them (the same bits as
    // four at a time); the batch gets the groups in their order.
    let mut held: Option<BumpGroup> = None;
    let mut finish = |g: BumpGroup, taps: [[f32; 4]; 3]| {
        let n = texturing::bumped_from_taps(b, w, frame, g.planes, g.n, taps);
        batch.push4(&g.pos, &n, (len - g.k).min(4), material, first + g.k as u32);
    };
    let taps4 = |g: &BumpGroup| {
        let [u, v, lambda] = g.lookups;
        tex.sample4_taps3_red(sampler, u, v, offsets, lambda)
    };
    for_run_planes(tri, fx0, fy, len, |k, q, s| {
        let beta = [q[0] * s, q[1] * s, q[2] * s];
        let g = BumpGroup {
            k,
            planes: (q, s),
            pos: interpolate4(&w.p, &beta),
            n: interpolate4(&w.n, &beta),
            lookups: texturing::bump_lookups(b, rot, &obj.uv, tri, (q, s)),
        };
        let Some(h) = held.take() else {
            held = Some(g);
            return;
        };
        let join = |c: usize| -> [f32; 8] {
            let mut a = [0f32; 8];
            a[..4].copy_from_slice(&h.lookups[c]);
            a[4..].copy_from_slice(&g.lookups[c]);
            a
        };
        let lanes = [join(0), join(1), join(2)];
        match tex.sample8_taps3_red(sampler, [&lanes[0], &lanes[1], &lanes[2]], offsets) {
            Some(t) => {
                let half = |o: usize| t.map(|t| <[f32; 4]>::try_from(&t[o..o + 4]).expect("4"));
                finish(h, half(0));
                finish(g, half(4));
            }
            None => {
                let (th, tg) = (taps4(&h), taps4(&g));
                finish(h, th);
                finish(g, tg);
            }
        }
    });
    if let Some(h) = held {
        let t = taps4(&h);
        finish(h, t);
    }
}

/// Four pixels of a bump-mapped run between their interpolation and their
/// height taps ([`bump_run`]).
struct BumpGroup {
    /// The group's first pixel in the run.
    k: usize,
    /// The pixels' planes and 1/Σq.
    planes: ([wide::f32x4; 3], wide::f32x4),
    pos: [[f32; 4]; 3],
    n: [[f32; 4]; 3],
    /// The height map's u, v and λ ([`texturing::bump_lookups`]).
    lookups: [[f32; 4]; 3],
}

/// [`surface_run`] for a Phong run that reflects its environment with the
/// interpolated normal: four pixels at a time
/// ([`texturing::reflected_lanes`]), the mirror directions into the tile's
/// [`EnvQueue`] (looked up by [`Environment::sample4`] in full groups when
/// the tile is walked; the same bits as the pixel-by-pixel path), the
/// pixels into the batch.
#[inline(never)]
pub(super) fn reflect_run(r: &Run, w: &WorldTri, sc: &mut TileScratch) {
    let (fr, material, tri, (fx0, fy)) = (r.fr, r.material, r.tri, (r.fx0, r.fy));
    let run = r.pixels.clone();
    let (first, len) = (run.start, run.len());
    if sc.env_queue.key != Some((material, false)) {
        sc.env_queue.flush(fr, &mut sc.env);
        sc.env_queue.key = Some((material, false));
    }
    let (batch, queue) = (&mut sc.batch, &mut sc.env_queue);
    let sums = texturing::MirrorSums::new(w, tri);
    for_run_planes(tri, fx0, fy, len, |k, q, s| {
        let beta = [q[0] * s, q[1] * s, q[2] * s];
        let pos = interpolate4(&w.p, &beta);
        let n = interpolate4(&w.n, &beta);
        let [r, rx, ry] = texturing::reflected_lanes(&fr.viewer, &sums, s, pos, n);
        let count = (len - k).min(4);
        let lanes = [r[0], r[1], r[2], rx[0], rx[1], rx[2], ry[0], ry[1], ry[2]];
        queue.push(lanes, count, (first + k) as u32);
        batch.push4(&pos, &n, count, material, (first + k) as u32);
    });
}

/// The texture colours of the run `run` of tile pixels showing `tri`,
/// starting at offset `(fx0, fy)` from its origin: the diffuse map into
/// `sc.tex_kd`, the specular map into `sc.tex_ks` (nothing where the material has
/// no such map). Uv-mapped maps go four pixels at a time — for Phong
/// objects through the tile's queue, so the lookups fill whole groups —
/// others pixel by pixel; every pixel gets the bits of
/// [`texturing::sample`].
#[inline(never)]
pub(super) fn texture_run(r: &Run, sc: &mut TileScratch) {
    let (four_wide, materials) = (r.fr.four_wide, &r.fr.materials[..]);
    let (p, m, material, tri, vi, (fx0, fy)) = (r.p, r.m, r.material, r.tri, r.vi, (r.fx0, r.fy));
    let run = r.pixels.clone();
    // Positions and normals only for two-part maps (made on first use).
    let uv_only = TriVertices {
        p: [Vec3::ZERO; 3],
        n: [Vec3::ZERO; 3],
        uv: mesh_uvs(&p.mesh, vi),
    };
    let mut full = None;
    let queued = p.object.shading == Shading::Phong;
    for specular in [false, true] {
        let map = if specular {
            &m.specular_map
        } else {
            &m.diffuse_map
        };
        let Some(map) = map else {
            // `finish` does not read the colour of a missing map.
            continue;
        };
        if four_wide && queued && texturing::four_wide(map) {
            let key = Some((material, specular));
            let queue = &mut sc.queues[specular as usize];
            if queue.key != key {
                queue.flush(materials, &mut sc.tex_kd, &mut sc.tex_ks);
                queue.key = key;
            }
            let (len, first) = (run.len(), run.start as u32);
            texturing::uv_lanes_run(map, &uv_only, tri, (fx0, fy), len, |k, c| {
                let lanes = [c.u, c.v, c.dx.0, c.dx.1, c.dy.0, c.dy.1];
                queue.push(lanes, (len - k).min(4), first + k as u32);
            });
            continue;
        }
        let out = if specular {
            &mut sc.tex_ks[run.clone()]
        } else {
            &mut sc.tex_kd[run.clone()]
        };
        if four_wide && texturing::uv_run(map, &uv_only, tri, (fx0, fy), out) {
            continue;
        }
        let tv = full.get_or_insert_with(|| tri_vertices(&p.mesh, vi));
        for (k, o) in out.iter_mut().enumerate() {
            let px = PixelPlanes::at(tri, fx0 + k as f32, fy);
            *o = texturing::sample(map, m.miss_color, tv, &px, p.eye);
        }
    }
}
