//! A walk (`kind = "walk"`) under the contract (issue 32): compiled, then played in headless
//! MuJoCo on the floor with the walking feedback, as `wbc play` plays it; a gait that falls
//! is refused, naming the step it falls in, its length and its time.

use wbc_compiler::compile::{CompileError, CompileOptions, Plan, Robot, TaskSource};
use wbc_compiler::walk::WalkSpec;

use super::trial::{Trial, WalkPlay};
use super::{FastestError, Outcome};

/// Where a walk fell.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkFall {
    /// When [s].
    pub t_s: f64,
    /// The step it was in (1-based; 0: before the first lift-off), of how many.
    pub step: usize,
    /// Steps planned.
    pub steps: usize,
    /// That step's length [m].
    pub length_m: f64,
    /// The step's time from lift-off to landing [s].
    pub swing_s: f64,
    /// Why (the player's fall test).
    pub reason: String,
}

/// Compiles the walk `task` and plays it with `trial`.
pub fn compile(
    task: &TaskSource,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Result<Outcome, FastestError> {
    let mut compiled = crate::contract::compile(task, opts)?;
    let spec = WalkSpec::from_toml(&task.text, &task.origin).map_err(CompileError::from)?;
    let (robot, _) = Robot::for_task(&spec.model, &task.dir)?;
    let mut outcome = Outcome {
        compiled: compiled.clone(),
        plays: Vec::new(),
        chosen: None,
        completed_source: None,
        walk: None,
    };
    if robot.text != Robot::hrp4().text {
        return Ok(outcome);
    }
    let play = play(&compiled, trial)?;
    if let Some((t_s, reason)) = &play.fell {
        let fall = fall_at(&compiled.plan, *t_s, reason);
        if !opts.allow_infeasible {
            return Err(FastestError::WalkFalls {
                task: task.origin.clone(),
                fall: Box::new(fall),
            });
        }
        compiled.warnings.push(format!(
            "compiled with --allow-infeasible: the gait falls in MuJoCo at {:.2} s",
            fall.t_s
        ));
        outcome.compiled = compiled;
    }
    outcome.walk = Some(play);
    Ok(outcome)
}

/// Plays the compiled walk through a temporary plan file.
fn play(
    compiled: &wbc_compiler::compile::Compiled,
    trial: &dyn Trial,
) -> Result<WalkPlay, FastestError> {
    let file = super::trial::plan_file(compiled)?;
    trial
        .play_walk(file.path())
        .map_err(|why| FastestError::CannotChoose {
            task: compiled.name().to_string(),
            what: format!("the walk cannot be played in MuJoCo: {why}"),
        })
}

/// The step a walk falls in at `t_s` [s].
fn fall_at(plan: &Plan, t_s: f64, reason: &str) -> WalkFall {
    let steps: &[wbc_compiler::walk::Step] = match plan {
        Plan::Walk { steps, .. } => steps,
        _ => &[],
    };
    let k = steps.iter().filter(|s| s.lift_s <= t_s).count();
    let (length_m, swing_s) = k
        .checked_sub(1)
        .and_then(|i| steps.get(i))
        .map_or((0.0, 0.0), |s| {
            ((s.to - s.from).xy().norm(), s.land_s - s.lift_s)
        });
    WalkFall {
        t_s,
        step: k,
        steps: steps.len(),
        length_m,
        swing_s,
        reason: reason.to_string(),
    }
}
