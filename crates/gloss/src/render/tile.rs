//! One 64×64 tile: rasterise its binned triangles into the tile's depth and
//! visibility buffers, then shade each visible pixel once, run by run of
//! pixels that show the same triangle.

use glam::Vec3;
use wide::{f32x4, u32x4};

use crate::model::Shading;
use crate::raster::{self, Chunk, Sample, NO_TRIANGLE, OFF_CENTRE, TILE};
use crate::shade::batch::{self};
use crate::shade::Lit;
use crate::simd::lane8::Lane8;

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
    // What this pass draws: the union of its triangles' boxes (from the
    // tile's corner). An opaque pass starts from planes cleared where the
    // worker's last tiles drew; a layer's, from the opaque depths the
    // caller restored on every plane, and covers the whole rectangle —
    // only the rectangle: a tile at the frame's right or bottom edge is
    // narrower than TILE, and the gathering of mixed pixels walks the box
    // (the whole TILE × TILE box ran it past the rectangle's width, an
    // overflow found by fuzzing: tests/data/fuzz/render).
    let mut drawn = TileBox::EMPTY;
    if pass == Pass::Opaque {
        sc.clear_planes();
    } else {
        sc.ids.fill(NO_TRIANGLE);
        drawn = TileBox {
            x0: 0,
            y0: 0,
            x1: x1 - x0,
            y1: y1 - y0,
        };
    }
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
            drawn = drawn.union(TileBox {
                x0: (tri.x0.max(rect.0) - rect.0) as u32,
                y0: (tri.y0.max(rect.1) - rect.1) as u32,
                x1: ((tri.x1 + 1).clamp(rect.0, rect.2) - rect.0) as u32,
                y1: ((tri.y1 + 1).clamp(rect.1, rect.3) - rect.1) as u32,
            });
            let Some(m) = &mask else {
                raster::depth_test_samples(tri, rect, samples, depth, ids, id);
                continue;
            };
            raster::for_each_plane(samples, depth, ids, |at, depth, ids| {
                raster::depth_test_where(tri, rect, at, depth, ids, id, |x, y| {
                    m.keeps(tri, x, y, at)
                })
            });
        }
    }
    if pass == Pass::Opaque && !fr.layers.is_empty() {
        // The blended layers test against every sample's opaque depth.
        sc.opaque_depth.clear();
        sc.opaque_depth.extend_from_slice(&sc.depth);
    }
    sc.dirty = sc.dirty.union(drawn);
    if samples.len() > 1 {
        gather_fragments((x0, y0, x1, y1), drawn, samples, sc);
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
/// Only the box `drawn` is read: elsewhere every plane is cleared, so plane
/// 0 already is the view (no triangle, depth 1).
fn gather_fragments(
    rect: (u32, u32, u32, u32),
    drawn: TileBox,
    samples: &[Sample],
    sc: &mut TileScratch,
) {
    sc.frags.clear();
    if drawn.is_empty() {
        return;
    }
    match samples.len() {
        2 => gather::<2, 1>(rect, drawn, sc),
        4 => gather::<4, 1>(rect, drawn, sc),
        8 => gather::<8, 2>(rect, drawn, sc),
        16 => gather::<16, 4>(rect, drawn, sc),
        n => unreachable!("{n} samples: the patterns have 2, 4, 8 or 16"),
    }
}

/// [`gather_fragments`] for `N` samples per pixel, `V` = ⌈N / 4⌉.
#[inline(never)]
fn gather<const N: usize, const V: usize>(
    (x0, y0, x1, _): (u32, u32, u32, u32),
    b: TileBox,
    sc: &mut TileScratch,
) {
    let w = (x1 - x0) as usize;
    for y in y0 + b.y0..y0 + b.y1 {
        let row = ((y - y0) * TILE) as usize;
        // Four pixels at a time from the box's group of four; lanes past
        // the rectangle's right end are columns of the same tile row that
        // nothing reads (w ≤ TILE).
        for c in (b.x0 as usize & !3..b.x1 as usize).step_by(4) {
            let i = row + c;
            let valid = if w - c < 4 { (1 << (w - c)) - 1 } else { 0xf };
            let mut mixed = pixel_view4(&mut sc.depth, &sc.ids, i, N) & valid;
            while mixed != 0 {
                let l = mixed.trailing_zeros() as usize;
                mixed &= mixed - 1;
                mixed_pixel::<N, V>(sc, i + l, (x0 + (c + l) as u32, y));
            }
        }
    }
}
/// The pixels' view for pixels i..i + 4 of the tile's `n` planes: each
/// one's nearest sample depth into plane 0; returns a bit per pixel whose
/// samples do not all show plane 0's id. [`pixel_view_reference`] for
/// four pixels at once.
#[inline(always)]
fn pixel_view4(depth: &mut [f32], ids: &[u32], i: usize, n: usize) -> u32 {
    let f4 = |j: usize| f32x4::from(<[f32; 4]>::try_from(&depth[j..j + 4]).unwrap());
    let u4 = |j: usize| u32x4::from(<[u32; 4]>::try_from(&ids[j..j + 4]).unwrap());
    let first = u4(i);
    let mut near = f4(i);
    let mut same = u32x4::splat(u32::MAX);
    for k in 1..n {
        let d = f4(k * PLANE + i);
        near = d.simd_lt(near).select(d, near);
        same &= u4(k * PLANE + i).simd_eq(first);
    }
    depth[i..i + 4].copy_from_slice(&near.to_array());
    !same.to_bitmask() & 0xf
}

/// One pixel of [`pixel_view4`]: its nearest sample depth (`d < near`
/// picks, the order of the four-wide minimum) and whether every sample
/// shows plane 0's id.
#[cfg(test)]
fn pixel_view_reference(depth: &[f32], ids: &[u32], i: usize, n: usize) -> (f32, bool) {
    let mut near = depth[i];
    let mut pure = true;
    for k in 1..n {
        let d = depth[k * PLANE + i];
        if d < near {
            near = d;
        }
        pure &= ids[k * PLANE + i] == ids[i];
    }
    (near, pure)
}

/// Pixel `i` (at frame position (x, y)) of the tile is mixed: its
/// fragments, in sample order, to `sc.frags`, and its id in plane 0. Each
/// fragment is the set of samples showing one stored id, as a bit mask;
/// whether its triangle covers the centre is the id's [`OFF_CENTRE`] flag,
/// and its offset sum comes from the mask ([`SampleSums`]).
#[inline(always)]
fn mixed_pixel<const N: usize, const V: usize>(sc: &mut TileScratch, i: usize, (x, y): (u32, u32)) {
    // The ids in sample order, four to a vector (V of them); MIXED (never
    // stored) pads the vector of two samples.
    let mut raw = [[MIXED; 4]; V];
    for k in 0..N {
        raw[k / 4][k % 4] = sc.ids[k * PLANE + i];
    }
    let lanes = raw.map(u32x4::from);
    let start = sc.frags.len();
    let mut place = None;
    let mut background = None;
    let mut left = (1u32 << N) - 1;
    while left != 0 {
        let k = left.trailing_zeros() as usize;
        let first = raw[k / 4][k % 4];
        let splat = u32x4::splat(first);
        let mut mask = 0;
        for (v, l) in lanes.iter().enumerate() {
            mask |= l.simd_eq(splat).to_bitmask() << (4 * v);
        }
        left &= !mask;
        let (id, centre) = match first {
            NO_TRIANGLE => (NO_TRIANGLE, false),
            r => (r & !OFF_CENTRE, r & OFF_CENTRE == 0),
        };
        let f = sc.frags.len();
        if centre && place.is_none() {
            place = Some(f);
        }
        if id == NO_TRIANGLE {
            background = Some(f);
        }
        let (sum, count) = sc.sums.of(mask);
        sc.frags.push(Fragment {
            pixel: i as u32,
            x,
            y,
            id,
            count,
            sum,
            centre,
            in_place: false,
        });
    }
    debug_assert!(
        sc.frags.len() - start > 1,
        "a mixed pixel has two fragments"
    );
    sc.ids[i] = match place.or(background) {
        Some(f) => {
            sc.frags[f].in_place = true;
            sc.frags[f].id
        }
        None => MIXED,
    };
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
        sc.points.clear();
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
            if plain_phong(fr, raster::lookup(chunks, g.id)) {
                sc.points.push((g.id, f as u32));
                continue;
            }
            let at = shading_offset(&g);
            tile_extras |= shade_run(fr, chunks, g.id, (g.x, g.y), at, slot..slot + 1, sc);
        }
        phong_fragments(fr, chunks, sc);
    }
    finish_tile(fr, sc, tile_extras);
    if !sc.frags.is_empty() && resolve {
        resolve_fragments(samples, sc);
    }
}

