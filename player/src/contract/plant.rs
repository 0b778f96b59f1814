//! An ideal plant for the dry run: servos that reach their targets within the period, an
//! object that gives the hands exactly the planned force, feet flat where they were put.
//! Pure kinematics: what the controller would command if the world were the plan.

use nalgebra::{Matrix3, Vector3};
use wbc_compiler::balance::{BalanceError, ConvexPolygon, Wrench};
use wbc_model::kinematics::{KinematicsData, Matrix6xN, forward_kinematics, point_jacobian};
use wbc_model::{G, RobotModel, RobotState};

use super::effort::{Beyond, PointForce, static_torques};
use crate::plant::{Command, Plant, PlantError, Sensors, Truth};

/// The plan's world with perfect servos.
pub struct KinematicPlant {
    model: RobotModel,
    state: RobotState,
    jac: Matrix6xN,
    period: f64,
    cycles: u64,
    /// The planned force on the object along x at each period's end [N].
    force: Vec<f64>,
    /// Which soles stand on the floor at each period's end (right, left).
    stance: Vec<[bool; 2]>,
    /// Which hands push (right, left).
    active: [bool; 2],
    hand_sites: [usize; 2],
    sole_sites: [usize; 2],
    support: Vec<nalgebra::Vector2<f64>>,
    kin: KinematicsData,
    beyond: Beyond,
    tau: Vec<f64>,
    /// Per joint: the largest static torque over its effort limit [1], and when [s].
    effort: Vec<(f64, f64)>,
    /// The soles' orientations where they were put (the start's) in the world (right, left).
    sole_rot: [Matrix3<f64>; 2],
}

impl KinematicPlant {
    /// Starting at `start`, stepping by `period` [s]; `force[k]` is the planned force at the
    /// end of period k [N], shared by the `active` hands, and `stance[k]` which soles stand
    /// then (both when empty); `support` the support polygon's vertices [m].
    pub fn new(
        model: &RobotModel,
        start: RobotState,
        period: f64,
        (force, stance): (Vec<f64>, Vec<[bool; 2]>),
        active: [bool; 2],
        support: &[[f64; 2]],
    ) -> Option<Self> {
        let site = |n: &str| model.site_id(n);
        let hand_sites = [site("r_hand")?, site("l_hand")?];
        let sole_sites = [site("r_sole")?, site("l_sole")?];
        let mut kin = KinematicsData::new(model);
        forward_kinematics(model, &start, &mut kin);
        let sole_rot = sole_sites.map(|s| wbc_model::kinematics::site_pose(model, &kin, s).1);
        Some(Self {
            sole_rot,
            jac: Matrix6xN::zeros(6 + model.nq()),
            hand_sites,
            sole_sites,
            kin,
            beyond: Beyond::new(
                model,
                &[hand_sites[0], hand_sites[1], sole_sites[0], sole_sites[1]],
            ),
            tau: vec![0.0; model.nq()],
            effort: vec![(0.0, 0.0); model.nq()],
            model: model.clone(),
            state: start,
            period,
            cycles: 0,
            force,
            stance,
            active,
            support: support
                .iter()
                .map(|p| nalgebra::Vector2::new(p[0], p[1]))
                .collect(),
        })
    }

    /// The configuration the servos hold now (the last targets, on the start's base); its
    /// kinematics are those of the last step.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// Per joint: the largest static torque it needed over its effort limit [1] (gravity
    /// and the planned hand force, [`super::effort`]), and when [s].
    pub fn effort(&self) -> &[(f64, f64)] {
        &self.effort
    }

    /// The static torques of the configuration the servos hold, with the planned force at
    /// the hands and the floor's reaction shared by the soles.
    fn record_effort(&mut self) {
        forward_kinematics(&self.model, &self.state, &mut self.kin);
        let pos = |s: usize| wbc_model::kinematics::site_pose(&self.model, &self.kin, s).0;
        let hands = self.wrist_forces();
        let pushed: f64 = hands.iter().map(|f| f.x).sum();
        let w = self.model.mass * G;
        let forces = [
            PointForce {
                at: pos(self.hand_sites[0]),
                force: -hands[0],
            },
            PointForce {
                at: pos(self.hand_sites[1]),
                force: -hands[1],
            },
            PointForce {
                at: pos(self.sole_sites[0]),
                force: Vector3::new(0.5 * pushed, 0.0, 0.5 * w),
            },
            PointForce {
                at: pos(self.sole_sites[1]),
                force: Vector3::new(0.5 * pushed, 0.0, 0.5 * w),
            },
        ];
        static_torques(&self.model, &self.kin, &self.beyond, &forces, &mut self.tau);
        let t = self.time();
        for ((e, tau), joint) in self
            .effort
            .iter_mut()
            .zip(&self.tau)
            .zip(&self.model.joints)
        {
            let ratio = tau.abs() / joint.effort_limit;
            if ratio > e.0 {
                *e = (ratio, t);
            }
        }
    }

