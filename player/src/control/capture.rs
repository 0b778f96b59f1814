//! Capture-point stepping: the next footstep moved when the measured divergent component of
//! motion (DCM, the capture point) leaves its plan (Englsberger et al., "Three-dimensional
//! bipedal walking control based on divergent component of motion", IEEE T-RO 2015; the
//! step adjustment of Khadiv et al. 2016 and Griffin et al. 2017).
//!
//! For the linear inverted pendulum of natural frequency ω = √(g / z_c), the DCM
//! ξ = c + ċ / ω diverges from the ZMP p: ξ̇ = ω (ξ − p), so with the ZMP held where it is,
//! the DCM is at ξ_T = p + (ξ − p)·exp(ω T) when the swing foot lands, T from now. The
//! ankles of the new support foot can take back a few centimetres of error from the plan's
//! DCM then; more they cannot. So the landing moves only when ξ_T falls outside a capture
//! region around the plan's DCM at touchdown, and then by as much as takes ξ_T back to the
//! region's edge (minimal intervention), and only once the DCM's error is beyond a dead band
//! (the prediction multiplies its noise by exp(ω T)): the nominal plays keep their
//! footsteps. From there the rest of the walk is the plan shifted by that much: the CoM and
//! ZMP references follow the shift (smoothly), and every later footstep lands shifted too.
//!
//! The move is bounded in the landing sole's frame, forwards (the leg's reach) more than back
//! and inwards (the soles keep their clearance; a DCM thrown
//! over the standing foot's outer edge needs the step after, which moves outwards), frozen in
//! the swing's last moments (a foot about to land is not thrown sideways), and rate-limited.
//! The time of the landing is kept: the thesis's ZMP plan and the servo loop are timed by
//! the plan's samples.

use nalgebra::{Vector2, Vector3};

/// One planned footstep: which foot swings, from when to when [s], to where [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landing {
    /// 0 right, 1 left.
    pub foot: usize,
    /// Lift-off [s].
    pub lift_s: f64,
    /// Touchdown [s].
    pub land_s: f64,
    /// The sole's planned position at touchdown (x, y) [m].
    pub to: [f64; 2],
    /// The sole's planned heading at touchdown [rad]: the frame of the move's bounds.
    pub yaw: f64,
    /// The plan's DCM at touchdown, c + ċ / ω (x, y) [m].
    pub dcm: [f64; 2],
}

/// The settings of [`StepAdjust`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepGains {
    /// The DCM's error from the plan's now below which no landing moves [m] (the prediction
    /// multiplies its noise by exp(ω T)).
    pub deadband_m: f64,
    /// Half size of the capture region around the plan's DCM at touchdown (x, y) [m]: the
    /// error the new support foot's ankles can take back.
    pub region_m: [f64; 2],
    /// The most a landing moves forward, along its sole [m].
    pub max_forward_m: f64,
    /// The most a landing moves back [m].
    pub max_back_m: f64,
    /// The most a landing moves sideways away from the other foot [m].
    pub max_out_m: f64,
    /// The most a landing moves sideways towards the other foot [m].
    pub max_in_m: f64,
    /// The most the landing's target moves per second [m/s].
    pub rate_mps: f64,
    /// No change in the swing's last this many seconds [s].
    pub frozen_s: f64,
    /// Time constant of the references' shift after a moved landing [s].
    pub shift_tau_s: f64,
    /// Time constant of the measured CoM velocity's low-pass [s].
    pub velocity_tau_s: f64,
}

/// The walking settings.
pub const STEP_GAINS: StepGains = StepGains {
    deadband_m: 0.03,
    // HRP-4's sole is 0.23 × 0.13 m.
    region_m: [0.05, 0.03],
    // Forwards at most 5 cm: 10 cm made walk_1m's 0.15 m steps the long steps that fall (two
    // 120 N shoves that stand with the footsteps as planned fell).
    max_forward_m: 0.05,
    max_back_m: 0.10,
    max_out_m: 0.08,
    max_in_m: 0.02,
    rate_mps: 1.0,
    frozen_s: 0.08,
    shift_tau_s: 0.15,
    velocity_tau_s: 0.03,
};