/// Whether `tri` is Phong-shaded by a material without texture or
/// environment colours: its fragments go to the batch four at a time.
#[inline(always)]
fn plain_phong(fr: &Frame, tri: &raster::RasterTri) -> bool {
    let p = &fr.objects[tri.object as usize];
    p.object.shading == Shading::Phong && !fr.extras[material_index(fr, tri) as usize].any()
}

/// The index in [`Frame::materials`] of `tri`'s material.
#[inline(always)]
fn material_index(fr: &Frame, tri: &raster::RasterTri) -> u32 {
    let p = &fr.objects[tri.object as usize];
    p.material_base + slot_of(p.object, p.mesh, tri.triangle as usize) as u32
}

/// The world positions and normals of `tri`'s corners, the normals turned
/// to the side the triangle is seen from (a back face's are flipped).
#[inline(always)]
fn phong_corners(p: &Prepared, tri: &raster::RasterTri, vi: [u32; 3]) -> ([Vec3; 3], [Vec3; 3]) {
    let v = &p.vb.vertices;
    let flip = if tri.back { -1.0 } else { 1.0 };
    (
        vi.map(|i| v[i as usize].world),
        vi.map(|i| v[i as usize].normal * flip),
    )
}

/// The fragments in `sc.points` (in fragment order), grouped by triangle
/// four at a time: a group stays open in the slot its triangle's id picks
/// (of [`OPEN`]), a fragment joins it or, when another triangle holds the
/// slot, has that group shaded first; a full group is shaded at once.
/// Each lane is its own fragment's shading point, by the same plane
/// arithmetic as a run's lane (the same bits as [`phong_run`] on a run of
/// one), into the batch for its slot. The order of shading follows from
/// the fragments' order alone, so it is the same on every run.
fn phong_fragments(fr: &Frame, chunks: &[Chunk], sc: &mut TileScratch) {
    // (id, fragments, count) per slot.
    let mut open = [(NO_TRIANGLE, [0u32; 4], 0usize); OPEN];
    for k in 0..sc.points.len() {
        let (id, f) = sc.points[k];
        let o = &mut open[id as usize % OPEN];
        if o.0 != id {
            let (held, fs, n) = std::mem::replace(o, (id, [0; 4], 0));
            if n > 0 {
                phong_group(fr, chunks, sc, held, &fs[..n]);
            }
        }
        let o = &mut open[id as usize % OPEN];
        o.1[o.2] = f;
        o.2 += 1;
        if o.2 == 4 {
            let (id, fs, _) = *o;
            o.2 = 0;
            phong_group(fr, chunks, sc, id, &fs);
        }
    }
    for (id, fs, n) in open {
        if n > 0 {
            phong_group(fr, chunks, sc, id, &fs[..n]);
        }
    }
}

