//! Task specs: what the user knows about the object and the motion, read from TOML.
//!
//! Every field is documented in `docs/task-format.md`, with its unit, default and range.
//! Unknown fields are rejected; each invalid value is reported with its field name, the value
//! and the allowed range.

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::task_file::{DEFAULT_MODEL, check, parse_toml};
pub use crate::task_file::{MIN_DT_S, TaskError};
use crate::timing::{Duration, FreeTiming, NOMINAL};

/// Standard gravity [m/s²].
pub use wbc_model::G;

/// Push (the hands press the object away, +x) or pull (towards the robot, −x).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum TaskKind {
    /// Force on the object along +x.
    Push,
    /// Force on the object along −x.
    Pull,
}

impl TaskKind {
    /// +1 for push, −1 for pull: the sign of the hand force on the object along x.
    pub fn sign(self) -> f64 {
        match self {
            TaskKind::Push => 1.0,
            TaskKind::Pull => -1.0,
        }
    }
}

/// Which hands touch the object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum ActiveHands {
    /// Both hands share the force.
    #[default]
    Both,
    /// Right hand only; the left holds its initial pose.
    Right,
    /// Left hand only; the right holds its initial pose.
    Left,
}

/// A task spec, as written in `tasks/*.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Task name.
    pub name: String,
    /// `push` or `pull`.
    pub kind: TaskKind,
    /// Control period [s], in (0, 0.05]. HRP-4: 0.005.
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// The robot's MJCF file, relative to the task file.
    #[serde(default = "default_model")]
    pub model: PathBuf,
    /// The model's key frame the robot starts from.
    #[serde(default = "default_key")]
    pub initial_key: String,
    /// Centre of mass.
    pub com: ComSpec,
    /// Hands.
    pub hands: HandsSpec,
    /// Prior knowledge of the object.
    pub object: ObjectSpec,
    /// Durations of the phases.
    pub phases: PhaseSpec,
    /// Optional: after the straight part, the hand follows a circle about a vertical hinge
    /// (a door).
    #[serde(default)]
    pub arc: Option<ArcSpec>,
    /// Where the feet stand; defaults to the model's key-frame stance.
    #[serde(default)]
    pub stance: StanceSpec,
    /// The player's hand-speed limiter (thesis Eq. 70).
    #[serde(default)]
    pub limiter: LimiterSpec,
    /// Preview controller weights and horizon.
    #[serde(default)]
    pub preview: PreviewSpec,
    /// Optional: the robot walks while the object moves (beyond the thesis; issue 19). The
    /// walk's distance defaults to `phases.distance_m`.
    #[serde(default)]
    pub walk: Option<crate::walk::WalkMotion>,
    /// The durations the file leaves out, for `wbc compile` to choose (not part of the format:
    /// read from which keys the file has; [`crate::timing`]).
    #[serde(skip)]
    #[schemars(skip)]
    pub free: FreeTiming,
}

fn default_dt() -> f64 {
    0.005
}
fn default_key() -> String {
    "half_sitting".to_string()
}

fn default_model() -> PathBuf {
    PathBuf::from(DEFAULT_MODEL)
}

/// Centre of mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ComSpec {
    /// CoM height z_com during the task [m], in [0.3, 1.2].
    pub height_m: f64,
}

/// Hands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HandsSpec {
    /// Hand height z_hand at the contact [m], in [0, 2].
    pub height_m: f64,
    /// x of the contact points (the object's face) at the start [m], in [0, 1.5].
    pub contact_x_m: f64,
    /// |y| of each hand's contact point from the stance centre [m], in [0, 0.5].
    #[serde(default = "default_half_width")]
    pub half_width_m: f64,
    /// `both`, `right` or `left`.
    #[serde(default)]
    pub active: ActiveHands,
    /// Hand orientation at the contact: the initial posture's, turned about the world y axis
    /// by this [rad], in [−π, π]. The default −π/2 points the fingers forward (HRP-4's wrist
    /// cannot hold a hanging hand's orientation at shoulder height).
    #[serde(default = "default_pitch")]
    pub pitch_rad: f64,
}

fn default_half_width() -> f64 {
    0.15
}

fn default_pitch() -> f64 {
    -std::f64::consts::FRAC_PI_2
}