    fn planned_force(&self) -> f64 {
        let k = (self.cycles as usize).min(self.force.len().saturating_sub(1));
        self.force.get(k).copied().unwrap_or(0.0)
    }
}

impl Sensors for KinematicPlant {
    fn time(&self) -> f64 {
        self.cycles as f64 * self.period
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn encoders(&self, q: &mut [f64]) {
        q.copy_from_slice(&self.state.q);
    }

    fn wrist_forces(&self) -> [Vector3<f64>; 2] {
        let n = self.active.iter().filter(|a| **a).count().max(1) as f64;
        let f = self.planned_force() / n;
        self.active.map(|a| {
            if a {
                Vector3::new(f, 0.0, 0.0)
            } else {
                Vector3::zeros()
            }
        })
    }

    fn wrist_forces_mean(&self) -> [Vector3<f64>; 2] {
        self.wrist_forces()
    }

    fn foot_wrenches(&self) -> [Wrench; 2] {
        // The weight shared by the feet, the hands' reaction taken by the soles' friction.
        let kin = &self.kin;
        let w = self.model.mass * G;
        let fx = -self.planned_force();
        self.sole_sites.map(|s| {
            let (point, _) = wbc_model::kinematics::site_pose(&self.model, kin, s);
            Wrench {
                point,
                force: Vector3::new(0.5 * fx, 0.0, 0.5 * w),
                moment: Vector3::zeros(),
            }
        })
    }

    fn support_polygon(&self, out: &mut ConvexPolygon) -> Result<[bool; 2], BalanceError> {
        out.set_hull(&self.support)?;
        Ok([true, true])
    }

    fn floor_height(&self) -> f64 {
        0.0
    }

    fn base_attitude(&self) -> Matrix3<f64> {
        // The servos hold the targets on the start's base; the base itself turns so that a
        // standing sole stays as it was put (what an IMU on the robot would read): the right,
        // unless only the left stands (a walk's swing foot is in the air).
        let k = (self.cycles as usize).min(self.stance.len().saturating_sub(1));
        let f = match self.stance.get(k) {
            Some([false, true]) => 1,
            _ => 0,
        };
        let sole = wbc_model::kinematics::site_pose(&self.model, &self.kin, self.sole_sites[f]).1;
        self.sole_rot[f] * sole.transpose() * self.state.base_rot
    }

    fn truth(&self) -> Option<Truth<'_>> {
        None
    }
}

impl Plant for KinematicPlant {
    fn hand_masses(&self) -> [f64; 2] {
        [0.0; 2]
    }

    fn hand_compliance_x(&self) -> [f64; 2] {
        let kin = &self.kin;
        let mut jac = self.jac.clone();
        self.hand_sites.map(|s| {
            let (pos, _) = wbc_model::kinematics::site_pose(&self.model, kin, s);
            point_jacobian(&self.model, kin, self.model.sites[s].link, &pos, &mut jac);
            compliance_x(&self.model, &jac)
        })
    }

    fn send(&mut self, cmd: &Command) {
        self.state.q.copy_from_slice(cmd.q);
    }

    fn step(&mut self) -> Result<(), PlantError> {
        self.cycles += 1;
        if self.state.q.iter().all(|x| x.is_finite()) {
            self.record_effort();
            Ok(())
        } else {
            Err(PlantError::Diverged {
                time_s: self.time(),
            })
        }
    }
}

/// A point's compliance along x from the joints' servos [m/N]: Σ_j J_xj² / k_p,j over the
/// servo-driven joints, J the point's Jacobian (6 × (6 + n), base columns first).
pub fn compliance_x(model: &RobotModel, jac: &Matrix6xN) -> f64 {
    model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.servo_kp > 0.0)
        .map(|(i, j)| jac[(0, 6 + i)].powi(2) / j.servo_kp)
        .sum()
}
