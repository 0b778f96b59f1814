//! The benchmarks' shared timing harness and statistics: per-call times less the clock's own
//! cost, medians, and the process's peak memory.
//!
//! Timing: each workload runs over a fixed set of seeded targets, every call timed on its own
//! (less the clock's own cost), several passes; medians, means and 99th percentiles per call.

use std::hint::black_box;
use std::time::Instant;

/// Per-call times of a workload [ns].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Median call [ns].
    pub median_ns: f64,
    /// Mean call [ns].
    pub mean_ns: f64,
    /// 99th percentile [ns].
    pub p99_ns: f64,
}

/// Untimed passes for at least this long before timing: a core coming out of idle may run
/// slower for tens of milliseconds, longer than a pass of a fast workload takes.
const WARM_UP: std::time::Duration = std::time::Duration::from_millis(100);

/// Times every call of `f` over `items`, `rounds` times after [`WARM_UP`] of untimed passes,
/// less the cost of reading the clock.
pub fn time_calls<T>(items: &[T], rounds: usize, mut f: impl FnMut(&T)) -> Timing {
    let start = Instant::now();
    loop {
        for it in items {
            f(it);
        }
        if start.elapsed() >= WARM_UP {
            break;
        }
    }
    let clock = clock_overhead_ns();
    let mut samples = Vec::with_capacity(items.len() * rounds.max(1));
    for _ in 0..rounds.max(1) {
        for it in items {
            let t = Instant::now();
            f(black_box(it));
            samples.push((t.elapsed().as_nanos() as f64 - clock).max(0.0));
        }
    }
    samples.sort_unstable_by(f64::total_cmp);
    let n = samples.len().max(1);
    Timing {
        median_ns: samples[n / 2],
        mean_ns: samples.iter().sum::<f64>() / n as f64,
        p99_ns: samples[(n * 99 / 100).min(n - 1)],
    }
}

/// Median cost of `Instant::now()` + `elapsed()` around nothing [ns].
fn clock_overhead_ns() -> f64 {
    let mut v: Vec<f64> = (0..10_001)
        .map(|_| {
            let t = Instant::now();
            black_box(());
            t.elapsed().as_nanos() as f64
        })
        .collect();
    v.sort_unstable_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The median of `v` (the upper one of an even count); 0 when empty.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_unstable_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Peak resident set size [MB] (Linux: VmHWM).
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}
