//! Writing finished tiles into the framebuffer: raw pointers shared by the
//! tile tasks (tiles are disjoint), with streaming stores.

use crate::raster::TILE;

/// Raw pointers to the framebuffer, shared by the tile tasks, which write
/// disjoint pixels.
#[derive(Clone, Copy)]
pub(super) struct SharedFrame {
    pub(super) color: *mut [f32; 4],
    pub(super) depth: *mut f32,
    pub(super) width: usize,
}

impl SharedFrame {
    /// Copies a tile's colour and depth (row stride [`TILE`]) into the frame.
    ///
    /// # Safety
    /// `rect` is inside the frame, which outlives the call, and no other
    /// thread touches those pixels meanwhile.
    #[inline]
    pub(super) unsafe fn write_tile(
        &self,
        (x0, y0, x1, y1): (u32, u32, u32, u32),
        color: &[[f32; 4]],
        depth: &[f32],
    ) {
        let w = (x1 - x0) as usize;
        for y in y0..y1 {
            let src = ((y - y0) * TILE) as usize;
            let dst = y as usize * self.width + x0 as usize;
            // SAFETY: as the caller promises; the source rows hold `w` pixels.
            unsafe {
                stream_copy(color.as_ptr().add(src), self.color.add(dst), w);
                std::ptr::copy_nonoverlapping(depth.as_ptr().add(src), self.depth.add(dst), w);
            }
        }
        #[cfg(target_arch = "x86_64")]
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
/// # Safety
/// `src` and `dst` are valid for `n` pixels and do not overlap.
#[inline]
pub(super) unsafe fn stream_copy(src: *const [f32; 4], dst: *mut [f32; 4], n: usize) {
    #[cfg(target_arch = "x86_64")]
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

// SAFETY: every tile task writes only the pixels of its own tile.
unsafe impl Send for SharedFrame {}
unsafe impl Sync for SharedFrame {}
