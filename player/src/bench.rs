//! Workloads and a timing harness for `wbc bench` and the criterion benches: the closed-form
//! limb IK, the iterative baseline, and whole-body FK with the momentum matrices.
//!
//! Timing: each workload runs over a fixed set of seeded targets, every call timed on its own
//! (less the clock's own cost), several passes; medians, means and 99th percentiles per call.

use std::hint::black_box;
use std::time::Instant;

use crate::control::foot_pose;
use wbc_model::ik::{Pose, arm, leg, numeric};
use wbc_model::kinematics::{KinematicsData, Momentum, forward_kinematics, momentum_matrices};
use wbc_model::workloads::Problem;
use wbc_model::{RobotModel, RobotState};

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

/// One numeric-IK configuration's outcome.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct NumericPoint {
    /// Time per solve.
    pub time: Timing,
    /// Worst final position error over the targets [m].
    pub max_err_m: f64,
    /// Worst final orientation error [rad].
    pub max_err_rad: f64,
    /// Share of targets that reached the tolerance.
    pub converged: f64,
}

/// Times the numeric IK on the arm problems and measures where it ends.
///
/// Each solve starts from the problem's start angles, or from `from` for all when given.
pub fn numeric_point(
    g: &arm::ArmGeometry,
    problems: &[Problem<7>],
    p: &numeric::NumericIk,
    from: Option<&[f64; 7]>,
    rounds: usize,
) -> NumericPoint {
    let time = time_calls(problems, rounds, |pr| {
        black_box(numeric::solve(g, &pr.target, from.unwrap_or(&pr.start), p));
    });
    let (mut ep, mut er, mut ok) = (0.0f64, 0.0f64, 0usize);
    for pr in problems {
        let r = numeric::solve(g, &pr.target, from.unwrap_or(&pr.start), p);
        let (a, b) = pr.target.error_to(&arm::forward(g, &r.q));
        ep = ep.max(a);
        er = er.max(b);
        ok += usize::from(r.converged);
    }
    NumericPoint {
        time,
        max_err_m: ep,
        max_err_rad: er,
        converged: ok as f64 / problems.len().max(1) as f64,
    }
}

/// Worst FK(IK(x)) error of the closed-form solvers over the problems: (m, rad, failures).
pub fn analytic_roundtrip(
    ga: &arm::ArmGeometry,
    arms: &[Problem<7>],
    gl: &leg::LegGeometry,
    legs: &[Problem<6>],
) -> (f64, f64, usize) {
    let (mut ep, mut er, mut failed) = (0.0f64, 0.0f64, 0);
    for pr in arms {
        match arm::solve(ga, &pr.target, &pr.start, arm::PsiPreference::Current) {
            Ok(s) => {
                let (a, b) = pr.target.error_to(&arm::forward(ga, &s.q));
                ep = ep.max(a);
                er = er.max(b);
            }
            Err(_) => failed += 1,
        }
    }
    for pr in legs {
        match leg::solve(gl, &pr.target) {
            Ok(q) => {
                let (a, b) = pr.target.error_to(&leg::forward(gl, &q));
                ep = ep.max(a);
                er = er.max(b);
            }
            Err(_) => failed += 1,
        }
    }
    (ep, er, failed)
}

/// Whole-body FK plus momentum matrices, once per state.
pub fn fk_momentum(model: &RobotModel, states: &[RobotState], rounds: usize) -> Timing {
    let mut data = KinematicsData::new(model);
    let mut mom = Momentum::new(model);
    time_calls(states, rounds, |s| {
        forward_kinematics(model, s, &mut data);
        momentum_matrices(model, &data, &mut mom);
        black_box(&mom);
    })
}

/// One RMC workload: HRP-4 in half-sitting, the CoM moving at 0.05 m/s forward and 0.03 m/s
/// sideways with the feet (and, when `arms_ik`, the hands) held: (model, RMC split, start, targets).
pub fn rmc_inputs(
    arms_ik: bool,
) -> (
    RobotModel,
    crate::rmc::RmcModel,
    RobotState,
    crate::rmc::Targets,
) {
    let model = RobotModel::hrp4();
    let rmc = crate::rmc::RmcModel::new(&model, arms_ik).expect("HRP-4 limbs");
    let key = model.keyframe("half_sitting").expect("half_sitting");
    let start = RobotState::from_qpos(&model, &key.qpos).expect("key frame qpos");
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &start, &mut kin);
    let pose = |n: &str| {
        let (pos, rot) =
            wbc_model::kinematics::site_pose(&model, &kin, model.site_id(n).expect("site"));
        Pose { pos, rot }
    };
    let v = nalgebra::Vector3::new(0.05, -0.03, 0.0);
    let targets = crate::rmc::Targets {
        com_velocity: v,
        momentum: crate::rmc::MomentumTarget::from_com_velocity(model.mass, v),
        feet: [pose("r_sole"), pose("l_sole")],
        hands: [pose("r_hand"), pose("l_hand")],
        limb_velocity: None,
    };
    (model, rmc, start, targets)
}

