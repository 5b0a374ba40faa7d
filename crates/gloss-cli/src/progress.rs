//! The progress display of the slow steps of a command — loading, rendering
//! (with its stages), writing the picture: the work runs on a scoped worker
//! thread while the calling thread draws, on stderr, a bar for work it can
//! count and a spinner for work it cannot, each with the step's name. It
//! appears only on a terminal and only once [`bar_delay`] has passed, so a
//! fast command or a pipeline sees nothing of it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Mutex};
use std::time::{Duration, Instant};

use gloss::resolve::{ReadSeek, Resolver};
use gloss::{Error, Progress, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::deadline;

/// How often the calling thread looks at the worker.
const POLL: Duration = Duration::from_millis(75);

/// No display before this much time has passed: 1 s, or the milliseconds
/// in `GLOSS_BAR_DELAY_MS` (0 shows it at once; the tests use that).
pub fn bar_delay() -> Duration {
    std::env::var("GLOSS_BAR_DELAY_MS")
        .ok()
        .and_then(|v| v.parse().ok())
        .map_or(Duration::from_secs(1), Duration::from_millis)
}

/// What the display shows at one moment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Status {
    /// The step in words: "loading teapot.obj (3 files read)".
    pub what: String,
    /// Units done, units in all and their name, for a bar; `None` for a spinner.
    pub counts: Option<(u64, u64, &'static str)>,
}

impl Status {
    /// The status in one phrase: "rendering (12 of 300 tiles)".
    pub fn words(&self) -> String {
        match self.counts {
            Some((done, total, unit)) if total > 0 => {
                format!("{} ({done} of {total} {unit})", self.what)
            }
            _ => self.what.clone(),
        }
    }
}

/// Runs `work` on a worker thread; while it runs, shows `status()` on
/// stderr if `show` (stderr is a terminal) once [`bar_delay`] has passed.
/// A panic of the worker is passed on. Under `--time-limit` a step that
/// would start after the limit ran out does not start.
pub fn run<T: Send>(
    show: bool,
    status: impl Fn() -> Status,
    work: impl FnOnce() -> Result<T> + Send,
) -> Result<T> {
    run_stoppable(show, status, &|| {}, work)
}

/// [`run`] for work that `stop()` can stop (a render by
/// [`Progress::cancel`], a batch job by its cancel flag): called once when
/// the `--time-limit` runs out, or on Ctrl-C where
/// [`deadline::catch_interrupt`] is on. A render so stopped ends with the
/// limit's error ([`deadline::error`]) instead of [`Error::Cancelled`].
pub fn run_stoppable<T: Send>(
    show: bool,
    status: impl Fn() -> Status,
    stop: &(dyn Fn() + Sync),
    work: impl FnOnce() -> Result<T> + Send,
) -> Result<T> {
    let timed = deadline::active();
    if timed {
        deadline::note(&status().words());
        if deadline::expired() {
            return Err(deadline::error());
        }
    }
    let delay = bar_delay();
    let mut stopped = false;
    let result = std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        let worker = s.spawn(move || {
            // The receiver outlives the worker; a failed send only means it is gone.
            let _ = tx.send(work());
        });
        let start = Instant::now();
        let mut display: Option<Display> = None;
        let result = loop {
            match rx.recv_timeout(POLL) {
                Ok(r) => break Some(r),
                Err(mpsc::RecvTimeoutError::Disconnected) => break None,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
            if timed {
                deadline::note(&status().words());
            }
            if !stopped && (deadline::expired() || deadline::interrupted()) {
                stop();
                stopped = true;
            }
            if show && display.is_none() && start.elapsed() >= delay {
                display = Some(Display::new(start.elapsed()));
            }
            if let Some(d) = &mut display {
                d.show(status());
            }
        };
        if let Some(d) = display {
            d.bar.finish_and_clear();
        }
        match (result, worker.join()) {
            (Some(r), _) => r,
            // The worker died without a result: it panicked; pass the panic on.
            (None, Err(panic)) => std::panic::resume_unwind(panic),
            (None, Ok(())) => Err(Error::Invalid {
                what: "progress",
                message: "the worker thread ended without a result".into(),
            }),
        }
    });
    match result {
        Err(Error::Cancelled) if deadline::expired() => Err(deadline::error()),
        r => r,
    }
}

/// The bar on stderr, and what it showed last (a new step restarts its
/// clock for the time-left estimate and switches bar ↔ spinner).
struct Display {
    bar: ProgressBar,
    last: Option<(String, bool)>,
}

