//! Hand control by acceleration (thesis §5.1) with the hand-speed limit of Eq. (70).
//!
//! While a hand works on the object along the push axis x, its command is not the compiled
//! position but the integral of the compiled acceleration: v ← v + a_ref dt, x ← x + v dt.
//! The limiter caps the target speed at V_limit = (x_hand^ref − x_hand) / t (Eq. 70, t = 1 s),
//! x_hand from the forward kinematics of the joint encoders: a hand that the object holds back
//! stops being driven faster towards its goal. The command never passes the goal x_hand^ref.
//!
//! The cap never binds on a hand that keeps to its plan: a floor under V_limit lets it move
//! at the plan's speed, up to Eq. (70) on the plan's own distance to go over a quarter of t,
//! less what the measured hand is ahead of the plan over t ([`plan_floor`]). A compiled move
//! stops at its goal by itself, more smoothly than the cap's exponential approach: capped,
//! push_box_10kg's hands stopped 0.05–0.2 s ahead of the plan, the box stopped early and the
//! measured ZMP swung 13 mm off the plan's (RMS over the push 3.3 mm; 2.6 mm with the floor).
//! The quarter horizon still rounds off a plan that stops at once (the fridge door's straight
//! pull ends at 0.27 m/s). A hand that runs ahead of its plan (a light box) is capped as in
//! Eq. (70).

/// The push axis state of one hand's command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisCommand {
    /// Commanded position along x [m].
    pub x: f64,
    /// Commanded velocity along x [m/s].
    pub v: f64,
    /// Commanded acceleration along x in the last cycle [m/s²].
    pub a: f64,
    /// Whether Eq. (70) limited the target speed in the last cycle.
    pub limited: bool,
}

/// Constants of the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandLimits {
    /// Goal of the push along x, x_hand^ref [m].
    pub x_goal: f64,
    /// +1 when the hand pushes towards +x, −1 when it pulls.
    pub direction: f64,
    /// t of Eq. (70) [s]; `None`: no speed limit.
    pub horizon_s: Option<f64>,
}

/// V_limit of Eq. (70) [m/s], along `direction` (never negative: the limit stops the hand, it
/// does not pull it back).
pub fn speed_limit(x_goal: f64, x_hand: f64, direction: f64, horizon_s: f64) -> f64 {
    (direction * (x_goal - x_hand) / horizon_s).max(0.0)
}

/// The share of Eq. (70)'s horizon over which [`plan_floor`] lets a hand on its plan approach
/// the goal at the latest [1].
pub const PLAN_HORIZON_SHARE: f64 = 0.25;

/// The floor under V_limit for a hand on its plan [m/s], along `direction`: the plan's speed
/// `v_plan` [m/s], at most Eq. (70) on the plan's `x_plan` [m] with [`PLAN_HORIZON_SHARE`] of
/// `horizon_s` [s], less what the measured hand `x_hand` [m] is ahead of the plan over
/// `horizon_s` (never negative).
pub fn plan_floor(
    (x_plan, v_plan): (f64, f64),
    x_hand: f64,
    lim: &HandLimits,
    horizon_s: f64,
) -> f64 {
    let d = lim.direction;
    let on_plan = (d * v_plan).min(speed_limit(
        lim.x_goal,
        x_plan,
        d,
        horizon_s * PLAN_HORIZON_SHARE,
    ));
    let ahead = (d * (x_hand - x_plan)).max(0.0);
    (on_plan - ahead / horizon_s).max(0.0)
}

