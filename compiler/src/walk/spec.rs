//! The `[walk]` section of a task, and the walking-only task (`kind = "walk"`, the stepping
//! stone to pushing while walking): where the feet go and how fast.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::feet::Foot;
use crate::task_file::{TaskError, check};

/// One footstep given by the task: which foot, and where its sole frame lands (x, y) [m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FootstepSpec {
    /// `right` or `left`.
    pub foot: Foot,
    /// Where its sole frame's origin lands, x [m], in [−3, 3] of the start.
    pub x_m: f64,
    /// And y [m], in [−1, 1] of the start.
    pub y_m: f64,
    /// The sole's turn about the vertical when it lands [rad], in [−π, π] of the start's
    /// (0: facing +x, as at the start; > 0 turns left).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub yaw_rad: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Where a walk ends (`[walk.goal]`): the feet side by side about this pose, reached by steps
/// straight ahead, then side steps, then turning in place.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WalkGoal {
    /// Forward, from the feet's midpoint at the start [m], in [−3, 3].
    #[serde(default)]
    pub x_m: f64,
    /// To the left [m], in [−1, 1].
    #[serde(default)]
    pub y_m: f64,
    /// The turn at the end [rad], in [−π, π] (> 0: to the left).
    #[serde(default)]
    pub yaw_rad: f64,
}

/// How the robot walks (`[walk]`): either a distance in steps of a length, or a list of
/// footsteps. All distances along +x from where the feet start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WalkMotion {
    /// How far the feet end up ahead of where they start [m], in (0, 5]; with
    /// `step_length_m`, instead of `footsteps`.
    #[serde(default)]
    pub distance_m: Option<f64>,
    /// The advance of each footstep over the one before it [m], in [0.02, 0.3]; the last
    /// steps are shorter to end at `distance_m` with the feet side by side.
    #[serde(default)]
    pub step_length_m: Option<f64>,
    /// The footsteps, in order, instead of `distance_m` and `step_length_m` (1 to 100).
    #[serde(default)]
    pub footsteps: Option<Vec<FootstepSpec>>,
    /// A pose to walk to, instead of `distance_m` or `footsteps`: straight ahead in steps of
    /// `step_length_m`, then side steps, then turning in place in turns of at most
    /// `turn_step_rad`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<WalkGoal>,
    /// The most a turning footstep turns the feet [rad], in [0.05, 0.5] (with `goal`).
    #[serde(
        default = "default_turn_step",
        skip_serializing_if = "is_default_turn_step"
    )]
    pub turn_step_rad: f64,
    /// The foot that steps first (with `distance_m`): `right` (default) or `left`.
    #[serde(default = "default_first")]
    pub first_foot: Foot,
    /// One step: single support then double support [s], in [0.3, 4]; left out, `wbc
    /// compile` chooses it (0.8 s until then).
    #[serde(default = "default_step")]
    pub step_s: f64,
    /// The double-support part of each step [s], in [0.05, step_s − 0.2]; left out, `wbc
    /// compile` chooses it (0.2 s until then, shortened to fit the step).
    #[serde(default = "default_double_support")]
    pub double_support_s: f64,
    /// How high the swing foot rises [m], in [0.01, 0.15].
    #[serde(default = "default_height")]
    pub step_height_m: f64,
    /// Standing still before the ZMP moves onto the first support foot [s], in [1, 10]. The
    /// preview servo sees the steps 1.6 s ahead: from rest, a ZMP that starts moving 1 s in
    /// starts the CoM with a jerk whose ZMP spikes 1.3 cm past the plan, 0.5 s in 17 cm
    /// (1.5 s: 0.3 mm).
    #[serde(default = "default_start")]
    pub start_s: f64,
    /// Standing after the last step (the ZMP back between the feet) [s], in [0.5, 10].
    #[serde(default = "default_end")]
    pub end_s: f64,
}

fn default_turn_step() -> f64 {
    DEFAULT_TURN_STEP_RAD
}
fn is_default_turn_step(x: &f64) -> bool {
    *x == DEFAULT_TURN_STEP_RAD
}

/// A goal's steps straight ahead unless `step_length_m` says [m].
pub const DEFAULT_GOAL_STEP_M: f64 = 0.15;

/// How far a turning footstep turns the feet unless the task says [rad] (14°: at 20° the
/// turned heel of HRP-4 passes 2 mm from the other sole).
pub const DEFAULT_TURN_STEP_RAD: f64 = 0.25;

