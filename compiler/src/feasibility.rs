//! Whole-body kinematic feasibility of a plan, sample by sample, with the closed-form IK the
//! player runs (thesis Eqs. 14–53): the legs from the planned CoM to the stance's soles, the
//! arms from the leaning torso to the planned hand poses. A plan whose limbs cannot follow it
//! is refused at compile time with the limb, the joint, the time and the amount, instead of
//! falling in play (a torso that leans into the box folds the arms to their elbow limit; the
//! RMC then has no solution and the robot lunges).
//!
//! The whole-body posture is the player's at the start: the base carried with the planned CoM
//! (the limbs' motion shifts the CoM a little more, which the margin on the joint limits
//! covers), the chest and neck as in the key frame.

use nalgebra::{Quaternion, UnitQuaternion, Vector2, Vector3};
use wbc_model::ik::{IkError, Pose, Side, arm, leg};
use wbc_model::kinematics::{KinematicsData, forward_kinematics, link_pose, site_pose};
use wbc_model::{RobotModel, RobotState};

use crate::trajectory::{Sample, Trajectory};

/// How far a limb may miss its target with its joints within their ranges [m], [rad]: the
/// player's IK takes the nearest pose, and its CoM feedback and the arms' compliance absorb a
/// few millimetres.
pub const REACH_TOLERANCE_M: f64 = 0.01;
/// See [`REACH_TOLERANCE_M`].
pub const REACH_TOLERANCE_RAD: f64 = 0.09;
/// A joint may need this many times its velocity limit for a sample [1]: the player limits
/// the speed itself and a blip is harmless; a jump of many times the limit is an arm that
/// folds through its reach (measured: the falling plans need 5–30× at a shoulder or elbow).
pub const SPEED_TOLERANCE: f64 = 3.0;

/// Where a plan asks a limb for what it cannot do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{limb} at {t_s:.3} s: {what}")]
pub struct Infeasible {
    /// Trajectory time [s].
    pub t_s: f64,
    /// `right arm`, `left leg`, …
    pub limb: &'static str,
    /// What it cannot do, with the amount.
    pub what: String,
}

fn limb_name(side: Side, arm: bool) -> &'static str {
    match (side, arm) {
        (Side::Right, true) => "right arm",
        (Side::Left, true) => "left arm",
        (Side::Right, false) => "right leg",
        (Side::Left, false) => "left leg",
    }
}

/// The limbs' geometry and the posture the plan starts from.
struct Body {
    arms: [arm::ArmGeometry; 2],
    legs: [leg::LegGeometry; 2],
    key: RobotState,
    com0: Vector3<f64>,
    soles: [Pose; 2],
}

impl Body {
    fn new(model: &RobotModel, key: &str, feet: [Vector2<f64>; 2]) -> Option<Self> {
        let k = model.keyframe(key)?;
        let key = RobotState::from_qpos(model, &k.qpos)?;
        let mut kin = KinematicsData::new(model);
        forward_kinematics(model, &key, &mut kin);
        let sole = |n: &str, f: Vector2<f64>| {
            let (p, r) = site_pose(model, &kin, model.site_id(n)?);
            Some(Pose {
                pos: Vector3::new(f.x, f.y, p.z),
                rot: r,
            })
        };
        Some(Self {
            arms: [
                arm::ArmGeometry::from_model(model, Side::Right).ok()?,
                arm::ArmGeometry::from_model(model, Side::Left).ok()?,
            ],
            legs: [
                leg::LegGeometry::from_model(model, Side::Right).ok()?,
                leg::LegGeometry::from_model(model, Side::Left).ok()?,
            ],
            com0: kin.com(),
            soles: [sole("r_sole", feet[0])?, sole("l_sole", feet[1])?],
            key,
        })
    }
}

/// Why a limb's IK failed, in words.
fn ik_failure(model: &RobotModel, e: &IkError) -> String {
    match e {
        IkError::OutOfReach { beyond_m } => {
            format!("its target is {:.3} m out of reach", beyond_m)
        }
        IkError::JointLimits {
            joint,
            angle_rad,
            lower,
            upper,
        } => {
            let past = if angle_rad < lower {
                lower - angle_rad
            } else {
                angle_rad - upper
            };
            format!(
                "{} would need {angle_rad:.3} rad, {past:.3} rad past its range [{lower:.3}, {upper:.3}] rad",
                model.joints[*joint].name
            )
        }
        IkError::NonFinite => "its target is not finite".into(),
    }
}

/// A limb's joints' speeds since the last sample `dt` [s] ago against their velocity limits
/// (with [`SPEED_TOLERANCE`]: the player limits the speed itself, a blip is harmless).
fn check_speed(
    model: &RobotModel,
    joints: &[usize],
    q: &[f64],
    previous: &[f64],
    dt: f64,
) -> Result<(), String> {
    for (i, &j) in joints.iter().enumerate() {
        let jt = &model.joints[j];
        let v = (q[i] - previous[j]).abs() / dt;
        if v > SPEED_TOLERANCE * jt.velocity_limit {
            return Err(format!(
                "{} would move at {v:.2} rad/s, beyond its {:.2} rad/s",
                jt.name, jt.velocity_limit
            ));
        }
    }
    Ok(())
}

