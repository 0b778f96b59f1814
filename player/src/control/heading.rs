//! The waist's heading while the feet turn (issue 34): a walk that turns in place turns the
//! soles by the plan, and the base must turn with them, or the hip yaw joints run out of
//! range. The RMC itself does not turn the base (its momentum target has no angular
//! momentum, and the base's rotation is weighted down), so the reference configuration's base
//! is turned about the vertical towards the feet's mean heading, the legs' closed-form IK then
//! placing the soles where the plan has them from the turned base. The rotation that the RMC
//! solved for (roll, pitch) is kept.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// How fast the base's heading follows the feet's [1/s] (a time constant of 0.25 s).
pub const HEADING_GAIN: f64 = 4.0;

/// The fastest the base turns [rad/s].
pub const MAX_TURN_RATE: f64 = 1.0;

/// The heading of a rotation: the turn of its x axis about the vertical [rad].
pub fn heading(r: &Matrix3<f64>) -> f64 {
    r[(1, 0)].atan2(r[(0, 0)])
}

/// The mean heading of the two feet's headings `yaw` [rad] (on the circle).
pub fn mean_heading(yaw: [f64; 2]) -> f64 {
    let (s, c) = yaw
        .iter()
        .map(|y| y.sin_cos())
        .fold((0.0, 0.0), |(s, c), (a, b)| (s + a, c + b));
    s.atan2(c)
}

/// `base_rot` turned about the vertical towards the heading `target` [rad] for one period of
/// `dt` [s].
pub fn turn_towards(base_rot: &Matrix3<f64>, target: f64, dt: f64) -> Matrix3<f64> {
    let err = wrap(target - heading(base_rot));
    let rate = (HEADING_GAIN * err).clamp(-MAX_TURN_RATE, MAX_TURN_RATE);
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), rate * dt);
    turn.matrix() * base_rot
}

/// `a` in (−π, π] [rad].
pub fn wrap(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let w = a - two_pi * (a / two_pi).round();
    if w <= -std::f64::consts::PI {
        w + two_pi
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_base_turns_towards_the_feet_and_keeps_its_tilt() {
        let tilt = *Rotation3::from_axis_angle(&Vector3::y_axis(), 0.02).matrix();
        let mut r = tilt;
        for _ in 0..800 {
            r = turn_towards(&r, 1.2, 0.005);
        }
        assert!((heading(&r) - 1.2).abs() < 1e-3, "{}", heading(&r));
        // The tilt is the same, seen from the turned heading.
        let back = Rotation3::from_axis_angle(&Vector3::z_axis(), -heading(&r));
        assert!((back.matrix() * r - tilt).abs().max() < 1e-3);
        // Never faster than the limit.
        let one = turn_towards(&Matrix3::identity(), 3.0, 0.005);
        assert!((heading(&one) - MAX_TURN_RATE * 0.005).abs() < 1e-12);
        assert!((mean_heading([0.2, 0.4]) - 0.3).abs() < 1e-12);
        assert!((mean_heading([3.0, -3.0]).abs() - std::f64::consts::PI).abs() < 1e-9);
        assert!((wrap(3.5) - (3.5 - std::f64::consts::TAU)).abs() < 1e-12);
    }
}
