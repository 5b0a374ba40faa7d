//! Writing finished tiles into the framebuffer: raw pointers shared by the
//! tile tasks (tiles are disjoint), with streaming stores; or, for a frame
//! wanted only as 8-bit pixels, encoding them into the picture as each tile
//! is finished (conventions §3, "Fused resolve").

use crate::color::Rgba8Encoder;
use crate::raster::TILE;
use crate::simd::isa::{Isa, Supported};

/// Raw pointers to the framebuffer, shared by the tile tasks, which write
/// disjoint pixels.
#[derive(Clone, Copy)]
pub(super) struct SharedFrame {
    pub(super) color: *mut [f32; 4],
    pub(super) depth: *mut f32,
    pub(super) width: usize,
}

impl SharedFrame {
    /// Copies a tile's colour and depth (row stride [`TILE`]) into the frame,
    /// with the streaming stores of the instruction set [`Isa::active`].
    ///
    /// # Safety
    /// `rect` is inside the frame, which outlives the call, and no other
    /// thread touches those pixels meanwhile.
    #[inline]
    pub(super) unsafe fn write_tile(
        &self,
        rect: (u32, u32, u32, u32),
        color: &[[f32; 4]],
        depth: &[f32],
    ) {
        // SAFETY: as the caller promises.
        unsafe { self.write_tile_on(Supported::active(), rect, color, depth) }
    }

    /// [`SharedFrame::write_tile`] on the instruction set `isa`.
    ///
    /// # Safety
    /// As [`SharedFrame::write_tile`].
    #[inline]
    pub(super) unsafe fn write_tile_on(
        &self,
        isa: Supported,
        (x0, y0, x1, y1): (u32, u32, u32, u32),
        color: &[[f32; 4]],
        depth: &[f32],
    ) {
        let w = (x1 - x0) as usize;
        // The source rows are read through raw pointers: they must hold the
        // rectangle (once a tile, so checked in every build).
        let rows = (y1 - y0) as usize;
        let need = if rows == 0 {
            0
        } else {
            (rows - 1) * TILE as usize + w
        };
        assert!(
            w <= TILE as usize && color.len() >= need && depth.len() >= need,
            "a {w}×{rows} tile from {} colours and {} depths",
            color.len(),
            depth.len()
        );
        for y in y0..y1 {
            let src = ((y - y0) * TILE) as usize;
            let dst = y as usize * self.width + x0 as usize;
            // SAFETY: the destination as the caller promises; the source
            // rows hold `w` pixels (asserted above).
            unsafe {
                stream_copy_on(isa, color.as_ptr().add(src), self.color.add(dst), w);
                stream_copy_depth(depth.as_ptr().add(src), self.depth.add(dst), w);
            }
        }
        // Not under Miri, which runs no streaming store (see `stream_copy`).
        #[cfg(all(target_arch = "x86_64", not(miri)))]
        // SAFETY: SSE2 is part of x86-64; the fence orders the streaming stores
        // before the task ends (and the pool's join publishes them).
        unsafe {
            std::arch::x86_64::_mm_sfence()
        };
    }
}

/// Copies `n` pixels, with streaming (non-temporal) stores where the target
/// is 16-byte aligned: the frame is written once and not read back during
/// the frame, so it need not pass through the cache.
///
/// Under Miri the copies are plain ones (`copy_nonoverlapping`, the same
/// bytes to the same places): the streaming stores and the fence are
/// inline assembly in `std::arch`, which Miri cannot run
/// (docs/robustness.md, "Miri").
///
/// # Safety
/// `src` and `dst` are valid for `n` pixels and do not overlap.
#[inline]
pub(super) unsafe fn stream_copy(src: *const [f32; 4], dst: *mut [f32; 4], n: usize) {
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    if (dst as usize) % 16 == 0 {
        use std::arch::x86_64::{_mm_loadu_ps, _mm_stream_ps};
        for i in 0..n {
            // SAFETY: in bounds by the caller's promise; dst + i is 16-byte aligned
            // because dst is and a pixel is 16 bytes; SSE2 is part of x86-64.
            unsafe {
                _mm_stream_ps(
                    dst.add(i) as *mut f32,
                    _mm_loadu_ps(src.add(i) as *const f32),
                )
            };
        }
        return;
    }
    // SAFETY: as the caller promises.
    unsafe { std::ptr::copy_nonoverlapping(src, dst, n) };
}

/// [`stream_copy`] on the instruction set `isa`: with AVX2, two pixels a
/// store from the first 32-byte aligned pixel on. The same bytes land.
///
/// # Safety
/// As [`stream_copy`].
#[inline(always)]
pub(super) unsafe fn stream_copy_on(
    isa: Supported,
    src: *const [f32; 4],
    dst: *mut [f32; 4],
    n: usize,
) {
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    if isa == Isa::Avx2 && (dst as usize) % 16 == 0 {
        // SAFETY: the CPU has AVX2 (`isa` is a `Supported` one); as stream_copy.
        return unsafe { stream_copy_avx2(src, dst, n) };
    }
    let _ = isa;
    // SAFETY: as the caller promises.
    unsafe { stream_copy(src, dst, n) }
}

