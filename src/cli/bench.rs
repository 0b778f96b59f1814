//! `wbc bench …`: medians of the hot paths on this machine.

use std::collections::BTreeMap;
use std::hint::black_box;

use anyhow::{Result, bail};
use clap::Subcommand;
use serde::Serialize;
use wbc_player::bench::{self, NumericPoint, Timing};
use wbc_player::ik::{arm, leg, numeric::NumericIk};
use wbc_player::model::RobotModel;

use super::{Outcome, emit, emit_json};

#[derive(Subcommand)]
pub enum BenchCommand {
    /// One RMC cycle with closed-form IK (the thesis's method and the limb-Jacobian momentum
    /// solve with corrections): median time and the CoM-velocity and angular-momentum errors
    /// it leaves, for pushing (legs and arms IK) and kicking (legs IK, arms free).
    Rmc {
        /// Timed cycles per configuration.
        #[arg(long, default_value_t = 2000)]
        rounds: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Planning push_box_10kg (preview control, hands, checks; no file writing) at 5 ms and
    /// 1 ms control periods, and the process's peak memory.
    Compile {
        /// Timed runs per configuration; the median is reported.
        #[arg(long, default_value_t = 51)]
        rounds: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Closed-form arm and leg IK, whole-body FK + momentum matrices, and the iterative IK
    /// baseline at 10/50/100 iterations (HRP-4's right limbs; medians per call).
    Ik {
        /// Targets per workload (random in-limit configurations, seeded).
        #[arg(long, default_value_t = 2000)]
        targets: usize,
        /// Timed passes over the targets; the median pass is reported.
        #[arg(long, default_value_t = 31)]
        rounds: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// `wbc bench ik` results. Times in nanoseconds per call, errors in metres and radians.
#[derive(Debug, Serialize)]
struct IkBench {
    targets: usize,
    rounds: usize,
    /// Closed-form arm IK, starting from angles near the solution (a control cycle), median [ns].
    arm_analytic_ns: f64,
    /// Closed-form leg IK, median [ns].
    leg_analytic_ns: f64,
    /// Whole-body FK, CoM, subtree inertias and the momentum matrices of Eq. (1), median [ns].
    fk_momentum_ns: f64,
    /// The same four workloads in full (median, mean, 99th percentile); `arm_far` starts the
    /// arm from the zero posture, far from the solution, so the ψ-interval search runs more.
    timings: BTreeMap<&'static str, Timing>,
    /// Iterative IK with the thesis's gain K_p = 0.1, by iteration count [ns].
    numeric_ns: BTreeMap<usize, f64>,
    /// Its worst final position error, by iteration count [m].
    numeric_max_err_m: BTreeMap<usize, f64>,
    /// The same with K_p = 0.1 in full, and with full Gauss–Newton steps (K_p = 1).
    numeric_gain_0_1: BTreeMap<usize, NumericPoint>,
    numeric_gain_1: BTreeMap<usize, NumericPoint>,
    /// K_p = 1, at most 100 iterations, from the zero posture (compare `timings.arm_far`).
    numeric_far: NumericPoint,
    /// Worst FK(IK(x)) error of the closed-form solvers [m] and [rad].
    roundtrip_max_err_m: f64,
    roundtrip_max_err_rad: f64,
    /// Targets the closed-form solvers failed on.
    analytic_failures: usize,
    /// The fastest iterative configuration that reaches the closed form's accuracy (1e-9 m and
    /// 1e-9 rad) on at least 95 % of the targets, if any.
    numeric_same_accuracy: Option<String>,
    /// Its median time over the closed-form arm IK's.
    speedup_vs_numeric_same_accuracy: Option<f64>,
}

const ITERATIONS: [usize; 3] = [10, 50, 100];

/// `wbc bench compile` results.
#[derive(Debug, Serialize)]
struct CompileBench {
    rounds: usize,
    /// push_box_10kg at dt = 5 ms: median time to plan [ms].
    lq_5ms_ms: f64,
    /// The same at dt = 1 ms [ms].
    lq_1ms_ms: f64,
    /// `--solver qp` at dt = 5 ms [ms].
    qp_5ms_ms: f64,
    /// Samples planned at 5 ms and at 1 ms.
    samples: [usize; 2],
    /// Peak resident memory of this process [MB].
    peak_memory_mb: Option<f64>,
}

/// Peak resident set size [MB] (Linux: VmHWM).
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn compile_bench(rounds: usize) -> CompileBench {
    let time = |dt: f64, solver: wbc_compiler::plan::Solver| {
        let (spec, desc, mut opts) = bench::compile_inputs(dt);
        opts.solver = solver;
        let samples = wbc_compiler::plan::plan(&spec, &desc, &opts).map_or(0, |t| t.samples.len());
        let t = bench::time_calls(&[()], rounds, |_| {
            black_box(wbc_compiler::plan::plan(&spec, &desc, &opts)).ok();
        });
        (t.median_ns * 1e-6, samples)
    };
    use wbc_compiler::plan::Solver;
    let (lq_5ms_ms, n5) = time(0.005, Solver::Lq);
    let (lq_1ms_ms, n1) = time(0.001, Solver::Lq);
    let (qp_5ms_ms, _) = time(0.005, Solver::Qp);
    CompileBench {
        rounds,
        lq_5ms_ms,
        lq_1ms_ms,
        qp_5ms_ms,
        samples: [n5, n1],
        peak_memory_mb: peak_memory_mb(),
    }
}

/// One RMC configuration's outcome.
#[derive(Debug, Serialize)]
struct RmcPoint {
    /// `push` (legs and arms IK, chest and neck free) or `kick` (legs IK, arms, chest, neck free).
    split: &'static str,
    /// `thesis` or `limb_jacobians`.
    momentum: &'static str,
    /// Corrections of steps 2–3.
    refinements: usize,
    /// Median time per cycle [µs].
    cycle_us: f64,
    /// |v_CoM − ξ_com^ref| after one cycle [m/s].
    com_velocity_error_m_s: f64,
    /// |L| produced, the target being 0 [kg m²/s].
    angular_momentum: f64,
}

/// `wbc bench rmc` results.
#[derive(Debug, Serialize)]
struct RmcBench {
    rounds: usize,
    /// The thesis's method, pushing split, median per whole-body cycle [µs].
    analytic_us: f64,
    points: Vec<RmcPoint>,
}

fn rmc_bench(rounds: usize) -> RmcBench {
    use wbc_player::rmc::analytic::{self, MomentumSolve, Options};
    let mut points = Vec::new();
    for (arms_ik, split) in [(true, "push"), (false, "kick")] {
        let (model, rmc, start, targets) = bench::rmc_inputs(arms_ik);
        let mut work = analytic::Workspace::new(&model, &rmc);
        for (momentum, name, refinements) in [
            (MomentumSolve::Thesis, "thesis", 0),
            (MomentumSolve::LimbJacobians, "limb_jacobians", 0),
            (MomentumSolve::LimbJacobians, "limb_jacobians", 2),
            (MomentumSolve::LimbJacobians, "limb_jacobians", 6),
        ] {
            let opts = Options {
                momentum,
                refinements,
                ..Default::default()
            };
            let mut state = start.clone();
            let t = bench::time_calls(&[()], rounds, |_| {
                state.clone_from(&start);
                black_box(analytic::step(
                    &model, &rmc, &mut work, &mut state, &targets, 0.005, &opts,
                ))
                .ok();
            });
            state.clone_from(&start);
            let r = analytic::step(&model, &rmc, &mut work, &mut state, &targets, 0.005, &opts)
                .unwrap_or_default();
            let (p, l) = bench::step_momentum(&model, &start, &state, &r.base_twist, 0.005);
            points.push(RmcPoint {
                split,
                momentum: name,
                refinements,
                cycle_us: t.median_ns * 1e-3,
                com_velocity_error_m_s: (p / model.mass - targets.com_velocity).norm(),
                angular_momentum: l.norm(),
            });
        }
    }
    RmcBench {
        rounds,
        analytic_us: points[0].cycle_us,
        points,
    }
}

pub fn run(cmd: BenchCommand) -> Result<Outcome> {
    match cmd {
        BenchCommand::Rmc { rounds, json } => {
            if rounds == 0 || rounds > 1_000_000 {
                bail!("--rounds = {rounds} is outside the allowed range [1, 1000000]");
            }
            let r = rmc_bench(rounds);
            if json {
                emit_json(&r)?;
            } else {
                let mut o = String::new();
                w!(
                    o,
                    "one RMC cycle (dt = 5 ms), HRP-4 from half-sitting, CoM at (0.05, -0.03, 0) m/s, median of {} cycles",
                    r.rounds
                );
                w!(
                    o,
                    "{:<6} {:<16} {:>11} {:>12} {:>20} {:>14}",
                    "split",
                    "momentum",
                    "corrections",
                    "cycle [µs]",
                    "CoM vel. err [m/s]",
                    "|L| [kg m²/s]"
                );
                for p in &r.points {
                    w!(
                        o,
                        "{:<6} {:<16} {:>11} {:>12.2} {:>20.2e} {:>14.2e}",
                        p.split,
                        p.momentum,
                        p.refinements,
                        p.cycle_us,
                        p.com_velocity_error_m_s,
                        p.angular_momentum
                    );
                }
                emit(&o)?;
            }
            Ok(Outcome::Success)
        }
        BenchCommand::Compile { rounds, json } => {
            if rounds == 0 || rounds > 10_000 {
                bail!("--rounds = {rounds} is outside the allowed range [1, 10000]");
            }
            let r = compile_bench(rounds);
            if json {
                emit_json(&r)?;
            } else {
                let mut o = String::new();
                w!(o, "planning push_box_10kg, median of {} runs", r.rounds);
                w!(
                    o,
                    "  LQ preview, dt = 5 ms   {:>8.3} ms   ({} samples)",
                    r.lq_5ms_ms,
                    r.samples[0]
                );
                w!(
                    o,
                    "  LQ preview, dt = 1 ms   {:>8.3} ms   ({} samples)",
                    r.lq_1ms_ms,
                    r.samples[1]
                );
                w!(o, "  QP, dt = 5 ms           {:>8.3} ms", r.qp_5ms_ms);
                w!(
                    o,
                    "peak memory               {}",
                    r.peak_memory_mb
                        .map_or("-".into(), |m| format!("{m:.1} MB"))
                );
                emit(&o)?;
            }
            Ok(Outcome::Success)
        }
        BenchCommand::Ik {
            targets,
            rounds,
            json,
        } => {
            if targets == 0 || targets > 1_000_000 {
                bail!("--targets = {targets} is outside the allowed range [1, 1000000]");
            }
            if rounds == 0 || rounds > 10_000 {
                bail!("--rounds = {rounds} is outside the allowed range [1, 10000]");
            }
            let r = ik(targets, rounds);
            if json {
                emit_json(&r)?;
            } else {
                emit(&text(&r))?;
            }
            Ok(Outcome::Success)
        }
    }
}

fn ik(targets: usize, rounds: usize) -> IkBench {
    let model = RobotModel::hrp4();
    let (ga, gl) = bench::hrp4_limbs(&model);
    let arms = bench::arm_problems(&ga, targets, 0.05, 1);
    let legs = bench::leg_problems(&gl, targets, 0.05, 2);
    let states = bench::states(&model, targets, 3);

    let arm_t = bench::time_calls(&arms, rounds, |p| {
        black_box(arm::solve(
            &ga,
            &p.target,
            &p.start,
            arm::PsiPreference::Current,
        ))
        .ok();
    });
    let zero = [0.0; 7];
    let arm_far = bench::time_calls(&arms, rounds, |p| {
        black_box(arm::solve(
            &ga,
            &p.target,
            &zero,
            arm::PsiPreference::Current,
        ))
        .ok();
    });
    let leg_t = bench::time_calls(&legs, rounds, |p| {
        black_box(leg::solve(&gl, &p.target)).ok();
    });
    let fk_t = bench::fk_momentum(&model, &states, rounds);
    let (roundtrip_max_err_m, roundtrip_max_err_rad, analytic_failures) =
        bench::analytic_roundtrip(&ga, &arms, &gl, &legs);

    // The iterative baseline is slower: time it on a subset so the run stays short.
    let subset = &arms[..arms.len().min(500)];
    let point = |gain: f64, n: usize| {
        let p = NumericIk {
            max_iterations: n,
            gain,
            ..Default::default()
        };
        bench::numeric_point(&ga, subset, &p, None, rounds.min(11))
    };
    let numeric_gain_0_1: BTreeMap<usize, NumericPoint> =
        ITERATIONS.iter().map(|&n| (n, point(0.1, n))).collect();
    let numeric_gain_1: BTreeMap<usize, NumericPoint> =
        ITERATIONS.iter().map(|&n| (n, point(1.0, n))).collect();
    let numeric_far = bench::numeric_point(
        &ga,
        subset,
        &NumericIk::default(),
        Some(&zero),
        rounds.min(11),
    );
    let same = numeric_gain_0_1
        .iter()
        .map(|(n, p)| (format!("K_p = 0.1, {n} iterations"), p))
        .chain(
            numeric_gain_1
                .iter()
                .map(|(n, p)| (format!("K_p = 1, {n} iterations"), p)),
        )
        .filter(|(_, p)| p.converged >= 0.95)
        .min_by(|a, b| a.1.time.median_ns.total_cmp(&b.1.time.median_ns));
    IkBench {
        targets,
        rounds,
        arm_analytic_ns: arm_t.median_ns,
        leg_analytic_ns: leg_t.median_ns,
        fk_momentum_ns: fk_t.median_ns,
        timings: [
            ("arm", arm_t),
            ("arm_far", arm_far),
            ("leg", leg_t),
            ("fk_momentum", fk_t),
        ]
        .into_iter()
        .collect(),
        numeric_ns: numeric_gain_0_1
            .iter()
            .map(|(n, p)| (*n, p.time.median_ns))
            .collect(),
        numeric_max_err_m: numeric_gain_0_1
            .iter()
            .map(|(n, p)| (*n, p.max_err_m))
            .collect(),
        numeric_same_accuracy: same.as_ref().map(|(name, _)| name.clone()),
        speedup_vs_numeric_same_accuracy: same.map(|(_, p)| p.time.median_ns / arm_t.median_ns),
        numeric_gain_0_1,
        numeric_gain_1,
        numeric_far,
        roundtrip_max_err_m,
        roundtrip_max_err_rad,
        analytic_failures,
    }
}

fn text(r: &IkBench) -> String {
    let mut o = String::new();
    w!(
        o,
        "HRP-4 right limbs, {} targets x {} passes, each call timed",
        r.targets,
        r.rounds
    );
    w!(
        o,
        "{:<34} {:>11} {:>11} {:>11}",
        "",
        "median [ns]",
        "mean [ns]",
        "p99 [ns]"
    );
    let rows = [
        ("arm", "arm IK, closed form"),
        ("arm_far", "arm IK, closed form, from far"),
        ("leg", "leg IK, closed form"),
        ("fk_momentum", "FK + CoM + momentum matrices"),
    ];
    for (key, label) in rows {
        if let Some(t) = r.timings.get(key) {
            w!(
                o,
                "{label:<34} {:>11.0} {:>11.0} {:>11.0}",
                t.median_ns,
                t.mean_ns,
                t.p99_ns
            );
        }
    }
    w!(
        o,
        "closed-form round trip: worst {:.1e} m, {:.1e} rad; {} failures",
        r.roundtrip_max_err_m,
        r.roundtrip_max_err_rad,
        r.analytic_failures
    );
    w!(o);
    w!(
        o,
        "arm IK, iterative (DLS)           median [ns]   worst error [m]   converged"
    );
    for (label, table) in [
        ("K_p = 0.1", &r.numeric_gain_0_1),
        ("K_p = 1  ", &r.numeric_gain_1),
    ] {
        for (n, p) in table {
            w!(
                o,
                "  {label}, {n:>3} iterations      {:>11.0}   {:>15.2e}   {:>7.1} %",
                p.time.median_ns,
                p.max_err_m,
                100.0 * p.converged
            );
        }
    }
    w!(
        o,
        "  K_p = 1, from far, max 100 it. {:>11.0}   {:>15.2e}   {:>7.1} %",
        r.numeric_far.time.median_ns,
        r.numeric_far.max_err_m,
        100.0 * r.numeric_far.converged
    );
    w!(
        o,
        "  (iterative runs start 0.05 rad per joint from the solution, unless from far: the zero posture)"
    );
    match (&r.numeric_same_accuracy, r.speedup_vs_numeric_same_accuracy) {
        (Some(name), Some(x)) => w!(
            o,
            "closed form is {x:.1}x faster than the fastest iterative IK that reaches 1e-9 m, 1e-9 rad on ≥ 95 % of targets ({name})"
        ),
        _ => w!(
            o,
            "no iterative configuration reached 1e-9 m on every target"
        ),
    }
    o
}
