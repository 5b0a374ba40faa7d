//! One 64×64 tile: rasterise its binned triangles into the tile's depth and
//! visibility buffers, then shade each visible pixel once, run by run of
//! pixels that show the same triangle.

use glam::Vec3;

use crate::model::Shading;
use crate::raster::{self, Chunk, Sample, NO_TRIANGLE, TILE};
use crate::shade::batch::{self};
use crate::shade::Lit;

use super::alpha::MaskTest;
use super::prepare::blended;
use super::prepare::*;
use super::queue::TILE_PIXELS;
use super::runs::*;
use super::scratch::*;

/// Which triangles a raster pass draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Pass {
    /// Every triangle but the blended ones, into cleared depth planes.
    Opaque,
    /// Only one layer's blended triangles, against the depth planes as the
    /// caller left them (the opaque surfaces').
    Layer(Layer),
}

/// Rasterises every triangle binned to tile `t`, in primitive order, into the
/// tile's depth and visibility buffers (row stride [`TILE`]), one pair per
/// sample position; with several samples, then sorts each pixel into pure
/// (one id on every sample) or mixed, whose fragments go to `sc.frags`
/// (conventions §2, "Multisampling").
#[inline(never)]
pub(super) fn raster_tile(
    fr: &Frame,
    chunks: &[Chunk],
    t: usize,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    samples: &[Sample],
    sc: &mut TileScratch,
    pass: Pass,
) {
    if pass == Pass::Opaque {
        sc.depth.fill(1.0);
    }
    sc.ids.fill(NO_TRIANGLE);
    let (depth, ids) = (&mut sc.depth[..], &mut sc.ids[..]);
    let rect = (x0 as i32, y0 as i32, x1 as i32, y1 as i32);
    for (c, chunk) in chunks.iter().enumerate() {
        for &l in chunk.in_tile(t) {
            let tri = &chunk.tris[l as usize];
            let p = &fr.objects[tri.object as usize];
            let layer = p.masked && blended(p.object, p.mesh, tri.triangle as usize);
            match pass {
                Pass::Opaque if layer => continue,
                Pass::Layer(Layer::Object(o)) if !layer || tri.object != o => continue,
                Pass::Layer(Layer::Triangle(o, t))
                    if !layer || tri.object != o || tri.triangle != t =>
                {
                    continue
                }
                _ => {}
            }
            // A cut-out: each sample asks the mask (conventions §2).
            let mask = match p.masked && !layer {
                true => MaskTest::of(p.object, p.mesh, tri.triangle as usize, p.eye),
                false => None,
            };
            let id = raster::vis_id(c, l);
            for (k, &at) in samples.iter().enumerate() {
                let plane = k * PLANE..(k + 1) * PLANE;
                let (depth, ids) = (&mut depth[plane.clone()], &mut ids[plane]);
                match &mask {
                    Some(m) => raster::depth_test_where(tri, rect, at, depth, ids, id, |x, y| {
                        m.keeps(tri, x, y, at)
                    }),
                    None => raster::depth_test(tri, rect, at, depth, ids, id),
                }
            }
        }
    }
    if pass == Pass::Opaque && !fr.layers.is_empty() {
        // The blended layers test against every sample's opaque depth.
        sc.opaque_depth.clear();
        sc.opaque_depth.extend_from_slice(&sc.depth);
    }
    if samples.len() > 1 {
        gather_fragments(chunks, (x0, y0, x1, y1), samples, sc);
    }
}

