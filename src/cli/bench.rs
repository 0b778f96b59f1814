//! `wbc bench …`: medians of the hot paths on this machine.

use std::collections::BTreeMap;
use std::hint::black_box;

use anyhow::Result;
use clap::Subcommand;
use serde::Serialize;
use wbc_model::RobotModel;
use wbc_model::ik::{arm, leg, numeric::NumericIk};
use wbc_player::bench::{self, NumericPoint, Timing};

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
    /// The workloads in full (median, mean, 99th percentile): `arm` starts within 0.1 rad of
    /// the solution (warm), `arm_cold` from the joint-range midpoints, `arm_far` from the zero
    /// posture, far from the solution, so the feasible-ψ sets are needed more often.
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
    /// The arm's stress categories from a cold start (a joint within 1e-9 rad of a limit, the
    /// elbow within 1e-9 rad of straight): the share solved to 1e-9 m and 1e-9 rad.
    arm_stress_solved: BTreeMap<&'static str, f64>,
    /// How far past a limit a joint may come out and be clamped onto it [rad].
    limit_tolerance_rad: f64,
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
    /// `--solver qp` at dt = 5 ms [ms] (no bound binds: the Riccati recursion).
    qp_5ms_ms: f64,
    /// `--solver qp` at dt = 5 ms with the approach and the preload cut to 0.1 s, where the
    /// ZMP bound binds (the interior-point method) [ms].
    qp_binding_5ms_ms: f64,
    /// Of that plan, in its median run: QP solves (the planner's pass on the cruise solves
    /// twice), and the QP's matrix building, solver setup and solving, summed [ms].
    qp_binding_solves: usize,
    qp_binding_build_ms: f64,
    qp_binding_setup_ms: f64,
    qp_binding_solve_ms: f64,
    /// The same split for the non-binding QP plan (Riccati: solving only) [ms].
    qp_5ms_solve_ms: f64,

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

/// `wbc bench play`'s result.
#[derive(Debug, Serialize)]
struct PlayBench {
    runs: usize,
    /// Simulated time per run [s].
    duration_s: f64,
    /// Median over the runs of the realtime factor.
    realtime_factor_median: f64,
    /// Smallest realtime factor seen.
    realtime_factor_min: f64,
    /// Medians over the runs of the per-run controller p50, p99 and max [µs].
    controller_us_p50: f64,
    controller_us_p99: f64,
    controller_us_max: f64,
    /// Median realtime factor of MuJoCo alone on the same scene for the same time (the
    /// servo targets held at the key frame, bare `mj_step`), interleaved with the plays.
    mujoco_realtime_factor_median: f64,
    /// The same through the plant's step (servo ramp, wrist sensors' mean, gyro).
    plant_realtime_factor_median: f64,
    /// MuJoCo replaying the play's own servo targets through the plant: the same run and the
    /// same contacts (the hands on the box), nothing else computed.
    replay_realtime_factor_median: f64,
    /// The play's over the replay's (what the loop costs on top of the same physics).
    ratio_to_replay: f64,
    /// The play's over MuJoCo's alone (1: the loop costs nothing).
    ratio_to_mujoco: f64,
    /// Medians over the runs of where a play's cycle went [µs per cycle]: reading sensors and
    /// references, the controller, clamping/sending/fall test/guard, the physics, the
    /// observers (statistics, progress).
    cycle_us: BTreeMap<&'static str, f64>,
    /// Whether any run fell (it should not).
    fell: bool,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_unstable_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// How many control periods a play and its baselines take turns by (about 10 ms of wall
/// clock each): long enough that a turn's cache refill costs nothing, short enough that the
/// machine's drift falls on all of them alike.
const INTERLEAVE_CYCLES: usize = 20;

fn play_bench(runs: usize) -> Result<PlayBench> {
    use wbc_player::sim::play::{PlayConfig, play};
    let bytes = wbc_compiler::bundled::push_box_10kg(0.005).to_bytes()?;
    let path = std::env::temp_dir().join(format!("wbc-bench-play-{}.mcap", std::process::id()));
    wbc_compiler::format::write_atomic(&path, &bytes)?;
    let open = || wbc_compiler::stream::ReferenceStream::open(&path);
    let r = (|| -> Result<_> {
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
        (0..runs)
            .map(|_| interleaved_play(&mut open()?, &targets))
            .collect::<Result<Vec<_>>>()
    })();
    let _ = std::fs::remove_file(&path);
    let runs_out = r?;
    let col = |f: &dyn Fn(&InterleavedRun) -> f64| median(runs_out.iter().map(f).collect());
    let play_rtf = col(&|r| r.play_rtf);
    let [bare, plant, replay] = [0, 1, 2].map(|i| col(&|r| r.baseline_rtf[i]));
    let mut cycle_us = BTreeMap::new();
    for k in ["sense", "control", "command", "physics", "observe"] {
        cycle_us.insert(k, col(&|r| r.cycle_us[k]));
    }
    let summary = |f: fn(&wbc_player::sim::play::PlaySummary) -> f64| {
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
        fell: runs_out.iter().any(|r| r.summary.fell),
    })
}

