//! `wbc bench sweep`: `wbc sweep` of push_box_10kg against eight box masses with the limiter
//! on and off (16 plays) on one thread and on every core, alternately: median wall-clock
//! times, their ratio, and whether the tables were identical.

use super::stats::median;

/// Why `wbc bench sweep` could not run.
#[derive(Debug, thiserror::Error)]
pub enum SweepBenchError {
    /// Writing the bundled task into the temporary folder.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The sweep.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
}

/// `wbc bench sweep` results.
#[derive(Debug, serde::Serialize)]
pub struct SweepBench {
    /// Runs of each.
    pub runs: usize,
    /// Plays per sweep.
    pub plays: usize,
    /// Threads of the parallel runs (the machine's cores).
    pub jobs: usize,
    /// Median wall-clock time of a sweep on one thread [s].
    pub serial_s_median: f64,
    /// On `jobs` threads [s].
    pub parallel_s_median: f64,
    /// The one over the other.
    pub speedup: f64,
    /// Whether every run's table was the same.
    pub identical: bool,
}

/// Runs `wbc bench sweep`: the sweep `runs` times on one thread and on every usable core,
/// alternately, in a temporary folder holding the bundled task.
pub fn sweep_bench(runs: usize) -> Result<SweepBench, SweepBenchError> {
    use crate::sweep::{self, SweepOptions, SweepSpec};
    let dir = std::env::temp_dir().join(format!("wbc-bench-sweep-{}", std::process::id()));
    let spec = SweepSpec::from_text(
        "name = \"bench\"\ntasks = [\"push_box_10kg.toml\"]\n[axes]\n\
         mass_ratio = [0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0, \"inf\"]\nspeed_limit = [true, false]\n",
        "bench sweep",
        &write_bundled_task(&dir)?,
    )?;
    let jobs = crate::sweep::cpus::usable_cpus();
    let (mut serial, mut parallel, mut tables) = (Vec::new(), Vec::new(), Vec::new());
    let result = (|| -> Result<(), SweepBenchError> {
        for _ in 0..runs {
            for (j, times) in [(1, &mut serial), (jobs, &mut parallel)] {
                let t0 = std::time::Instant::now();
                let r = sweep::run(
                    &spec,
                    &dir,
                    SweepOptions {
                        jobs: j,
                        shard: None,
                    },
                    &|_, _| {},
                )?;
                times.push(t0.elapsed().as_secs_f64());
                tables.push(r.to_json()?);
            }
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result?;
    let (serial_s, parallel_s) = (median(serial), median(parallel));
    Ok(SweepBench {
        runs,
        plays: 16,
        jobs,
        serial_s_median: serial_s,
        parallel_s_median: parallel_s,
        speedup: serial_s / parallel_s.max(1e-9),
        identical: tables.windows(2).all(|w| w[0] == w[1]),
    })
}

/// Writes the bundled push_box_10kg task into `dir`; the folder.
fn write_bundled_task(dir: &std::path::Path) -> std::io::Result<std::path::PathBuf> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(
        dir.join("push_box_10kg.toml"),
        wbc_compiler::bundled::PUSH_BOX_10KG,
    )?;
    Ok(dir.to_path_buf())
}

impl SweepBench {
    /// `wbc bench sweep` as text.
    pub fn text(&self) -> String {
        let mut o = String::new();
        w!(
            o,
            "wbc sweep of push_box_10kg, {} plays, medians of {} runs each",
            self.plays,
            self.runs
        );
        w!(o, "  1 thread            {:.2} s", self.serial_s_median);
        w!(
            o,
            "  {} threads           {:.2} s",
            self.jobs,
            self.parallel_s_median
        );
        w!(o, "  speed-up            {:.2}×", self.speedup);
        w!(
            o,
            "  tables              {}",
            if self.identical {
                "identical"
            } else {
                "DIFFERENT"
            }
        );
        o
    }
}