impl Display {
    fn new(elapsed: Duration) -> Display {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr_with_hz(10))
            .with_elapsed(elapsed);
        Display { bar, last: None }
    }

    fn show(&mut self, s: Status) {
        // The step without its changing numbers, to tell a new step.
        let step = s.what.split(" (").next().unwrap_or("").to_string();
        let counted = s.counts.is_some_and(|(_, total, _)| total > 0);
        if self.last.as_ref() != Some(&(step.clone(), counted)) {
            self.bar.set_message(s.what.clone());
            // wide_bar takes what the terminal's width leaves, so the line never wraps.
            let template = if counted {
                "{msg} {wide_bar:.cyan/blue} {percent:>3}%, {elapsed}, ~{eta} left"
            } else {
                "{spinner} {msg}, {elapsed}"
            };
            let style = ProgressStyle::with_template(template)
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("█▉▊▋▌▍▎▏ ");
            self.bar.set_style(style);
            self.bar.reset_eta();
            self.last = Some((step, counted));
        }
        match s.counts {
            Some((done, total, unit)) if total > 0 => {
                self.bar
                    .set_message(format!("{}: {done} of {total} {unit}", s.what));
                self.bar.set_length(total);
                self.bar.set_position(done.min(total));
            }
            _ => {
                self.bar.set_message(s.what);
                self.bar.tick();
            }
        }
    }
}

/// The status of a frame rendering with `progress`, by its stage.
pub fn render_status(progress: &Progress) -> Status {
    Status {
        what: progress.stage().describe(),
        counts: progress.units(),
    }
}

/// A [`Resolver`] that tells which file its inner resolver read last and
/// how many it has read, for the loading step's status. It changes nothing
/// of what is read, but reads nothing more once the `--time-limit` has run
/// out (the load stops at its next file with the limit's error).
pub struct Watched<R> {
    inner: R,
    last: Mutex<Option<PathBuf>>,
    files: AtomicU64,
    bytes: AtomicU64,
}

impl<R: Resolver> Watched<R> {
    pub fn new(inner: R) -> Watched<R> {
        Watched {
            inner,
            last: Mutex::new(None),
            files: AtomicU64::new(0),
            bytes: AtomicU64::new(0),
        }
    }

    fn note(&self, path: &Path) {
        *self.last.lock().unwrap_or_else(|p| p.into_inner()) = Some(path.to_path_buf());
        self.files.fetch_add(1, Ordering::Relaxed);
    }

    /// "loading NAME (N files read, M MB)": the file read last, which is
    /// the one being parsed or decoded until the next is read.
    pub fn status(&self, first: &Path) -> Status {
        let last = self.last.lock().unwrap_or_else(|p| p.into_inner()).clone();
        let name = last.as_deref().unwrap_or(first).display().to_string();
        let files = self.files.load(Ordering::Relaxed);
        let mb = self.bytes.load(Ordering::Relaxed) as f64 / 1e6;
        let what = match files {
            0 | 1 => format!("loading {name}"),
            n => format!("loading {name} ({n} files read, {mb:.1} MB)"),
        };
        Status { what, counts: None }
    }
}

impl<R: Resolver> Resolver for Watched<R> {
    fn read(&self, path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
        if deadline::expired() {
            return Err(deadline::error());
        }
        self.note(path);
        let bytes = self.inner.read(path, max_bytes)?;
        self.bytes.fetch_add(bytes.len() as u64, Ordering::Relaxed);
        Ok(bytes)
    }

    fn open(&self, path: &Path, max_bytes: u64) -> Result<Box<dyn ReadSeek + '_>> {
        if deadline::expired() {
            return Err(deadline::error());
        }
        self.note(path);
        self.inner.open(path, max_bytes)
    }

    fn is_file(&self, path: &Path) -> bool {
        self.inner.is_file(path)
    }

    fn is_dir(&self, path: &Path) -> bool {
        self.inner.is_dir(path)
    }

    fn list(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        self.inner.list(dir)
    }

    fn identity(&self, path: &Path) -> PathBuf {
        self.inner.identity(path)
    }

    fn check(&self, path: &Path) -> Result<()> {
        self.inner.check(path)
    }

    fn size(&self, path: &Path) -> Option<u64> {
        self.inner.size(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gloss::resolve::Memory;

    #[test]
    fn watched_names_the_last_file_and_counts_what_was_read() {
        let mut files = Memory::default();
        files.insert("a.obj", b"v 0 0 0\n".to_vec());
        files.insert("b.png", vec![0; 2_000_000]);
        let w = Watched::new(files);
        assert_eq!(w.status(Path::new("s.toml")).what, "loading s.toml");
        w.read(Path::new("a.obj"), 1 << 30).unwrap();
        assert_eq!(w.status(Path::new("s.toml")).what, "loading a.obj");
        w.read(Path::new("b.png"), 1 << 30).unwrap();
        assert_eq!(
            w.status(Path::new("s.toml")).what,
            "loading b.png (2 files read, 2.0 MB)"
        );
        assert!(w.read(Path::new("missing"), 10).is_err());
        assert!(w
            .status(Path::new("s.toml"))
            .what
            .starts_with("loading missing (3 files"));
    }

    #[test]
    fn render_status_follows_the_stage() {
        let p = Progress::default();
        assert_eq!(
            render_status(&p),
            Status {
                what: "starting".into(),
                counts: None
            }
        );
        let scene = gloss::default_scene(64, 48).unwrap();
        gloss::Renderer::new(1)
            .unwrap()
            .render_with_progress(&scene, &p)
            .unwrap();
        let s = render_status(&p);
        assert_eq!(s.what, "rendering");
        let (done, total, unit) = s.counts.unwrap();
        assert!(total > 0 && done == total && unit == "tiles");
    }
}
