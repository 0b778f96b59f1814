//! The plays that decide whether a plan is safe against what its prior knowledge may have got
//! wrong (issue 32): the plan played against the object it was planned for, then against
//! the ends of the task's `object.mass_tolerance`. [`Trial`] is the seam: MuJoCo implements
//! it (`crate::sim::trial`), a test can too; [`verdict`] turns the plays into accept or refuse.

use std::path::Path;
use wbc_compiler::format::summary::JointAtSpeedLimit;

use wbc_compiler::compile::{CompileError, Compiled};
use wbc_compiler::task::TaskSpec;
use wbc_model::number::Short;

/// What one play of a plan showed.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialPlay {
    /// The object's mass over the planned mass [1].
    pub mass_ratio: f64,
    /// The robot fell.
    pub fell: bool,
    /// The guard aborted the plan, and when [s].
    pub aborted_at_s: Option<f64>,
    /// The object's travel over the task's distance [1] (`None`: a door).
    pub distance_ratio: Option<f64>,
    /// The smallest ZMP margin inside the support polygon [m].
    pub zmp_margin_min_m: f64,
    /// When the object came to rest (a box) or the door reached 30° [s].
    pub done_at_s: Option<f64>,
}

/// What a walk's play showed.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkPlay {
    /// The robot fell, when [s] and why.
    pub fell: Option<(f64, String)>,
    /// The smallest ZMP margin inside the support polygon [m].
    pub zmp_margin_min_m: f64,
    /// How far the base walked [m].
    pub distance_m: f64,
    /// The largest distance of a landing from its planned footstep [m] (capture stepping's
    /// moves included).
    pub landing_error_max_m: f64,
    /// The joint that ran at its velocity limit most often before any fall, and the periods
    /// played until then.
    pub at_speed_limit: Option<(JointAtSpeedLimit, u64)>,
}

/// Plays a plan file against an object `mass_ratio` times the planned mass, or a walk. `Sync`:
/// [`verdict`] runs a plan's plays side by side.
pub trait Trial: Sync {
    /// One play of the push or pull plan in `plan`; `Err` where the play could not run at all
    /// (a message).
    fn play(&self, plan: &Path, mass_ratio: f64) -> Result<TrialPlay, String>;
    /// One play of the walk plan in `plan` (`kind = "walk"`), on the floor.
    fn play_walk(&self, plan: &Path) -> Result<WalkPlay, String>;
}

/// What the play against the planned object must show beyond standing without an abort.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Demands {
    /// The least share of the task's distance the object moves [1].
    pub distance_min: Option<f64>,
    /// The least ZMP margin inside the support polygon [m].
    pub margin_min_m: Option<f64>,
}

/// A task's own timing: standing is enough (a short travel under the hand-speed limiter is
/// the dry run's warning, as before the plays).
pub const GIVEN: Demands = Demands {
    distance_min: None,
    margin_min_m: None,
};

/// A timing the compiler chooses: the object at least 0.95 of the way (the fastest
/// candidates cut the hands' last approach short under the limiter) and the ZMP 5 mm inside
/// the feet.
pub const CHOSEN: Demands = Demands {
    distance_min: Some(0.95),
    margin_min_m: Some(0.005),
};
// At the tolerance's ends the robot must stand; the guard may abort (the bundled
// push_box_10kg, the thesis's, rides the feet's edge against 15 kg, margin 0.1 mm, and
// stands).

/// Why a plan is refused by its plays.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("played in MuJoCo against a {mass} kg object ({ratio}× the planned mass): {what}")]
pub struct Refused {
    /// The object's mass [kg].
    pub mass: Short,
    /// Its ratio to the planned mass [1].
    pub ratio: Short,
    /// What went wrong, with the amount.
    pub what: String,
    /// The play.
    pub play: TrialPlay,
}

/// Why the plays did not accept a plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NotPlayed {
    /// A play refused it.
    #[error(transparent)]
    Refused(Box<Refused>),
    /// It cannot be played here (a control period MuJoCo's step does not divide, a scene
    /// that does not take it…): the message.
    #[error("it cannot be played in MuJoCo: {0}")]
    CannotPlay(String),
}

/// The mass ratios a plan of `spec` is played at, in order: the tolerance's high and low
/// ends (the likelier to refuse, so judged first), then the planned object. A pull along an
/// `[arc]` (the fridge door) plays only its own door; a straight pull (the cart) plays the
/// tolerance as a push does.
pub fn ratios(spec: &TaskSpec) -> Vec<f64> {
    if !spec.mass_sets_force() {
        return vec![1.0];
    }
    let [low, high] = spec.object.mass_tolerance();
    let mut r: Vec<f64> = [high, low].into_iter().filter(|x| *x != 1.0).collect();
    r.push(1.0);
    r
}