/// Open groups of [`phong_fragments`]: a few tile rows' worth of
/// triangles (fewer slots let neighbours evict each other's groups early).
const OPEN: usize = 128;

/// Up to four fragments of triangle `id` into the batch, one lane each.
#[inline(never)]
fn phong_group(fr: &Frame, chunks: &[Chunk], sc: &mut TileScratch, id: u32, group: &[u32]) {
    let tri = raster::lookup(chunks, id);
    let p = &fr.objects[tri.object as usize];
    let material = material_index(fr, tri);
    let (pos, nrm) = phong_corners(p, tri, p.mesh.triangles[tri.triangle as usize]);
    let (mut fx, mut fy, mut targets) = ([0.0f32; 4], [0.0f32; 4], [0u32; 4]);
    for (l, &f) in group.iter().enumerate() {
        let g = &sc.frags[f as usize];
        let at = shading_offset(g);
        fx[l] = (g.x as i32 - tri.x0) as f32 + at.0;
        fy[l] = (g.y as i32 - tri.y0) as f32 + at.1;
        targets[l] = (TILE_PIXELS + f as usize) as u32;
    }
    let b = raster::point_barycentrics(tri, fx, fy);
    let wp = interpolate4(&pos, &b);
    let n = interpolate4(&nrm, &b);
    sc.batch.push4_to(&wp, &n, group.len(), material, targets);
}

