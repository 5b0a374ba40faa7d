//! Blended layers (conventions §2, "Blending"): after a tile's opaque
//! surfaces are shaded, each layer — an object's translucent triangles, or
//! with `blend_order = triangles` one triangle — back to front, is
//! rasterised on its own against the opaque depth of every sample
//! (the depth test on, nothing written to the frame's depth), shaded once per
//! pixel and triangle as any surface, and laid over the tile:
//! C ← Σ_f w_f α_f c_f + C (1 − Σ_f w_f α_f), w_f a fragment's share of the
//! pixel's samples and α_f its alpha at its shading point.

use crate::raster::{self, Chunk, Sample, NO_TRIANGLE, TILE};

use super::alpha::MaskTest;
use super::prepare::blended;
use super::prepare::{Frame, Layer};
use super::queue::TILE_PIXELS;
use super::scratch::{TileScratch, MIXED};
use super::tile::{raster_tile, shade_tile, shading_offset, Pass};

/// Lays the frame's blended objects over tile `t`, whose opaque colours
/// and depths `sc` holds (its per-sample opaque depths in
/// `sc.opaque_depth`); leaves the colours in `sc.color` and the pixels'
/// opaque depth in plane 0.
pub(super) fn blend_layers(
    fr: &Frame,
    chunks: &[Chunk],
    t: usize,
    rect: (u32, u32, u32, u32),
    samples: &[Sample],
    sc: &mut TileScratch,
) {
    let (x0, y0, x1, y1) = rect;
    let n = samples.len();
    sc.under.clear();
    sc.under.extend_from_slice(&sc.color[..TILE_PIXELS]);
    let pixel_depth: Vec<f32> = sc.depth[..TILE_PIXELS].to_vec();
    let mut done = vec![false; TILE_PIXELS];
    // The layers with a triangle in this tile.
    let mut here: Vec<Layer> = Vec::new();
    for chunk in chunks {
        for &l in chunk.in_tile(t) {
            let tri = &chunk.tris[l as usize];
            let p = &fr.objects[tri.object as usize];
            if p.masked && blended(p.object, p.mesh, tri.triangle as usize) {
                here.push(match fr.layers.first() {
                    Some(Layer::Triangle(..)) => Layer::Triangle(tri.object, tri.triangle),
                    _ => Layer::Object(tri.object),
                });
            }
        }
    }
    here.sort_unstable();
    here.dedup();
    for &layer in &fr.layers {
        if here.binary_search(&layer).is_err() {
            continue;
        }
        sc.depth.copy_from_slice(&sc.opaque_depth);
        raster_tile(fr, chunks, t, rect, samples, sc, Pass::Layer(layer));
        if sc.frags.is_empty() && sc.ids[..TILE_PIXELS].iter().all(|&id| id == NO_TRIANGLE) {
            continue; // the object is not in this tile, or hidden here
        }
        shade_tile(fr, chunks, rect, n, sc, [0.0; 4], false);
        done.fill(false);
        // Mixed pixels: their fragments, each weighed by its samples and α.
        let inv = 1.0 / n as f32;
        let mut f = 0;
        while f < sc.frags.len() {
            let pixel = sc.frags[f].pixel as usize;
            let (mut rgb, mut a) = ([0.0f32; 3], 0.0f32);
            while f < sc.frags.len() && sc.frags[f].pixel as usize == pixel {
                let g = sc.frags[f];
                if g.id != NO_TRIANGLE {
                    let tri = raster::lookup(chunks, g.id);
                    let at = shading_offset(&g);
                    let alpha = alpha_at(fr, tri).map_or(1.0, |m| {
                        m.alpha(
                            tri,
                            g.x as i32,
                            g.y as i32,
                            Sample {
                                sub: (0, 0),
                                px: at,
                            },
                        )
                    }) * g.count as f32
                        * inv;
                    let c = sc.color[if g.in_place { pixel } else { TILE_PIXELS + f }];
                    for k in 0..3 {
                        rgb[k] += alpha * c[k];
                    }
                    a += alpha;
                }
                f += 1;
            }
            over(&mut sc.under[pixel], rgb, a);
            done[pixel] = true;
        }
        // Pure pixels: one triangle on every sample (its α test made once
        // per run of pixels showing it).
        let mut last: Option<(u32, Option<MaskTest>)> = None;
        for y in y0..y1 {
            for x in x0..x1 {
                let i = ((y - y0) * TILE + (x - x0)) as usize;
                let id = sc.ids[i];
                if done[i] || id == NO_TRIANGLE || id == MIXED {
                    continue;
                }
                let tri = raster::lookup(chunks, id);
                if last.as_ref().is_none_or(|(l, _)| *l != id) {
                    last = Some((id, alpha_at(fr, tri)));
                }
                let alpha = match last.as_ref().and_then(|(_, m)| m.as_ref()) {
                    Some(m) => m.alpha(tri, x as i32, y as i32, Sample::CENTRE),
                    None => 1.0,
                };
                let c = sc.color[i];
                over(
                    &mut sc.under[i],
                    [alpha * c[0], alpha * c[1], alpha * c[2]],
                    alpha,
                );
            }
        }
    }
    sc.color[..TILE_PIXELS].copy_from_slice(&sc.under);
    sc.depth[..TILE_PIXELS].copy_from_slice(&pixel_depth);
}

/// `dst ← src + dst (1 − a)` for a premultiplied `src` of coverage `a`.
fn over(dst: &mut [f32; 4], src: [f32; 3], a: f32) {
    let keep = 1.0 - a;
    for k in 0..3 {
        dst[k] = src[k] + dst[k] * keep;
    }
    dst[3] = a + dst[3] * keep;
}

/// The α test of the blended triangle `tri` (`None`: opaque, α 1).
fn alpha_at<'a>(fr: &Frame<'a>, tri: &raster::RasterTri) -> Option<MaskTest<'a>> {
    let p = &fr.objects[tri.object as usize];
    MaskTest::of(p.object, p.mesh, tri.triangle as usize, p.eye)
}