fn default_first() -> Foot {
    Foot::Right
}
fn default_step() -> f64 {
    crate::timing::NOMINAL.step_s
}
fn default_double_support() -> f64 {
    crate::timing::NOMINAL.double_support_s
}
fn default_height() -> f64 {
    0.04
}
fn default_start() -> f64 {
    1.5
}
fn default_end() -> f64 {
    1.5
}

/// The most footsteps a task may list or generate.
pub const MAX_FOOTSTEPS: usize = 100;

impl WalkMotion {
    /// Fits the placeholder of a step timing left out (`free`) to the one given: a double
    /// support left out shrinks to fit a short step, a step left out grows to hold a long
    /// double support ([`crate::timing::Nominal`]).
    pub fn fit_free(&mut self, free: &crate::timing::FreeTiming) {
        let n = crate::timing::NOMINAL;
        match (free.step, free.double_support) {
            (false, true) => self.double_support_s = n.double_support_for(self.step_s),
            (true, false) => self.step_s = n.step_for(self.double_support_s),
            _ => {}
        }
    }

    /// Sets `walk.step_s` or `walk.double_support_s` (other durations are not the walk's).
    pub fn set_duration(&mut self, d: crate::timing::Duration, v: f64) {
        match d {
            crate::timing::Duration::Step => self.step_s = v,
            crate::timing::Duration::DoubleSupport => self.double_support_s = v,
            _ => {}
        }
    }

    /// This walk, covering `distance` [m] when it gives neither a distance nor footsteps (a
    /// push's walk follows the object).
    pub fn with_distance(&self, distance: f64) -> Self {
        let mut w = self.clone();
        if w.footsteps.is_none() && w.distance_m.is_none() && w.goal.is_none() {
            w.distance_m = Some(distance);
        }
        w
    }

    /// Refuses what a push's or pull's walk does not take: its footsteps follow the object
    /// over `phases.distance_m` from the breakaway to the end of the move.
    pub fn validate_in_push(&self) -> Result<(), TaskError> {
        let refuse = |field, value: String, allowed| {
            Err(TaskError::Range {
                field,
                value,
                allowed,
            })
        };
        if let Some(steps) = &self.footsteps {
            return refuse(
                "walk.footsteps",
                format!("{} footsteps", steps.len()),
                "none in a push or pull: its footsteps follow the object",
            );
        }
        if self.goal.is_some() {
            return refuse(
                "walk.goal",
                "a goal".into(),
                "none in a push or pull: the walk covers phases.distance_m",
            );
        }
        if let Some(d) = self.distance_m {
            return refuse(
                "walk.distance_m",
                format!("{d}"),
                "none in a push or pull: the walk covers phases.distance_m",
            );
        }
        if self.start_s != default_start() {
            return refuse(
                "walk.start_s",
                format!("{}", self.start_s),
                "none in a push or pull: the steps start at the breakaway (phases)",
            );
        }
        if self.end_s != default_end() {
            return refuse(
                "walk.end_s",
                format!("{}", self.end_s),
                "none in a push or pull: the feet come side by side as the object stops",
            );
        }
        Ok(())
    }

