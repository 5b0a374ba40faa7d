//! How busy the rest of the machine was during a measurement, from Linux's
//! `/proc/stat` (all CPUs) and `/proc/self/stat` (this process), like
//! bench.py's `foreign_cpu_share`: the share of the machine's CPU time that
//! other processes used. `None` where /proc is not readable.

use std::time::{Duration, Instant};

/// CPU counters at one instant, in clock ticks.
#[derive(Clone, Copy, Debug)]
pub struct CpuSample {
    total: u64,
    busy: u64,
    own: u64,
}

impl CpuSample {
    pub fn now() -> Option<CpuSample> {
        let stat = std::fs::read_to_string("/proc/stat").ok()?;
        let line = stat.lines().next()?;
        let f: Vec<u64> = line
            .split_whitespace()
            .skip(1)
            .take(8)
            .filter_map(|x| x.parse().ok())
            .collect();
        if f.len() < 5 {
            return None;
        }
        // user nice system idle iowait irq softirq steal
        let total: u64 = f.iter().sum();
        let busy = total - f[3] - f[4];
        let me = std::fs::read_to_string("/proc/self/stat").ok()?;
        // Fields after the command name, which may contain spaces: state is field 3, utime 14, stime 15.
        let rest = &me[me.rfind(')')? + 1..];
        let g: Vec<&str> = rest.split_whitespace().collect();
        let own = g.get(11)?.parse::<u64>().ok()? + g.get(12)?.parse::<u64>().ok()?;
        Some(CpuSample { total, busy, own })
    }

    /// Share of all CPU time between `self` and `later` used by other processes, in [0, 1].
    pub fn foreign_share(&self, later: &CpuSample) -> Option<f64> {
        let total = later.total.checked_sub(self.total)?;
        if total == 0 {
            return None;
        }
        let busy = later.busy.saturating_sub(self.busy);
        let own = later.own.saturating_sub(self.own);
        Some((busy.saturating_sub(own) as f64 / total as f64).clamp(0.0, 1.0))
    }
}

/// Waits up to `max_wait` for the machine to be quiet (other processes below
/// `threshold` of it over a 0.5 s window); returns the time waited.
pub fn wait_for_quiet(max_wait: Duration, threshold: f64) -> Duration {
    let start = Instant::now();
    while start.elapsed() < max_wait {
        let Some(a) = CpuSample::now() else { break };
        std::thread::sleep(Duration::from_millis(500));
        let Some(b) = CpuSample::now() else { break };
        match a.foreign_share(&b) {
            Some(share) if share > threshold => continue,
            _ => break,
        }
    }
    start.elapsed()
}
