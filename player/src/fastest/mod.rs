//! `wbc compile` with the player in the loop (issue 32): the fastest timing that plays, chosen
//! for the durations a task leaves out, and every planted push proved against its declared
//! mass tolerance by playing it, instead of the blanket force-range rule.
//!
//! - [`trial`]: the plays (the seam [`trial::Trial`], which MuJoCo implements in
//!   `crate::sim::trial`) and their verdict.
//! - [`search`]: the candidates, from a fast human push to five times slower.
//! - [`completed`]: the task with the chosen durations written in, the source the plan file
//!   records and `--write-task` writes.
//! - [`suggest`]: what would compile when a task is refused (`--suggest`).
//!
//! - [`walk`]: a walk (`kind = "walk"`) played on the floor, refused if it falls.
//!
//! - [`walk_push`]: a push that walks, its move and hold fitted to its steps.
//!
//! Kicks compile as before ([`crate::contract::compile`]).

pub mod balanced;
pub mod completed;
pub mod search;
pub mod suggest;
pub mod trial;
pub mod walk;
pub mod walk_push;

use std::time::Instant;

use wbc_compiler::compile::{CompileError, CompileOptions, Compiled, Robot, TaskSource};
use wbc_compiler::task::TaskSpec;
use wbc_compiler::task_file;
use wbc_model::number::Short;

use completed::Choice;
use trial::{NotPlayed, Refused, Trial, TrialPlay, verdict_of};

/// What the search chose.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// The durations chosen, in the timeline's order [s].
    pub durations: Vec<Choice>,
    /// The candidate's scale of the search's shape [1].
    pub scale: f64,
    /// Candidates compiled, and how many of them were played.
    pub candidates: usize,
    /// Candidates played.
    pub played: usize,
    /// Wall-clock time of the search [s].
    pub search_s: f64,
}

/// A compiled task, with what its plays showed and what was chosen.
pub struct Outcome {
    /// The plan (its recorded source is the completed task when timing was chosen).
    pub compiled: Compiled,
    /// The plays that accepted it (empty when none ran: a kick, a walk, a walking push, or no
    /// MuJoCo).
    pub plays: Vec<TrialPlay>,
    /// The timing chosen, when the task left some out.
    pub chosen: Option<Chosen>,
    /// The completed task's text, when timing was chosen.
    pub completed_source: Option<String>,
    /// A walk's play on the floor, when it ran.
    pub walk: Option<trial::WalkPlay>,
}

/// Why a task was refused.
#[derive(Debug, thiserror::Error)]
pub enum FastestError {
    /// The task, the planner or the contract's dry run.
    #[error(transparent)]
    Compile(#[from] CompileError),
    /// The plan's generalized ZMP leaves its region, as `wbc check` finds ([`balanced`]).
    #[error(
        "{task}: the plan's generalized ZMP leaves its region at {t_s:.3} s (margin {margin_m:.4} m; wbc check refuses it); give the task more time (or leave its timing out for wbc compile to choose) or lower the force (--allow-infeasible compiles it anyway)"
    )]
    Unbalanced {
        /// The task.
        task: String,
        /// When [s].
        t_s: f64,
        /// By how much [m] (negative).
        margin_m: f64,
    },
    /// The plan compiles, and its plays refuse it.
    #[error(
        "{task}: refused: {refused}; give the task more time (or leave its timing out for wbc compile to choose), lower the force or narrow object.mass_tolerance (--allow-infeasible compiles it anyway)"
    )]
    Played {
        /// The task.
        task: String,
        /// The play that refused it.
        refused: Box<Refused>,
    },
    /// No candidate timing compiles and plays.
    #[error(
        "{task}: no timing plays: {tried} candidates up to {slowest}× the fastest ({played} played); the last: {last}"
    )]
    NoTiming {
        /// The task.
        task: String,
        /// Candidates tried.
        tried: usize,
        /// Candidates played.
        played: usize,
        /// The slowest scale tried [1].
        slowest: Short,
        /// Why the last one was refused.
        last: String,
    },
    /// A walk falls when played.
    #[error(
        "{task}: the gait falls in MuJoCo at {:.2} s, in step {} of {} (the foot travels {:.3} m in {:.2} s): {}{}; shorten the steps (walk.step_length_m) or give them more time (walk.step_s) (--allow-infeasible compiles it anyway)",
        fall.t_s, fall.step, fall.steps, fall.length_m, fall.swing_s, fall.reason, fall.speed_note()
    )]
    WalkFalls {
        /// The task.
        task: String,
        /// Where and why.
        fall: Box<walk::WalkFall>,
    },
    /// Timing left out where it cannot be chosen.
    #[error("{task}: {what}")]
    CannotChoose {
        /// The task.
        task: String,
        /// Why, and what to give.
        what: String,
    },
}

