//! `wbc bench play`: `wbc play` of push_box_10kg against the push_box scene, headless, taking
//! turns with three baselines (MuJoCo alone with the servo targets held at the key frame, the
//! same through the plant's step, and the replay of the play's own servo targets): the
//! realtime factors, the controller's compute time per cycle, and where a cycle went, as
//! medians over the runs.

use std::collections::BTreeMap;

use super::stats::median;
use crate::sim::play::PlayError;

/// Why `wbc bench play` could not run.
#[derive(Debug, thiserror::Error)]
pub enum PlayBenchError {
    /// Serialising the bundled plan.
    #[error(transparent)]
    Compile(#[from] wbc_compiler::CompileError),
    /// Writing the plan to a temporary file, or reading the play's log.
    #[error(transparent)]
    Format(#[from] wbc_compiler::format::FormatError),
    /// Opening the plan as a reference stream.
    #[error(transparent)]
    Stream(#[from] wbc_compiler::stream::StreamError),
    /// A play or a baseline.
    #[error(transparent)]
    Play(#[from] PlayError),
}

/// `wbc bench play`'s result.
#[derive(Debug, serde::Serialize)]
pub struct PlayBench {
    /// Runs.
    pub runs: usize,
    /// Simulated time per run [s].
    pub duration_s: f64,
    /// Median over the runs of the realtime factor.
    pub realtime_factor_median: f64,
    /// Smallest realtime factor seen.
    pub realtime_factor_min: f64,
    /// Medians over the runs of the per-run controller p50, p99 and max [µs].
    pub controller_us_p50: f64,
    pub controller_us_p99: f64,
    pub controller_us_max: f64,
    /// Median realtime factor of MuJoCo alone on the same scene for the same time (the
    /// servo targets held at the key frame, bare `mj_step`), interleaved with the plays.
    pub mujoco_realtime_factor_median: f64,
    /// The same through the plant's step (servo ramp, wrist sensors' mean, gyro).
    pub plant_realtime_factor_median: f64,
    /// MuJoCo replaying the play's own servo targets through the plant: the same run and the
    /// same contacts (the hands on the box), nothing else computed.
    pub replay_realtime_factor_median: f64,
    /// The play's over the replay's (what the loop costs on top of the same physics).
    pub ratio_to_replay: f64,
    /// The play's over MuJoCo's alone (1: the loop costs nothing).
    pub ratio_to_mujoco: f64,
    /// Medians over the runs of where a play's cycle went [µs per cycle]: reading sensors and
    /// references, the controller, clamping/sending/fall test/guard, the physics, the
    /// observers (statistics, progress).
    pub cycle_us: BTreeMap<&'static str, f64>,
    /// Medians over the runs of a plain play's realtime factor without `--log` and with it,
    /// back to back, and of their ratio per run (1: the log costs nothing).
    pub unlogged_realtime_factor_median: f64,
    pub logged_realtime_factor_median: f64,
    pub logged_ratio: f64,
    /// Whether any run fell (it should not).
    pub fell: bool,
}

/// How many control periods a play and its baselines take turns by (about 10 ms of wall
/// clock each): long enough that a turn's cache refill costs nothing, short enough that the
/// machine's drift falls on all of them alike.
const INTERLEAVE_CYCLES: usize = 20;

/// Runs `wbc bench play`: one logged play for the servo targets the replay sends again, then
/// `runs` plays, each interleaved with its baselines.
pub fn play_bench(runs: usize) -> Result<PlayBench, PlayBenchError> {
    use crate::sim::play::{PlayConfig, play};
    let bytes = wbc_compiler::bundled::push_box_10kg(0.005).to_bytes()?;
    let path = std::env::temp_dir().join(format!("wbc-bench-play-{}.mcap", std::process::id()));
    wbc_compiler::format::write_atomic(&path, &bytes)?;
    let open = || wbc_compiler::stream::ReferenceStream::open(&path);
    let r = (|| -> Result<_, PlayBenchError> {
        // The play logged once, for the servo targets the replay sends again.
        let logged = PlayConfig {
            log: true,
            ..PlayConfig::default()
        };
        let bytes = play(&mut open()?, &logged, &mut |_, _| {})?
            .log
            .unwrap_or_default();
        let log = wbc_compiler::format::PlayLog::from_bytes(&bytes, "bench log")?;
        let targets: Vec<Vec<f64>> = log.joints.into_iter().map(|(_, j)| j.target).collect();
        let interleaved = (0..runs)
            .map(|_| Ok(interleaved_play(&mut open()?, &targets)?))
            .collect::<Result<Vec<_>, PlayBenchError>>()?;
        // The log's cost: a plain play without it and with it, back to back, per run.
        let rtf = |cfg: &PlayConfig| -> Result<f64, PlayBenchError> {
            Ok(play(&mut open()?, cfg, &mut |_, _| {})?
                .summary
                .realtime_factor)
        };
        let logged = (0..runs)
            .map(|_| Ok([rtf(&PlayConfig::default())?, rtf(&logged)?]))
            .collect::<Result<Vec<_>, PlayBenchError>>()?;
        Ok((interleaved, logged))
    })();
    let _ = std::fs::remove_file(&path);
    let (runs_out, logged) = r?;
    let col = |f: &dyn Fn(&InterleavedRun) -> f64| median(runs_out.iter().map(f).collect());
    let play_rtf = col(&|r| r.play_rtf);
    let [bare, plant, replay] = [0, 1, 2].map(|i| col(&|r| r.baseline_rtf[i]));
    let mut cycle_us = BTreeMap::new();
    for k in ["sense", "control", "command", "physics", "observe"] {
        cycle_us.insert(k, col(&|r| r.cycle_us[k]));
    }
    let summary = |f: fn(&crate::sim::play::PlaySummary) -> f64| {
        median(runs_out.iter().map(|r| f(&r.summary)).collect())
    };
    Ok(PlayBench {
        runs,
        duration_s: runs_out.first().map_or(0.0, |r| r.summary.duration_s),
        realtime_factor_median: play_rtf,
        realtime_factor_min: runs_out
            .iter()
            .map(|r| r.play_rtf)
            .fold(f64::INFINITY, f64::min),
        controller_us_p50: summary(|s| s.controller_us_p50),
        controller_us_p99: summary(|s| s.controller_us_p99),
        controller_us_max: summary(|s| s.controller_us_max),
        mujoco_realtime_factor_median: bare,
        plant_realtime_factor_median: plant,
        ratio_to_mujoco: col(&|r| r.play_rtf / r.baseline_rtf[0]),
        replay_realtime_factor_median: replay,
        ratio_to_replay: col(&|r| r.play_rtf / r.baseline_rtf[2]),
        cycle_us,
        unlogged_realtime_factor_median: median(logged.iter().map(|l| l[0]).collect()),
        logged_realtime_factor_median: median(logged.iter().map(|l| l[1]).collect()),
        logged_ratio: median(logged.iter().map(|l| l[1] / l[0].max(1e-9)).collect()),
        fell: runs_out.iter().any(|r| r.summary.fell),
    })
}

/// One play and its three baselines (held at the key frame by `mj_step`, the same through
/// the plant, the replay of `targets`), taking turns every [`INTERLEAVE_CYCLES`].
struct InterleavedRun {
    summary: crate::sim::play::PlaySummary,
    /// The play's realtime factor, the baselines' turns taken out of its wall clock.
    play_rtf: f64,
    baseline_rtf: [f64; 3],
    cycle_us: BTreeMap<&'static str, f64>,
}

fn interleaved_play(
    stream: &mut wbc_compiler::stream::ReferenceStream,
    targets: &[Vec<f64>],
) -> Result<InterleavedRun, PlayError> {
    use crate::sim::bare::{Baseline, BaselineKind};
    let mut baselines = [
        BaselineKind::Held,
        BaselineKind::HeldPlant,
        BaselineKind::Replay(targets.to_vec()),
    ]
    .into_iter()
    .map(|k| Baseline::new(stream, k))
    .collect::<Result<Vec<_>, _>>()?;
    let (mut cycles, mut turns_s) = (0usize, 0.0);
    let mut err = None;
    let cfg = crate::sim::play::PlayConfig::default();
    let played = crate::sim::play::play(stream, &cfg, &mut |_, _| {
        cycles += 1;
        if cycles % INTERLEAVE_CYCLES == 0 {
            let t0 = std::time::Instant::now();
            for b in &mut baselines {
                if let Err(e) = b.step(INTERLEAVE_CYCLES) {
                    err.get_or_insert(e);
                }
            }
            turns_s += t0.elapsed().as_secs_f64();
        }
    })?;
    if let Some(e) = err {
        return Err(e);
    }
    for b in &mut baselines {
        b.step(cycles % INTERLEAVE_CYCLES)?;
    }
    let rtf = |i: usize| baselines[i].realtime_factor();
    let s = played.summary;
    let play_wall = (s.duration_s / s.realtime_factor.max(1e-9) - turns_s).max(1e-9);
    let t = played.times;
    let per = |x: f64| x * 1e6 / s.cycles.max(1) as f64;
    let cycle_us = BTreeMap::from([
        ("sense", per(t.sense_s)),
        ("control", per(t.control_s)),
        ("command", per(t.command_s)),
        ("physics", per(t.physics_s)),
        ("observe", per((t.observe_s - turns_s).max(0.0))),
    ]);
    Ok(InterleavedRun {
        play_rtf: s.duration_s / play_wall,
        baseline_rtf: [rtf(0), rtf(1), rtf(2)],
        summary: s,
        cycle_us,
    })
}

impl PlayBench {
    /// `wbc bench play` as text.
    pub fn text(&self) -> String {
        let mut o = String::new();
        w!(
            o,
            "wbc play push_box_10kg (push_box scene, {:.1} s simulated), medians of {} runs",
            self.duration_s,
            self.runs
        );
        w!(
            o,
            "  realtime factor      {:.1}× (slowest run {:.1}×)",
            self.realtime_factor_median,
            self.realtime_factor_min
        );
        w!(
            o,
            "  MuJoCo alone         {:.1}× (the same scene and time, targets held; through the plant's step {:.1}×)",
            self.mujoco_realtime_factor_median,
            self.plant_realtime_factor_median
        );
        w!(o, "  play / MuJoCo alone  {:.2}", self.ratio_to_mujoco);
        w!(
            o,
            "  MuJoCo replaying     {:.1}× (the play's own targets: the same run and contacts); play / replay {:.2}",
            self.replay_realtime_factor_median,
            self.ratio_to_replay
        );
        let part = |k: &str| self.cycle_us.get(k).copied().unwrap_or(0.0);
        w!(
            o,
            "  per cycle            physics {:.1} µs, controller {:.1} µs, sensors and references {:.1} µs, commands, fall test and guard {:.1} µs, statistics {:.1} µs",
            part("physics"),
            part("control"),
            part("sense"),
            part("command"),
            part("observe")
        );
        w!(
            o,
            "  controller per cycle p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            self.controller_us_p50,
            self.controller_us_p99,
            self.controller_us_max
        );
        w!(
            o,
            "  with --log          {:.1}× against {:.1}× without, back to back; logged / unlogged {:.2}",
            self.logged_realtime_factor_median,
            self.unlogged_realtime_factor_median,
            self.logged_ratio
        );
        if self.fell {
            w!(o, "  a run FELL");
        }
        o
    }
}