/// The adjustment's state along a walk.
#[derive(Debug, Clone, PartialEq)]
pub struct StepAdjust {
    gains: StepGains,
    /// ω [1/s].
    omega: f64,
    landings: Vec<Landing>,
    /// The landing now swinging or next.
    next: usize,
    /// Each foot's offset from its plan [m] (right, left).
    offsets: [Vector2<f64>; 2],
    /// The swinging foot's offset at lift-off [m].
    lifted_from: Vector2<f64>,
    /// The swing's landing moved by this much from its plan (shifted) [m].
    target: Vector2<f64>,
    /// Where the plan stands after the landings moved so far [m].
    shift_goal: Vector2<f64>,
    /// The CoM and ZMP references' shift, following `shift_goal` [m].
    shift: Vector2<f64>,
    /// The measured CoM and its filtered velocity.
    com: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The largest adjustment of a landing so far [m], how many landings moved, and whether
    /// the one swinging has.
    largest: f64,
    moved: usize,
    moving: bool,
}

/// What one period of [`StepAdjust`] gives the controller.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Adjustment {
    /// Add to each foot's planned position (right, left) [m].
    pub feet: [Vector2<f64>; 2],
    /// Add to the CoM and the ZMP references [m].
    pub shift: Vector2<f64>,
    /// The measured DCM's error from the (shifted) plan's [m].
    pub dcm_error: Vector2<f64>,
}

impl StepAdjust {
    /// The walk's `landings` (in time order), its CoM height `z_c` [m].
    pub fn new(gains: StepGains, z_c: f64, mut landings: Vec<Landing>) -> Self {
        landings.sort_by(|a, b| a.lift_s.total_cmp(&b.lift_s));
        Self {
            gains,
            omega: (wbc_model::G / z_c.max(0.1)).sqrt(),
            landings,
            next: 0,
            offsets: [Vector2::zeros(); 2],
            lifted_from: Vector2::zeros(),
            target: Vector2::zeros(),
            shift_goal: Vector2::zeros(),
            shift: Vector2::zeros(),
            com: None,
            largest: 0.0,
            moved: 0,
            moving: false,
        }
    }

    /// The largest adjustment of a landing so far [m] and the number of landings moved.
    pub fn moved(&self) -> (f64, usize) {
        (self.largest, self.moved)
    }