/// One cycle of `dt` [s]: the reference acceleration `a_ref` [m/s²] integrated into `cmd`, the
/// target speed limited by Eq. (70) with the measured hand position `x_measured` [m], no lower
/// than [`plan_floor`] of the plan's hand `plan` = (position [m], velocity [m/s]).
pub fn step(
    cmd: &mut AxisCommand,
    (a_ref, plan): (f64, (f64, f64)),
    x_measured: f64,
    lim: &HandLimits,
    dt: f64,
) {
    let v0 = cmd.v;
    let mut v = cmd.v + a_ref * dt;
    cmd.limited = false;
    if let Some(h) = lim.horizon_s {
        let v_lim = speed_limit(lim.x_goal, x_measured, lim.direction, h)
            .max(plan_floor(plan, x_measured, lim, h));
        if lim.direction * v > v_lim {
            v = lim.direction * v_lim;
            cmd.limited = true;
        }
    }
    // The hand pushes (or pulls) on: it does not back off when the plan decelerates more than
    // the limited command had accelerated.
    v = lim.direction * (lim.direction * v).max(0.0);
    let mut x = cmd.x + v * dt;
    if lim.direction * (x - lim.x_goal) > 0.0 {
        // The goal reached: stop there (a command already past it stays).
        x = if lim.direction * (cmd.x - lim.x_goal) > 0.0 {
            cmd.x
        } else {
            lim.x_goal
        };
        v = (x - cmd.x) / dt;
    }
    cmd.a = (v - v0) / dt;
    cmd.v = v;
    cmd.x = x;
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.005;

    fn lim(h: Option<f64>) -> HandLimits {
        HandLimits {
            x_goal: 0.10,
            direction: 1.0,
            horizon_s: h,
        }
    }

    #[test]
    fn integrates_the_acceleration_when_unlimited() {
        let mut c = AxisCommand::default();
        for _ in 0..100 {
            let x = c.x;
            step(&mut c, (0.2, (0.0, 0.0)), x, &lim(None), DT);
        }
        // 0.5 s at 0.2 m/s²: v = 0.1 m/s, x ≈ ½ a t² = 0.025 m (semi-implicit Euler: + a t dt / 2).
        assert!((c.v - 0.1).abs() < 1e-12, "{}", c.v);
        assert!((c.x - 0.025).abs() < 3e-4, "{}", c.x);
        assert!(!c.limited);
    }

    #[test]
    fn eq70_caps_the_speed_by_the_distance_to_go() {
        let mut c = AxisCommand {
            v: 0.5,
            ..Default::default()
        };
        // The hand measured 0.06 m short of the goal: V_limit = 0.06 m/s with t = 1 s.
        step(&mut c, (1.0, (0.0, 0.0)), 0.04, &lim(Some(1.0)), DT);
        assert!(c.limited);
        assert!((c.v - 0.06).abs() < 1e-12);
        // A hand held back at the start stays limited however long the plan accelerates.
        let mut c = AxisCommand::default();
        for _ in 0..1000 {
            step(&mut c, (1.0, (0.0, 0.0)), 0.0, &lim(Some(1.0)), DT);
            assert!(c.v <= 0.1 + 1e-12);
        }
    }

    #[test]
    fn a_hand_on_its_plan_is_not_capped_one_ahead_of_it_is() {
        // 5 mm to go at the plan's 0.065 m/s: Eq. (70) alone caps at 0.025 m/s (t = 0.2 s);
        // on the plan's distance over t / 4, 0.1 m/s: the plan's speed stands.
        let on_plan = (0.095, 0.065);
        let l = lim(Some(0.2));
        assert!((speed_limit(0.10, 0.095, 1.0, 0.2) - 0.025).abs() < 1e-12);
        let mut c = AxisCommand {
            x: 0.095,
            v: 0.065,
            ..Default::default()
        };
        step(&mut c, (0.0, on_plan), 0.095, &l, DT);
        assert!(!c.limited && (c.v - 0.065).abs() < 1e-12);
        // 4 mm ahead of its plan (a light box): the floor is 0.065 − 0.004 / 0.2 = 0.045 m/s.
        assert!((plan_floor(on_plan, 0.099, &l, 0.2) - 0.045).abs() < 1e-12);
        let mut c = AxisCommand {
            x: 0.099,
            v: 0.065,
            ..Default::default()
        };
        step(&mut c, (0.0, on_plan), 0.099, &l, DT);
        assert!(c.limited && (c.v - 0.045).abs() < 1e-12, "{}", c.v);
        // A plan that would stop at once 1 mm short of the goal at 0.27 m/s is rounded off by
        // Eq. (70) on its own distance over t / 4: 0.001 / 0.05 = 0.02 m/s.
        assert!((plan_floor((0.099, 0.27), 0.099, &l, 0.2) - 0.02).abs() < 1e-12);
        // A pull mirrors it.
        let pull = HandLimits {
            x_goal: -0.10,
            direction: -1.0,
            horizon_s: Some(0.2),
        };
        assert!((plan_floor((-0.095, -0.065), -0.099, &pull, 0.2) - 0.045).abs() < 1e-12);
    }

    #[test]
    fn never_passes_the_goal_and_pulls_mirror_pushes() {
        let mut c = AxisCommand::default();
        for _ in 0..2000 {
            let x = c.x;
            step(&mut c, (1.0, (0.0, 0.0)), x, &lim(None), DT);
            assert!(c.x <= 0.10 + 1e-15);
        }
        assert_eq!(c.x, 0.10);
        let pull = HandLimits {
            x_goal: -0.03,
            direction: -1.0,
            horizon_s: Some(1.0),
        };
        let mut c = AxisCommand::default();
        for _ in 0..2000 {
            let x = c.x;
            step(&mut c, (-1.0, (0.0, 0.0)), x, &pull, DT);
            assert!(c.x >= -0.03 - 1e-15 && c.v <= 0.0);
        }
        // With the limit the approach is exponential, time constant t = 1 s: after 10 s the
        // hand is e^-10 of the way short.
        assert!((c.x + 0.03).abs() < 0.03 * 1e-4, "{}", c.x);
    }
}