/// What the robot knows about the object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Mass M [kg], > 0.
    pub mass_kg: f64,
    /// Friction coefficient μ against the floor, static = dynamic, in [0, 2].
    pub friction: f64,
    /// Force F_max needed to set it moving [N], > 0; default μ M g (a box). Larger than μ M g
    /// for a latch that gives way, as on the fridge door.
    #[serde(default)]
    pub force_n: Option<f64>,
    /// Rise time t_max of the force ramp F_max sin(π t / (2 t_max)) (Eq. 66) [s], in (0, 30];
    /// left out, `wbc compile` chooses it.
    #[serde(default = "nominal_t_max")]
    pub t_max_s: f64,
    /// The object masses the plan must stand against, as multiples of `mass_kg` (low, high)
    /// [1], low in [0.1, 1], high in [1, 10]; default [`MASS_TOLERANCE`]. `wbc compile` plays
    /// the plan against both ends in MuJoCo and refuses it if the robot falls.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_tolerance: Option<[f64; 2]>,
}

/// The default of `object.mass_tolerance`: a box 0.6 to 1.5 times the mass the robot knows
/// (thesis §6.3.2 plays a 20 kg plan against 10–30 kg).
pub const MASS_TOLERANCE: [f64; 2] = [0.6, 1.5];

fn nominal_t_max() -> f64 {
    NOMINAL.t_max_s
}
fn nominal_approach() -> f64 {
    NOMINAL.approach_s
}
fn nominal_move() -> f64 {
    NOMINAL.move_s
}
fn nominal_arc() -> f64 {
    NOMINAL.arc_s
}

impl ObjectSpec {
    /// F_max [N].
    pub fn breakaway_force(&self) -> f64 {
        self.force_n.unwrap_or(self.friction * self.mass_kg * G)
    }

    /// `mass_tolerance`, or its default [`MASS_TOLERANCE`].
    pub fn mass_tolerance(&self) -> [f64; 2] {
        self.mass_tolerance.unwrap_or(MASS_TOLERANCE)
    }

    /// μ M g: what the object resists with while sliding [N].
    pub fn sliding_force(&self) -> f64 {
        self.friction * self.mass_kg * G
    }
}

/// Phase durations [s]. The timeline: approach, preload (`object.t_max_s`), move, release,
/// hold, then the arc if any.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PhaseSpec {
    /// Approach: CoM and hands from the initial posture to the start pose [s], in [0.1, 30];
    /// left out, `wbc compile` chooses it.
    #[serde(default = "nominal_approach")]
    pub approach_s: f64,
    /// Move: the object is pushed (or pulled) for this time [s], in [0.1, 30]; left out,
    /// `wbc compile` chooses it.
    #[serde(default = "nominal_move")]
    pub move_s: f64,
    /// Distance the object travels [m], in (0, 1]: where it comes to rest after the release's
    /// slide (a door: the straight part, to the unlatching).
    pub distance_m: f64,
    /// Release: the force ramps back to zero [s], in [0.05, 10].
    #[serde(default = "default_release")]
    pub release_s: f64,
    /// Hold at the end, force zero [s], in [0, 30].
    #[serde(default)]
    pub hold_s: f64,
}

fn default_release() -> f64 {
    0.4
}

/// A circle about a vertical hinge, after the straight part (thesis §6.2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArcSpec {
    /// Hinge axis position (x, y) on the floor [m].
    pub hinge_m: [f64; 2],
    /// Angle swept about the hinge [rad], in (−π, π], positive counter-clockwise seen from above.
    pub angle_rad: f64,
    /// Duration [s], in [0.1, 30]; left out, `wbc compile` chooses it.
    #[serde(default = "nominal_arc")]
    pub duration_s: f64,
}

/// Stance. The support polygon follows from the model's soles placed here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StanceSpec {
    /// Right sole frame origin (x, y) [m]; default: the model's key frame.
    #[serde(default)]
    pub right_m: Option<[f64; 2]>,
    /// Left sole frame origin (x, y) [m]; default: the model's key frame.
    #[serde(default)]
    pub left_m: Option<[f64; 2]>,
    /// ZMP reference (x, y) [m]; default: the centre of the support polygon.
    #[serde(default)]
    pub zmp_m: Option<[f64; 2]>,
    /// Margin kept between the planned ZMP and the support polygon's edges [m], in [0, 0.1].
    #[serde(default = "default_margin")]
    pub margin_m: f64,
}