/// [`stream_copy`] with 32-byte streaming stores (two pixels) where the
/// target is 32-byte aligned, 16-byte ones for a pixel before and after.
///
/// # Safety
/// As [`stream_copy`]; `dst` is 16-byte aligned; the CPU has AVX2.
#[cfg(all(target_arch = "x86_64", not(miri)))]
#[target_feature(enable = "avx2")]
unsafe fn stream_copy_avx2(src: *const [f32; 4], dst: *mut [f32; 4], n: usize) {
    use std::arch::x86_64::*;
    // SAFETY: every pixel i < n is in bounds (the caller's promise); the
    // 16-byte stores go to 16-byte aligned pixels, the 32-byte ones to
    // pixels whose address was checked to be 32-byte aligned.
    unsafe {
        let mut i = 0;
        if n > 0 && (dst as usize) % 32 != 0 {
            _mm_stream_ps(dst as *mut f32, _mm_loadu_ps(src as *const f32));
            i = 1;
        }
        while i + 2 <= n {
            _mm256_stream_ps(
                dst.add(i) as *mut f32,
                _mm256_loadu_ps(src.add(i) as *const f32),
            );
            i += 2;
        }
        if i < n {
            _mm_stream_ps(
                dst.add(i) as *mut f32,
                _mm_loadu_ps(src.add(i) as *const f32),
            );
        }
    }
}

/// Copies `n` depths, with streaming stores (four at a time) from the first
/// 16-byte aligned one when there are whole groups of four: like the
/// colours, the frame's depths are written once and not read back.
///
/// # Safety
/// `src` and `dst` are valid for `n` floats and do not overlap.
#[inline]
pub(super) unsafe fn stream_copy_depth(src: *const f32, dst: *mut f32, n: usize) {
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    if (dst as usize) % 4 == 0 {
        use std::arch::x86_64::{_mm_loadu_ps, _mm_stream_ps};
        // Floats before the first 16-byte aligned one, then groups of four.
        let head = (((16 - (dst as usize) % 16) % 16) / 4).min(n);
        // SAFETY: every index below n is in bounds (the caller's promise);
        // dst + head + 4k is 16-byte aligned; SSE2 is part of x86-64.
        unsafe {
            std::ptr::copy_nonoverlapping(src, dst, head);
            let mut i = head;
            while i + 4 <= n {
                _mm_stream_ps(dst.add(i), _mm_loadu_ps(src.add(i)));
                i += 4;
            }
            std::ptr::copy_nonoverlapping(src.add(i), dst.add(i), n - i);
        }
        return;
    }
    // SAFETY: as the caller promises.
    unsafe { std::ptr::copy_nonoverlapping(src, dst, n) };
}

// SAFETY: the pointers are only written through by the unsafe
// `write_tile`, whose callers promise that each tile task writes only the
// pixels of its own tile (tiles are disjoint) while the picture outlives
// the tasks; nothing reads through them.
unsafe impl Send for SharedFrame {}
// SAFETY: as for `Send`: shared, the value gives no access but the
// disjoint writes of `write_tile`.
unsafe impl Sync for SharedFrame {}

/// A raw pointer to an 8-bit RGBA picture, shared by the tile tasks, which
/// write disjoint pixels.
#[derive(Clone, Copy)]
pub(super) struct SharedRgba8 {
    pub(super) rgba: *mut u8,
    pub(super) width: usize,
}

impl SharedRgba8 {
    /// Encodes a tile's colours (row stride [`TILE`]) into the picture with
    /// `encoder`, the per-pixel encoding of `Framebuffer::to_rgba8`
    /// (conventions §3), on the instruction set [`Isa::active`].
    ///
    /// # Safety
    /// `rect` is inside the picture, which outlives the call, and no other
    /// thread touches those pixels meanwhile.
    #[inline]
    pub(super) unsafe fn write_tile(
        &self,
        (x0, y0, x1, y1): (u32, u32, u32, u32),
        color: &[[f32; 4]],
        encoder: &Rgba8Encoder,
    ) {
        let w = (x1 - x0) as usize;
        for y in y0..y1 {
            let src = ((y - y0) * TILE) as usize;
            let dst = 4 * (y as usize * self.width + x0 as usize);
            // SAFETY: as the caller promises: the row's 4·w bytes are inside
            // the picture and this task's alone.
            let out = unsafe { std::slice::from_raw_parts_mut(self.rgba.add(dst), 4 * w) };
            encoder.encode_row(&color[src..src + w], out);
        }
    }
}

// SAFETY: the pointers are only written through by the unsafe
// `write_tile`, whose callers promise that each tile task writes only the
// pixels of its own tile (tiles are disjoint) while the picture outlives
// the tasks; nothing reads through them.
unsafe impl Send for SharedRgba8 {}
// SAFETY: as for `Send`: shared, the value gives no access but the
// disjoint writes of `write_tile`.
unsafe impl Sync for SharedRgba8 {}