    /// Checks every field against its range (`walk.…` in messages).
    pub fn validate(&self) -> Result<(), TaskError> {
        check(
            "walk.step_s",
            self.step_s,
            (0.3..=4.0).contains(&self.step_s),
            "[0.3, 4] s",
        )?;
        let ds = self.double_support_s;
        check(
            "walk.double_support_s",
            ds,
            ds >= 0.05 && ds <= self.step_s - 0.2 + 1e-9,
            "[0.05, walk.step_s − 0.2] s",
        )?;
        check(
            "walk.step_height_m",
            self.step_height_m,
            (0.01..=0.15).contains(&self.step_height_m),
            "[0.01, 0.15] m",
        )?;
        check(
            "walk.start_s",
            self.start_s,
            (1.0..=10.0).contains(&self.start_s),
            "[1, 10] s",
        )?;
        check(
            "walk.end_s",
            self.end_s,
            (0.5..=10.0).contains(&self.end_s),
            "[0.5, 10] s",
        )?;
        check(
            "walk.turn_step_rad",
            self.turn_step_rad,
            (0.05..=0.5).contains(&self.turn_step_rad),
            "[0.05, 0.5] rad",
        )?;
        if let Some(g) = &self.goal {
            if self.footsteps.is_some() || self.distance_m.is_some() {
                return Err(TaskError::Range {
                    field: "walk.goal",
                    value: "a goal with distance_m or footsteps".into(),
                    allowed: "either goal (and step_length_m), distance_m and step_length_m, or footsteps",
                });
            }
            check(
                "walk.goal.x_m",
                g.x_m,
                (-3.0..=3.0).contains(&g.x_m),
                "[-3, 3] m",
            )?;
            check(
                "walk.goal.y_m",
                g.y_m,
                (-1.0..=1.0).contains(&g.y_m),
                "[-1, 1] m",
            )?;
            let pi = std::f64::consts::PI;
            check(
                "walk.goal.yaw_rad",
                g.yaw_rad,
                (-pi..=pi).contains(&g.yaw_rad),
                "[-π, π] rad",
            )?;
            let l = self.step_length_m.unwrap_or(DEFAULT_GOAL_STEP_M);
            return check(
                "walk.step_length_m",
                l,
                (0.02..=0.3).contains(&l),
                "[0.02, 0.3] m",
            );
        }
        match (&self.footsteps, self.distance_m, self.step_length_m) {
            (Some(steps), None, None) => {
                if steps.is_empty() || steps.len() > MAX_FOOTSTEPS {
                    return Err(TaskError::Range {
                        field: "walk.footsteps",
                        value: format!("{} footsteps", steps.len()),
                        allowed: "1 to 100 footsteps",
                    });
                }
                for s in steps {
                    check(
                        "walk.footsteps.x_m",
                        s.x_m,
                        (-3.0..=3.0).contains(&s.x_m),
                        "[-3, 3] m",
                    )?;
                    check(
                        "walk.footsteps.y_m",
                        s.y_m,
                        (-1.0..=1.0).contains(&s.y_m),
                        "[-1, 1] m",
                    )?;
                    check(
                        "walk.footsteps.yaw_rad",
                        s.yaw_rad,
                        (-std::f64::consts::PI..=std::f64::consts::PI).contains(&s.yaw_rad),
                        "[-π, π] rad",
                    )?;
                }
                Ok(())
            }
            (None, Some(d), Some(l)) => {
                check("walk.distance_m", d, d > 0.0 && d <= 5.0, "(0, 5] m")?;
                check(
                    "walk.step_length_m",
                    l,
                    (0.02..=0.3).contains(&l),
                    "[0.02, 0.3] m",
                )?;
                if (d / l).ceil() as usize + 1 > MAX_FOOTSTEPS {
                    return Err(TaskError::Range {
                        field: "walk.step_length_m",
                        value: wbc_model::number::short(l),
                        allowed: "at least walk.distance_m / 99",
                    });
                }
                Ok(())
            }
            _ => Err(TaskError::Range {
                field: "walk",
                value: "a mix of distance_m, step_length_m and footsteps".into(),
                allowed: "either distance_m and step_length_m, footsteps, or goal",
            }),
        }
    }
}

/// A walking-only task (`kind = "walk"`): no object, the hands held where they start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WalkSpec {
    /// Task name.
    pub name: String,
    /// `walk`.
    pub kind: String,
    /// Control period [s], in (0, 0.05].
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// The robot's MJCF file, relative to the task file.
    #[serde(default = "default_model")]
    pub model: std::path::PathBuf,
    /// The key frame the robot starts from.
    #[serde(default = "default_key")]
    pub initial_key: String,
    /// The steps.
    pub walk: WalkMotion,
    /// Which step durations the file leaves out, for `wbc compile` to choose (not a field of
    /// the file).
    #[serde(skip)]
    #[schemars(skip)]
    pub free: crate::timing::FreeTiming,
}

fn default_dt() -> f64 {
    0.005
}
fn default_model() -> std::path::PathBuf {
    crate::task_file::DEFAULT_MODEL.into()
}
fn default_key() -> String {
    "half_sitting".into()
}

impl WalkSpec {
    /// Parses and validates TOML text (`path` for messages).
    pub fn from_toml(text: &str, path: &str) -> Result<Self, TaskError> {
        let mut spec: WalkSpec = crate::task_file::parse_toml(text, path)?;
        spec.free = crate::timing::FreeTiming::of_walk_toml(text);
        spec.walk.fit_free(&spec.free);
        check(
            "dt_s",
            spec.dt_s,
            (crate::task_file::MIN_DT_S..=0.05).contains(&spec.dt_s),
            "[1e-5, 0.05] s",
        )?;
        if spec.kind != "walk" {
            return Err(TaskError::Range {
                field: "kind",
                value: spec.kind.clone(),
                allowed: "walk",
            });
        }
        spec.walk.validate()?;
        Ok(spec)
    }
}