fn default_margin() -> f64 {
    0.02
}

impl Default for StanceSpec {
    fn default() -> Self {
        Self {
            right_m: None,
            left_m: None,
            zmp_m: None,
            margin_m: default_margin(),
        }
    }
}

/// The player's hand-speed limiter, V_limit = (x_ref − x) / t (thesis Eq. 70).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimiterSpec {
    /// Horizon t [s], in (0, 10]; default the move's time over 8
    /// ([`LIMITER_HORIZON_MOVE_SHARE`]), with a `[walk]` 0.2 s ([`WALK_LIMITER_HORIZON_S`]). The thesis's t = 1 s is for a light box's runaway
    /// hands (§6.3.2): against a matched box it caps a hand at its distance to go over t, so its
    /// last approach is exponential with time constant t, and a 1.6 s move covers 76 % of its
    /// distance in MuJoCo (push_box_10kg; 97 % with t = 0.2 s, `docs/results/fidelity.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon_s: Option<f64>,
}

/// The limiter's default horizon as a share of the move's time: the matched hands then reach
/// the distance with the plan (the cap binds about one horizon before the move ends, with a
/// seventh of the distance to go).
pub const LIMITER_HORIZON_MOVE_SHARE: f64 = 0.125;

/// The limiter's default horizon for a push that walks [s]: push_box_10kg's (its 1.6 s move
/// over 8). A walk's move is long, and the hands approach their goal at the walking speed
/// until the cap binds a horizon before it: with the share of push_walk_10kg's move (1 s)
/// the box stopped 5 % short of its distance in MuJoCo.
pub const WALK_LIMITER_HORIZON_S: f64 = 0.2;

/// Preview control (Kajita's preview servo with integral action).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PreviewSpec {
    /// Weight Q on the output error y − y_ref [1/m²], > 0. (The thesis's Eq. 62 weighs the force
    /// error; with ZMP_x fixed, F error = (m g / z_hand) y error, so the two differ by a factor.)
    #[serde(default = "default_q")]
    pub q: f64,
    /// Weight R on the change of jerk [s⁶/m²], > 0.
    #[serde(default = "default_r")]
    pub r: f64,
    /// Preview horizon [s], in [0.1, 5].
    #[serde(default = "default_horizon")]
    pub horizon_s: f64,
}

fn default_q() -> f64 {
    1.0
}
fn default_r() -> f64 {
    1e-6
}
fn default_horizon() -> f64 {
    1.6
}

impl Default for PreviewSpec {
    fn default() -> Self {
        Self {
            q: default_q(),
            r: default_r(),
            horizon_s: default_horizon(),
        }
    }
}

impl TaskSpec {
    /// Whether the object's mass sets the force the hands meet (a box pushed, a cart pulled
    /// straight), so that plays judge the plan across `object.mass_tolerance`; a door's pull
    /// along an `[arc]` meets its latch instead.
    pub fn mass_sets_force(&self) -> bool {
        self.kind == TaskKind::Push || self.arc.is_none()
    }

    /// Parses and validates TOML text; `path` is only used in messages.
    pub fn from_toml(text: &str, path: &str) -> Result<Self, TaskError> {
        let mut spec: TaskSpec = parse_toml(text, path)?;
        spec.free = FreeTiming::of_toml(text);
        if let Some(w) = &mut spec.walk {
            w.fit_free(&spec.free);
        }
        spec.validate()?;
        Ok(spec)
    }

    /// Sets the duration `d` [s] (a task without an `[arc]` has no arc duration to set).
    pub fn set_duration(&mut self, d: Duration, v: f64) {
        match d {
            Duration::Approach => self.phases.approach_s = v,
            Duration::TMax => self.object.t_max_s = v,
            Duration::Move => self.phases.move_s = v,
            Duration::Release => self.phases.release_s = v,
            Duration::Hold => self.phases.hold_s = v,
            Duration::Arc => {
                if let Some(a) = &mut self.arc {
                    a.duration_s = v;
                }
            }
            Duration::Step | Duration::DoubleSupport => {
                if let Some(w) = &mut self.walk {
                    w.set_duration(d, v);
                }
            }
        }
    }