/// Where fragment `g` is shaded, in pixels from its pixel's centre: the
/// centre when its triangle covers it, else the centroid of its covered
/// samples (conventions §2).
pub(super) fn shading_offset(g: &Fragment) -> (f32, f32) {
    if g.centre {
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
    let material = material_index(fr, tri);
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
        None => fill_pixels_on(fr.isa, &mut sc.color[run], background),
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
        fill_pixels_on(r.fr.isa, &mut sc.color[run], [red, green, blue, 1.0]);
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
    #[cfg(target_arch = "x86_64")]
    if r.fr.isa == crate::simd::isa::Isa::Avx2 && len > 4 {
        // SAFETY: the frame's instruction set is one the CPU has (a `Supported`).
        return unsafe { gouraud_run_avx2(r, extras, lit, sc) };
    }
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

/// [`gouraud_run`] eight pixels a step in AVX2 lanes ([`for_run8`]), each
/// pixel with the bits of the four-pixel walk: the colours (or both halves,
/// finished by [`finish8`]) interpolated in lanes and moved to the pixels
/// by one transpose.
///
/// # Safety
/// The CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn gouraud_run_avx2(r: &Run, extras: Extras, lit: &[Lit], sc: &mut TileScratch) {
    use crate::simd::avx2::F8;
    let (m, tri, vi, (fx0, fy), run) = (r.m, r.tri, r.vi, (r.fx0, r.fy), r.pixels.clone());
    let (start, len) = (run.start, run.len());
    let store = |out: &mut [[f32; 4]], k: usize, rgb: [F8; 3]| {
        let px = F8::rgb1(rgb);
        if len - k >= 8 {
            out[start + k..start + k + 8].copy_from_slice(&px);
        } else {
            for (o, p) in out[start + k..start + len].iter_mut().zip(px) {
                *o = p;
            }
        }
    };
    if extras.any() {
        let d = vi.map(|i| lit[i as usize].diffuse);
        let s = vi.map(|i| lit[i as usize].specular);
        // Disjoint borrows: the walk writes `color` and reads the maps.
        let maps = Maps {
            kd: &sc.tex_kd,
            ks: &sc.tex_ks,
            env: &sc.env,
        };
        let color = &mut sc.color;
        for_run8::<F8>(tri, fx0, fy, len, |k, b| {
            let (d, s) = (interpolate8(&d, &b), interpolate8(&s, &b));
            let n = (len - k).min(8);
            let targets: [u32; 8] = std::array::from_fn(|l| (start + k + l) as u32);
            store(color, k, finish8(m, extras, &maps, &targets[..n], d, s));
        });
    } else {
        let c = vi.map(|i| lit[i as usize].total());
        for_run8::<F8>(tri, fx0, fy, len, |k, b| {
            store(&mut sc.color, k, interpolate8(&c, &b));
        });
    }
}

/// A Phong-shaded run without per-pixel normal changes: positions and
/// normals interpolated four pixels at a time into the tile's batch. Kept
/// out of line: inside the large `shade_tile` the compiler stops inlining
/// the run's per-group closure, which costs more than this call.
#[inline(never)]
fn phong_run(r: &Run, sc: &mut TileScratch) {
    let (p, material, tri, vi, (fx0, fy), run) = (
        r.p,
        r.material,
        r.tri,
        r.vi,
        (r.fx0, r.fy),
        r.pixels.clone(),
    );
    let (pos, nrm) = phong_corners(p, tri, vi);
    let first = run.start as u32;
    let len = run.len();
    let batch = &mut sc.batch;
    #[cfg(target_arch = "x86_64")]
    if r.fr.isa == crate::simd::isa::Isa::Avx2 {
        /// The walk below eight pixels a step in AVX2 lanes: the same
        /// entries, the same bits ([`for_run8`]).
        #[target_feature(enable = "avx2")]
        unsafe fn avx2(
            tri: &raster::RasterTri,
            (fx0, fy): (f32, f32),
            (pos, nrm): (&[Vec3; 3], &[Vec3; 3]),
            (first, len, material): (u32, usize, u32),
            batch: &mut batch::Batch,
        ) {
            use crate::simd::avx2::F8;
            for_run8::<F8>(tri, fx0, fy, len, |k, b| {
                let wp = interpolate8(pos, &b);
                let n = interpolate8(nrm, &b);
                batch.push8(&wp, &n, (len - k).min(8), material, first + k as u32);
            });
        }
        // SAFETY: the frame's instruction set is one the CPU has (a `Supported`).
        return unsafe { avx2(tri, (fx0, fy), (&pos, &nrm), (first, len, material), batch) };
    }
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
        batch::shade_rgba_on(
            fr.isa,
            &sc.batch,
            &fr.materials,
            &fr.viewer,
            &fr.lights,
            &mut sc.color,
        );
    } else if !sc.batch.is_empty() {
        // Disjoint borrows: the sink writes `color` and reads the rest.
        let maps = Maps {
            kd: &sc.tex_kd,
            ks: &sc.tex_ks,
            env: &sc.env,
        };
        let sink = Finished {
            fr,
            maps,
            color: &mut sc.color,
        };
        batch::shade_into(
            fr.isa,
            &sc.batch,
            &fr.materials,
            &fr.viewer,
            &fr.lights,
            sink,
        );
    }
}

