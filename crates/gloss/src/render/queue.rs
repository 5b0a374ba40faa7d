//! Lookups of a tile's Phong pixels that wait for full groups of four
//! (uv textures, environment lookups): filled during the tile walk, run
//! four lanes at a time after it, with the bits of the scalar lookups.

use glam::Vec3;

use crate::model::Material;
use crate::raster::TILE;

use super::prepare::*;

pub(super) const TILE_PIXELS: usize = (TILE * TILE) as usize;

/// Lookups of a tile's Phong pixels that wait for full groups of four (a
/// run of a 100k-triangle mesh is a few pixels long, so run by run most
/// lanes would be wasted). Phong pixels are shaded after the whole tile is
/// walked, so their texture and environment colours may wait; constant and
/// Gouraud pixels are finished in the walk and are looked up run by run.
/// Every lookup's bits are those of the pixel alone: lanes do not interact.
///
/// Entries `0..n`: tile pixel `target[e]`, its inputs in `cols[c][e]`. Each
/// push stores four lanes at `n` and advances `n` by the valid ones; the
/// columns have seven lanes of slack past a full tile (a group of eight
/// from the last entry), and what lies past `n` (lanes of other pixels, or
/// zeros) is looked up with the last group and not written.
pub(super) struct LaneQueue<const N: usize> {
    /// What is queued: the material, and whether it is its specular map.
    pub(super) key: Option<(u32, bool)>,
    pub(super) n: usize,
    pub(super) target: Vec<u32>,
    pub(super) cols: [Vec<f32>; N],
}

/// The uv lookups ([`texturing::sample_lanes`]): u, v, ∂u/∂x, ∂v/∂x,
/// ∂u/∂y, ∂v/∂y.
pub(super) type TexQueue = LaneQueue<6>;

/// The environment lookups of reflections ([`Environment::sample4`]): the
/// mirror direction r₀ and its derivatives ∂r/∂x, ∂r/∂y, x, y and z of
/// each, computed per run.
pub(super) type EnvQueue = LaneQueue<9>;

impl<const N: usize> LaneQueue<N> {
    /// A queue for up to `entries` pixels of one tile.
    pub(super) fn new(entries: usize) -> Self {
        let len = entries + 8;
        LaneQueue {
            key: None,
            n: 0,
            target: vec![0; len],
            cols: std::array::from_fn(|_| vec![0.0; len]),
        }
    }

    /// Queues lanes `0..count` (count ≤ 4) of `lanes`, the tile pixels
    /// `first, first + 1, …`.
    #[inline(always)]
    pub(super) fn push(&mut self, lanes: [[f32; 4]; N], count: usize, first: u32) {
        let n = self.n;
        for (dst, src) in self.cols.iter_mut().zip(lanes) {
            dst[n..n + 4].copy_from_slice(&src);
        }
        self.target[n..n + 4].copy_from_slice(&[first, first + 1, first + 2, first + 3]);
        self.n = n + count;
    }

    /// Lanes `g..g + 4` of column `c`.
    #[inline(always)]
    pub(super) fn lanes(&self, c: usize, g: usize) -> [f32; 4] {
        self.lanes8(c, g)[..4].try_into().expect("four lanes")
    }

    /// Lanes `g..g + 8` of column `c`.
    #[inline(always)]
    pub(super) fn lanes8(&self, c: usize, g: usize) -> &[f32; 8] {
        self.cols[c][g..g + 8].try_into().expect("eight lanes")
    }

    /// Writes group `g`'s results into `out` at the queued pixels (the valid
    /// lanes only).
    #[inline(always)]
    pub(super) fn write<R>(
        &self,
        g: usize,
        results: [R; 4],
        out: &mut [Vec3],
        f: impl Fn(&R) -> Vec3,
    ) {
        for (l, r) in results.iter().enumerate().take(self.n - g) {
            out[self.target[g + l] as usize] = f(r);
        }
    }
}

