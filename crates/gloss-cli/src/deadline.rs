//! `--time-limit`: the wall-clock budget of one command (docs/robustness.md,
//! "Time limit"). Once it has run out, the step in progress is stopped the
//! gentle way where it can be — a render at its next tile, a load at its
//! next file, a batch job after the frames it cancels — and ends the
//! command with an error naming the limit and the step. A step that cannot
//! be stopped (a single parse) is ended [`GRACE`] later by a watchdog
//! thread, which prints the same error and exits with code 1.
//!
//! Ctrl-C in `gloss batch` ([`catch_interrupt`]) takes the gentle way too.
//!
//! The library reads no clock of its own (ARCHITECTURE.md): the clock and
//! the thread are the command's.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use gloss::Error;

/// How long after the limit the watchdog waits for a gentle stop.
pub const GRACE: Duration = Duration::from_secs(2);

/// When the command started and its limit.
static LIMIT: OnceLock<(Instant, Duration)> = OnceLock::new();

/// What the command is doing, in words, for the error: set by
/// `progress::run` from the step's status.
static STEP: Mutex<String> = Mutex::new(String::new());

/// Set by the first Ctrl-C when [`catch_interrupt`] is on.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Starts the clock of a `limit` and its watchdog thread.
pub fn start(limit: Duration) {
    if LIMIT.set((Instant::now(), limit)).is_err() {
        return;
    }
    let watchdog = std::thread::Builder::new().name("gloss-time-limit".into());
    // Without the thread the gentle stops still act; only the hard one is lost.
    let _ = watchdog.spawn(move || {
        std::thread::sleep(limit + GRACE);
        eprintln!("error: {}; the command was stopped", error());
        std::process::exit(1);
    });
}

/// Whether the limit has run out.
pub fn expired() -> bool {
    LIMIT
        .get()
        .is_some_and(|(t0, limit)| t0.elapsed() >= *limit)
}

/// Whether the command has a limit (then `progress::run` notes each step).
pub fn active() -> bool {
    LIMIT.get().is_some()
}

/// Records what the command is doing now.
pub fn note(step: &str) {
    let mut s = STEP.lock().unwrap_or_else(|p| p.into_inner());
    if *s != step {
        s.clear();
        s.push_str(step);
    }
}

/// The error of a limit that ran out: the limit and the step it stopped.
pub fn error() -> Error {
    let limit = LIMIT.get().map_or(Duration::ZERO, |l| l.1);
    let step = STEP.lock().unwrap_or_else(|p| p.into_inner()).clone();
    let step = if step.is_empty() {
        "starting".into()
    } else {
        step
    };
    Error::Limit(format!(
        "the time limit of {} (--time-limit) ran out while {step}",
        words(limit)
    ))
}

/// A duration as the flag takes it: `1.5s`, `2m`, `250ms`.
fn words(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 1.0 {
        format!("{} ms", d.as_millis())
    } else if s < 120.0 {
        format!("{} s", trim(s))
    } else {
        format!("{} min", trim(s / 60.0))
    }
}

fn trim(v: f64) -> String {
    let t = format!("{v:.3}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `--time-limit`'s value: a number of seconds, or a number with `ms`, `s`,
/// `min` or `h` (the batch job's `frame_time_limit` takes the same).
pub fn parse(text: &str) -> Result<Duration, String> {
    gloss_batch::job::parse_duration(text)
}

/// From now on the first Ctrl-C (SIGINT) or SIGTERM only marks the command
/// interrupted ([`interrupted`]), for a gentle stop; a second one ends it
/// at once, as by default.
#[cfg(unix)]
pub fn catch_interrupt() {
    extern "C" fn on_signal(sig: libc::c_int) {
        INTERRUPTED.store(true, Ordering::SeqCst);
        // SAFETY: signal() is async-signal-safe; restoring the default
        // action so that a second signal ends the process.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
        }
    }
    // SAFETY: installing a handler that only stores to an atomic and calls
    // the async-signal-safe signal(); the fn pointer outlives the process.
    unsafe {
        let handler = on_signal as extern "C" fn(libc::c_int) as *const () as libc::sighandler_t;
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// No signals are caught where there are none to catch.
#[cfg(not(unix))]
pub fn catch_interrupt() {}

/// Whether Ctrl-C or SIGTERM came since [`catch_interrupt`].
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_takes_the_batch_jobs_durations() {
        assert_eq!(parse("250ms"), Ok(Duration::from_millis(250)));
        assert_eq!(parse("2 min"), Ok(Duration::from_secs(120)));
        assert!(parse("0").is_err() && parse("9d").is_err());
    }

    /// Run in a child process by the test below: a step that never looks
    /// at the clock, ended by the watchdog.
    #[test]
    #[ignore = "run by a_step_that_cannot_stop_is_ended_by_the_watchdog in its own process"]
    fn child_stuck_past_its_limit() {
        start(Duration::from_millis(100));
        note("loading stuck.toml");
        std::thread::sleep(Duration::from_secs(30));
    }

    #[test]
    fn a_step_that_cannot_stop_is_ended_by_the_watchdog() {
        let t0 = Instant::now();
        let o = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--ignored",
                "--nocapture",
                "--exact",
                "deadline::tests::child_stuck_past_its_limit",
            ])
            .output()
            .unwrap();
        let took = t0.elapsed();
        let said = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{said}");
        assert!(
            said.contains(
                "error: limit exceeded: the time limit of 100 ms (--time-limit) ran out while \
                 loading stuck.toml; the command was stopped"
            ),
            "{said}"
        );
        // The limit and the grace, not the 30 s the step would take.
        assert!(
            took >= Duration::from_millis(2100) && took < Duration::from_secs(10),
            "{took:?}"
        );
    }

    #[test]
    fn limits_are_told_in_their_units() {
        assert_eq!(words(Duration::from_millis(250)), "250 ms");
        assert_eq!(words(Duration::from_millis(1500)), "1.5 s");
        assert_eq!(words(Duration::from_secs(30)), "30 s");
        assert_eq!(words(Duration::from_secs(300)), "5 min");
    }
}
