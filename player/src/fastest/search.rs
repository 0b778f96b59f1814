//! The search for the fastest timing that plays (issue 32). The force's part of the timeline
//! follows one shape, a fast human push (the thesis's authors chose by hand, §6.3: "moving
//! the target object quickly and avoid falling"): the force rises in 0.4 s, the object moves
//! at 0.25 m/s (at least 0.4 s), the force is released in 0.2 s (a door's arc: 1 s), then a
//! 1 s hold lets the CoM settle. That shape is scaled from 0.75 to 6 ([`SCALES`]). At each
//! scale the approach is the shortest of [`APPROACHES`] that the contract accepts (the
//! planner and the dry run through the controller: the preview servo leans the CoM ahead of
//! the force, and too short an approach kicks the planned ZMP off the feet at the start)
//! with the planned ZMP [`PLANNED_MARGIN_MIN_M`] inside the feet;
//! that candidate is played against its mass tolerance ([`super::trial`]). The first to pass
//! both is the choice. Given durations are kept as they are.
//!
//! A push that walks ([`super::walk_push`]) scales its steps instead ([`WALK_SCALES`]): its
//! move is as short as the steps' length allows at their pace, and its hold lasts until the
//! walk has ended.

use wbc_compiler::task::TaskSpec;
use wbc_compiler::timing::{Duration, FreeTiming, NOMINAL};

use super::completed::{Choice, to_ms};

/// The shape's durations at scale 1 [s].
const T_MAX_S: f64 = 0.4;
const RELEASE_S: f64 = 0.2;
/// The object's mean speed during the move at scale 1 [m/s], and the shortest move [s].
const MOVE_SPEED_MPS: f64 = 0.25;
const MOVE_MIN_S: f64 = 0.4;
/// The door's arc at scale 1 [s].
const ARC_S: f64 = 1.0;
/// The hold after the release when the task leaves it out [s]: the CoM settles over the
/// feet (the preview servo's output within a millimetre of its reference about 0.6 s after
/// the force ends). A door's arc comes after the hold: it gets none.
pub const HOLD_S: f64 = 1.0;

/// The scales tried, fast to slow [1]: finer where the fastest plans are, then coarser, so
/// that a task needing the thesis's slow timing is reached within [`MAX_PLAYED`] plays.
pub const SCALES: [f64; 6] = [0.75, 1.0, 1.5, 2.5, 4.0, 6.0];

/// A walking push's scales [1]: its step at scale 1 is [`STEP_S`], and the fastest steps
/// that stand are within a tenth of it (steps of 0.6–0.65 s drift 0.1 m off their landings
/// in MuJoCo on push_walk_10kg; 0.7 s stays within 25 mm).
pub const WALK_SCALES: [f64; 6] = [0.75, 0.875, 1.0, 1.25, 1.5, 2.5];

/// A step at scale 1, when a walk leaves its timing out [s] (walk_1m's).
pub const STEP_S: f64 = 0.8;

/// The scales for `spec`: a push that walks takes [`WALK_SCALES`].
pub fn scales(spec: &TaskSpec) -> &'static [f64] {
    if spec.walk.is_some() {
        &WALK_SCALES
    } else {
        &SCALES
    }
}

/// The approaches tried at each scale, short to long [s].
pub const APPROACHES: [f64; 16] = [
    0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4, 1.7, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0,
];

/// At most this many candidates that compile are played (each costs a few plays in MuJoCo):
/// past them the task is refused with the last one's reason.
pub const MAX_PLAYED: usize = 5;

/// A candidate's planned ZMP must keep at least this far inside the support polygon [m]: a
/// short approach that puts it on the edge at the start (the preview servo leaning the CoM
/// ahead of the force) leaves the GZMP region of `wbc check` by a fraction of a millimetre.
pub const PLANNED_MARGIN_MIN_M: f64 = 0.005;

/// The durations of the candidate at `scale` with an approach of `approach_s` [s] for `spec`,
/// whose free durations are `free`, in the timeline's order [s].
pub fn candidate(spec: &TaskSpec, free: &FreeTiming, scale: f64, approach_s: f64) -> Vec<Choice> {
    let distance = spec.phases.distance_m.abs();
    let walk = spec.walk.as_ref();
    let step_s = walk.map(|w| {
        if free.step {
            to_ms((STEP_S * scale).clamp(0.3, 4.0))
        } else {
            w.step_s
        }
    });
    Duration::ALL
        .into_iter()
        .filter(|d| free.is_free(*d))
        .map(|d| {
            let (v, lo, hi) = match d {
                Duration::Approach => (approach_s, 0.1, 30.0),
                Duration::TMax => (T_MAX_S * scale, 0.05, 30.0),
                // A walking push: as slow as its steps' length and time allow.
                Duration::Move if walk.is_some() => (
                    super::walk_push::move_for_steps(spec, step_s.unwrap_or(STEP_S)),
                    0.1,
                    30.0,
                ),
                Duration::Move => (
                    (distance / MOVE_SPEED_MPS).max(MOVE_MIN_S) * scale,
                    0.1,
                    30.0,
                ),
                Duration::Step => (step_s.unwrap_or(STEP_S), 0.3, 4.0),
                Duration::DoubleSupport => (
                    NOMINAL.double_support_for(step_s.unwrap_or(STEP_S)),
                    0.05,
                    3.8,
                ),
                Duration::Release => (RELEASE_S * scale, 0.05, 10.0),
                // A door's arc follows the hold: no hold before it.
                Duration::Hold if spec.arc.is_some() => (0.0, 0.0, 30.0),
                Duration::Hold => (HOLD_S, 0.0, 30.0),
                Duration::Arc => (ARC_S * scale, 0.1, 30.0),
            };
            (d, to_ms(v.clamp(lo, hi)))
        })
        .collect()
}

/// `spec` with the durations of `choice` set, none left free.
pub fn apply(spec: &TaskSpec, choice: &[Choice]) -> TaskSpec {
    let mut s = spec.clone();
    for &(d, v) in choice {
        s.set_duration(d, v);
    }
    s.free = FreeTiming::default();
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_scale_the_free_durations_and_keep_the_hold() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tasks/push_box_10kg.toml"
        ))
        .unwrap();
        let spec = TaskSpec::from_toml(&text, "push_box_10kg").unwrap();
        let free = FreeTiming {
            approach: true,
            t_max: true,
            move_: true,
            release: true,
            hold: true,
            ..FreeTiming::default()
        };
        let c = candidate(&spec, &free, 1.0, 0.8);
        assert_eq!(
            c,
            [
                (Duration::Approach, 0.8),
                (Duration::TMax, 0.4),
                (Duration::Move, 0.4),
                (Duration::Release, 0.2),
                (Duration::Hold, 1.0)
            ]
        );
        let slow = candidate(&spec, &free, 2.5, 0.8);
        assert_eq!(slow[2], (Duration::Move, 1.0));
        assert_eq!(slow[4], (Duration::Hold, 1.0));
        let s = apply(&spec, &c);
        assert_eq!(
            (s.phases.approach_s, s.object.t_max_s, s.phases.move_s),
            (0.8, 0.4, 0.4)
        );
    }
}