/// Plays the plan file `plan` (a plan of `spec`) at every one of [`ratios`], side by side on
/// the threads of the current rayon pool (the plays are deterministic, so the verdict does not
/// depend on how they are spread), and judges them in order: `Ok` with the plays, or why the
/// first that refuses it does.
pub fn verdict(
    spec: &TaskSpec,
    plan: &Path,
    trial: &dyn Trial,
    demands: Demands,
) -> Result<Vec<TrialPlay>, NotPlayed> {
    use rayon::prelude::*;
    let played: Vec<Result<TrialPlay, String>> = ratios(spec)
        .into_par_iter()
        .map(|ratio| trial.play(plan, ratio))
        .collect();
    let mut plays = Vec::new();
    for (ratio, play) in ratios(spec).into_iter().zip(played) {
        let play = play.map_err(NotPlayed::CannotPlay)?;
        if let Some(what) = trouble(&play, demands) {
            return Err(NotPlayed::Refused(Box::new(Refused {
                // To the gram: 1.5 × 29.787 kg printed 44.680499999999995.
                mass: Short((spec.object.mass_kg * ratio * 1e3).round() / 1e3),
                ratio: Short(ratio),
                what,
                play,
            })));
        }
        plays.push(play);
    }
    Ok(plays)
}

/// [`verdict`] on a compiled plan, written to a temporary file for the plays (uncompressed:
/// the bytes differ from the written plan's only in their compression).
pub fn verdict_of(
    spec: &TaskSpec,
    compiled: &Compiled,
    trial: &dyn Trial,
    demands: Demands,
) -> Result<Result<Vec<TrialPlay>, NotPlayed>, CompileError> {
    let file = plan_file(compiled)?;
    Ok(verdict(spec, file.path(), trial, demands))
}

/// `compiled` written to a temporary plan file (uncompressed), the one way a plan streams into
/// a play; the file goes when the handle drops.
pub fn plan_file(compiled: &Compiled) -> Result<tempfile::NamedTempFile, CompileError> {
    let bytes = compiled.to_bytes_with(wbc_compiler::format::Compression::None)?;
    let io = |e: std::io::Error| {
        CompileError::Encode(wbc_compiler::format::FormatError::Io {
            path: "a temporary plan file for the plays".into(),
            message: e.to_string(),
        })
    };
    let file = tempfile::Builder::new()
        .prefix("wbc-trial-")
        .suffix(".mcap")
        .tempfile()
        .map_err(io)?;
    std::fs::write(file.path(), &bytes).map_err(io)?;
    Ok(file)
}

/// What is wrong with `play`, if anything.
fn trouble(play: &TrialPlay, demands: Demands) -> Option<String> {
    if play.fell {
        return Some("the robot falls".into());
    }
    if play.mass_ratio == 1.0 {
        if let Some(t) = play.aborted_at_s {
            return Some(format!("the guard aborts the plan at {t:.3} s"));
        }
        if let (Some(d), Some(min)) = (play.distance_ratio, demands.distance_min)
            && d < min
        {
            return Some(format!(
                "the object moves {d:.2} of the distance (at least {min} wanted)"
            ));
        }
        if let Some(min) = demands.margin_min_m
            && play.zmp_margin_min_m < min
        {
            return Some(format!(
                "the ZMP comes within {:.4} m of the feet's edge (at least {min} m wanted)",
                play.zmp_margin_min_m
            ));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn play(ratio: f64) -> TrialPlay {
        TrialPlay {
            mass_ratio: ratio,
            fell: false,
            aborted_at_s: None,
            distance_ratio: Some(1.0),
            zmp_margin_min_m: 0.03,
            done_at_s: Some(1.8),
        }
    }

    #[test]
    fn a_matched_play_must_finish_the_task_and_the_ends_must_stand() {
        assert_eq!(trouble(&play(1.0), CHOSEN), None);
        let short = TrialPlay {
            distance_ratio: Some(0.8),
            ..play(1.0)
        };
        assert!(
            trouble(&short, CHOSEN)
                .unwrap()
                .contains("0.80 of the distance")
        );
        assert_eq!(
            trouble(&short, GIVEN),
            None,
            "a task's own timing need only stand"
        );
        let aborted_end = TrialPlay {
            aborted_at_s: Some(1.2),
            zmp_margin_min_m: 0.0,
            ..play(0.6)
        };
        assert_eq!(
            trouble(&aborted_end, CHOSEN),
            None,
            "aborting is fine at an end"
        );
        let fell = TrialPlay {
            fell: true,
            ..play(1.5)
        };
        assert_eq!(trouble(&fell, GIVEN).as_deref(), Some("the robot falls"));
        let toe = TrialPlay {
            zmp_margin_min_m: 0.0,
            ..play(0.6)
        };
        assert_eq!(trouble(&toe, CHOSEN), None, "an end need only stand");
    }
}