/// One play and its three baselines (held at the key frame by `mj_step`, the same through
/// the plant, the replay of `targets`), taking turns every [`INTERLEAVE_CYCLES`].
struct InterleavedRun {
    summary: wbc_player::sim::play::PlaySummary,
    /// The play's realtime factor, the baselines' turns taken out of its wall clock.
    play_rtf: f64,
    baseline_rtf: [f64; 3],
    cycle_us: BTreeMap<&'static str, f64>,
}

fn interleaved_play(
    stream: &mut wbc_compiler::stream::ReferenceStream,
    targets: &[Vec<f64>],
) -> Result<InterleavedRun> {
    use wbc_player::sim::bare::{Baseline, BaselineKind};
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
    let cfg = wbc_player::sim::play::PlayConfig::default();
    let played = wbc_player::sim::play::play(stream, &cfg, &mut |_, _| {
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
        return Err(e.into());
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

/// `wbc bench sweep` results.
#[derive(Debug, Serialize)]
struct SweepBench {
    runs: usize,
    /// Plays per sweep.
    plays: usize,
    /// Threads of the parallel runs (the machine's cores).
    jobs: usize,
    /// Median wall-clock time of a sweep on one thread [s].
    serial_s_median: f64,
    /// On `jobs` threads [s].
    parallel_s_median: f64,
    /// The one over the other.
    speedup: f64,
    /// Whether every run's table was the same.
    identical: bool,
}

fn sweep_bench(runs: usize) -> Result<SweepBench> {
    use wbc_player::sweep::{self, SweepOptions, SweepSpec};
    let dir = std::env::temp_dir().join(format!("wbc-bench-sweep-{}", std::process::id()));
    let spec = SweepSpec::from_text(
        "name = \"bench\"\ntasks = [\"push_box_10kg.toml\"]\n[axes]\n\
         mass_ratio = [0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0, \"inf\"]\nspeed_limit = [true, false]\n",
        "bench sweep",
        &write_bundled_task(&dir)?,
    )?;
    let jobs = wbc_player::sweep::cpus::usable_cpus();
    let (mut serial, mut parallel, mut tables) = (Vec::new(), Vec::new(), Vec::new());
    let result = (|| -> Result<()> {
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
fn write_bundled_task(dir: &std::path::Path) -> Result<std::path::PathBuf> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(
        dir.join("push_box_10kg.toml"),
        wbc_compiler::bundled::PUSH_BOX_10KG,
    )?;
    Ok(dir.to_path_buf())
}

/// The QP's times in the plan of median total QP time over `rounds` plans.
fn qp_split(
    spec: &wbc_compiler::task::TaskSpec,
    desc: &wbc_compiler::robot::RobotDescription,
    opts: &wbc_compiler::plan::PlanOptions,
    rounds: usize,
) -> wbc_compiler::qp::QpTimes {
    let mut runs: Vec<wbc_compiler::qp::QpTimes> = (0..rounds.max(1))
        .filter_map(|_| wbc_compiler::plan::plan_timed(spec, desc, opts).ok())
        .map(|(_, t)| t)
        .collect();
    let total = |t: &wbc_compiler::qp::QpTimes| t.build_s + t.setup_s + t.solve_s;
    runs.sort_by(|a, b| total(a).total_cmp(&total(b)));
    runs.get(runs.len() / 2).copied().unwrap_or_default()
}

fn compile_bench(rounds: usize) -> CompileBench {
    use wbc_compiler::options::{PlanOptions, Solver};
    let time_plan = |spec: &wbc_compiler::task::TaskSpec,
                     desc: &wbc_compiler::robot::RobotDescription,
                     opts: &PlanOptions| {
        let samples = wbc_compiler::plan::plan(spec, desc, opts).map_or(0, |t| t.samples.len());
        let t = bench::time_calls(&[()], rounds, |_| {
            black_box(wbc_compiler::plan::plan(spec, desc, opts)).ok();
        });
        (t.median_ns * 1e-6, samples)
    };
    let time = |dt: f64, solver: Solver| {
        let (spec, desc, mut opts) = wbc_compiler::bundled::push_box_10kg_plan_inputs(dt);
        opts.solver = solver;
        time_plan(&spec, &desc, &opts)
    };
    let (lq_5ms_ms, n5) = time(0.005, Solver::Lq);
    let (lq_1ms_ms, n1) = time(0.001, Solver::Lq);
    let (qp_5ms_ms, _) = time(0.005, Solver::Qp);
    // The force 0.1 s after the start: the CoM must brake hard, and the ZMP bound binds.
    let (mut spec, desc, mut opts) = wbc_compiler::bundled::push_box_10kg_plan_inputs(0.005);
    spec.phases.approach_s = 0.1;
    spec.object.t_max_s = 0.1;
    opts.solver = Solver::Qp;
    let (qp_binding_5ms_ms, _) = time_plan(&spec, &desc, &opts);
    let binding = qp_split(&spec, &desc, &opts, rounds);
    let plain = {
        let (spec, desc, mut opts) = wbc_compiler::bundled::push_box_10kg_plan_inputs(0.005);
        opts.solver = Solver::Qp;
        qp_split(&spec, &desc, &opts, rounds)
    };
    CompileBench {
        rounds,
        lq_5ms_ms,
        lq_1ms_ms,
        qp_5ms_ms,
        qp_binding_5ms_ms,
        qp_binding_solves: binding.solves,
        qp_binding_build_ms: binding.build_s * 1e3,
        qp_binding_setup_ms: binding.setup_s * 1e3,
        qp_binding_solve_ms: binding.solve_s * 1e3,
        qp_5ms_solve_ms: plain.solve_s * 1e3,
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
    /// The thesis's method on the kick (legs IK, 30 DoF moving), median per cycle [µs].
    analytic_us: f64,
    /// The Jacobian RMC on the kick at K_p = 0.1 (thesis), median per cycle, by max iterations [µs].
    jacobian_us: BTreeMap<usize, f64>,
    /// One cycle from half-sitting, by method.
    points: Vec<RmcPoint>,
    /// The kicking experiment (thesis §6.1), by method.
    kick: Vec<KickRow>,
}

/// One method's kick.
#[derive(Debug, Serialize)]
struct KickRow {
    method: String,
    /// The CoM feedback's gain K [1/s].
    com_gain_per_s: f64,
    /// Whether it feeds back against the sample the cycle ends at.
    com_against_next: bool,
    /// The Jacobian RMC at the thesis's K_p = 0.1: its iteration limit.
    #[serde(skip)]
    thesis_jacobian_iterations: Option<usize>,
    result: bench::KickResult,
}

/// The Jacobian RMC at the thesis's K_p = 0.1 with at most `n` iterations, the base's
/// rotation weighted 0.1.
fn jacobian_thesis(n: usize) -> bench::RmcMethod {
    bench::RmcMethod::Jacobian(wbc_player::rmc::jacobian::Options {
        max_iterations: n,
        gain: 0.1,
        base_rotation_weight: 0.1,
        ..Default::default()
    })
}

fn kick_rows() -> Vec<KickRow> {
    use wbc_player::rmc::{analytic, jacobian};
    let mut methods: Vec<(String, Option<usize>, bench::RmcMethod)> = vec![
        (
            "analytic (thesis)".into(),
            None,
            bench::RmcMethod::Analytic(analytic::Options::default()),
        ),
        (
            "analytic, limb Jacobians, 2 corrections".into(),
            None,
            bench::RmcMethod::Analytic(analytic::Options {
                momentum: analytic::MomentumSolve::LimbJacobians,
                refinements: 2,
                ..Default::default()
            }),
        ),
        (
            "analytic, limb Jacobians, 2 corrections, w_ω 0.1".into(),
            None,
            bench::RmcMethod::Analytic(analytic::Options {
                momentum: analytic::MomentumSolve::LimbJacobians,
                refinements: 2,
                base_rotation_weight: 0.1,
                ..Default::default()
            }),
        ),
    ];
    for n in [10, 50, 100] {
        methods.push((
            format!("Jacobian, K_p = 0.1, max {n} iterations, w_ω 0.1"),
            Some(n),
            jacobian_thesis(n),
        ));
    }
    methods.push((
        "Jacobian, K_p = 1, max 10 iterations, w_ω 0.1".into(),
        None,
        bench::RmcMethod::Jacobian(jacobian::Options {
            max_iterations: 10,
            gain: 1.0,
            base_rotation_weight: 0.1,
            ..Default::default()
        }),
    ));
    let player = bench::KickFeedback::PLAYER;
    let mut runs: Vec<_> = methods
        .into_iter()
        .map(|(name, iterations, m)| (name, iterations, m, player))
        .collect();
    // Table 6's accuracy: the thesis gives no K for Eq. (67). A deadbeat K = 1 / dt corrects
    // the whole CoM error of the RMC's own configuration in one cycle.
    let analytic = bench::RmcMethod::Analytic(analytic::Options::default());
    let deadbeat = bench::KickFeedback {
        gain_per_s: 200.0,
        ..player
    };
    runs.insert(
        1,
        (
            "analytic (thesis), CoM fed back against the cycle's end sample".into(),
            None,
            analytic,
            bench::KickFeedback {
                against_next: true,
                ..player
            },
        ),
    );
    runs.insert(
        2,
        (
            "analytic (thesis), K = 200 1/s (1 / dt)".into(),
            None,
            analytic,
            deadbeat,
        ),
    );
    runs.push((
        "Jacobian, K_p = 0.1, max 10 iterations, w_ω 0.1, without ξ_IK^ref".into(),
        None,
        jacobian_thesis(10),
        bench::KickFeedback {
            limb_feedforward: false,
            ..player
        },
    ));
    runs.push((
        "Jacobian, K_p = 0.1, max 10 iterations, w_ω 0.1, K = 200 1/s".into(),
        None,
        jacobian_thesis(10),
        deadbeat,
    ));
    runs.into_iter()
        .map(
            |(method, thesis_jacobian_iterations, m, feedback)| KickRow {
                method,
                com_gain_per_s: feedback.gain_per_s,
                com_against_next: feedback.against_next,
                thesis_jacobian_iterations,
                result: bench::kick_experiment(m, feedback),
            },
        )
        .collect()
}

/// What limits Table 6's CoM accuracy and Table 5's baseline, from the rows above (issue 16).
const TABLE_6_READING: &str = "\
Table 6, the CoM error of the thesis's method. The thesis gives no gain for Eq. (67). With
`wbc play`'s K = 20 1/s the feedback corrects a tenth of the error per 5 ms cycle, and the
momentum the closed-form step 2 leaves out (the limbs' IK velocities taken as given, about
20 % of a CoM translation) stays as an error of order v / K: up to 2.6 mm while the foot kicks.
Feeding back against the sample the cycle ends at (with the reference's own step as
feedforward) instead of the one it starts from changes nothing after 2 s; it halves the error in
y while the CoM shifts onto the stance foot (0.99 → 0.41 mm at 0–1 s), where the reference
moves fastest, and leaves x, where the kick's error is, as it was: the one-sample lag is not
what limits it. The gain is:
with K = 1 / dt = 200 1/s (deadbeat on the RMC's own CoM, which is kinematic, not measured,
so nothing noisy is amplified) the errors fall tenfold, to within 2× of the thesis's in seven
of the eight intervals and 0.26 mm at worst (y at 1–2 s: 19.2 µm against its 4.0 µm, the CoM
still settling onto the stance foot after the shift's preview control).
`wbc play`'s controller keeps K = 20 (`ControllerOptions::com_gain`): against MuJoCo K = 200
moved push_box_10kg's ZMP from its plan's by 12.9 mm at most instead of 13.7 mm.

Table 5, the Jacobian RMC's baseline. Algorithm 1 feeds the limbs' reference velocities
ξ_IK^ref forward and closes the error with K_p; without ξ_IK^ref (the row so named) each cycle's
whole step goes through K_p = 0.1, ten iterations close 65 % of it, and the swing foot lags by
up to 1.6 mm while it kicks. With it the lag is the linearisation's alone: 10 iterations keep
the swing foot within 2.1 µm in x and 9.7 µm in z (the thesis: 0.8 and 1.7 µm at worst), 50
within 20 nm and 95 nm (the thesis: 0.8 and 0.3 µm).
The thesis's \"100 iterations oscillate\" does not appear: the minimum-norm solve here is
damped (λ 1e-9) and the base's rotation weighted (w_ω 0.1).
";

/// The thesis's Tables 5 and 6 (max errors per 1-s interval) and its Fig. 13 remark.
const THESIS_KICK: &str = "\
Thesis (HRP-4, 5 ms cycle, its own model and solver settings), max error per interval:

| | swing foot x [nm] 0–1/1–2/2–3/3–4 s | swing foot y [nm] | swing foot z [nm] | CoM x [µm] | CoM y [µm] |
|---|---|---|---|---|---|
| analytical IK | 628.6 / 377.0 / 370.1 / 452.8 | 756.6 / 701.2 / 616.6 / 807.3 | 130.1 / 147.2 / 129.6 / 161.0 | 7.9 / 88.6 / 94.4 / 231.1 | 142.7 / 4.0 / 6.2 / 57.2 |
| numerical, 10 iterations | 805.6 / 583.2 / 172.9 / 797.9 | 1989.0 / 1130.6 / 1325.8 / 1175.4 | 1673.9 / 429.4 / 137.1 / 252.3 | 107.7 / 160.2 / 381.9 / 859.4 | 5248.0 / 1149.9 / 235.1 / 359.3 |
| numerical, 50 iterations | 144.6 / 597.1 / 144.3 / 789.3 | 344.5 / 1160.6 / 1282.8 / 1174.2 | 292.1 / 37.3 / 63.3 / 322.1 | 22.9 / 67.8 / 99.1 / 149.3 | 915.9 / 98.9 / 61.2 / 63.8 |
| numerical, 100 iterations | 60.7 / 599.2 / 128.7 / 1127.0 | 139.1 / 1164.7 / 1105.7 / 1631.9 | 118.6 / 37.5 / 100.4 / 366.6 | 11.1 / 67.9 / 117.9 / 302.0 | 372.6 / 98.9 / 80.8 / 271.7 |

The thesis's proposed method averaged about 0.3 ms per cycle on a 1.6 GHz Pentium M (Fig. 13),
with the same accuracy as 50 iterations of the original at about 1/30 of its time.
";

fn kick_markdown(rows: &[KickRow]) -> String {
    let mut o = String::new();
    w!(
        o,
        "# The kicking experiment (thesis §6.1, Tables 4–6, Fig. 13)"
    );
    w!(o);
    w!(
        o,
        "Regenerate: `wbc bench rmc --markdown docs/results/kick.md`. Kinematic: the RMC's own state"
    );
    w!(
        o,
        "(no physics), HRP-4 model of `models/hrp4.xml`, 5 ms cycle, task `tasks/kick.toml` (CoM onto"
    );
    w!(
        o,
        "the right foot 0–1 s, left foot up 0.08 m 1–2 s, back 0.12 m 2–3 s, forward to +0.20 m 3–4 s,"
    );
    w!(
        o,
        "then held, the hold not counted). Legs are IK joints; arms, chest and neck are free. P_ref = m (ξ_com^ref +"
    );
    w!(
        o,
        "K (c_ref − c)), P_z = m K (z_B,ref − z_B), K = 20 1/s unless the row says, L_ref = 0 (Eqs. 67–69),"
    );
    w!(
        o,
        "c_ref the sample the cycle starts from unless the row says. Errors: the swing sole and the CoM\nagainst the references of the sample the cycle ends at, max per 1-s interval."
    );
    w!(o);
    w!(
        o,
        "| method | cycle median [µs] | mean [µs] | swing foot x [nm] 0–1/1–2/2–3/3–4 s | swing foot y [nm] | swing foot z [nm] | CoM x [µm] | CoM y [µm] | failed cycles |"
    );
    w!(o, "|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        if r.result.diverged {
            w!(
                o,
                "| {} | {:.1} | {:.1} | diverged (> 5 cm off) | | | | | {} |",
                r.method,
                r.result.cycle.median_ns * 1e-3,
                r.result.cycle.mean_ns * 1e-3,
                r.result.failures
            );
            continue;
        }
        let f = |i: usize| {
            r.result
                .swing_foot_max_err_m
                .iter()
                .map(|e| format!("{:.1}", e[i] * 1e9))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let c = |i: usize| {
            r.result
                .com_max_err_m
                .iter()
                .map(|e| format!("{:.1}", e[i] * 1e6))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        w!(
            o,
            "| {} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} |",
            r.method,
            r.result.cycle.median_ns * 1e-3,
            r.result.cycle.mean_ns * 1e-3,
            f(0),
            f(1),
            f(2),
            c(0),
            c(1),
            r.result.failures
        );
    }
    w!(o);
    w!(
        o,
        "Reading: w_ω is the weight of the base's angular velocity in the minimum-norm momentum solve."
    );
    w!(
        o,
        "Unweighted (w_ω = 1), the solves that satisfy L = 0 exactly roll the waist while the CoM moves"
    );
    w!(
        o,
        "onto the stance foot, until a leg turns singular and the run diverges; w_ω = 0.1 lets the free"
    );
    w!(
        o,
        "arms and chest take the angular momentum instead. The thesis's analytic step 2 satisfies the"
    );
    w!(
        o,
        "momentum only approximately, so it does not roll the waist and needs no weight; its CoM error"
    );
    w!(
        o,
        "comes from that approximation (the CoM feedback catches it). The swing foot of the analytic"
    );
    w!(
        o,
        "methods is exact: closed-form IK puts it on its reference every cycle."
    );
    w!(o);
    w!(
        o,
        "The dynamic result, the kick played in MuJoCo by the RMC and by IK only (thesis Figs. 11–12,"
    );
    w!(
        o,
        "its ZMP deflection after the kick): [kick-play.md](kick-play.md), `wbc play --method`."
    );
    w!(o);
    o.push_str(TABLE_6_READING);
    w!(o);
    o.push_str(THESIS_KICK);
    o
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
    let kick = kick_rows();
    RmcBench {
        rounds,
        analytic_us: kick[0].result.cycle.median_ns * 1e-3,
        jacobian_us: kick
            .iter()
            .filter_map(|r| {
                Some((
                    r.thesis_jacobian_iterations?,
                    r.result.cycle.median_ns * 1e-3,
                ))
            })
            .collect(),
        points,
        kick,
    }
}

pub fn run(cmd: BenchCommand) -> Result<Outcome> {
    match cmd {
        BenchCommand::Rmc {
            rounds,
            markdown,
            json,
        } => {
            let r = rmc_bench(rounds);
            if let Some(path) = &markdown {
                wbc_compiler::format::write_atomic(path, kick_markdown(&r.kick).as_bytes())?;
            }
            if json {
                emit_json(&r)?
            } else {
                emit(&rmc_text(&r))?
            }
            Ok(Outcome::Success)
        }
        BenchCommand::Compile { rounds, json } => {
            let r = compile_bench(rounds);
            if json {
                emit_json(&r)?
            } else {
                emit(&compile_text(&r))?
            }
            Ok(Outcome::Success)
        }
        BenchCommand::Sweep { runs, json } => {
            let r = sweep_bench(runs)?;
            if json {
                emit_json(&r)?
            } else {
                let mut o = String::new();
                w!(
                    o,
                    "wbc sweep of push_box_10kg, {} plays, medians of {} runs each",
                    r.plays,
                    r.runs
                );
                w!(o, "  1 thread            {:.2} s", r.serial_s_median);
                w!(
                    o,
                    "  {} threads           {:.2} s",
                    r.jobs,
                    r.parallel_s_median
                );
                w!(o, "  speed-up            {:.2}×", r.speedup);
                w!(
                    o,
                    "  tables              {}",
                    if r.identical {
                        "identical"
                    } else {
                        "DIFFERENT"
                    }
                );
                emit(&o)?
            }
            Ok(if r.identical {
                Outcome::Success
            } else {
                Outcome::CheckFailed
            })
        }
        BenchCommand::Play { runs, json } => {
            let r = play_bench(runs)?;
            if json {
                emit_json(&r)?
            } else {
                emit(&play_text(&r))?
            }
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
            let r = ik(targets, rounds);
            if json {
                emit_json(&r)?
            } else {
                emit(&text(&r))?
            }
            Ok(Outcome::Success)
        }
    }
}

/// `wbc bench rmc` as text.
fn rmc_text(r: &RmcBench) -> String {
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
    w!(o);
    w!(
        o,
        "the kick (thesis §6.1), 900 cycles: median cycle, worst swing-foot and CoM errors"
    );
    for k in &r.kick {
        let foot = k
            .result
            .swing_foot_max_err_m
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(*b));
        let com = k
            .result
            .com_max_err_m
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(*b));
        if k.result.diverged {
            w!(
                o,
                "  {:<42} {:>8.2} µs   diverged (more than 5 cm off the references)",
                k.method,
                k.result.cycle.median_ns * 1e-3
            );
        } else {
            w!(
                o,
                "  {:<42} {:>8.2} µs   foot {:>9.3e} m   CoM {:>9.3e} m   failed {}",
                k.method,
                k.result.cycle.median_ns * 1e-3,
                foot,
                com,
                k.result.failures
            );
        }
    }
    o
}

/// `wbc bench compile` as text.
fn compile_text(r: &CompileBench) -> String {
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
    w!(
        o,
        "  QP, dt = 5 ms           {:>8.3} ms   (no bound binds: Riccati, {:.3} ms of it solving)",
        r.qp_5ms_ms,
        r.qp_5ms_solve_ms
    );
    w!(
        o,
        "  QP, dt = 5 ms, binding  {:>8.3} ms   (approach and preload 0.1 s: interior point)",
        r.qp_binding_5ms_ms
    );
    w!(
        o,
        "    of which the QP      {} solves: build {:.3} ms, solver setup {:.3} ms, solve {:.3} ms",
        r.qp_binding_solves,
        r.qp_binding_build_ms,
        r.qp_binding_setup_ms,
        r.qp_binding_solve_ms
    );
    w!(
        o,
        "peak memory               {}",
        r.peak_memory_mb
            .map_or("-".into(), |m| format!("{m:.1} MB"))
    );
    o
}

/// `wbc bench play` as text.
fn play_text(r: &PlayBench) -> String {
    let mut o = String::new();
    w!(
        o,
        "wbc play push_box_10kg (push_box scene, {:.1} s simulated), medians of {} runs",
        r.duration_s,
        r.runs
    );
    w!(
        o,
        "  realtime factor      {:.1}× (slowest run {:.1}×)",
        r.realtime_factor_median,
        r.realtime_factor_min
    );
    w!(
        o,
        "  MuJoCo alone         {:.1}× (the same scene and time, targets held; through the plant's step {:.1}×)",
        r.mujoco_realtime_factor_median,
        r.plant_realtime_factor_median
    );
    w!(o, "  play / MuJoCo alone  {:.2}", r.ratio_to_mujoco);
    w!(
        o,
        "  MuJoCo replaying     {:.1}× (the play's own targets: the same run and contacts); play / replay {:.2}",
        r.replay_realtime_factor_median,
        r.ratio_to_replay
    );
    let part = |k: &str| r.cycle_us.get(k).copied().unwrap_or(0.0);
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
        r.controller_us_p50,
        r.controller_us_p99,
        r.controller_us_max
    );
    if r.fell {
        w!(o, "  a run FELL");
    }
    o
}

fn ik(targets: usize, rounds: usize) -> IkBench {
    let model = RobotModel::hrp4();
    let (ga, gl) = wbc_model::workloads::hrp4_limbs(&model);
    let arms = wbc_model::workloads::arm_problems(&ga, targets, 0.1, 1);
    let legs = wbc_model::workloads::leg_problems(&gl, targets, 0.05, 2);
    let states = wbc_model::workloads::states(&model, targets, 3);

    // Warm: the start within 0.1 rad of the solution in every joint (a control cycle).
    let arm_t = bench::time_calls(&arms, rounds, |p| {
        black_box(arm::solve(
            &ga,
            &p.target,
            &p.start,
            arm::PsiPreference::Current,
        ))
        .ok();
    });
    // Cold: from the joint-range midpoints.
    let mid: [f64; 7] = std::array::from_fn(|i| 0.5 * (ga.lower[i] + ga.upper[i]));
    let arm_cold = bench::time_calls(&arms, rounds, |p| {
        black_box(arm::solve(
            &ga,
            &p.target,
            &mid,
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
    let stress = [
        ("near_limit", wbc_model::workloads::ArmStress::NearLimit),
        (
            "straight_elbow",
            wbc_model::workloads::ArmStress::StraightElbow,
        ),
    ]
    .map(|(name, kind)| {
        let problems = wbc_model::workloads::arm_stress_problems(&ga, targets, kind, 7);
        let solved = problems
            .iter()
            .filter(|p| {
                arm::solve(&ga, &p.target, &p.start, arm::PsiPreference::Current).is_ok_and(|s| {
                    let (dp, dr) = arm::forward(&ga, &s.q).error_to(&p.target);
                    dp < 1e-9 && dr < 1e-9
                })
            })
            .count();
        (name, solved as f64 / problems.len().max(1) as f64)
    });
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
            ("arm_cold", arm_cold),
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
        arm_stress_solved: stress.into_iter().collect(),
        limit_tolerance_rad: arm::LIMIT_TOLERANCE_RAD,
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
        ("arm", "arm IK, warm (within 0.1 rad)"),
        ("arm_cold", "arm IK, cold (range midpoints)"),
        ("arm_far", "arm IK, from the zero posture"),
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
    let share = |k: &str| 100.0 * r.arm_stress_solved.get(k).copied().unwrap_or(0.0);
    w!(
        o,
        "arm stress, cold: {:.1} % with a joint within 1e-9 rad of a limit, {:.1} % with the elbow within 1e-9 rad of straight (limit tolerance {:.0e} rad)",
        share("near_limit"),
        share("straight_elbow"),
        r.limit_tolerance_rad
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
