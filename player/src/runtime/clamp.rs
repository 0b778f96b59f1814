//! Joint targets are never sent past a joint's range, nor as anything but a finite number.

use wbc_model::Joint;

/// Writes into `targets` the controller's joint angles `q` clamped to the joints' ranges; a
/// non-finite angle is replaced by the encoder's `encoders` (hold where the joint is). Marks
/// each joint that had to be changed in `clamped`; returns how many were.
pub fn clamp_targets(
    joints: &[Joint],
    q: &[f64],
    encoders: &[f64],
    targets: &mut [f64],
    clamped: &mut [bool],
) -> u64 {
    let mut n = 0;
    for (j, jt) in joints.iter().enumerate() {
        let c = q[j].clamp(jt.lower, jt.upper);
        if c != q[j] || !q[j].is_finite() {
            n += 1;
            clamped[j] = true;
        }
        targets[j] = if q[j].is_finite() { c } else { encoders[j] };
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn joint(lower: f64, upper: f64) -> Joint {
        Joint {
            name: "j".into(),
            link: 1,
            axis: Vector3::z(),
            lower,
            upper,
            velocity_limit: f64::INFINITY,
            effort_limit: f64::INFINITY,
            servo_kp: 0.0,
        }
    }

    #[test]
    fn out_of_range_and_non_finite_targets_never_leave() {
        let joints = [joint(-1.0, 1.0), joint(-1.0, 1.0), joint(-1.0, 1.0)];
        let mut t = [0.0; 3];
        let mut c = [false; 3];
        let n = clamp_targets(
            &joints,
            &[0.5, 2.0, f64::NAN],
            &[0.1, 0.2, 0.3],
            &mut t,
            &mut c,
        );
        assert_eq!(n, 2);
        assert_eq!(t, [0.5, 1.0, 0.3]);
        assert_eq!(c, [false, true, true]);
    }
}
