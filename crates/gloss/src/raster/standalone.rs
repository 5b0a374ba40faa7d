//! The raster stage on its own, without shading: setup, binning and the
//! tile walk over clip-space triangles, reporting coverage, the visible
//! triangle, depth and barycentrics per pixel. A test oracle (and later a
//! learner's tool); the renderer itself walks tiles in `render`.

use glam::Vec4;

use super::{
    samples, setup_triangle, traverse, traverse_sample_reference, vis_id, Chunk, Sample, SetupMode,
    Tiles, Viewport, CHUNK_TRIS, NO_TRIANGLE,
};
use crate::error::Result;

/// Sets up and bins `tris` (clip-space positions; object 0, triangle = index)
/// in parallel chunks.
pub fn setup_chunks(tiles: &Tiles, mode: SetupMode, clip: &[[Vec4; 3]]) -> Vec<Chunk> {
    setup_chunks_sampled(tiles, mode, clip, 1)
}

/// [`setup_chunks`] for frames of `samples` per pixel (bounding boxes that
/// reach every sample).
fn setup_chunks_sampled(
    tiles: &Tiles,
    mode: SetupMode,
    clip: &[[Vec4; 3]],
    samples: u32,
) -> Vec<Chunk> {
    let vp = Viewport::new(tiles.width, tiles.height).with_samples(samples);
    crate::exec::map_range(clip.len().div_ceil(CHUNK_TRIS), |c| {
        let tris = &clip[c * CHUNK_TRIS..((c + 1) * CHUNK_TRIS).min(clip.len())];
        let mut out = Vec::with_capacity(tris.len());
        for (i, t) in tris.iter().enumerate() {
            setup_triangle(&vp, mode, *t, 0, (c * CHUNK_TRIS + i) as u32, &mut |r| {
                out.push(r)
            });
        }
        Chunk::bin(out, tiles)
    })
}

/// What [`rasterize`] returns: the raster stage on its own, for tests and tools.
#[derive(Clone, Debug)]
pub struct RasterOutput {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// How many triangles covered each pixel centre (before the depth test).
    pub coverage: Vec<u32>,
    /// Input index of the visible triangle per pixel, or [`NO_TRIANGLE`].
    pub triangle: Vec<u32>,
    /// Window depth of the visible triangle (1.0 where none).
    pub depth: Vec<f32>,
    /// Barycentrics of the visible triangle's three input vertices (perspective-
    /// correct or screen-linear as `mode` says); zero where none.
    pub barycentrics: Vec<[f32; 3]>,
}

/// Rasterises clip-space triangles with the renderer's own setup and tile
/// loop, with a depth "less" test, and reports coverage counts, the visible
/// triangle, depth and barycentrics per pixel.
pub fn rasterize(
    width: u32,
    height: u32,
    mode: SetupMode,
    clip: &[[Vec4; 3]],
) -> Result<RasterOutput> {
    crate::limits::check_frame_size(width, height)?;
    crate::limits::check_triangle_count(clip.len())?;
    let tiles = Tiles::new(width, height);
    let chunks = setup_chunks(&tiles, mode, clip);
    let n = (width * height) as usize;
    let mut out = RasterOutput {
        width,
        height,
        coverage: vec![0; n],
        triangle: vec![NO_TRIANGLE; n],
        depth: vec![1.0; n],
        barycentrics: vec![[0.0; 3]; n],
    };
    for t in 0..tiles.count() {
        let (rx0, ry0, rx1, ry1) = tiles.rect(t);
        for (c, chunk) in chunks.iter().enumerate() {
            for &l in chunk.in_tile(t) {
                let tri = &chunk.tris[l as usize];
                traverse(
                    tri,
                    rx0 as i32,
                    ry0 as i32,
                    rx1 as i32,
                    ry1 as i32,
                    |x, y| {
                        let i = (y as u32 * width + x as u32) as usize;
                        out.coverage[i] += 1;
                        let (fx, fy) = ((x - tri.x0) as f32, (y - tri.y0) as f32);
                        let z = tri.z.at(fx, fy);
                        if z < out.depth[i] {
                            out.depth[i] = z;
                            out.triangle[i] = tri.triangle;
                            let q = tri.q.map(|p| p.at(fx, fy));
                            let s = 1.0 / (q[0] + q[1] + q[2]);
                            out.barycentrics[i] = q.map(|v| v * s);
                        }
                    },
                );
                let _ = vis_id(c, l);
            }
        }
    }
    Ok(out)
}

/// How many triangles cover each sample of each pixel, for the `samples`
/// pattern (1, 2, 4, 8 or 16): `counts[k][y·width + x]` for sample k, by
/// the renderer's own setup, binning and edge functions at each sample
/// position. `None` for a count without a pattern.
pub fn sample_coverage(
    width: u32,
    height: u32,
    mode: SetupMode,
    clip: &[[Vec4; 3]],
    samples: u32,
) -> Result<Option<Vec<Vec<u32>>>> {
    crate::limits::check_frame_size(width, height)?;
    crate::limits::check_triangle_count(clip.len())?;
    let Some(pattern) = samples::pattern(samples) else {
        return Ok(None);
    };
    let tiles = Tiles::new(width, height);
    let chunks = setup_chunks_sampled(&tiles, mode, clip, samples);
    let mut counts = vec![vec![0u32; (width * height) as usize]; pattern.len()];
    for t in 0..tiles.count() {
        let (rx0, ry0, rx1, ry1) = tiles.rect(t);
        let rect = (rx0 as i32, ry0 as i32, rx1 as i32, ry1 as i32);
        for chunk in &chunks {
            for &l in chunk.in_tile(t) {
                let tri = &chunk.tris[l as usize];
                for (k, &o) in pattern.iter().enumerate() {
                    traverse_sample_reference(tri, rect, Sample::sixteenths(o), |x, y| {
                        counts[k][(y as u32 * width + x as u32) as usize] += 1;
                    });
                }
            }
        }
    }
    Ok(Some(counts))
}
