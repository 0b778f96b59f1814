//! The timing search's cost in `wbc bench compile` (issue 32): `wbc compile` of the bundled
//! push_box_10kg_fastest (push_box_10kg with its timing left out), search and plays in
//! MuJoCo included, on one thread.

use std::path::Path;
use std::time::Instant;

use wbc_compiler::compile::{CompileOptions, TaskSource};

use super::compile::TimingSearchBench;
use super::stats::median;
use crate::fastest::{FastestError, compile};
use crate::sim::trial::MujocoTrial;

/// Compiles push_box_10kg_fastest `runs` times.
pub fn timing_search(runs: usize) -> Result<TimingSearchBench, FastestError> {
    let task = TaskSource::from_text(
        wbc_compiler::bundled::PUSH_BOX_10KG_FASTEST,
        "push_box_10kg_fastest.toml",
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../tasks")),
    );
    let mut times = Vec::with_capacity(runs);
    let mut counts = (0, 0);
    for _ in 0..runs.max(1) {
        let run = || compile(&task, &CompileOptions::default(), Some(&MujocoTrial));
        let t0 = Instant::now();
        // One thread: the plays of a candidate would otherwise run side by side.
        let o = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
            Ok(pool) => pool.install(run),
            Err(_) => run(),
        }?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        if let Some(c) = o.chosen {
            counts = (c.candidates, c.played);
        }
    }
    Ok(TimingSearchBench {
        runs: times.len(),
        compile_ms: median(times),
        candidates: counts.0,
        played: counts.1,
    })
}
