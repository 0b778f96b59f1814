//! A walk (`kind = "walk"`) under the contract (issue 32): compiled, then played in headless
//! MuJoCo on the floor with the walking feedback, as `wbc play` plays it; a gait that falls
//! is refused, naming the step it falls in, its length and its time. A walk that leaves out
//! `walk.step_s` or `walk.double_support_s` gets the fastest gait that stands.

use wbc_compiler::compile::{CompileError, CompileOptions, Plan, Robot, TaskSource};
use wbc_compiler::format::summary::JointAtSpeedLimit;
use wbc_compiler::walk::WalkSpec;

use std::time::Instant;

use wbc_compiler::timing::{Duration, NOMINAL};
use wbc_model::number::Short;

use super::completed::{Choice, source_with, to_ms};
use super::search;
use super::trial::{self, Trial, WalkPlay};
use super::{Chosen, FastestError, Outcome};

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
    /// The joint that ran at its velocity limit most often before the fall, and the periods
    /// played until then, when it did in [`SPEED_LIMITED_SHARE`] of them at least.
    pub at_speed_limit: Option<(JointAtSpeedLimit, u64)>,
}

/// The share of a walk's periods with a joint at its velocity limit beyond which a fall's
/// refusal names it [1]. walk_1m: 3 of 1600 periods (0.2 %); accepted random gaits of
/// 0.19–0.27 m steps in 0.7–0.9 s: 4–11 % (a knee); the refused ones of 0.26–0.30 m in
/// 0.61–0.93 s: 16–19 % before the fall, and all six stand with the legs' limits tripled
/// (they then ask the knees for 5.0–7.9 rad/s; HRP-4's: 2.62 rad/s).
pub const SPEED_LIMITED_SHARE: f64 = 0.02;

impl WalkFall {
    /// The refusal's words on the joint speed, "" when it was not at its limit for long.
    pub fn speed_note(&self) -> String {
        match &self.at_speed_limit {
            Some((j, cycles)) => format!(
                "; {} ran at its velocity limit ({:.2} rad/s) in {} of the {} periods before the fall: the steps ask the legs for more speed than their joints give",
                j.joint, j.limit_rad_s, j.cycles, cycles
            ),
            None => String::new(),
        }
    }
}

