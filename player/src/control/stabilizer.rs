//! Balance feedback for walking: the CoM velocity the whole body is given is corrected by the
//! measured CoM and ZMP (Choi et al., "Posture/walking control for humanoid robot based on
//! kinematic resolution of CoM Jacobian with embedded motion", IEEE T-RO 2007):
//!
//!   u = ċ_ref + k_c (c_ref − c) − k_p (p_ref − p),
//!
//! c the CoM by leg odometry (encoders and the IMU's attitude, anchored at the soles on the
//! floor where they were put), p the ZMP from the foot force/torque sensors. The controller
//! integrates u into the CoM it commands. For the linear inverted pendulum of natural
//! frequency ω = √(g / z_c), the loop is stable for k_c > ω and 0 < k_p < ω (Choi's
//! Theorem 1). The ZMP term acts through the CoM's acceleration, at once; the CoM term brings
//! the robot's own CoM back to the plan when its servos and soles give under the load and it
//! leans further than its joint angles say.
//!
//! While the hands push, the wrist force sensors move the CoM reference too (the external
//! wrench compensation of mc_rtc's LIPM stabilizer, its CoM-offset mode): the plan leans the
//! CoM by z_h F_plan / (m g) against the force it expects (Eqs. 58–62); when the object
//! resists with F_meas instead, the lean that keeps the ZMP at its reference is
//! z_h (F_meas − F_plan) / (m g) further. Low-passed (the landings jolt the hands' force) and
//! bounded, and only ever taking lean back (the controller's choice), it carries a box lighter
//! than the prior knowledge said.
//!
//! Only what a robot measures: encoders, IMU, foot and wrist force sensors.

use nalgebra::{Vector2, Vector3};

/// The gains of [`Stabilizer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilizerGains {
    /// k_c: CoM position feedback [1/s], > ω.
    pub k_com: f64,
    /// k_p: ZMP feedback [1/s], in (0, ω).
    pub k_zmp: f64,
    /// Time constant of the measured ZMP's low-pass [s] (the impacts of landing feet).
    pub zmp_tau_s: f64,
    /// The most the commanded CoM may move from the plan's, per axis [m].
    pub max_offset_m: f64,
    /// Time constant of the low-pass on the lean from the measured hand force [s].
    pub force_tau_s: f64,
    /// The most the measured hand force may move the CoM reference along x [m].
    pub max_force_lean_m: f64,
}

/// The walking gains: ω = 3.6 rad/s for HRP-4's CoM at 0.76 m.
pub const WALK_GAINS: StabilizerGains = StabilizerGains {
    k_com: 8.0,
    k_zmp: 3.0,
    zmp_tau_s: 0.01,
    max_offset_m: 0.05,
    force_tau_s: 1.0,
    max_force_lean_m: 0.06,
};

/// The stabilizer's state: the commanded CoM's offset from the plan's, the filtered ZMP.
#[derive(Debug, Clone, PartialEq)]
pub struct Stabilizer {
    gains: StabilizerGains,
    offset: Vector2<f64>,
    zmp: Option<Vector2<f64>>,
    /// The CoM reference's shift along x from the measured hand force [m].
    force_lean: f64,
}

/// The CoM the whole body is given: position [m], velocity [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComCommand {
    /// Position [m].
    pub pos: Vector3<f64>,
    /// Velocity [m/s].
    pub vel: Vector3<f64>,
}

impl Stabilizer {
    /// At rest on the plan.
    pub fn new(gains: StabilizerGains) -> Self {
        Self {
            gains,
            offset: Vector2::zeros(),
            zmp: None,
            force_lean: 0.0,
        }
    }

    /// The commanded CoM's offset from the plan's (x, y) [m].
    pub fn offset(&self) -> Vector2<f64> {
        self.offset
    }