/// After a multisampled raster: plane 0 becomes the pixels' view — the id
/// of a pixel whose samples all show one triangle (or none), and the
/// nearest depth of its samples — and every mixed pixel's distinct ids, in
/// sample order, become fragments with their sample counts and the sum of
/// their covered sample offsets. Of a mixed pixel, the first fragment whose
/// triangle covers the pixel centre (or else its background fragment) is
/// shaded in place, by the tile's runs, so a mesh's inner edges keep their
/// runs whole; the pixel's id is then that fragment's, else [`MIXED`].
fn gather_fragments(
    chunks: &[Chunk],
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    samples: &[Sample],
    sc: &mut TileScratch,
) {
    sc.frags.clear();
    let n = samples.len();
    for y in y0..y1 {
        for x in x0..x1 {
            let i = ((y - y0) * TILE + (x - x0)) as usize;
            let first = sc.ids[i];
            let mut near = sc.depth[i];
            let mut pure = true;
            for k in 1..n {
                near = near.min(sc.depth[k * PLANE + i]);
                pure &= sc.ids[k * PLANE + i] == first;
            }
            sc.depth[i] = near;
            if pure {
                continue;
            }
            let start = sc.frags.len();
            for (k, at) in samples.iter().enumerate() {
                let id = if k == 0 { first } else { sc.ids[k * PLANE + i] };
                let (ox, oy) = (at.sub.0 as i32, at.sub.1 as i32);
                match sc.frags[start..].iter_mut().find(|f| f.id == id) {
                    Some(f) => {
                        f.count += 1;
                        f.sum.0 += ox;
                        f.sum.1 += oy;
                    }
                    None => sc.frags.push(Fragment {
                        pixel: i as u32,
                        x,
                        y,
                        id,
                        count: 1,
                        sum: (ox, oy),
                        in_place: false,
                    }),
                }
            }
            let frags = &mut sc.frags[start..];
            let centre = frags
                .iter()
                .position(|f| {
                    f.id != NO_TRIANGLE
                        && raster::covers(
                            raster::lookup(chunks, f.id),
                            x as i32,
                            y as i32,
                            Sample::CENTRE,
                        )
                })
                .or_else(|| frags.iter().position(|f| f.id == NO_TRIANGLE));
            sc.ids[i] = match centre {
                Some(k) => {
                    frags[k].in_place = true;
                    frags[k].id
                }
                None => MIXED,
            };
        }
    }
}

/// Turns the tile's visibility buffer into colour: constant and Gouraud
/// pixels directly, Phong pixels through the eight-wide batch; with
/// multisampling, each fragment of a mixed pixel is shaded once in a slot
/// of its own and (with `resolve`) the pixel is their coverage-weighted
/// mean; without, the fragments' colours stay in their slots (the blended
/// layers weigh them by α too).
#[inline(never)]
pub(super) fn shade_tile(
    fr: &Frame,
    chunks: &[Chunk],
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    samples: usize,
    sc: &mut TileScratch,
    background: [f32; 4],
    resolve: bool,
) {
    sc.batch.clear();
    // Whether any pixel of the tile has texture or environment colours.
    let mut tile_extras = false;
    for y in y0..y1 {
        let row = ((y - y0) * TILE) as usize;
        let mut x = x0;
        while x < x1 {
            let i = row + (x - x0) as usize;
            let id = sc.ids[i];
            // The run of pixels showing the same triangle.
            let run = i..run_end(&sc.ids[..row + (x1 - x0) as usize], i);
            let end = x + run.len() as u32;
            if id == MIXED {
                x = end; // shaded fragment by fragment below
                continue;
            }
            if id == NO_TRIANGLE {
                background_run(fr, (x, y), run, sc, background);
                x = end;
                continue;
            }
            tile_extras |= shade_run(fr, chunks, id, (x, y), (0.0, 0.0), run, sc);
            x = end;
        }
    }
    if !sc.frags.is_empty() {
        sc.make_room(TILE_PIXELS + sc.frags.len());
        for f in 0..sc.frags.len() {
            let g = sc.frags[f];
            let slot = TILE_PIXELS + f;
            if g.in_place {
                continue; // shaded by the runs above
            }
            if g.id == NO_TRIANGLE {
                background_run(fr, (g.x, g.y), slot..slot + 1, sc, background);
                continue;
            }
            let at = shading_offset(raster::lookup(chunks, g.id), &g);
            tile_extras |= shade_run(fr, chunks, g.id, (g.x, g.y), at, slot..slot + 1, sc);
        }
    }
    finish_tile(fr, sc, tile_extras);
    if !sc.frags.is_empty() && resolve {
        resolve_fragments(samples, sc);
    }
}

/// Where fragment `g` of triangle `tri` is shaded, in pixels from its
/// pixel's centre: the centre when the triangle covers it, else the
/// centroid of its covered samples (conventions §2).
pub(super) fn shading_offset(tri: &raster::RasterTri, g: &Fragment) -> (f32, f32) {
    if raster::covers(tri, g.x as i32, g.y as i32, Sample::CENTRE) {
        (0.0, 0.0)
    } else {
        let d = (g.count * 256) as f32;
        (g.sum.0 as f32 / d, g.sum.1 as f32 / d)
    }
}

