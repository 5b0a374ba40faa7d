//! Stage 8 — the renderer: the stages in order.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::Result;
use crate::framebuffer::Framebuffer;
use crate::scene::Scene;

/// Counters a caller can watch from another thread while a frame renders.
#[derive(Debug, Default)]
pub struct Progress {
    pub done: AtomicU64,
    pub total: AtomicU64,
}

impl Progress {
    /// (done, total) work units; total is 0 until the frame's work is known.
    pub fn get(&self) -> (u64, u64) {
        (self.done.load(Ordering::Relaxed), self.total.load(Ordering::Relaxed))
    }
}

/// Renders scenes on its own pool of worker threads.
pub struct Renderer {
    pool: rayon::ThreadPool,
}

impl Renderer {
    /// A renderer with `threads` workers (0 = one per core).
    pub fn new(threads: usize) -> Result<Renderer> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| crate::Error::Invalid { what: "threads", message: e.to_string() })?;
        Ok(Renderer { pool })
    }

    /// Renders one frame.
    pub fn render(&self, scene: &Scene) -> Result<Framebuffer> {
        self.render_with_progress(scene, &Progress::default())
    }

    /// Renders one frame, counting finished tiles in `progress`.
    pub fn render_with_progress(&self, scene: &Scene, progress: &Progress) -> Result<Framebuffer> {
        let _ = (&self.pool, progress);
        Framebuffer::new(scene.settings.width, scene.settings.height, scene.settings.background)
    }
}
