//! `wbc bench rmc`: one RMC cycle with closed-form IK (the thesis's method and the
//! limb-Jacobian momentum solve with corrections) from half-sitting, for pushing (legs and arms
//! IK) and kicking (legs IK, arms free): median time and the CoM-velocity and angular-momentum
//! errors it leaves; and the kicking experiment by every method ([`super::kick`]).

use std::collections::BTreeMap;
use std::hint::black_box;

use wbc_model::ik::Pose;
use wbc_model::kinematics::{KinematicsData, Momentum, forward_kinematics, momentum_matrices};
use wbc_model::{RobotModel, RobotState};

use super::kick::{KickRow, kick_rows};
use super::stats::time_calls;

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

/// One RMC configuration's outcome.
#[derive(Debug, serde::Serialize)]
pub struct RmcPoint {
    /// `push` (legs and arms IK, chest and neck free) or `kick` (legs IK, arms, chest, neck free).
    pub split: &'static str,
    /// `thesis` or `limb_jacobians`.
    pub momentum: &'static str,
    /// Corrections of steps 2–3.
    pub refinements: usize,
    /// Median time per cycle [µs].
    pub cycle_us: f64,
    /// |v_CoM − ξ_com^ref| after one cycle [m/s].
    pub com_velocity_error_m_s: f64,
    /// |L| produced, the target being 0 [kg m²/s].
    pub angular_momentum: f64,
}

/// `wbc bench rmc` results.
#[derive(Debug, serde::Serialize)]
pub struct RmcBench {
    /// Timed cycles per configuration.
    pub rounds: usize,
    /// The thesis's method on the kick (legs IK, 30 DoF moving), median per cycle [µs].
    pub analytic_us: f64,
    /// The Jacobian RMC on the kick at K_p = 0.1 (thesis), median per cycle, by max iterations [µs].
    pub jacobian_us: BTreeMap<usize, f64>,
    /// One cycle from half-sitting, by method.
    pub points: Vec<RmcPoint>,
    /// The kicking experiment (thesis §6.1), by method.
    pub kick: Vec<KickRow>,
}

/// Runs `wbc bench rmc`: [`RmcBench::points`] over `rounds` timed cycles each, then the kick
/// ([`kick_rows`]).
pub fn rmc_bench(rounds: usize) -> RmcBench {
    use crate::rmc::analytic::{self, MomentumSolve, Options};
    let mut points = Vec::new();
    for (arms_ik, split) in [(true, "push"), (false, "kick")] {
        let (model, rmc, start, targets) = rmc_inputs(arms_ik);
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
            let t = time_calls(&[()], rounds, |_| {
                state.clone_from(&start);
                black_box(analytic::step(
                    &model, &rmc, &mut work, &mut state, &targets, 0.005, &opts,
                ))
                .ok();
            });
            state.clone_from(&start);
            let r = analytic::step(&model, &rmc, &mut work, &mut state, &targets, 0.005, &opts)
                .unwrap_or_default();
            let (p, l) = step_momentum(&model, &start, &state, &r.base_twist, 0.005);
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

impl RmcBench {
    /// `wbc bench rmc` as text.
    pub fn text(&self) -> String {
        let mut o = String::new();
        w!(
            o,
            "one RMC cycle (dt = 5 ms), HRP-4 from half-sitting, CoM at (0.05, -0.03, 0) m/s, median of {} cycles",
            self.rounds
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
        for p in &self.points {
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
        for k in &self.kick {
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
}
