//! The footsteps as played, for the summaries of plans that walk (a walk, or a push with a
//! `[walk]`): where each foot landed against its plan, the ZMP's margin through each step, how
//! far the soles moved, the CoM's error and the waist's yaw.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wbc_compiler::format::summary::WalkOutcome;
use wbc_compiler::trajectory::FootRef;

/// What the footsteps did, cycle by cycle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepStats {
    /// The plan's support flags in the last period.
    support: Option<[bool; 2]>,
    /// Per footstep landed: horizontal distance from its plan [m].
    landing_error: Vec<f64>,
    /// Per footstep lifted: the smallest ZMP margin since its lift-off [m].
    margin: Vec<Option<f64>>,
    /// The soles' mean x at the start and now [m].
    feet_x: Option<(f64, f64)>,
    /// The CoM's largest horizontal distance from the plan's [m].
    com_err: f64,
    /// The waist's largest yaw from the start's, by the IMU [rad].
    yaw: f64,
    base_rot0: Option<Matrix3<f64>>,
    /// The simulated base's last (x, y) [m] and heading [rad].
    base_final: Option<([f64; 2], f64)>,
}

impl StepStats {
    /// One period: the plan's feet `plan`, the simulated soles `feet` [m], the measured ZMP's
    /// margin `margin` [m].
    pub fn cycle(
        &mut self,
        plan: &[FootRef; 2],
        feet: Option<&[Vector3<f64>; 2]>,
        margin: Option<f64>,
    ) {
        let support = plan.map(|f| f.support);
        let before = self.support.unwrap_or(support);
        for i in 0..2 {
            if before[i] && !support[i] {
                self.margin.push(None);
            }
            if !before[i]
                && support[i]
                && let Some(f) = feet
            {
                let e = (f[i] - Vector3::from(plan[i].pos)).xy().norm();
                self.landing_error.push(e);
            }
        }
        if let (Some(m), Some(last)) = (margin.filter(|m| m.is_finite()), self.margin.last_mut()) {
            *last = Some(last.map_or(m, |w: f64| w.min(m)));
        }
        if let Some(f) = feet {
            let x = 0.5 * (f[0].x + f[1].x);
            self.feet_x = Some((self.feet_x.map_or(x, |(x0, _)| x0), x));
        }
        self.support = Some(support);
    }

    /// One period of the body: the simulated CoM `com` against the plan's `com_ref` [m], the
    /// IMU's attitude `imu`.
    pub fn body(&mut self, com: Option<Vector3<f64>>, com_ref: Vector3<f64>, imu: Matrix3<f64>) {
        if let Some(c) = com {
            self.com_err = self.com_err.max((c - com_ref).xy().norm());
        }
        let r0 = *self.base_rot0.get_or_insert(imu);
        let rel = imu * r0.transpose();
        self.yaw = self.yaw.max(rel[(1, 0)].atan2(rel[(0, 0)]).abs());
    }

    /// One period of the simulated base: its pose (position [m], orientation), when known.
    pub fn base(&mut self, base: Option<&(Vector3<f64>, UnitQuaternion<f64>)>) {
        if let Some((p, q)) = base {
            let r = q.to_rotation_matrix();
            let r = r.matrix();
            self.base_final = Some(([p.x, p.y], r[(1, 0)].atan2(r[(0, 0)])));
        }
    }

    /// Whether any foot has lifted yet.
    pub fn stepped(&self) -> bool {
        !self.margin.is_empty()
    }

    /// The summary's walk fields, for a plan of `steps` footsteps.
    pub fn outcome(&self, steps: usize) -> WalkOutcome {
        WalkOutcome {
            walk_steps: steps,
            walk_landing_error_m: self.landing_error.clone(),
            walk_landing_error_max_m: self.landing_error.iter().copied().reduce(f64::max),
            walk_step_zmp_margin_min_m: self.margin.clone(),
            walk_distance_m: self.feet_x.map_or(0.0, |(x0, x)| x - x0),
            walk_com_error_max_m: self.com_err,
            walk_waist_yaw_max_deg: self.yaw.to_degrees(),
            base_xy_final_m: self.base_final.map(|b| b.0),
            base_yaw_final_rad: self.base_final.map(|b| b.1),
            walk_landings_moved: None,
            walk_landing_move_max_m: None,
        }
    }

    /// The footsteps lifted so far.
    pub fn lifted(&self) -> usize {
        self.margin.len()
    }
}