impl<const N: usize> LaneQueue<N> {
    /// Writes the colours of group `g..g + 8` (red, green and blue planes)
    /// into `out` at the queued pixels (the valid lanes only).
    #[inline(always)]
    fn write8(&self, g: usize, [r, gr, b]: [[f32; 8]; 3], out: &mut [Vec3]) {
        for l in 0..(self.n - g).min(8) {
            out[self.target[g + l] as usize] = Vec3::new(r[l], gr[l], b[l]);
        }
    }
}

impl TexQueue {
    /// Looks up every queued pixel into `kd` or `ks` and empties the queue.
    pub(super) fn flush(&mut self, materials: &[&Material], kd: &mut [Vec3], ks: &mut [Vec3]) {
        let Some((material, specular)) = self.key.take() else {
            return;
        };
        let m = materials[material as usize];
        let (map, out) = if specular {
            (m.specular_map.as_ref(), ks)
        } else {
            (m.diffuse_map.as_ref(), kd)
        };
        let map = map.expect("queued map");
        // λ of every group first, into the ∂u/∂x column (read before it is
        // overwritten): the level-of-detail arithmetic is a long chain, and
        // a loop of it alone overlaps the groups. (Up to a multiple of eight
        // entries, for the lookups' groups of eight.)
        let tex = &map.texture;
        let end = self.n.next_multiple_of(8);
        for g in (0..end).step_by(4) {
            let l = crate::texture::lod4(
                (self.lanes(2, g), self.lanes(3, g)),
                (self.lanes(4, g), self.lanes(5, g)),
                tex.width(),
                tex.height(),
                map.sampler.lod_bias,
            );
            self.cols[2][g..g + 4].copy_from_slice(&l);
        }
        // Eight lookups a group where the AVX2 kernel takes them (lane by
        // lane the same bits as `sample4`), else two groups of four.
        let s = &map.sampler;
        for g in (0..self.n).step_by(8) {
            let (u, v, lambda) = (self.lanes8(0, g), self.lanes8(1, g), self.lanes8(2, g));
            if let Some(rgb) = tex.sample8_rgb(s, u, v, lambda) {
                self.write8(g, rgb, out);
                continue;
            }
            for g in [g, g + 4].into_iter().filter(|&g| g < self.n) {
                let c = tex.sample4(s, self.lanes(0, g), self.lanes(1, g), self.lanes(2, g));
                self.write(g, c, out, |c| Vec3::new(c[0], c[1], c[2]));
            }
        }
        self.n = 0;
    }
}

impl EnvQueue {
    /// Looks up every queued pixel into `out` and empties the queue.
    pub(super) fn flush(&mut self, fr: &Frame, out: &mut [Vec3]) {
        let Some((material, _)) = self.key.take() else {
            return;
        };
        let m = fr.materials[material as usize];
        let (Some(r), Some(env)) = (m.reflection.as_ref(), fr.envs[material as usize].as_deref())
        else {
            // Not queued by `reflect_run`, which needs both.
            self.n = 0;
            return;
        };
        let vector = |c: usize, g: usize| {
            crate::simd::from_arrays([self.lanes(c, g), self.lanes(c + 1, g), self.lanes(c + 2, g)])
        };
        let vectors = |g: usize| [vector(0, g), vector(3, g), vector(6, g)];
        // Eight lookups a group where they share a cube face and the AVX2
        // kernel takes them (the same bits as `sample4`), else two groups of
        // four.
        for g in (0..self.n).step_by(8) {
            let (lo, hi) = (vectors(g), vectors(g + 4));
            let [a, b] = [&lo, &hi].map(|v| [&v[0], &v[1], &v[2]]);
            if let Some(rgb) = env.sample8_rgb(&r.sampler, a, b) {
                self.write8(g, rgb, out);
                continue;
            }
            for (g, v) in [(g, lo), (g + 4, hi)] {
                if g < self.n {
                    let c = env.sample4(&r.sampler, &v[0], &v[1], &v[2]);
                    self.write(g, c, out, |c| c.unwrap_or(m.miss_color));
                }
            }
        }
        self.n = 0;
    }
}
