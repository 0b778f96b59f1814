//! The durations a push or pull task may leave out, for `wbc compile` to choose (issue 32):
//! which ones a file leaves out ([`FreeTiming`]), and the values a spec carries for them until
//! they are chosen ([`NOMINAL`]: the thesis's push_box_10kg).
//!
//! A `[walk]` (a walking push, or a walk) may leave out `walk.step_s` and
//! `walk.double_support_s` too.
//!
//! A task that gives its move's timing (`phases.approach_s`, `phases.move_s` and
//! `object.t_max_s`, required before timing was optional) keeps the old defaults for the rest
//! (`release_s` 0.4 s, `hold_s` 0 s) and compiles as before. A task that leaves any of those
//! three out gets every duration it leaves out chosen.

use serde::Deserialize;
use serde::de::IgnoredAny;

/// The durations a spec carries where its file gives none, until `wbc compile` chooses them
/// [s]: the thesis's push_box_10kg (approach 2 s, force ramp 2 s, move 1.6 s), the release and
/// hold defaults, and the fridge door's arc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nominal {
    /// `phases.approach_s` [s].
    pub approach_s: f64,
    /// `object.t_max_s` [s].
    pub t_max_s: f64,
    /// `phases.move_s` [s].
    pub move_s: f64,
    /// `phases.release_s` [s].
    pub release_s: f64,
    /// `phases.hold_s` [s].
    pub hold_s: f64,
    /// `arc.duration_s` [s].
    pub arc_s: f64,
    /// `walk.step_s` [s]: walk_1m's step.
    pub step_s: f64,
    /// `walk.double_support_s` [s]: walk_1m's.
    pub double_support_s: f64,
}

/// See [`Nominal`].
pub const NOMINAL: Nominal = Nominal {
    approach_s: 2.0,
    t_max_s: 2.0,
    move_s: 1.6,
    release_s: 0.4,
    hold_s: 0.0,
    arc_s: 4.0,
    step_s: 0.8,
    double_support_s: 0.2,
};

impl Nominal {
    /// The double support a step of `step_s` [s] carries when the task leaves it out [s]:
    /// [`NOMINAL`]'s, shortened to leave 0.2 s on one foot, at least 0.05 s (the ranges of
    /// `walk.double_support_s`).
    pub fn double_support_for(&self, step_s: f64) -> f64 {
        ms(self.double_support_s.min(step_s - 0.2).max(0.05))
    }

    /// The step a double support of `double_support_s` [s] gets when the task leaves the step
    /// out [s]: [`NOMINAL`]'s, at least 0.2 s more than the double support.
    pub fn step_for(&self, double_support_s: f64) -> f64 {
        ms(self.step_s.max(double_support_s + 0.2))
    }
}

/// `v` [s] rounded to the millisecond.
fn ms(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// One of the durations a push or pull task may leave out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Duration {
    /// `phases.approach_s`.
    Approach,
    /// `object.t_max_s`.
    TMax,
    /// `phases.move_s`.
    Move,
    /// `phases.release_s`.
    Release,
    /// `phases.hold_s`.
    Hold,
    /// `arc.duration_s`.
    Arc,
    /// `walk.step_s`.
    Step,
    /// `walk.double_support_s`.
    DoubleSupport,
}

impl Duration {
    /// Every one, in the timeline's order (the gait's last: it runs through the move).
    pub const ALL: [Duration; 8] = [
        Self::Approach,
        Self::TMax,
        Self::Move,
        Self::Release,
        Self::Hold,
        Self::Arc,
        Self::Step,
        Self::DoubleSupport,
    ];

    /// Its dotted field name in the task file.
    pub fn field(self) -> &'static str {
        match self {
            Self::Approach => "phases.approach_s",
            Self::TMax => "object.t_max_s",
            Self::Move => "phases.move_s",
            Self::Release => "phases.release_s",
            Self::Hold => "phases.hold_s",
            Self::Arc => "arc.duration_s",
            Self::Step => "walk.step_s",
            Self::DoubleSupport => "walk.double_support_s",
        }
    }
}

/// Which of a push or pull task's durations its file leaves out: `wbc compile` chooses those.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FreeTiming {
    /// `phases.approach_s`.
    pub approach: bool,
    /// `object.t_max_s`.
    pub t_max: bool,
    /// `phases.move_s`.
    pub move_: bool,
    /// `phases.release_s`.
    pub release: bool,
    /// `phases.hold_s`.
    pub hold: bool,
    /// `arc.duration_s` (a task with an `[arc]`).
    pub arc: bool,
    /// `walk.step_s` (a task with a `[walk]`).
    pub step: bool,
    /// `walk.double_support_s` (a task with a `[walk]`).
    pub double_support: bool,
}

impl FreeTiming {
    /// Whether any duration is left to choose.
    pub fn any(&self) -> bool {
        Duration::ALL.iter().any(|d| self.is_free(*d))
    }