    /// The limiter's horizon t of Eq. (70) [s]: the task's, or the move's time times
    /// [`LIMITER_HORIZON_MOVE_SHARE`].
    pub fn limiter_horizon_s(&self) -> f64 {
        self.limiter.horizon_s.unwrap_or(if self.walk.is_some() {
            WALK_LIMITER_HORIZON_S
        } else {
            LIMITER_HORIZON_MOVE_SHARE * self.phases.move_s
        })
    }

    /// Reads and validates a task file.
    pub fn from_file(path: &Path) -> Result<(Self, String), TaskError> {
        let shown = path.display().to_string();
        let text = wbc_model::input::read_to_string(path, wbc_model::input::TASK).map_err(|e| {
            TaskError::Read {
                path: shown.clone(),
                message: e.to_string(),
            }
        })?;
        Ok((Self::from_toml(&text, &shown)?, text))
    }

    /// Every range check of `docs/task-format.md`.
    pub fn validate(&self) -> Result<(), TaskError> {
        self.validate_robot_and_object()?;
        self.validate_motion()
    }

    /// The control period, the CoM, the hands and the object.
    fn validate_robot_and_object(&self) -> Result<(), TaskError> {
        check(
            "dt_s",
            self.dt_s,
            (MIN_DT_S..=0.05).contains(&self.dt_s),
            "[1e-5, 0.05] s",
        )?;
        let c = &self.com;
        check(
            "com.height_m",
            c.height_m,
            (0.3..=1.2).contains(&c.height_m),
            "[0.3, 1.2] m",
        )?;
        let h = &self.hands;
        check(
            "hands.height_m",
            h.height_m,
            (0.3..=2.0).contains(&h.height_m),
            "[0.3, 2] m (z_hand is the force's lever arm, Eq. 58: the CoM balances the force by leaning z_hand F / (m g), and at 0 no lean balances it)",
        )?;
        check(
            "hands.contact_x_m",
            h.contact_x_m,
            (0.0..=1.5).contains(&h.contact_x_m),
            "[0, 1.5] m",
        )?;
        check(
            "hands.half_width_m",
            h.half_width_m,
            (0.0..=0.5).contains(&h.half_width_m),
            "[0, 0.5] m",
        )?;
        check(
            "hands.pitch_rad",
            h.pitch_rad,
            h.pitch_rad.abs() <= std::f64::consts::PI,
            "[-π, π] rad",
        )?;
        let o = &self.object;
        check(
            "object.mass_kg",
            o.mass_kg,
            o.mass_kg > 0.0 && o.mass_kg <= 1e4,
            "(0, 10000] kg",
        )?;
        check(
            "object.friction",
            o.friction,
            (0.0..=2.0).contains(&o.friction),
            "[0, 2]",
        )?;
        if let Some(f) = o.force_n {
            check("object.force_n", f, f > 0.0 && f <= 1e4, "(0, 10000] N")?;
        }
        if o.breakaway_force() <= 0.0 {
            return Err(TaskError::Range {
                field: "object.force_n",
                value: "μ M g = 0".into(),
                allowed: "(0, 10000] N (give force_n when the friction is 0)",
            });
        }
        check(
            "object.t_max_s",
            o.t_max_s,
            o.t_max_s > 0.0 && o.t_max_s <= 30.0,
            "(0, 30] s",
        )?;
        if let Some([low, high]) = o.mass_tolerance {
            check(
                "object.mass_tolerance[0]",
                low,
                (0.1..=1.0).contains(&low),
                "[0.1, 1]",
            )?;
            check(
                "object.mass_tolerance[1]",
                high,
                (1.0..=10.0).contains(&high),
                "[1, 10]",
            )?;
        }
        Ok(())
    }