    /// One period of `dt` [s]: the plan's CoM `c_ref` [m], `v_ref` [m/s] and ZMP `p_ref` [m];
    /// the measured CoM `c` [m] and ZMP `p` [m] (`None`: the feet carry nothing, no ZMP
    /// feedback); `lean`: z_h (F_meas − F_plan) / (m g) while the hands push [m] (`None`: no
    /// hand on the object). Returns the CoM to command for the period.
    pub fn step(
        &mut self,
        (c_ref, v_ref, p_ref): (Vector3<f64>, Vector3<f64>, Vector2<f64>),
        (c, p): (Vector3<f64>, Option<Vector2<f64>>),
        lean: Option<f64>,
        dt: f64,
    ) -> ComCommand {
        let g = &self.gains;
        let target = lean
            .filter(|l| l.is_finite())
            .unwrap_or(0.0)
            .clamp(-g.max_force_lean_m, g.max_force_lean_m);
        let lean_before = self.force_lean;
        self.force_lean += (target - lean_before) * (dt / (g.force_tau_s + dt));
        let lean_rate = (self.force_lean - lean_before) / dt;
        let c_ref = c_ref + Vector3::new(self.force_lean, 0.0, 0.0);
        let v_ref = v_ref + Vector3::new(lean_rate, 0.0, 0.0);
        let alpha = dt / (g.zmp_tau_s + dt);
        self.zmp = match (self.zmp, p.filter(|p| p.iter().all(|x| x.is_finite()))) {
            (Some(z), Some(p)) => Some(z + (p - z) * alpha),
            (None, p) => p,
            (_, None) => None,
        };
        let mut u = v_ref.xy();
        if c.iter().all(|x| x.is_finite()) {
            u += (c_ref.xy() - c.xy()) * g.k_com;
        }
        if let Some(z) = self.zmp {
            u -= (p_ref - z) * g.k_zmp;
        }
        // u is the commanded CoM's velocity: its offset from the plan's integrates u − ċ_ref,
        // within ± max_offset_m.
        let m = g.max_offset_m;
        let before = self.offset;
        self.offset = (before + (u - v_ref.xy()) * dt).map(|x| x.clamp(-m, m));
        let du = (self.offset - before) / dt;
        ComCommand {
            pos: Vector3::new(c_ref.x + self.offset.x, c_ref.y + self.offset.y, c_ref.z),
            vel: Vector3::new(v_ref.x + du.x, v_ref.y + du.y, v_ref.z),
        }
    }
}

/// The gains of [`SwingFeedback`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingGains {
    /// Integral gain on the swing foot's horizontal error by leg odometry [1/s].
    pub k_swing: f64,
    /// The largest correction, per axis [m].
    pub max_m: f64,
    /// Once the foot stands, the correction fades with this time constant [s].
    pub fade_s: f64,
    /// Proportional share of the swing foot's error added to the integral's correction [1].
    pub k_p: f64,
    /// The largest proportional part, per axis [m].
    pub p_max_m: f64,
}

/// The walking gains: the swing lasts 0.6 s on walk_1m; 10/s corrects in 0.1 s (30/s
/// rang with the stabilizer and the feet landed 2.8 cm off; 20/s: 7 mm, 10/s: 2.3 mm). The
/// integral alone lags an error that grows through the swing (the legs give under a push's
/// load): push_walk_10kg's feet landed up to 5.9 mm short. Half the error added at once, at
/// most 4 mm: landings within 2.0 mm (walk_1m, was 4.1), 2.6 mm (push_walk_10kg), 12 mm
/// (push_walk_20kg, was 16); unbounded (or bounded at 2 mm) it took push_walk_20kg's ZMP
/// margin from 6.9 mm to the sole's edge.
pub const SWING_GAINS: SwingGains = SwingGains {
    k_swing: 10.0,
    max_m: 0.03,
    fade_s: 0.2,
    k_p: 0.5,
    p_max_m: 0.004,
};

/// Landing where the plan says: the swing foot's command is corrected by the integral of its
/// horizontal error by leg odometry plus a bounded share of the error itself (a PI law; the
/// proportional part stays in the correction when the foot lands, and fades with it), which stands the robot on the soles where they stand in
/// the world ([`super::estimator::Footholds`]). The controller's own configuration is not the
/// robot's (the servos give under the load, the soles roll a little): a swing foot placed by
/// the joint angles alone lands 1.5–2 mm a step ahead of its plan on walk_1m, and the error
/// adds up from step to step.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingFeedback {
    gains: SwingGains,
    offset: [Vector2<f64>; 2],
    /// The proportional part of each foot's correction in its swing.
    proportional: [Vector2<f64>; 2],
}

impl SwingFeedback {
    /// No correction yet.
    pub fn new(gains: SwingGains) -> Self {
        Self {
            gains,
            offset: [Vector2::zeros(); 2],
            proportional: [Vector2::zeros(); 2],
        }
    }