/// Whether joint `j` sits at one of its limits at `q` [rad].
fn at_limit(model: &RobotModel, j: usize, q: f64) -> bool {
    let jt = &model.joints[j];
    (q - jt.lower).abs() < 1e-9 || (q - jt.upper).abs() < 1e-9
}

/// The nearest pose the limb reaches within its joint ranges misses the target by `e_p` [m]
/// and `e_r` [rad]: which joints hold it back.
fn miss(model: &RobotModel, joints: &[usize], q: &[f64], e_p: f64, e_r: f64) -> String {
    let at_limit: Vec<String> = joints
        .iter()
        .zip(q)
        .filter(|(j, q)| at_limit(model, **j, **q))
        .map(|(j, q)| format!("{} at {q:.3} rad", model.joints[*j].name))
        .collect();
    format!(
        "its target is {:.1} mm and {:.1}° from where it reaches{}",
        e_p * 1e3,
        e_r.to_degrees(),
        if at_limit.is_empty() {
            String::new()
        } else {
            format!(" ({} at a limit)", at_limit.join(", "))
        }
    )
}

/// Checks every sample of `traj` for the robot of `model` starting from key frame `key`, the
/// soles at `feet` (x, y) [m]. The first sample that a limb cannot follow is the error.
pub fn check(
    model: &RobotModel,
    key: &str,
    feet: [Vector2<f64>; 2],
    traj: &Trajectory,
) -> Result<(), Infeasible> {
    check_samples(model, key, feet, &traj.samples, traj.dt)
}

/// [`check`] on samples `dt` [s] apart.
pub fn check_samples(
    model: &RobotModel,
    key: &str,
    feet: [Vector2<f64>; 2],
    samples: &[Sample],
    dt: f64,
) -> Result<(), Infeasible> {
    let Some(body) = Body::new(model, key, feet) else {
        return Ok(()); // a model without HRP-4's limbs is described elsewhere
    };
    let mut state = body.key.clone();
    let mut previous = state.q.clone();
    for (k, s) in samples.iter().enumerate() {
        let fail = |limb, what| Infeasible {
            t_s: s.t,
            limb,
            what,
        };
        state.base_pos = body.key.base_pos + (Vector3::from(s.com.pos) - body.com0);
        let inv = Pose {
            pos: state.base_pos,
            rot: state.base_rot,
        }
        .inverse();
        for (g, sole) in body.legs.iter().zip(&body.soles) {
            let limb = limb_name(g.side, false);
            let target = inv.compose(sole);
            let sol =
                leg::solve_nearest(g, &target).map_err(|e| fail(limb, ik_failure(model, &e)))?;
            let (e_p, e_r) = target.error_to(&leg::forward(g, &sol.q));
            if e_p > REACH_TOLERANCE_M || e_r > REACH_TOLERANCE_RAD {
                return Err(fail(
                    limb,
                    miss(model, g.joints.as_slice(), &sol.q, e_p, e_r),
                ));
            }
            for (i, &j) in g.joints.iter().enumerate() {
                state.q[j] = sol.q[i];
            }
            if k > 0 {
                check_speed(model, &g.joints, &sol.q, &previous, dt).map_err(|w| fail(limb, w))?;
            }
        }
        for (i, g) in body.arms.iter().enumerate() {
            let h = &s.hands[i];
            if !h.active {
                continue;
            }
            let limb = limb_name(g.side, true);
            let (pos, rot) = link_pose(model, &state, g.base_link);
            let torso = Pose { pos, rot };
            let q_h = UnitQuaternion::from_quaternion(Quaternion::new(
                h.quat[0], h.quat[1], h.quat[2], h.quat[3],
            ));
            let target = torso.inverse().compose(&Pose {
                pos: Vector3::from(h.pos),
                rot: *q_h.to_rotation_matrix().matrix(),
            });
            // As the player does: continuity first, no joint faster than its limit.
            let current = g.joints.map(|j| state.q[j]);
            let max_step = g
                .joints
                .map(|j| SPEED_TOLERANCE * model.joints[j].velocity_limit * dt);
            let sol = arm::solve_tracking(g, &target, &current, &max_step)
                .map_err(|e| fail(limb, ik_failure(model, &e)))?;
            let (e_p, e_r) = target.error_to(&arm::forward(g, &sol.q));
            // A wrist at its limit only turns the hand a little on the object (the player
            // copes); a shoulder or the elbow at its limit leaves the hand behind.
            let held_back =
                sol.beyond_reach_m > 0.0 || (0..4).any(|n| at_limit(model, g.joints[n], sol.q[n]));
            if (e_p > REACH_TOLERANCE_M || e_r > REACH_TOLERANCE_RAD) && held_back {
                return Err(fail(
                    limb,
                    miss(model, g.joints.as_slice(), &sol.q, e_p, e_r),
                ));
            }
            for (n, &j) in g.joints.iter().enumerate() {
                state.q[j] = sol.q[n];
            }
            if k > 0 {
                check_speed(model, &g.joints, &sol.q, &previous, dt).map_err(|w| fail(limb, w))?;
            }
        }
        previous.copy_from_slice(&state.q);
    }
    Ok(())
}