/// Each mixed pixel's colour: Σ (count / samples) · colour of its
/// fragments, in fragment (sample) order.
fn resolve_fragments(samples: usize, sc: &mut TileScratch) {
    let inv = 1.0 / samples as f32;
    let mut f = 0;
    while f < sc.frags.len() {
        let pixel = sc.frags[f].pixel as usize;
        let mut acc = [0.0f32; 4];
        while f < sc.frags.len() && sc.frags[f].pixel as usize == pixel {
            let g = &sc.frags[f];
            let w = g.count as f32 * inv;
            let c = sc.color[if g.in_place { pixel } else { TILE_PIXELS + f }];
            for (a, v) in acc.iter_mut().zip(c) {
                *a += w * v;
            }
            f += 1;
        }
        sc.color[pixel] = acc;
    }
}

/// Shades the run `pixels` of the tile's buffers showing triangle `id`,
/// whose first pixel is (x, y), at `at` (pixels) from the pixel centres;
/// returns whether the material has texture or environment colours.
#[inline(always)]
fn shade_run(
    fr: &Frame,
    chunks: &[Chunk],
    id: u32,
    (x, y): (u32, u32),
    at: (f32, f32),
    pixels: std::ops::Range<usize>,
    sc: &mut TileScratch,
) -> bool {
    let tri = raster::lookup(chunks, id);
    let p = &fr.objects[tri.object as usize];
    let material = p.material_base + slot_of(p.object, p.mesh, tri.triangle as usize) as u32;
    let extras = fr.extras[material as usize];
    let r = Run {
        fr,
        p,
        m: fr.materials[material as usize],
        material,
        tri,
        vi: p.mesh.triangles[tri.triangle as usize],
        // The centre's offsets are 0.0: the same bits as a single sample.
        fx0: (x as i32 - tri.x0) as f32 + at.0,
        fy: (y as i32 - tri.y0) as f32 + at.1,
        pixels,
    };
    if extras.textured {
        texture_run(&r, sc);
    }
    if extras.perturbed || extras.reflective {
        // Per pixel: the (perturbed) normal, the environment, and
        // for Phong the batch entry.
        surface_run(&r, sc);
        if p.object.shading == Shading::Phong {
            return extras.any();
        }
    }
    match p.object.shading {
        Shading::Constant => constant_run(&r, extras, sc),
        Shading::Gouraud => gouraud_run(&r, extras, sc),
        Shading::Phong => phong_run(&r, sc),
    }
    extras.any()
}

/// Pixels that show no triangle: the background colour, or the
/// environment along each pixel's view ray.
#[inline(always)]
fn background_run(
    fr: &Frame,
    (x, y): (u32, u32),
    run: std::ops::Range<usize>,
    sc: &mut TileScratch,
    background: [f32; 4],
) {
    match &fr.background {
        None => sc.color[run].fill(background),
        Some(b) => {
            for (k, i) in run.enumerate() {
                sc.color[i] = b.color(x + k as u32, y);
            }
        }
    }
}

/// A constant-shaded run: the polygon's colour, finished with the run's
/// texture and environment colours when the material has any.
#[inline(always)]
fn constant_run(r: &Run, extras: Extras, sc: &mut TileScratch) {
    let (p, m, tri, run) = (r.p, r.m, r.tri, r.pixels.clone());
    if extras.any() {
        let lit =
            p.flat[tri.back as usize][p.mesh.triangle_polygon[tri.triangle as usize] as usize];
        for i in run {
            let c = finish(m, extras, &sc.maps(), i, lit);
            sc.color[i] = [c.x, c.y, c.z, 1.0];
        }
    } else {
        let [red, green, blue] = tri.color;
        sc.color[run].fill([red, green, blue, 1.0]);
    }
}