/// Compiles the walk `task` and plays it with `trial`; a walk that leaves its step timing
/// out gets the fastest gait that stands ([`choose`]).
pub fn compile(
    task: &TaskSource,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Result<Outcome, FastestError> {
    let spec = WalkSpec::from_toml(&task.text, &task.origin).map_err(CompileError::from)?;
    let (robot, _) = Robot::for_task(&spec.model, &task.dir)?;
    let bundled = robot.text == Robot::hrp4().text;
    if spec.free.any() {
        if !bundled {
            return Err(FastestError::CannotChoose {
                task: task.origin.clone(),
                what: format!(
                    "choosing a gait plays it in MuJoCo's floor scene, which holds the bundled HRP-4 only: give {}",
                    spec.free.fields().collect::<Vec<_>>().join(", ")
                ),
            });
        }
        return choose(task, &spec, opts, trial);
    }
    let mut compiled = crate::contract::compile(task, opts)?;
    let mut outcome = Outcome {
        compiled: compiled.clone(),
        plays: Vec::new(),
        chosen: None,
        completed_source: None,
        walk: None,
    };
    if !bundled {
        return Ok(outcome);
    }
    let play = play(&compiled, trial)?;
    if let Some((t_s, reason)) = &play.fell {
        let mut fall = fall_at(&compiled.plan, *t_s, reason);
        fall.at_speed_limit = play
            .at_speed_limit
            .clone()
            .filter(|(j, cycles)| j.cycles as f64 >= SPEED_LIMITED_SHARE * (*cycles).max(1) as f64);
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
    if play.fell.is_none()
        && let Some(w) = strays(&play)
    {
        outcome.compiled.warnings.push(w);
    }
    outcome.walk = Some(play);
    Ok(outcome)
}

/// Beyond this distance of a landing from its footstep a walk that stands is accepted with a
/// warning [m]: it stands, but not on its plan (walk_1m lands within 2 mm; accepted random
/// gaits of 0.24–0.27 m steps in 0.7–0.9 s land up to 0.36 m off, their ZMP on the soles' edges).
pub const LANDING_STRAY_M: f64 = 0.05;

/// The warning for a walk that stands but strays from its plan: its landings beyond
/// [`LANDING_STRAY_M`] or its ZMP closer to the feet's edge than [`trial::CHOSEN`]'s margin.
pub fn strays(play: &WalkPlay) -> Option<String> {
    let margin_min = trial::CHOSEN.margin_min_m.unwrap_or(0.0);
    if play.landing_error_max_m <= LANDING_STRAY_M && play.zmp_margin_min_m >= margin_min {
        return None;
    }
    let speed = play
        .at_speed_limit
        .as_ref()
        .filter(|(j, cycles)| j.cycles as f64 >= SPEED_LIMITED_SHARE * (*cycles).max(1) as f64)
        .map_or(String::new(), |(j, cycles)| {
            format!(
                "; {} ran at its velocity limit ({:.2} rad/s) in {} of {} periods",
                j.joint, j.limit_rad_s, j.cycles, cycles
            )
        });
    Some(format!(
        "the gait stands in MuJoCo but strays from its plan: landings up to {:.3} m off their footsteps, the ZMP's least margin inside the feet {:.4} m ({margin_min} m wanted){speed}; shorten the steps (walk.step_length_m) or give them more time (walk.step_s)",
        play.landing_error_max_m, play.zmp_margin_min_m
    ))
}

/// The fastest gait that stands: the free step durations from fast to slow
/// ([`search::WALK_SCALES`] of [`search::STEP_S`], the double support
/// [`NOMINAL`]'s fitted to the step), each compiled and played on the floor; the first that
/// stands with the ZMP [`trial::CHOSEN`]'s margin inside the feet is the choice.
fn choose(
    task: &TaskSource,
    spec: &WalkSpec,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Result<Outcome, FastestError> {
    let t0 = Instant::now();
    let strict = super::strict(opts);
    let margin_min = trial::CHOSEN.margin_min_m.unwrap_or(0.0);
    let (mut tried, mut played, mut last) = (0, 0, String::new());
    let mut seen: Vec<Vec<Choice>> = Vec::new();
    for &scale in &search::WALK_SCALES {
        let durations = gait(spec, scale);
        if seen.contains(&durations) {
            continue;
        }
        seen.push(durations.clone());
        let source = source_with(task, &durations)?;
        tried += 1;
        let compiled = match crate::contract::compile(&source, &strict) {
            Ok(c) => c,
            Err(e @ (CompileError::Plan { .. } | CompileError::Task(_))) => {
                last = e.to_string();
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        played += 1;
        let walk = play(&compiled, trial)?;
        last = match &walk.fell {
            Some((t, why)) => format!("the gait falls at {t:.2} s: {why}"),
            None if walk.zmp_margin_min_m < margin_min => format!(
                "the ZMP comes within {:.4} m of the feet's edge (at least {margin_min} m wanted)",
                walk.zmp_margin_min_m
            ),
            None => {
                let chosen = Chosen {
                    durations,
                    scale,
                    candidates: tried,
                    played,
                    search_s: t0.elapsed().as_secs_f64(),
                };
                return Ok(Outcome {
                    compiled,
                    plays: Vec::new(),
                    chosen: Some(chosen),
                    completed_source: Some(source.text),
                    walk: Some(walk),
                });
            }
        };
    }
    Err(FastestError::NoTiming {
        task: task.origin.clone(),
        tried,
        played,
        slowest: Short(search::WALK_SCALES[search::WALK_SCALES.len() - 1]),
        last,
    })
}

/// The free step durations of `spec` at `scale` [s].
fn gait(spec: &WalkSpec, scale: f64) -> Vec<Choice> {
    let w = &spec.walk;
    let step_s = if spec.free.step {
        to_ms((search::STEP_S * scale).clamp(0.3, 4.0))
    } else {
        w.step_s
    };
    let mut out = Vec::new();
    if spec.free.step {
        out.push((Duration::Step, step_s));
    }
    if spec.free.double_support {
        out.push((
            Duration::DoubleSupport,
            to_ms(NOMINAL.double_support_for(step_s)),
        ));
    }
    out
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
        at_speed_limit: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn play(landing_error_max_m: f64, zmp_margin_min_m: f64) -> WalkPlay {
        WalkPlay {
            fell: None,
            zmp_margin_min_m,
            distance_m: 1.0,
            landing_error_max_m,
            at_speed_limit: Some((
                JointAtSpeedLimit {
                    joint: "L_KNEE_P".into(),
                    cycles: 200,
                    limit_rad_s: 2.62,
                },
                2000,
            )),
        }
    }

    #[test]
    fn a_walk_that_stands_off_its_plan_is_accepted_with_a_warning() {
        assert_eq!(strays(&play(0.002, 0.03)), None);
        let w = strays(&play(0.358, -0.0001)).expect("a warning");
        assert!(
            w.contains("landings up to 0.358 m off their footsteps"),
            "{w}"
        );
        assert!(
            w.contains("L_KNEE_P ran at its velocity limit (2.62 rad/s) in 200 of 2000"),
            "{w}"
        );
        // The ZMP on the soles' edge alone warns too.
        assert!(strays(&play(0.01, 0.001)).is_some());
    }
}