    /// Whether `d` is left to choose.
    pub fn is_free(&self, d: Duration) -> bool {
        match d {
            Duration::Approach => self.approach,
            Duration::TMax => self.t_max,
            Duration::Move => self.move_,
            Duration::Release => self.release,
            Duration::Hold => self.hold,
            Duration::Arc => self.arc,
            Duration::Step => self.step,
            Duration::DoubleSupport => self.double_support,
        }
    }

    /// The dotted names of the durations left to choose, in the timeline's order.
    pub fn fields(&self) -> impl Iterator<Item = &'static str> + '_ {
        Duration::ALL
            .into_iter()
            .filter(|d| self.is_free(*d))
            .map(Duration::field)
    }

    /// Which durations the task file `text` (TOML, already known to parse as a task) leaves
    /// out.
    pub fn of_toml(text: &str) -> Self {
        let Ok(p) = toml::from_str::<Presence>(text) else {
            return Self::default();
        };
        let given = |f: &Option<IgnoredAny>| f.is_some();
        let old_format =
            given(&p.phases.approach_s) && given(&p.phases.move_s) && given(&p.object.t_max_s);
        Self {
            approach: !given(&p.phases.approach_s),
            t_max: !given(&p.object.t_max_s),
            move_: !given(&p.phases.move_s),
            release: !old_format && !given(&p.phases.release_s),
            hold: !old_format && !given(&p.phases.hold_s),
            arc: p.arc.is_some_and(|a| !given(&a.duration_s)),
            ..Self::of_gait(p.walk.as_ref())
        }
    }

    /// Which of a walk's (`kind = "walk"`) durations the task file `text` leaves out: its
    /// step timing only.
    pub fn of_walk_toml(text: &str) -> Self {
        toml::from_str::<Presence>(text)
            .map(|p| Self::of_gait(p.walk.as_ref()))
            .unwrap_or_default()
    }

    /// The gait's durations a `[walk]` leaves out (none without one).
    fn of_gait(walk: Option<&WalkPresence>) -> Self {
        Self {
            step: walk.is_some_and(|w| w.step_s.is_none()),
            double_support: walk.is_some_and(|w| w.double_support_s.is_none()),
            ..Self::default()
        }
    }
}

/// The timing keys a task file has (everything else ignored).
#[derive(Deserialize)]
struct Presence {
    #[serde(default)]
    object: ObjectPresence,
    #[serde(default)]
    phases: PhasePresence,
    #[serde(default)]
    arc: Option<ArcPresence>,
    #[serde(default)]
    walk: Option<WalkPresence>,
}

#[derive(Deserialize)]
struct WalkPresence {
    #[serde(default)]
    step_s: Option<IgnoredAny>,
    #[serde(default)]
    double_support_s: Option<IgnoredAny>,
}

#[derive(Deserialize, Default)]
struct ObjectPresence {
    #[serde(default)]
    t_max_s: Option<IgnoredAny>,
}

#[derive(Deserialize, Default)]
struct PhasePresence {
    #[serde(default)]
    approach_s: Option<IgnoredAny>,
    #[serde(default)]
    move_s: Option<IgnoredAny>,
    #[serde(default)]
    release_s: Option<IgnoredAny>,
    #[serde(default)]
    hold_s: Option<IgnoredAny>,
}

#[derive(Deserialize)]
struct ArcPresence {
    #[serde(default)]
    duration_s: Option<IgnoredAny>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_task_with_its_move_timing_keeps_the_old_defaults() {
        let t = "[object]\nt_max_s = 2.0\n[phases]\napproach_s = 2.0\nmove_s = 1.6\n";
        assert_eq!(FreeTiming::of_toml(t), FreeTiming::default());
        assert!(!FreeTiming::of_toml(t).any());
    }

    #[test]
    fn a_task_without_timing_leaves_every_duration_free() {
        let t = "[object]\nmass_kg = 10.0\n[phases]\ndistance_m = 0.1\nrelease_s = 0.4\n\
                 [arc]\nhinge_m = [0.0, 0.0]\n";
        let f = FreeTiming::of_toml(t);
        assert_eq!(
            f.fields().collect::<Vec<_>>(),
            [
                "phases.approach_s",
                "object.t_max_s",
                "phases.move_s",
                "phases.hold_s",
                "arc.duration_s"
            ]
        );
    }

    #[test]
    fn a_walk_leaves_out_its_step_timing() {
        let t = "[walk]\nstep_length_m = 0.15\ndouble_support_s = 0.1\n";
        let f = FreeTiming::of_walk_toml(t);
        assert_eq!(f.fields().collect::<Vec<_>>(), ["walk.step_s"]);
        let push = "[object]\nt_max_s = 2.0\n[phases]\napproach_s = 2.0\nmove_s = 1.6\n\
                    [walk]\nstep_length_m = 0.15\n";
        assert_eq!(
            FreeTiming::of_toml(push).fields().collect::<Vec<_>>(),
            ["walk.step_s", "walk.double_support_s"]
        );
        assert_eq!(NOMINAL.double_support_for(0.3), 0.1);
        assert_eq!(NOMINAL.double_support_for(1.0), 0.2);
        assert_eq!(NOMINAL.step_for(0.7), 0.9);
    }
}
