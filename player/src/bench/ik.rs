//! `wbc bench ik`: the closed-form limb IK of HRP-4's right arm (warm, cold, from the zero
//! posture) and right leg, whole-body FK with the momentum matrices of Eq. (1), and the
//! iterative (DLS) IK baseline at 10/50/100 iterations; medians per call, and how accurate each
//! ends.

use std::collections::BTreeMap;
use std::hint::black_box;

use wbc_model::ik::{arm, leg, numeric, numeric::NumericIk};
use wbc_model::kinematics::{KinematicsData, Momentum, forward_kinematics, momentum_matrices};
use wbc_model::workloads::Problem;
use wbc_model::{RobotModel, RobotState};

use super::stats::{Timing, time_calls};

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

/// `wbc bench ik` results. Times in nanoseconds per call, errors in metres and radians.
#[derive(Debug, serde::Serialize)]
pub struct IkBench {
    /// Targets per workload.
    pub targets: usize,
    /// Timed passes over the targets.
    pub rounds: usize,
    /// Closed-form arm IK, starting from angles near the solution (a control cycle), median [ns].
    pub arm_analytic_ns: f64,
    /// Closed-form leg IK, median [ns].
    pub leg_analytic_ns: f64,
    /// Whole-body FK, CoM, subtree inertias and the momentum matrices of Eq. (1), median [ns].
    pub fk_momentum_ns: f64,
    /// The workloads in full (median, mean, 99th percentile): `arm` starts within 0.1 rad of
    /// the solution (warm), `arm_cold` from the joint-range midpoints, `arm_far` from the zero
    /// posture, far from the solution, so the feasible-ψ sets are needed more often.
    pub timings: BTreeMap<&'static str, Timing>,
    /// Iterative IK with the thesis's gain K_p = 0.1, by iteration count [ns].
    pub numeric_ns: BTreeMap<usize, f64>,
    /// Its worst final position error, by iteration count [m].
    pub numeric_max_err_m: BTreeMap<usize, f64>,
    /// The same with K_p = 0.1 in full, and with full Gauss–Newton steps (K_p = 1).
    pub numeric_gain_0_1: BTreeMap<usize, NumericPoint>,
    pub numeric_gain_1: BTreeMap<usize, NumericPoint>,
    /// K_p = 1, at most 100 iterations, from the zero posture (compare `timings.arm_far`).
    pub numeric_far: NumericPoint,
    /// Worst FK(IK(x)) error of the closed-form solvers [m] and [rad].
    pub roundtrip_max_err_m: f64,
    pub roundtrip_max_err_rad: f64,
    /// Targets the closed-form solvers failed on.
    pub analytic_failures: usize,
    /// The arm's stress categories from a cold start (a joint within 1e-9 rad of a limit, the
    /// elbow within 1e-9 rad of straight): the share solved to 1e-9 m and 1e-9 rad.
    pub arm_stress_solved: BTreeMap<&'static str, f64>,
    /// How far past a limit a joint may come out and be clamped onto it [rad].
    pub limit_tolerance_rad: f64,
    /// The fastest iterative configuration that reaches the closed form's accuracy (1e-9 m and
    /// 1e-9 rad) on at least 95 % of the targets, if any.
    pub numeric_same_accuracy: Option<String>,
    /// Its median time over the closed-form arm IK's.
    pub speedup_vs_numeric_same_accuracy: Option<f64>,
}

const ITERATIONS: [usize; 3] = [10, 50, 100];

/// Runs `wbc bench ik`: the closed-form arm IK warm, cold and from the zero posture, the leg IK,
/// whole-body FK + momentum matrices, the arm stress categories, and the iterative baseline.
pub fn ik_bench(targets: usize, rounds: usize) -> IkBench {
    let model = RobotModel::hrp4();
    let (ga, gl) = wbc_model::workloads::hrp4_limbs(&model);
    let arms = wbc_model::workloads::arm_problems(&ga, targets, 0.1, 1);
    let legs = wbc_model::workloads::leg_problems(&gl, targets, 0.05, 2);
    let states = wbc_model::workloads::states(&model, targets, 3);

    // Warm: the start within 0.1 rad of the solution in every joint (a control cycle).
    let arm_t = time_calls(&arms, rounds, |p| {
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
    let arm_cold = time_calls(&arms, rounds, |p| {
        black_box(arm::solve(
            &ga,
            &p.target,
            &mid,
            arm::PsiPreference::Current,
        ))
        .ok();
    });
    let zero = [0.0; 7];
    let arm_far = time_calls(&arms, rounds, |p| {
        black_box(arm::solve(
            &ga,
            &p.target,
            &zero,
            arm::PsiPreference::Current,
        ))
        .ok();
    });
    let leg_t = time_calls(&legs, rounds, |p| {
        black_box(leg::solve(&gl, &p.target)).ok();
    });
    let fk_t = fk_momentum(&model, &states, rounds);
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
        analytic_roundtrip(&ga, &arms, &gl, &legs);

    // The iterative baseline is slower: time it on a subset so the run stays short.
    let subset = &arms[..arms.len().min(500)];
    let point = |gain: f64, n: usize| {
        let p = NumericIk {
            max_iterations: n,
            gain,
            ..Default::default()
        };
        numeric_point(&ga, subset, &p, None, rounds.min(11))
    };
    let numeric_gain_0_1: BTreeMap<usize, NumericPoint> =
        ITERATIONS.iter().map(|&n| (n, point(0.1, n))).collect();
    let numeric_gain_1: BTreeMap<usize, NumericPoint> =
        ITERATIONS.iter().map(|&n| (n, point(1.0, n))).collect();
    let numeric_far = numeric_point(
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

impl IkBench {
    /// `wbc bench ik` as text.
    pub fn text(&self) -> String {
        let mut o = String::new();
        w!(
            o,
            "HRP-4 right limbs, {} targets x {} passes, each call timed",
            self.targets,
            self.rounds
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
            if let Some(t) = self.timings.get(key) {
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
            self.roundtrip_max_err_m,
            self.roundtrip_max_err_rad,
            self.analytic_failures
        );
        let share = |k: &str| 100.0 * self.arm_stress_solved.get(k).copied().unwrap_or(0.0);
        w!(
            o,
            "arm stress, cold: {:.1} % with a joint within 1e-9 rad of a limit, {:.1} % with the elbow within 1e-9 rad of straight (limit tolerance {:.0e} rad)",
            share("near_limit"),
            share("straight_elbow"),
            self.limit_tolerance_rad
        );
        w!(o);
        w!(
            o,
            "arm IK, iterative (DLS)           median [ns]   worst error [m]   converged"
        );
        for (label, table) in [
            ("K_p = 0.1", &self.numeric_gain_0_1),
            ("K_p = 1  ", &self.numeric_gain_1),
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
            self.numeric_far.time.median_ns,
            self.numeric_far.max_err_m,
            100.0 * self.numeric_far.converged
        );
        w!(
            o,
            "  (iterative runs start 0.05 rad per joint from the solution, unless from far: the zero posture)"
        );
        match (
            &self.numeric_same_accuracy,
            self.speedup_vs_numeric_same_accuracy,
        ) {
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
}