    /// The phases, the arc, the stance, the limiter and the preview.
    fn validate_motion(&self) -> Result<(), TaskError> {
        let p = &self.phases;
        check(
            "phases.approach_s",
            p.approach_s,
            (0.1..=30.0).contains(&p.approach_s),
            "[0.1, 30] s",
        )?;
        check(
            "phases.move_s",
            p.move_s,
            (0.1..=30.0).contains(&p.move_s),
            "[0.1, 30] s",
        )?;
        if let Some(w) = &self.walk {
            check(
                "phases.distance_m",
                p.distance_m,
                p.distance_m > 0.0 && p.distance_m <= 5.0,
                "(0, 5] m with [walk]",
            )?;
            if self.arc.is_some() {
                return Err(TaskError::Range {
                    field: "walk",
                    value: "with [arc]".into(),
                    allowed: "a straight push or pull (no [arc])",
                });
            }
            w.validate_in_push()?;
            w.with_distance(p.distance_m).validate()?;
        } else {
            check(
                "phases.distance_m",
                p.distance_m,
                p.distance_m > 0.0 && p.distance_m <= 1.0,
                "(0, 1] m (up to 5 m with [walk])",
            )?;
        }
        check(
            "phases.release_s",
            p.release_s,
            (0.05..=10.0).contains(&p.release_s),
            "[0.05, 10] s",
        )?;
        check(
            "phases.hold_s",
            p.hold_s,
            (0.0..=30.0).contains(&p.hold_s),
            "[0, 30] s",
        )?;
        if let Some(a) = &self.arc {
            check(
                "arc.hinge_m[0]",
                a.hinge_m[0],
                a.hinge_m[0].abs() <= 5.0,
                "[-5, 5] m",
            )?;
            check(
                "arc.hinge_m[1]",
                a.hinge_m[1],
                a.hinge_m[1].abs() <= 5.0,
                "[-5, 5] m",
            )?;
            check(
                "arc.angle_rad",
                a.angle_rad,
                a.angle_rad > -std::f64::consts::PI
                    && a.angle_rad <= std::f64::consts::PI
                    && a.angle_rad != 0.0,
                "(-π, π] rad, not 0",
            )?;
            check(
                "arc.duration_s",
                a.duration_s,
                (0.1..=30.0).contains(&a.duration_s),
                "[0.1, 30] s",
            )?;
        }
        let s = &self.stance;
        for (field_x, field_y, v) in [
            ("stance.right_m[0]", "stance.right_m[1]", s.right_m),
            ("stance.left_m[0]", "stance.left_m[1]", s.left_m),
            ("stance.zmp_m[0]", "stance.zmp_m[1]", s.zmp_m),
        ] {
            if let Some([x, y]) = v {
                check(field_x, x, x.abs() <= 2.0, "[-2, 2] m")?;
                check(field_y, y, y.abs() <= 2.0, "[-2, 2] m")?;
            }
        }
        check(
            "stance.margin_m",
            s.margin_m,
            (0.0..=0.1).contains(&s.margin_m),
            "[0, 0.1] m",
        )?;
        if let Some(h) = self.limiter.horizon_s {
            check("limiter.horizon_s", h, h > 0.0 && h <= 10.0, "(0, 10] s")?;
        }
        let pr = &self.preview;
        check("preview.q", pr.q, pr.q > 0.0, "(0, ∞)")?;
        check("preview.r", pr.r, pr.r > 0.0, "(0, ∞)")?;
        check(
            "preview.horizon_s",
            pr.horizon_s,
            (0.1..=5.0).contains(&pr.horizon_s),
            "[0.1, 5] s",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "name = \"t\"\nkind = \"push\"\n[com]\nheight_m = 0.76\n[hands]\nheight_m = 1.2\ncontact_x_m = 0.3\n\
        [object]\nmass_kg = 5.0\nfriction = 0.2\nt_max_s = 1.0\n[phases]\napproach_s = 1.0\nmove_s = 1.0\ndistance_m = 0.1\n";

    #[test]
    fn omitted_sections_take_their_documented_defaults() {
        let s = TaskSpec::from_toml(MINIMAL, "t.toml").unwrap();
        assert_eq!(s.dt_s, 0.005);
        assert_eq!(s.stance.margin_m, 0.02);
        assert_eq!(s.limiter.horizon_s, None);
        assert_eq!(s.limiter_horizon_s(), 0.125);
        assert_eq!(
            (s.preview.q, s.preview.r, s.preview.horizon_s),
            (1.0, 1e-6, 1.6)
        );
        assert_eq!(s.hands.half_width_m, 0.15);
        assert_eq!(s.phases.release_s, 0.4);
        assert!((s.object.breakaway_force() - 0.2 * 5.0 * G).abs() < 1e-12);
        assert_eq!(s.initial_key, "half_sitting");
    }

    #[test]
    fn syntax_errors_carry_line_and_column() {
        let text = MINIMAL.replace("[object]", "[object");
        match TaskSpec::from_toml(&text, "t.toml") {
            Err(TaskError::Syntax { line, column, .. }) => {
                assert_eq!((line, column), (8, 8), "{text}")
            }
            other => panic!("{other:?}"),
        }
    }
}