    /// One period of `dt` [s] at time `t` [s]: the plan's CoM position and velocity
    /// (`c_ref` [m], `v_ref` [m/s]) and ZMP `p_ref` [m], the CoM by leg odometry `c` [m] and
    /// the ZMP by the foot sensors `p` [m] (`None`: not measured), the feet's planned
    /// positions `feet` [m] (for which side is in).
    pub fn step(
        &mut self,
        t: f64,
        (c_ref, v_ref, p_ref): (Vector3<f64>, Vector3<f64>, Vector2<f64>),
        (c, p): (Option<Vector3<f64>>, Option<Vector2<f64>>),
        feet: [Vector3<f64>; 2],
        dt: f64,
    ) -> Adjustment {
        let g = self.gains;
        // The measured CoM's velocity, low-passed.
        let (c_now, v_now) = match (c.filter(|c| c.iter().all(|x| x.is_finite())), self.com) {
            (Some(c), Some((c0, v0))) => {
                let v = v0 + ((c - c0) / dt - v0) * (dt / (g.velocity_tau_s + dt));
                (Some(c), v)
            }
            (Some(c), None) => (Some(c), v_ref),
            (None, prev) => (None, prev.map_or(v_ref, |p| p.1)),
        };
        if let Some(c) = c_now {
            self.com = Some((c, v_now));
        }
        let xi = self.com.map(|(c, v)| c.xy() + v.xy() / self.omega);
        let xi_ref = c_ref.xy() + self.shift + v_ref.xy() / self.omega;
        let dcm_error = xi.map_or(Vector2::zeros(), |xi| xi - xi_ref);
        let zmp = p
            .filter(|p| p.iter().all(|x| x.is_finite()))
            .unwrap_or(p_ref + self.shift);
        // Landings past: their moves become the plan's shift.
        while let Some(l) = self.landings.get(self.next)
            && t >= l.land_s
        {
            self.offsets[l.foot] = self.shift_goal + self.target;
            self.shift_goal += self.target;
            self.target = Vector2::zeros();
            self.moving = false;
            self.next += 1;
            self.lifted_from = self
                .landings
                .get(self.next)
                .map_or(Vector2::zeros(), |n| self.offsets[n.foot]);
        }
        if let Some(l) = self.landings.get(self.next).copied()
            && t >= l.lift_s
        {
            let left = l.land_s - t;
            if left > g.frozen_s
                && let Some(xi) = xi
                && (dcm_error.norm() > g.deadband_m || self.target != Vector2::zeros())
            {
                let wanted = self.wanted((xi, zmp), left, &l, feet);
                let step = wanted - self.target;
                let most = g.rate_mps * dt;
                self.target += if step.norm() > most {
                    step * (most / step.norm())
                } else {
                    step
                };
            }
            let span = (l.land_s - l.lift_s).max(dt);
            let s = ((t - l.lift_s) / span).clamp(0.0, 1.0);
            let beta = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            let goal = self.shift_goal + self.target;
            self.offsets[l.foot] = self.lifted_from + (goal - self.lifted_from) * beta;
            let size = self.target.norm();
            if size > 1e-9 && !self.moving {
                self.moving = true;
                self.moved += 1;
            }
            self.largest = self.largest.max(size);
        } else if let Some(l) = self.landings.get(self.next) {
            self.lifted_from = self.offsets[l.foot];
        }
        self.shift += (self.shift_goal - self.shift) * (dt / (g.shift_tau_s + dt));
        Adjustment {
            feet: self.offsets,
            shift: self.shift,
            dcm_error,
        }
    }

