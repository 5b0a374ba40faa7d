//! How work runs: threads and clocks, each behind its feature, so that the
//! core forces neither on its caller (a browser page has no threads by
//! default, and `std::time::Instant` panics on `wasm32-unknown-unknown`).
//!
//! - `parallel` (default): the helpers below run on rayon's current pool;
//!   without it they run in order on the calling thread.
//! - `timing` (default): [`Stopwatch`] reads the monotonic clock; without it
//!   every reading is 0.
//!
//! The split of the work never depends on the feature or the thread count
//! (fixed chunk sizes, results in input order), so the bytes are the same
//! either way. A leaf module: it uses nothing of the crate.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Calls `f(k, chunk)` for the k-th `n`-element chunk of `data`.
pub fn for_each_chunk_mut<T: Send>(
    data: &mut [T],
    n: usize,
    f: impl Fn(usize, &mut [T]) + Sync + Send,
) {
    #[cfg(feature = "parallel")]
    data.par_chunks_mut(n)
        .enumerate()
        .for_each(|(k, c)| f(k, c));
    #[cfg(not(feature = "parallel"))]
    data.chunks_mut(n).enumerate().for_each(|(k, c)| f(k, c));
}

/// Calls `f(k, a, b)` for the k-th chunks of `a` (`na` elements) and `b`
/// (`nb` elements), as many as the shorter has.
pub fn for_each_chunk_pair<A: Send, B: Sync>(
    a: &mut [A],
    na: usize,
    b: &[B],
    nb: usize,
    f: impl Fn(&mut [A], &[B]) + Sync + Send,
) {
    #[cfg(feature = "parallel")]
    a.par_chunks_mut(na)
        .zip(b.par_chunks(nb))
        .for_each(|(x, y)| f(x, y));
    #[cfg(not(feature = "parallel"))]
    a.chunks_mut(na)
        .zip(b.chunks(nb))
        .for_each(|(x, y)| f(x, y));
}

/// `f` of each item, in order.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    return items.par_iter().map(f).collect();
    #[cfg(not(feature = "parallel"))]
    return items.iter().map(f).collect();
}

/// `f(k)` for k in 0..n, in order.
pub fn map_range<R: Send>(n: usize, f: impl Fn(usize) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    return (0..n).into_par_iter().map(f).collect();
    #[cfg(not(feature = "parallel"))]
    return (0..n).map(f).collect();
}

/// Calls `f(k, &mut scratch)` for k in 0..n, each worker with its own
/// scratch made by `init` (the order of the calls is unspecified).
pub fn for_each_with<S, I, F>(n: usize, init: I, f: F)
where
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize) + Sync + Send,
{
    #[cfg(feature = "parallel")]
    (0..n).into_par_iter().for_each_init(init, f);
    #[cfg(not(feature = "parallel"))]
    {
        let mut s = init();
        (0..n).for_each(|k| f(&mut s, k));
    }
}

/// Sorts `v` (unstable: equal elements are indistinguishable).
pub fn sort_unstable<T: Ord + Send>(v: &mut [T]) {
    #[cfg(feature = "parallel")]
    v.par_sort_unstable();
    #[cfg(not(feature = "parallel"))]
    v.sort_unstable();
}

/// The workers a renderer runs on: a rayon pool, or the calling thread.
pub struct Pool {
    #[cfg(feature = "parallel")]
    pool: rayon::ThreadPool,
}

impl Pool {
    /// A pool of `threads` workers (0 = one per core). Without `parallel`
    /// every count means the calling thread.
    pub fn new(threads: usize) -> Result<Pool, String> {
        #[cfg(feature = "parallel")]
        return rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map(|pool| Pool { pool })
            .map_err(|e| e.to_string());
        #[cfg(not(feature = "parallel"))]
        {
            let _ = threads;
            Ok(Pool {})
        }
    }

    /// Number of workers.
    pub fn threads(&self) -> usize {
        #[cfg(feature = "parallel")]
        return self.pool.current_num_threads();
        #[cfg(not(feature = "parallel"))]
        1
    }

    /// Runs `f` with this pool as the one the helpers above use.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        #[cfg(feature = "parallel")]
        return self.pool.install(f);
        #[cfg(not(feature = "parallel"))]
        f()
    }
}

/// A monotonic clock reading (0 without the `timing` feature).
#[derive(Clone, Copy)]
pub struct Stopwatch {
    #[cfg(feature = "timing")]
    at: std::time::Instant,
}

impl Stopwatch {
    /// Now.
    pub fn start() -> Stopwatch {
        Stopwatch {
            #[cfg(feature = "timing")]
            at: std::time::Instant::now(),
        }
    }

    /// Nanoseconds from `self` to `later`.
    pub fn ns_until(self, later: Stopwatch) -> u64 {
        #[cfg(feature = "timing")]
        return (later.at - self.at).as_nanos() as u64;
        #[cfg(not(feature = "timing"))]
        {
            let _ = later;
            0
        }
    }
}
