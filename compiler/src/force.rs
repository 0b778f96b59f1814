//! The hands' force on the object along x: its reference (Eq. 66 while it ramps up to the
//! breakaway, Eq. 63 while the object moves, then the release), and the force a lean of the
//! CoM balances (Eq. 64).

use std::f64::consts::PI;

use crate::task::{G, TaskSpec};
use crate::timeline::Timeline;

/// The planned object acceleration along its direction of motion during the move: a smooth
/// speed-up over the first quarter, then constant speed, covering `cruise_m` in `duration`
/// [m/s²]. (The object slows down and stops by friction when the force is released.)
fn move_acceleration(t: f64, duration: f64, cruise_m: f64) -> f64 {
    let ta = 0.25 * duration;
    let v_cruise = cruise_m / (duration - ta / 2.0);
    if (0.0..ta).contains(&t) {
        v_cruise / ta * (1.0 - (2.0 * PI * t / ta).cos())
    } else {
        0.0
    }
}

/// The force reference on the object along x at time `t` [N].
pub(crate) fn force_reference(spec: &TaskSpec, tl: &Timeline, t: f64) -> f64 {
    let o = &spec.object;
    let sign = spec.kind.sign();
    let sliding = o.sliding_force();
    if t < tl.contact {
        0.0
    } else if t < tl.breakaway {
        // Eq. (66): F_max sin(π t / (2 t_max)), the ramp until the object gives way.
        sign * o.breakaway_force() * (PI / (2.0 * o.t_max_s) * (t - tl.contact)).sin()
    } else if t < tl.move_end {
        // Eq. (63): μ M g + M a, a the planned acceleration.
        let a = move_acceleration(t - tl.breakaway, spec.phases.move_s, tl.cruise_m);
        sign * (sliding + o.mass_kg * a)
    } else if t < tl.arc_end {
        0.0 // the door swings freely once unlatched
    } else if t < tl.release_end {
        let f_end = if spec.arc.is_some() {
            0.0
        } else {
            sign * sliding
        };
        f_end * (PI / (2.0 * spec.phases.release_s) * (t - tl.arc_end)).cos()
    } else {
        0.0
    }
}

/// Eq. (64): the hand force a CoM output y − ZMP_ref [m] balances, for a robot of `mass` [kg]
/// with the hands `z_hand` [m] high [N].
pub(crate) fn balanced_force(mass: f64, z_hand: f64) -> impl Fn(f64) -> f64 {
    move |dy| mass * G / z_hand * dy
}