/// The lighting batch's results finished with the tile's texture and
/// environment colours ([`finish`], [`finish8`]) into the tile's colours.
struct Finished<'a> {
    fr: &'a Frame<'a>,
    maps: Maps<'a>,
    color: &'a mut [[f32; 4]],
}

impl batch::Sink for Finished<'_> {
    #[inline(always)]
    fn group<F: Lane8>(&mut self, targets: &[u32], m: u32, d: [F; 3], sp: [F; 3]) {
        let extras = self.fr.extras[m as usize];
        let rgb = if extras.any() {
            finish8(
                self.fr.materials[m as usize],
                extras,
                &self.maps,
                targets,
                d,
                sp,
            )
        } else {
            [d[0] + sp[0], d[1] + sp[1], d[2] + sp[2]]
        };
        for (&t, p) in targets.iter().zip(F::rgb1(rgb)) {
            self.color[t as usize] = p;
        }
    }
    #[inline(always)]
    fn one(&mut self, target: u32, m: u32, lit: Lit) {
        let t = target as usize;
        let extras = self.fr.extras[m as usize];
        let rgb = if extras.any() {
            finish(self.fr.materials[m as usize], extras, &self.maps, t, lit)
        } else {
            lit.total()
        };
        self.color[t] = [rgb.x, rgb.y, rgb.z, 1.0];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::isa::Isa;

    /// `finish8` in AVX2 lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn finish8_avx2(
        m: &crate::model::Material,
        extras: Extras,
        maps: &Maps,
        targets: &[u32],
        d: [[f32; 8]; 3],
        sp: [[f32; 8]; 3],
    ) -> [[f32; 8]; 3] {
        use crate::simd::avx2::F8;
        finish8(
            m,
            extras,
            maps,
            targets,
            d.map(F8::from_array),
            sp.map(F8::from_array),
        )
        .map(F8::to_array)
    }

    /// `finish8` gives each lane the bits `finish` gives its pixel, for
    /// every combination of maps and reflection and each way of combining,
    /// in the lanes of every instruction set this CPU has (the no-texture
    /// case is the halves' plain sum the tiles store).
    #[test]
    fn finish8_is_finish_lane_for_lane() {
        use crate::model::{EnvCombine, EnvSource, Material, Reflection};
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            // Values around [-0.5, 2): negative, above 1, and small.
            (state >> 40) as f32 / (1u64 << 24) as f32 * 2.5 - 0.5
        };
        let mut v3 = || Vec3::new(next(), next(), next());
        // 11 pixels, targets in another order than the lanes.
        let (kd, ks, env): (Vec<Vec3>, Vec<Vec3>, Vec<Vec3>) = (
            (0..11).map(|_| v3()).collect(),
            (0..11).map(|_| v3()).collect(),
            (0..11).map(|_| v3()).collect(),
        );
        let maps = Maps {
            kd: &kd,
            ks: &ks,
            env: &env,
        };
        let targets = [3u32, 9, 0, 7, 1, 10, 5, 2];
        let halves: Vec<Lit> = (0..8)
            .map(|_| Lit {
                diffuse: v3(),
                specular: v3(),
            })
            .collect();
        let lanes = |f: fn(&Lit) -> Vec3| -> [[f32; 8]; 3] {
            std::array::from_fn(|k| std::array::from_fn(|l| f(&halves[l])[k]))
        };
        let (d, sp) = (lanes(|h| h.diffuse), lanes(|h| h.specular));
        let mut cases = 0;
        for bits in 0..8u32 {
            for combine in [EnvCombine::Add, EnvCombine::Mix, EnvCombine::Multiply] {
                let (diffuse_map, specular_map, reflective) =
                    (bits & 1 != 0, bits & 2 != 0, bits & 4 != 0);
                let extras = Extras {
                    textured: diffuse_map || specular_map,
                    diffuse_map,
                    specular_map,
                    perturbed: false,
                    reflective,
                };
                let m = Material {
                    reflection: reflective.then(|| Reflection {
                        source: EnvSource::Scene { face_size: 8 },
                        sampler: Default::default(),
                        reflectivity: Vec3::new(0.25, 0.6, 1.0),
                        combine,
                    }),
                    ..Material::default()
                };
                let want: Vec<[u32; 3]> = (0..8)
                    .map(|l| {
                        let c = finish(&m, extras, &maps, targets[l] as usize, halves[l]);
                        c.to_array().map(f32::to_bits)
                    })
                    .collect();
                let check = |got: [[f32; 8]; 3], isa: &str| {
                    for (l, w) in want.iter().enumerate() {
                        let g = [got[0][l], got[1][l], got[2][l]].map(f32::to_bits);
                        assert_eq!(&g, w, "{isa}, {extras:?}, {combine:?}, lane {l}");
                    }
                };
                let base = finish8(
                    &m,
                    extras,
                    &maps,
                    &targets,
                    d.map(wide::f32x8::from),
                    sp.map(wide::f32x8::from),
                );
                check(base.map(|v| v.to_array()), "sse2");
                #[cfg(target_arch = "x86_64")]
                if Isa::Avx2.supported() {
                    // SAFETY: the CPU has AVX2 (checked).
                    let got = unsafe { finish8_avx2(&m, extras, &maps, &targets, d, sp) };
                    check(got, "avx2");
                }
                cases += 1;
            }
        }
        assert_eq!(cases, 24);
    }

    /// A mixed pixel's fragments by the plain rule, sample by sample: each
    /// new stored id opens a fragment, later samples of it add to its
    /// count and offset sum; the first fragment shaded at the centre (else
    /// the background) is shaded in place. Returns them and the pixel's id.
    fn fragments_reference(raw: &[u32], samples: &[Sample]) -> (Vec<Fragment>, u32) {
        let mut out: Vec<Fragment> = Vec::new();
        for (k, &r) in raw.iter().enumerate() {
            let id = if r == NO_TRIANGLE { r } else { r & !OFF_CENTRE };
            let (ox, oy) = (samples[k].sub.0 as i32, samples[k].sub.1 as i32);
            match out.iter_mut().find(|f| f.id == id) {
                Some(f) => {
                    f.count += 1;
                    f.sum = (f.sum.0 + ox, f.sum.1 + oy);
                }
                None => out.push(Fragment {
                    pixel: 0,
                    x: 0,
                    y: 0,
                    id,
                    count: 1,
                    sum: (ox, oy),
                    centre: r != NO_TRIANGLE && r & OFF_CENTRE == 0,
                    in_place: false,
                }),
            }
        }
        let k = out
            .iter()
            .position(|f| f.centre)
            .or_else(|| out.iter().position(|f| f.id == NO_TRIANGLE));
        let id = match k {
            Some(k) => {
                out[k].in_place = true;
                out[k].id
            }
            None => MIXED,
        };
        (out, id)
    }

    fn check_mixed_pixels<const N: usize, const V: usize>(next: &mut impl FnMut() -> u64) -> usize {
        let samples: Vec<Sample> = raster::samples::pattern(N as u32)
            .unwrap()
            .iter()
            .map(|&o| Sample::sixteenths(o))
            .collect();
        let mut sc = TileScratch::new(&samples);
        let mut checked = 0;
        for _ in 0..400 {
            let i = (next() % TILE_PIXELS as u64) as usize;
            // A triangle's flag belongs to the pixel: one per id here.
            let ids = [3, 9, 12, 40].map(|id| match next() % 2 {
                0 => id,
                _ => id | OFF_CENTRE,
            });
            let raw: Vec<u32> = (0..N)
                .map(|_| match next() % 5 {
                    4 => NO_TRIANGLE,
                    k => ids[k as usize],
                })
                .collect();
            let (want, want_id) = fragments_reference(&raw, &samples);
            if want.len() < 2 {
                continue; // a pure pixel: gather never calls mixed_pixel
            }
            for (k, &r) in raw.iter().enumerate() {
                sc.ids[k * PLANE + i] = r;
            }
            sc.frags.clear();
            mixed_pixel::<N, V>(&mut sc, i, (5, 7));
            assert_eq!(sc.frags.len(), want.len(), "{N} samples, {raw:x?}");
            for (g, w) in sc.frags.iter().zip(&want) {
                assert_eq!(
                    (g.pixel, g.x, g.y),
                    (i as u32, 5, 7),
                    "{N} samples, {raw:x?}"
                );
                assert_eq!(
                    (g.id, g.count, g.sum, g.centre, g.in_place),
                    (w.id, w.count, w.sum, w.centre, w.in_place),
                    "{N} samples, {raw:x?}"
                );
            }
            assert_eq!(sc.ids[i], want_id, "{N} samples, {raw:x?}");
            checked += 1;
        }
        checked
    }

    /// Every mixed pixel's fragments, counts, offset sums and in-place
    /// choice equal the sample-by-sample rule's, for 2, 4, 8 and 16
    /// samples over random ids with and without OFF_CENTRE and the
    /// background.
    #[test]
    fn mixed_pixel_equals_reference() {
        let mut s = 0x2545f4914f6cdd1du64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let checked = check_mixed_pixels::<2, 1>(&mut next)
            + check_mixed_pixels::<4, 1>(&mut next)
            + check_mixed_pixels::<8, 2>(&mut next)
            + check_mixed_pixels::<16, 4>(&mut next);
        assert!(checked > 1000, "only {checked} mixed pixels");
    }

    /// A run's colour fill on every instruction set this CPU runs, called
    /// explicitly, leaves the bytes of a plain fill, for every run length
    /// and start (odd starts make the AVX2 stores straddle pixels pairs).
    #[test]
    fn fill_pixels_equals_fill_on_every_isa() {
        for isa in crate::simd::isa::Supported::available() {
            for start in 0..3 {
                for len in 0..20 {
                    let mut got = vec![[0.5f32, -0.0, 2.0, 7.0]; 24];
                    let mut want = got.clone();
                    let v = [0.25, -0.0, f32::MIN_POSITIVE, 1.0];
                    fill_pixels_on(isa, &mut got[start..start + len], v);
                    want[start..start + len].fill(v);
                    let bits = |p: &Vec<[f32; 4]>| -> Vec<u32> {
                        p.iter().flatten().map(|f| f.to_bits()).collect()
                    };
                    assert_eq!(bits(&got), bits(&want), "{isa}: start {start}, len {len}");
                }
            }
        }
        if !Isa::Avx2.supported() {
            eprintln!("skipped: no AVX2");
        }
    }

    /// A finished tile written into the frame on every instruction set this
    /// CPU runs, called explicitly, lands in the frame's rows exactly as a
    /// plain copy, with and without 16- and 32-byte aligned rows, partial
    /// tiles and pixels around it untouched.
    #[test]
    fn write_tile_equals_copy_on_every_isa() {
        use super::super::write::SharedFrame;
        let color: Vec<[f32; 4]> = (0..TILE_PIXELS)
            .map(|i| [i as f32, -(i as f32), 0.5 + i as f32, 1.0])
            .collect();
        let depth: Vec<f32> = (0..TILE_PIXELS).map(|i| 1.0 / (1 + i) as f32).collect();
        for isa in crate::simd::isa::Supported::available() {
            for (width, rect) in [
                (150usize, (64u32, 0u32, 128u32, 64u32)),
                (151, (128, 64, 151, 90)),
                (130, (1, 3, 64, 40)),
                (64, (0, 0, 64, 64)),
            ] {
                // One spare pixel (and float) in front: the frame starts off
                // the allocation's alignment for one of the two offsets.
                for skew in 0..2 {
                    let h = 91;
                    let mut fc = vec![[9.0f32; 4]; width * h + 1];
                    let mut fd = vec![9.0f32; width * h + 1];
                    let (mut wc, mut wd) = (fc.clone(), fd.clone());
                    let out = SharedFrame {
                        color: fc[skew..].as_mut_ptr(),
                        depth: fd[skew..].as_mut_ptr(),
                        width,
                    };
                    // SAFETY: the rectangle is inside the frame; one thread.
                    unsafe { out.write_tile_on(isa, rect, &color, &depth) };
                    let (x0, y0, x1, y1) = rect;
                    for y in y0..y1 {
                        for x in x0..x1 {
                            let s = ((y - y0) * TILE + (x - x0)) as usize;
                            let d = skew + y as usize * width + x as usize;
                            wc[d] = color[s];
                            wd[d] = depth[s];
                        }
                    }
                    assert!(
                        fc == wc,
                        "{isa}: colours, width {width}, {rect:?}, skew {skew}"
                    );
                    assert!(
                        fd == wd,
                        "{isa}: depths, width {width}, {rect:?}, skew {skew}"
                    );
                }
            }
        }
        if !Isa::Avx2.supported() {
            eprintln!("skipped: no AVX2");
        }
    }

    /// The four-wide pixel view gives each pixel the nearest depth and the
    /// purity of the one-pixel reference, bit for bit, for 2 to 16 planes
    /// of random depths (with ties, ±0 and repeated ids).
    #[test]
    fn pixel_view4_equals_reference() {
        let mut s = 0x9e3779b97f4a7c15u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let depths = [0.25f32, 0.5, 0.0, -0.0, 1.0, 0.125];
        let (mut mixed, mut pure) = (0, 0);
        for n in [2usize, 4, 8, 16] {
            for _ in 0..200 {
                let mut depth = vec![0.0f32; n * PLANE];
                let mut ids = vec![0u32; n * PLANE];
                let i = (next() % (TILE_PIXELS as u64 - 4)) as usize;
                for k in 0..n {
                    for l in 0..4 {
                        depth[k * PLANE + i + l] = depths[(next() % 6) as usize];
                        // Mostly one id, so that pure pixels occur.
                        ids[k * PLANE + i + l] = if next() % 8 == 0 { 7 } else { 3 };
                    }
                }
                let want: Vec<(f32, bool)> = (0..4)
                    .map(|l| pixel_view_reference(&depth, &ids, i + l, n))
                    .collect();
                let got = pixel_view4(&mut depth, &ids, i, n);
                for (l, (near, p)) in want.into_iter().enumerate() {
                    assert_eq!(
                        depth[i + l].to_bits(),
                        near.to_bits(),
                        "{n} planes, lane {l}"
                    );
                    assert_eq!(got >> l & 1 == 0, p, "{n} planes, lane {l}");
                    if p {
                        pure += 1
                    } else {
                        mixed += 1
                    }
                }
            }
        }
        assert!(mixed > 100 && pure > 100, "{mixed} mixed, {pure} pure");
    }
}