/// A Gouraud-shaded run: the vertex colours interpolated four pixels at a
/// time (both lighting halves when the material has maps to finish with).
#[inline(always)]
fn gouraud_run(r: &Run, extras: Extras, sc: &mut TileScratch) {
    let (p, m, tri, vi, (fx0, fy), run) = (r.p, r.m, r.tri, r.vi, (r.fx0, r.fy), r.pixels.clone());
    let lit = if tri.back {
        &p.vb.lit_back
    } else {
        &p.vb.lit_front
    };
    let start = run.start;
    let len = run.len();
    if extras.any() {
        let d = vi.map(|i| lit[i as usize].diffuse);
        let s = vi.map(|i| lit[i as usize].specular);
        let mut halves = [Lit::default(); 4];
        for_run(tri, fx0, fy, len, |k, b| {
            let d = interpolate4(&d, &b);
            let s = interpolate4(&s, &b);
            for (l, h) in halves.iter_mut().enumerate() {
                h.diffuse = Vec3::new(d[0][l], d[1][l], d[2][l]);
                h.specular = Vec3::new(s[0][l], s[1][l], s[2][l]);
            }
            for (l, h) in halves.iter().enumerate().take(len - k) {
                let i = start + k + l;
                let c = finish(m, extras, &sc.maps(), i, *h);
                sc.color[i] = [c.x, c.y, c.z, 1.0];
            }
        });
    } else {
        let out = &mut sc.color[run];
        let c = vi.map(|i| lit[i as usize].total());
        for_run(tri, fx0, fy, len, |k, b| {
            let rgb = interpolate4(&c, &b);
            for (l, px) in out[k..].iter_mut().take(4).enumerate() {
                *px = [rgb[0][l], rgb[1][l], rgb[2][l], 1.0];
            }
        });
    }
}

/// A Phong-shaded run without per-pixel normal changes: positions and
/// normals interpolated four pixels at a time into the tile's batch.
#[inline(always)]
fn phong_run(r: &Run, sc: &mut TileScratch) {
    let (p, material, tri, vi, (fx0, fy), run) = (
        r.p,
        r.material,
        r.tri,
        r.vi,
        (r.fx0, r.fy),
        r.pixels.clone(),
    );
    let v = &p.vb.vertices;
    let flip = if tri.back { -1.0 } else { 1.0 };
    let pos = vi.map(|i| v[i as usize].world);
    let nrm = vi.map(|i| v[i as usize].normal * flip);
    let first = run.start as u32;
    let len = run.len();
    let batch = &mut sc.batch;
    for_run(tri, fx0, fy, len, |k, b| {
        let wp = interpolate4(&pos, &b);
        let n = interpolate4(&nrm, &b);
        batch.push4(&wp, &n, (len - k).min(4), material, first + k as u32);
    });
}

/// After the walk: the queued lookups in full groups of four, then the
/// batch of Phong pixels lit and finished.
fn finish_tile(fr: &Frame, sc: &mut TileScratch, tile_extras: bool) {
    for q in &mut sc.queues {
        q.flush(&fr.materials, &mut sc.tex_kd, &mut sc.tex_ks);
    }
    sc.env_queue.flush(fr, &mut sc.env);
    if !sc.batch.is_empty() && !tile_extras {
        let color = &mut sc.color;
        batch::shade(
            &sc.batch,
            &fr.materials,
            &fr.viewer,
            &fr.lights,
            |target, _, lit| {
                let rgb = lit.total();
                color[target as usize] = [rgb.x, rgb.y, rgb.z, 1.0];
            },
        );
    } else if !sc.batch.is_empty() {
        // Disjoint borrows: the closure writes `color` and reads the rest.
        let (batch, color) = (&sc.batch, &mut sc.color);
        let maps = Maps {
            kd: &sc.tex_kd,
            ks: &sc.tex_ks,
            env: &sc.env,
        };
        batch::shade(
            batch,
            &fr.materials,
            &fr.viewer,
            &fr.lights,
            |target, material, lit| {
                let t = target as usize;
                let extras = fr.extras[material as usize];
                let rgb = if extras.any() {
                    finish(fr.materials[material as usize], extras, &maps, t, lit)
                } else {
                    lit.total()
                };
                color[t] = [rgb.x, rgb.y, rgb.z, 1.0];
            },
        );
    }
}

/// The end of the run of equal ids that starts at `start` (exclusive).
#[inline(always)]
pub(super) fn run_end(ids: &[u32], start: usize) -> usize {
    let id = ids[start];
    let mut k = start + 1;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; each load reads ids[k..k + 4], in bounds.
        unsafe {
            let v = _mm_set1_epi32(id as i32);
            while k + 4 <= ids.len() {
                let eq = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(
                    _mm_loadu_si128(ids.as_ptr().add(k) as *const __m128i),
                    v,
                ))) as u32;
                if eq != 0xf {
                    return k + (!eq & 0xf).trailing_zeros() as usize;
                }
                k += 4;
            }
        }
    }
    while k < ids.len() && ids[k] == id {
        k += 1;
    }
    k
}