/// [P; L] of the step from `before` to `after` over `dt` with base twist `twist`, by the
/// momentum matrices of Eq. (1) at `before` ([kg m/s], [kg m²/s]).
pub fn step_momentum(
    model: &RobotModel,
    before: &RobotState,
    after: &RobotState,
    twist: &nalgebra::Vector6<f64>,
    dt: f64,
) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>) {
    let mut kin = KinematicsData::new(model);
    let mut mom = Momentum::new(model);
    forward_kinematics(model, before, &mut kin);
    momentum_matrices(model, &kin, &mut mom);
    let (v, w) = (
        twist.fixed_rows::<3>(0).into_owned(),
        twist.fixed_rows::<3>(3).into_owned(),
    );
    let mut p = mom.mass * v - mom.mass * wbc_model::kinematics::skew(&mom.r_b_to_c) * w;
    let mut l = mom.inertia * w;
    for j in 0..model.nq() {
        let qd = (after.q[j] - before.q[j]) / dt;
        p += mom.m_theta.column(j) * qd;
        l += mom.h_theta.column(j) * qd;
    }
    (p, l)
}

/// Which RMC runs the kick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RmcMethod {
    /// Closed-form IK, [`crate::rmc::analytic`].
    Analytic(crate::rmc::analytic::Options),
    /// Jacobians, [`crate::rmc::jacobian`].
    Jacobian(crate::rmc::jacobian::Options),
}

/// The kicking experiment's outcome for one method (thesis Tables 5–6, Fig. 13).
#[derive(Debug, Clone, serde::Serialize)]
pub struct KickResult {
    /// Cycle time: median, mean, 99th percentile.
    pub cycle: Timing,
    /// Max |error| of the swing foot position per 1-s interval (0–1, 1–2, 2–3, 3–4 s), x, y, z [m].
    pub swing_foot_max_err_m: [[f64; 3]; 4],
    /// Max |error| of the CoM position per interval, x, y [m].
    pub com_max_err_m: [[f64; 2]; 4],
    /// Cycles that failed (non-finite, held still).
    pub failures: usize,
    /// Whether the run left the references by more than 5 cm (the solve went unstable).
    pub diverged: bool,
}

/// The CoM feedback of the kick experiment, P_ref = m (ξ_com^ref + K (c_ref − c)) (Eq. 67 with a
/// feedforward term).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KickFeedback {
    /// K [1/s]. The thesis gives none for Eq. (67); `wbc play`'s controller uses 20.
    pub gain_per_s: f64,
    /// c_ref is the sample the cycle ends at (and ξ_com^ref the reference's step over the
    /// cycle), instead of the one it starts from.
    pub against_next: bool,
    /// The feet's reference twists over the cycle (ξ_IK^ref of Algorithm 1) go to the
    /// Jacobian RMC as feedforward; without, its iterations close each cycle's step by the
    /// gain alone.
    pub limb_feedforward: bool,
}

impl KickFeedback {
    /// `wbc play`'s controller: K = 20 1/s against the cycle's first sample.
    pub const PLAYER: Self = Self {
        gain_per_s: 20.0,
        against_next: false,
        limb_feedforward: true,
    };
}