/// Compiles `task` as `wbc compile` does: the contract's dry run, then, for a planted push or
/// pull and with a `trial`, the plays; a task that leaves durations out gets the fastest
/// timing that passes both.
pub fn compile(
    task: &TaskSource,
    opts: &CompileOptions,
    trial: Option<&dyn Trial>,
) -> Result<Outcome, FastestError> {
    let plain = |c| Outcome {
        compiled: c,
        plays: Vec::new(),
        chosen: None,
        completed_source: None,
        walk: None,
    };
    let kind = task_file::kind_of(&task.text, &task.origin).map_err(CompileError::from)?;
    match (kind.as_str(), trial) {
        ("walk", Some(trial)) => return walk::compile(task, opts, trial),
        ("walk" | "kick", _) => return Ok(plain(crate::contract::compile(task, opts)?)),
        _ => {}
    }
    let spec = TaskSpec::from_toml(&task.text, &task.origin).map_err(CompileError::from)?;
    let cannot = |what: String| FastestError::CannotChoose {
        task: task.origin.clone(),
        what,
    };
    let free: Vec<_> = spec.free.fields().collect();
    let trial = match trial {
        Some(t) if bundled_robot(task, &spec)? => t,
        _ => {
            if !free.is_empty() {
                let why = if trial.is_some() {
                    "choosing timing plays candidates in MuJoCo's scenes, which hold the bundled HRP-4 only"
                } else {
                    "choosing timing plays candidates in MuJoCo, and this build has none"
                };
                return Err(cannot(format!("{why}: give {}", free.join(", "))));
            }
            return Ok(plain(crate::contract::compile(task, opts)?));
        }
    };
    let opts = played(&spec, opts);
    if free.is_empty() {
        return given(task, &spec, &opts, trial);
    }
    choose(task, &spec, &opts, trial)
}

/// The plan [`compile`] gives `task` if its plays accept it, when that plan does not depend on
/// the plays (its timing is all given): a sweep plays its cells on it while the plays judge
/// it. `None` when the plays choose the plan (timing left out, walks) or it cannot be made.
/// A guess: the caller compares it with [`compile`]'s plan.
pub fn provisional(task: &TaskSource, opts: &CompileOptions) -> Option<Compiled> {
    let kind = task_file::kind_of(&task.text, &task.origin).ok()?;
    match kind.as_str() {
        "walk" => return None,
        "kick" => return crate::contract::compile(task, opts).ok(),
        _ => {}
    }
    let spec = TaskSpec::from_toml(&task.text, &task.origin).ok()?;
    if spec.free.fields().next().is_some() {
        return None;
    }
    let opts = if bundled_robot(task, &spec).ok()? {
        played(&spec, opts)
    } else {
        *opts
    };
    crate::contract::compile(task, &opts).ok()
}

/// `opts` as [`compile`] plans a task its plays judge: a push (or a cart's pull) held to its
/// mass tolerance by the plays instead of the force-range rule.
fn played(spec: &TaskSpec, opts: &CompileOptions) -> CompileOptions {
    CompileOptions {
        played_tolerance: spec.mass_sets_force(),
        ..*opts
    }
}

/// Whether `spec` is for the bundled HRP-4, the robot of the scenes the plays use.
fn bundled_robot(task: &TaskSource, spec: &TaskSpec) -> Result<bool, FastestError> {
    let (robot, _) = Robot::for_task(&spec.model, &task.dir)?;
    Ok(robot.text == Robot::hrp4().text)
}

