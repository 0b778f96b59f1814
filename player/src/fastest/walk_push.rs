//! A push that walks, timed by the compiler (issue 32): its steps keep their length
//! (`walk.step_length_m`) and set the pace, so the move is as short as that length allows at
//! the steps' time, and the hold lasts until the walk has ended. The planner says how far
//! off a candidate is (a step landing too far ahead, a walk ending after the plan), and
//! [`fit`] lengthens the move or the hold by that much; a move whose legs cannot keep up in
//! the dry run is lengthened by a fifth.

use wbc_compiler::compile::{CompileError, CompileOptions, Compiled, TaskSource};
use wbc_compiler::error::{PlanError, WalkPushError};
use wbc_compiler::task::TaskSpec;
use wbc_compiler::timing::Duration;

use super::completed::{Choice, source_with, to_ms};

/// The cruise's share of the move (the object's speed ramps up over the first and down over
/// the last sixteenth: its cruise speed is the cruise distance over 0.875 of the move) [1].
const CRUISE_SHARE: f64 = 0.875;

/// The first guess of the move is this share of the bound from the full distance (the
/// cruise is shorter than the distance by the release's slide; [`fit`] lengthens a move
/// that is too short) [1].
const FIRST_GUESS: f64 = 0.96;

/// The move is lengthened in steps of this much [s].
const MOVE_QUANTUM_S: f64 = 0.05;

/// Standing on both feet after the walk's last shift before the plan ends [s].
const SETTLE_AFTER_WALK_S: f64 = 0.5;

/// The longest move or hold a task may have (`phases.move_s`, `phases.hold_s`) [s].
const MAX_DURATION_S: f64 = 30.0;

/// A move the dry run's legs cannot follow is lengthened by this factor [1] (issue 32's
/// false reject: a walking push whose every candidate ran the base ahead of the feet, while
/// its own, longer move played standing).
const LEG_SLOWER: f64 = 1.2;

/// How many times a candidate is refitted before it is given up.
const FITS: usize = 6;

/// The shortest move whose steps of `step_s` [s] keep up with the object within
/// `walk.step_length_m` (a first guess; [`fit`] corrects it) [s]: each foot lands where the
/// object will be a step later, so a step leads the other foot by the object's speed times
/// `step_s`, at most the step length.
pub fn move_for_steps(spec: &TaskSpec, step_s: f64) -> f64 {
    let length = spec
        .walk
        .as_ref()
        .and_then(|w| w.step_length_m)
        .unwrap_or(0.15);
    let bound = spec.phases.distance_m.abs() * step_s / (CRUISE_SHARE * length);
    quantum_up(FIRST_GUESS * bound)
}

fn quantum_up(v: f64) -> f64 {
    to_ms((v / MOVE_QUANTUM_S - 1e-9).ceil() * MOVE_QUANTUM_S)
}

/// A fitted candidate: the durations finally written, the completed task and what its
/// compile gave.
pub type Fitted = (Vec<Choice>, TaskSource, Result<Compiled, CompileError>);

/// A candidate's compiled plan: `durations` written into `task` and compiled with `opts`;
/// for a push that walks, its free move and hold lengthened (at most [`FITS`] times) while
/// the planner says by how much they fall short.
pub fn fit(
    task: &TaskSource,
    spec: &TaskSpec,
    mut durations: Vec<Choice>,
    opts: &CompileOptions,
) -> Result<Fitted, CompileError> {
    let mut tries = 0;
    loop {
        let source = source_with(task, &durations)?;
        let compiled = crate::contract::compile(&source, opts);
        tries += 1;
        let current = |d: Duration| durations.iter().find(|c| c.0 == d).map(|c| c.1);
        let change = match &compiled {
            Err(CompileError::Plan {
                error:
                    PlanError::WalkPush(WalkPushError::StepTooLong {
                        lead_m, limit_m, ..
                    }),
                ..
            }) => current(Duration::Move)
                .map(|v| (Duration::Move, quantum_up(v * lead_m / limit_m * 1.005))),
            Err(CompileError::Plan {
                error: PlanError::WalkPush(WalkPushError::EndsLate { walk_end_s, end_s }),
                ..
            }) => current(Duration::Hold).map(|v| {
                (
                    Duration::Hold,
                    to_ms(v + walk_end_s - end_s + SETTLE_AFTER_WALK_S),
                )
            }),
            // The dry run's legs cannot keep up with the base (it runs ahead of the feet): a
            // slower object, the same steps.
            Err(CompileError::Infeasible { error, .. }) if error.limb.ends_with("leg") => {
                current(Duration::Move).map(|v| (Duration::Move, quantum_up(v * LEG_SLOWER)))
            }
            Err(_) => None,
            Ok(_) => return Ok((durations, source, compiled)),
        };
        // Past the field's range (30 s) the planner's refusal stands.
        let Some((d, v)) =
            change.filter(|(_, v)| spec.walk.is_some() && tries < FITS && *v <= MAX_DURATION_S)
        else {
            return Ok((durations, source, compiled));
        };
        for c in durations.iter_mut().filter(|c| c.0 == d) {
            c.1 = v;
        }
    }
}