    /// One period of `dt` [s]: each foot's planned position `plan` [m], whether it stands
    /// (`support`), and where leg odometry puts it (`measured`) [m]. Returns the horizontal
    /// corrections to add to the feet's commands (right, left) [m].
    pub fn step(
        &mut self,
        (plan, support): ([Vector3<f64>; 2], [bool; 2]),
        measured: [Vector3<f64>; 2],
        dt: f64,
    ) -> [Vector2<f64>; 2] {
        let g = &self.gains;
        let mut out = [Vector2::zeros(); 2];
        for i in 0..2 {
            let o = &mut self.offset[i];
            let p = &mut self.proportional[i];
            if support[i] {
                // Landed: the proportional part stays in the correction, which fades.
                *o = (*o + *p).map(|x| x.clamp(-g.max_m, g.max_m));
                *p = Vector2::zeros();
                *o *= (-dt / g.fade_s).exp();
            } else if measured[i].iter().all(|x| x.is_finite()) {
                let e = (plan[i] - measured[i]).xy();
                *o = (*o + e * (g.k_swing * dt)).map(|x| x.clamp(-g.max_m, g.max_m));
                *p = (e * g.k_p).map(|x| x.clamp(-g.p_max_m, g.p_max_m));
            }
            out[i] = (*o + *p).map(|x| x.clamp(-g.max_m, g.max_m));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The commanded CoM, the robot following it exactly, no ZMP reading, `n` periods of 5 ms
    /// with the measured-force lean `lean`.
    fn settle(s: &mut Stabilizer, c_ref: Vector3<f64>, lean: Option<f64>, n: usize) -> ComCommand {
        let mut c = c_ref;
        let mut cmd = None;
        for _ in 0..n {
            let out = s.step(
                (c_ref, Vector3::zeros(), c_ref.xy()),
                (c, None),
                lean,
                0.005,
            );
            c = out.pos;
            cmd = Some(out);
        }
        cmd.unwrap()
    }

    #[test]
    fn the_wrist_sensors_lean_moves_the_com_reference_slowly_and_within_bounds() {
        let c_ref = Vector3::new(0.15, 0.0, 0.76);
        let mut s = Stabilizer::new(WALK_GAINS);
        // After one time constant, 63 % of the way; after six, there.
        let one = settle(&mut s, c_ref, Some(-0.03), 200);
        assert!(
            (one.pos.x - (0.15 - 0.03 * 0.632)).abs() < 1e-3,
            "{}",
            one.pos.x
        );
        let all = settle(&mut s, c_ref, Some(-0.03), 1000);
        assert!((all.pos.x - 0.12).abs() < 1e-4, "{}", all.pos.x);
        assert!(all.vel.x.abs() < 1e-3 && all.pos.y.abs() < 1e-12);
        // Bounded; gone again once the hands let go; a NaN reading is no lean.
        let far = settle(&mut Stabilizer::new(WALK_GAINS), c_ref, Some(-1.0), 2000);
        assert!((far.pos.x - (0.15 - WALK_GAINS.max_force_lean_m)).abs() < 1e-4);
        let gone = settle(&mut s, c_ref, None, 2000);
        assert!((gone.pos.x - 0.15).abs() < 1e-4, "{}", gone.pos.x);
        let nan = settle(&mut Stabilizer::new(WALK_GAINS), c_ref, Some(f64::NAN), 10);
        assert!((nan.pos.x - 0.15).abs() < 1e-12);
    }

    #[test]
    fn a_swing_foot_short_of_its_plan_is_led_at_once_and_the_lead_fades_once_it_stands() {
        let mut f = SwingFeedback::new(SWING_GAINS);
        let plan = [Vector3::new(0.3, -0.08, 0.0), Vector3::new(0.0, 0.08, 0.0)];
        let short = [Vector3::new(0.29, -0.08, 0.0), plan[1]];
        // 1 cm short: half of it at once, bounded at 4 mm, plus the integral's first step.
        let out = f.step((plan, [false, true]), short, 0.005);
        let expected = SWING_GAINS.p_max_m + 0.01 * SWING_GAINS.k_swing * 0.005;
        assert!((out[0].x - expected).abs() < 1e-12, "{out:?}");
        assert_eq!(out[1], Vector2::zeros());
        // Landed: the lead stays, then fades.
        let landed = f.step((plan, [true, true]), short, 0.005);
        assert!(
            landed[0].x < out[0].x && landed[0].x > 0.9 * out[0].x,
            "{landed:?}"
        );
        let mut later = landed;
        for _ in 0..200 {
            later = f.step((plan, [true, true]), short, 0.005);
        }
        assert!(later[0].x < 0.01 * out[0].x, "{later:?}");
    }
}