/// A task whose timing is all given: compiled, then played.
fn given(
    task: &TaskSource,
    spec: &TaskSpec,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Result<Outcome, FastestError> {
    let mut compiled = crate::contract::compile(task, opts)?;
    if let Ok(Some((t_s, margin_m))) = balanced::leaves_region(&compiled) {
        let refusal = FastestError::Unbalanced {
            task: task.origin.clone(),
            t_s,
            margin_m,
        };
        if !opts.allow_infeasible {
            return Err(refusal);
        }
        compiled
            .warnings
            .push(format!("compiled with --allow-infeasible: {refusal}"));
    }
    let plays = match verdict_of(spec, &compiled, trial, trial::GIVEN)? {
        Ok(p) => p,
        Err(NotPlayed::CannotPlay(why)) => {
            // Held to the force-range rule instead, as before the plays.
            let unplayed = CompileOptions {
                played_tolerance: false,
                ..*opts
            };
            compiled = crate::contract::compile(task, &unplayed)?;
            compiled.warnings.push(format!(
                "not played against the mass tolerance ({why}): the force-range rule held instead"
            ));
            Vec::new()
        }
        Err(NotPlayed::Refused(refused)) if opts.allow_infeasible => {
            compiled
                .warnings
                .push(format!("compiled with --allow-infeasible: {refused}"));
            Vec::new()
        }
        Err(NotPlayed::Refused(refused)) => {
            return Err(FastestError::Played {
                task: task.origin.clone(),
                refused,
            });
        }
    };
    Ok(Outcome {
        compiled,
        plays,
        chosen: None,
        completed_source: None,
        walk: None,
    })
}

/// The smallest planned ZMP margin inside the support polygon [m] (∞ without samples).
fn planned_margin(c: &Compiled) -> f64 {
    c.motion().map_or(f64::INFINITY, |m| {
        m.traj
            .samples
            .iter()
            .map(|s| s.zmp.support_margin)
            .fold(f64::INFINITY, f64::min)
    })
}

/// `opts` refusing what the contract refuses: a candidate is judged, never forced
/// (`--allow-infeasible` applies to the choice only).
fn strict(opts: &CompileOptions) -> CompileOptions {
    CompileOptions {
        allow_infeasible: false,
        ..*opts
    }
}

/// The search: the first candidate, fast to slow, that compiles and plays.
fn choose(
    task: &TaskSource,
    spec: &TaskSpec,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Result<Outcome, FastestError> {
    let t0 = Instant::now();
    let strict = strict(opts);
    let (mut tried, mut played, mut last) = (0, 0, String::new());
    let scales = search::scales(spec);
    let mut slowest = scales[0];
    let mut fallback = None;
    'scales: for &scale in scales {
        slowest = scale;
        // The shortest approach the contract accepts at this scale (one try when the task
        // gives its approach).
        let approaches: &[f64] = if spec.free.approach {
            &search::APPROACHES
        } else {
            &[0.0]
        };
        let mut accepted = None;
        for &approach_s in approaches {
            let durations = search::candidate(spec, &spec.free, scale, approach_s);
            let (durations, source, compiled) = walk_push::fit(task, spec, durations, &strict)?;
            tried += 1;
            fallback.get_or_insert_with(|| source.clone());
            match compiled {
                Ok(c) if planned_margin(&c) < search::PLANNED_MARGIN_MIN_M => {
                    last = format!(
                        "the planned ZMP comes within {:.4} m of the feet's edge (at least {} m wanted)",
                        planned_margin(&c),
                        search::PLANNED_MARGIN_MIN_M
                    );
                }
                Ok(c) => match balanced::leaves_region(&c) {
                    Ok(Some((t, margin))) => {
                        last = format!(
                            "the plan's GZMP leaves its region at {t:.3} s (margin {margin:.4} m; wbc check refuses it)"
                        );
                    }
                    _ => {
                        accepted = Some((durations, source, c));
                        break;
                    }
                },
                Err(e @ (CompileError::Plan { .. } | CompileError::Infeasible { .. })) => {
                    last = e.to_string();
                }
                Err(e) => return Err(e.into()),
            }
        }
        let Some((durations, source, compiled)) = accepted else {
            continue 'scales;
        };
        played += 1;
        let candidate = search::apply(spec, &durations);
        match verdict_of(&candidate, &compiled, trial, trial::CHOSEN)? {
            Ok(plays) => {
                let chosen = Chosen {
                    durations,
                    scale,
                    candidates: tried,
                    played,
                    search_s: t0.elapsed().as_secs_f64(),
                };
                return Ok(Outcome {
                    compiled,
                    plays,
                    chosen: Some(chosen),
                    completed_source: Some(source.text),
                    walk: None,
                });
            }
            Err(NotPlayed::Refused(refused)) => last = refused.to_string(),
            Err(NotPlayed::CannotPlay(why)) => {
                return Err(FastestError::CannotChoose {
                    task: task.origin.clone(),
                    what: format!(
                        "choosing timing plays candidates in MuJoCo, and this plan cannot be played there: {why}"
                    ),
                });
            }
        }
        if played >= search::MAX_PLAYED {
            break;
        }
    }
    let refusal = FastestError::NoTiming {
        task: task.origin.clone(),
        tried,
        played,
        slowest: Short(slowest),
        last,
    };
    match fallback {
        Some(source) if opts.allow_infeasible => {
            let mut compiled = crate::contract::compile(&source, opts)?;
            compiled
                .warnings
                .push(format!("compiled with --allow-infeasible: {refusal}"));
            Ok(Outcome {
                compiled,
                plays: Vec::new(),
                chosen: None,
                completed_source: Some(source.text),
                walk: None,
            })
        }
        _ => Err(refusal),
    }
}