/// Runs the kick task (thesis §6.1, Table 4) kinematically with `method`: legs as IK joints,
/// arms, chest and neck free; P_ref = m (ξ_com^ref + K (c_ref − c)) in x, y and
/// P_z = m K (z_B,ref − z_B) (Eqs. 67–68 with a feedforward term, `feedback`), L_ref = 0.
pub fn kick_experiment(method: RmcMethod, feedback: KickFeedback) -> KickResult {
    let task = wbc_compiler::TaskSource::from_text(
        wbc_compiler::bundled::KICK,
        "kick.toml",
        std::path::Path::new("."),
    );
    let compiled = wbc_compiler::compile(&task, &wbc_compiler::CompileOptions::default())
        .expect("the bundled kick task compiles");
    let wbc_compiler::compile::Plan::Kick { spec, traj } = compiled.plan else {
        unreachable!("kick.toml is a kick task")
    };
    let model = RobotModel::hrp4();
    let rmc = crate::rmc::RmcModel::new(&model, false).expect("HRP-4 limbs");
    let key = model.keyframe(&spec.initial_key).expect("key frame");
    let mut state = RobotState::from_qpos(&model, &key.qpos).expect("qpos");
    let mut aw = crate::rmc::analytic::Workspace::new(&model, &rmc);
    let mut jw = crate::rmc::jacobian::Workspace::new(&model, &rmc);
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &state, &mut kin);
    let hands = ["r_hand", "l_hand"].map(|n| {
        let (pos, rot) =
            wbc_model::kinematics::site_pose(&model, &kin, model.site_id(n).expect("hand"));
        Pose { pos, rot }
    });
    let z_base_ref = state.base_pos.z;
    let (dt, k_fb, look) = (traj.dt, feedback.gain_per_s, feedback.against_next);
    let swing = match spec.kick.stance_foot {
        wbc_compiler::kick::Foot::Right => 1,
        wbc_compiler::kick::Foot::Left => 0,
    };
    let sole_site = model
        .site_id(if swing == 0 { "r_sole" } else { "l_sole" })
        .expect("sole");
    let mut times = Vec::with_capacity(traj.samples.len());
    let mut foot_err = [[0.0f64; 3]; 4];
    let mut com_err = [[0.0f64; 2]; 4];
    let mut failures = 0;
    // Tables 5–6 cover the four 1-s intervals up to the kick's end (not the hold after it).
    let end = traj
        .phases
        .iter()
        .find(|p| p.name == "kick")
        .map_or(f64::INFINITY, |p| p.end);
    for k in 0..traj.samples.len() - 1 {
        let (now, next) = (&traj.samples[k], &traj.samples[k + 1]);
        if next.t > end + 1e-9 {
            break;
        }
        let com = kin.com();
        let (c_now, c_next) = (
            nalgebra::Vector3::from(now.com.pos),
            nalgebra::Vector3::from(next.com.pos),
        );
        // The feedback against the sample the cycle ends at, with the reference's own step
        // as feedforward; or against the sample it starts from, with its velocity.
        let (c_ref, v_ref) = if look {
            (c_next, (c_next - c_now) / dt)
        } else {
            (c_now, nalgebra::Vector3::from(now.com.vel))
        };
        let p = (v_ref + (c_ref - com) * k_fb) * model.mass;
        let targets = crate::rmc::Targets {
            com_velocity: v_ref,
            momentum: crate::rmc::MomentumTarget {
                p: nalgebra::Vector3::new(
                    p.x,
                    p.y,
                    model.mass * k_fb * (z_base_ref - state.base_pos.z),
                ),
                l: nalgebra::Vector3::zeros(),
            },
            feet: next.feet.map(|f| foot_pose(&f)),
            hands,
            limb_velocity: feedback.limb_feedforward.then(|| {
                let foot = |i: usize| {
                    crate::rmc::twist_between(
                        &foot_pose(&now.feet[i]),
                        &foot_pose(&next.feet[i]),
                        dt,
                    )
                };
                [
                    foot(0),
                    foot(1),
                    nalgebra::Vector6::zeros(),
                    nalgebra::Vector6::zeros(),
                ]
            }),
        };
        let t0 = Instant::now();
        let ok = match method {
            RmcMethod::Analytic(o) => {
                crate::rmc::analytic::step(&model, &rmc, &mut aw, &mut state, &targets, dt, &o)
                    .is_ok()
            }
            RmcMethod::Jacobian(o) => {
                crate::rmc::jacobian::step(&model, &rmc, &mut jw, &mut state, &targets, dt, &o)
                    .is_ok()
            }
        };
        times.push(t0.elapsed().as_nanos() as f64);
        failures += usize::from(!ok);
        forward_kinematics(&model, &state, &mut kin);
        let interval = ((next.t - 1e-9).max(0.0) as usize).min(3);
        let (foot, _) = wbc_model::kinematics::site_pose(&model, &kin, sole_site);
        for i in 0..3 {
            foot_err[interval][i] =
                foot_err[interval][i].max((foot[i] - next.feet[swing].pos[i]).abs());
        }
        let com = kin.com();
        for i in 0..2 {
            com_err[interval][i] = com_err[interval][i].max((com[i] - next.com.pos[i]).abs());
        }
    }
    times.sort_unstable_by(f64::total_cmp);
    let n = times.len().max(1);
    KickResult {
        cycle: Timing {
            median_ns: times[n / 2],
            mean_ns: times.iter().sum::<f64>() / n as f64,
            p99_ns: times[(n * 99 / 100).min(n - 1)],
        },
        diverged: foot_err
            .iter()
            .flatten()
            .chain(com_err.iter().flatten())
            .any(|e| e.is_nan() || *e >= 0.05),
        swing_foot_max_err_m: foot_err,
        com_max_err_m: com_err,
        failures,
    }
}
