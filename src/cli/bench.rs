//! `wbc bench …`: medians of the hot paths on this machine. The benchmarks themselves are
//! [`wbc_player::bench`]'s; this parses their arguments and prints their results.

use anyhow::Result;
use clap::Subcommand;
use wbc_player::bench::{compile, ik, kick, play, rmc, sweep};

use super::{Outcome, args, emit, emit_json};

#[derive(Subcommand)]
pub enum BenchCommand {
    /// One RMC cycle with closed-form IK (the thesis's method and the limb-Jacobian momentum
    /// solve with corrections): median time and the CoM-velocity and angular-momentum errors
    /// it leaves, for pushing (legs and arms IK) and kicking (legs IK, arms free).
    Rmc {
        /// Timed cycles per configuration, in [1, 1000000].
        #[arg(long, default_value_t = 2000, value_parser = args::count("--rounds", 1usize, 1_000_000))]
        rounds: usize,
        /// Also write the kicking experiment's tables, beside the thesis's, as markdown here
        /// (e.g. docs/results/kick.md).
        #[arg(long)]
        markdown: Option<std::path::PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Planning push_box_10kg (preview control, hands, checks; no file writing) at 5 ms and
    /// 1 ms control periods, and the process's peak memory.
    Compile {
        /// Timed runs per configuration, in [1, 10000]; the median is reported.
        #[arg(long, default_value_t = 51, value_parser = args::count("--rounds", 1usize, 10_000))]
        rounds: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// `wbc play` of push_box_10kg against the push_box scene, headless: the realtime factor
    /// (simulated over wall-clock time) and the controller's compute time per cycle, as
    /// medians over the runs.
    Play {
        /// Runs, in [1, 1000]; the medians are reported.
        #[arg(long, default_value_t = 5, value_parser = args::count("--runs", 1usize, 1000))]
        runs: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// `wbc sweep` of push_box_10kg against eight box masses with the limiter on and off (16
    /// plays) on one thread and on every core, alternately: median wall-clock times and their
    /// ratio, and whether the tables were identical.
    Sweep {
        /// Runs of each, in [1, 100]; the medians are reported.
        #[arg(long, default_value_t = 3, value_parser = args::count("--runs", 1usize, 100))]
        runs: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Closed-form arm and leg IK, whole-body FK + momentum matrices, and the iterative IK
    /// baseline at 10/50/100 iterations (HRP-4's right limbs; medians per call).
    Ik {
        /// Targets per workload (random in-limit configurations, seeded), in [1, 1000000].
        #[arg(long, default_value_t = 2000, value_parser = args::count("--targets", 1usize, 1_000_000))]
        targets: usize,
        /// Timed passes over the targets, in [1, 10000]; the median pass is reported.
        #[arg(long, default_value_t = 31, value_parser = args::count("--rounds", 1usize, 10_000))]
        rounds: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// Prints `r` as JSON or as its text.
fn print<T: serde::Serialize>(r: &T, json: bool, text: impl FnOnce(&T) -> String) -> Result<()> {
    if json { emit_json(r) } else { emit(&text(r)) }
}

pub fn run(cmd: BenchCommand) -> Result<Outcome> {
    match cmd {
        BenchCommand::Rmc {
            rounds,
            markdown,
            json,
        } => {
            let r = rmc::rmc_bench(rounds);
            if let Some(path) = &markdown {
                wbc_compiler::format::write_atomic(path, kick::kick_markdown(&r.kick).as_bytes())?;
            }
            print(&r, json, rmc::RmcBench::text)?;
            Ok(Outcome::Success)
        }
        BenchCommand::Compile { rounds, json } => {
            let mut r = compile::compile_bench(rounds);
            // The search plays candidates in MuJoCo: a few runs, not `rounds`.
            let search = wbc_player::bench::fastest::timing_search(rounds.min(5))?;
            r.timing_search = Some(search);
            print(&r, json, compile::CompileBench::text)?;
            Ok(Outcome::Success)
        }
        BenchCommand::Sweep { runs, json } => {
            let r = sweep::sweep_bench(runs)?;
            print(&r, json, sweep::SweepBench::text)?;
            Ok(if r.identical {
                Outcome::Success
            } else {
                Outcome::CheckFailed
            })
        }
        BenchCommand::Play { runs, json } => {
            let r = play::play_bench(runs)?;
            print(&r, json, play::PlayBench::text)?;
            Ok(if r.fell {
                Outcome::CheckFailed
            } else {
                Outcome::Success
            })
        }
        BenchCommand::Ik {
            targets,
            rounds,
            json,
        } => {
            print(&ik::ik_bench(targets, rounds), json, ik::IkBench::text)?;
            Ok(Outcome::Success)
        }
    }
}