    /// The move of landing `l` that takes the DCM `xi` [m], diverging from the ZMP `p` [m]
    /// for the `left` [s] of the swing, to the capture region's edge (zero inside it),
    /// bounded (inwards: towards the other foot, whose side is the sign of its y from the
    /// swinging foot's).
    fn wanted(
        &self,
        (xi, p): (Vector2<f64>, Vector2<f64>),
        left: f64,
        l: &Landing,
        feet: [Vector3<f64>; 2],
    ) -> Vector2<f64> {
        let g = self.gains;
        let xi_t = p + (xi - p) * (self.omega * left).exp();
        // In the landing sole's frame (x along it).
        let turn = nalgebra::Rotation2::new(l.yaw);
        let d = turn.inverse() * (xi_t - (Vector2::from(l.dcm) + self.shift_goal));
        let beyond = |d: f64, h: f64| d - d.clamp(-h, h);
        let grown = Vector2::new(beyond(d.x, g.region_m[0]), beyond(d.y, g.region_m[1]));
        let foot = l.foot;
        let inward = (turn.inverse() * (feet[1 - foot] - feet[foot]).xy())
            .y
            .signum();
        let (lo, hi) = if inward > 0.0 {
            (-g.max_out_m, g.max_in_m)
        } else {
            (-g.max_in_m, g.max_out_m)
        };
        turn * Vector2::new(
            grown.x.clamp(-g.max_back_m, g.max_forward_m),
            grown.y.clamp(lo, hi),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.005;

    fn walk() -> StepAdjust {
        let landings = vec![
            Landing {
                foot: 0,
                lift_s: 1.0,
                land_s: 1.6,
                to: [0.0, -0.08],
                yaw: 0.0,
                dcm: [0.0, 0.0],
            },
            Landing {
                foot: 1,
                lift_s: 1.8,
                land_s: 2.4,
                to: [0.0, 0.08],
                yaw: 0.0,
                dcm: [0.0, 0.0],
            },
        ];
        StepAdjust::new(STEP_GAINS, 0.76, landings)
    }

    const FEET: [Vector3<f64>; 2] = [Vector3::new(0.0, -0.08, 0.0), Vector3::new(0.0, 0.08, 0.0)];

    /// Runs from `t0` to `t1` against a plan at rest at 0, the CoM measured at `c(t)` and the
    /// ZMP at `p` (`None`: not measured, the plan's).
    fn run(
        a: &mut StepAdjust,
        (t0, t1): (f64, f64),
        c: impl Fn(f64) -> Vector3<f64>,
        p: Option<Vector2<f64>>,
    ) -> Adjustment {
        let mut out = Adjustment::default();
        let mut t = t0;
        while t < t1 - 1e-9 {
            let plan = (Vector3::zeros(), Vector3::zeros(), Vector2::zeros());
            out = a.step(t, plan, (Some(c(t)), p), FEET, DT);
            t += DT;
        }
        out
    }

    #[test]
    fn a_dcm_the_landing_foot_can_take_back_moves_no_foot() {
        let mut a = walk();
        // Off the plan, but the ZMP under the CoM: the DCM stays where it is, over the soles.
        let c = Vector3::new(0.03, -0.01, 0.76);
        let out = run(&mut a, (0.0, 3.0), |_| c, Some(c.xy()));
        assert_eq!(out.feet, [Vector2::zeros(); 2]);
        assert_eq!(out.shift, Vector2::zeros());
        assert!((out.dcm_error - c.xy()).norm() < 1e-9, "{out:?}");
        assert_eq!(a.moved(), (0.0, 0));
    }

    #[test]
    fn a_dcm_running_ahead_lands_the_swing_foot_further_ahead_and_shifts_the_plan() {
        let mut a = walk();
        let omega = (wbc_model::G / 0.76).sqrt();
        // From the right foot's lift-off the CoM falls forwards off a ZMP held at the plan's,
        // as the pendulum does: c = 3 cm cosh(ω t), its DCM 3 cm exp(ω t).
        let c = |t: f64| Vector3::new(0.03 * (omega * (t - 1.0).max(0.0)).cosh(), 0.0, 0.76);
        let out = run(&mut a, (0.0, 1.0), c, None);
        assert_eq!(out.feet, [Vector2::zeros(); 2], "no swing yet");
        let mid = run(&mut a, (1.0, 1.3), c, None);
        assert!(
            mid.feet[0].x > 0.0 && mid.feet[1] == Vector2::zeros(),
            "{mid:?}"
        );
        let landed = run(&mut a, (1.3, 1.7), c, None);
        let moved = landed.feet[0].x;
        // The DCM at touchdown, 3 cm exp(ω 0.6 s) = 26 cm, less the region: beyond the bound.
        assert!(
            (moved - STEP_GAINS.max_forward_m).abs() < 1e-9,
            "{landed:?}"
        );
        assert_eq!(landed.feet[0].y, 0.0);
        assert_eq!(a.moved().1, 1);
        // The left foot stands until it lifts; the plan's references shift after the landing.
        assert_eq!(landed.feet[1], Vector2::zeros());
        let settled = Vector3::new(moved, 0.0, 0.76);
        let later = run(&mut a, (1.7, 3.0), |_| settled, Some(settled.xy()));
        assert!((later.shift.x - moved).abs() < 1e-3, "{later:?}");
        // Caught: the left foot lands shifted as the plan is, no further.
        assert!((later.feet[1].x - moved).abs() < 1e-9, "{later:?}");
        assert_eq!(a.moved().1, 1);
    }

    #[test]
    fn a_landing_moves_inwards_at_most_max_in() {
        let mut a = walk();
        // The right foot swings; the DCM far to the left (towards the left foot).
        let out = run(&mut a, (0.0, 1.7), |_| Vector3::new(0.0, 0.3, 0.76), None);
        assert!(
            (out.feet[0].y - STEP_GAINS.max_in_m).abs() < 1e-9,
            "{out:?}"
        );
    }
}
