//! A compiled push or pull plan (`wbc compile`): its channels, its metadata record
//! `wbc.compile` ([`PlanMetadata`], which kick files share), writing and reading it.
//!
//! Every control period is one sample: one message on each channel but `/phase`, all at the
//! sample's time, in [`PlanChannel`]'s order; a `/phase` message comes before the sample at
//! each phase's start.

use std::collections::BTreeMap;
use std::path::Path;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use foxglove::schemas::{FrameTransforms, SceneUpdate};

use super::channel::{Typed, file_channels};
use super::metadata::{MetadataError, from_metadata, to_metadata};
use super::reader::{ChannelInfo, RawFile};
use super::view3d::{Markers, View3d};
use super::writer::{Compression, Output, Writer};
use super::{FormatError, PLAN_METADATA, sha256_hex};
use crate::motion_plan::MotionPlan;
use crate::robot::RobotDescription;
use crate::task::{PreviewSpec, TaskKind, TaskSpec};
use crate::trajectory::{
    ComRef, FootRef, ForceRef, Gains, HandRef, ObjectRef, Phase, Sample, Trajectory, ZmpRef,
};

file_channels! {
    /// The channels of a compiled push or pull plan, in the order they appear within a sample.
    pub enum PlanChannel {
        /// The CoM reference.
        Com => COM: Json ComRef, "/com", "wbc.ComRef";
        /// The planned ZMP.
        Zmp => ZMP: Json ZmpRef, "/zmp", "wbc.ZmpRef";
        /// The hand force on the object.
        Force => FORCE: Json ForceRef, "/force", "wbc.ForceRef";
        /// The right hand.
        HandRight => HAND_RIGHT: Json HandRef, "/hand/right", "wbc.HandRef";
        /// The left hand.
        HandLeft => HAND_LEFT: Json HandRef, "/hand/left", "wbc.HandRef";
        /// The object's planned state.
        Object => OBJECT: Json ObjectRef, "/object", "wbc.ObjectRef";
        /// The right foot (a plan that walks; none in a plan whose feet stay planted).
        FootRight => FOOT_RIGHT: Json FootRef, "/foot/right", "wbc.FootRef";
        /// The left foot (a plan that walks).
        FootLeft => FOOT_LEFT: Json FootRef, "/foot/left", "wbc.FootRef";
        /// The phases, one message at each phase's start.
        Phase => PHASE: Json Phase, "/phase", "wbc.Phase";
        /// The 3D view's frames: the robot as the controller commands it (every
        /// [`super::view3d::VIEW_PERIOD_S`]).
        Transforms => TRANSFORMS: Protobuf FrameTransforms, "/tf", "foxglove.FrameTransforms";
        /// The robot's geoms (once, at the start).
        Scene => SCENE: Protobuf SceneUpdate, "/scene/robot", "foxglove.SceneUpdate";
        /// The planned force, ZMP and support polygon (with every `/tf`).
        Markers => MARKERS: Protobuf SceneUpdate, "/scene/markers", "foxglove.SceneUpdate";
    }
}

/// The hands' channels: right, left.
pub const HANDS: [Typed<PlanChannel, HandRef>; 2] = [HAND_RIGHT, HAND_LEFT];

impl PlanChannel {
    /// Whether every sample has a message on this channel (all but `/phase` and the 3D
    /// view's).
    pub fn is_sample(self) -> bool {
        self != Self::Phase && !self.is_view3d()
    }

    /// Whether this is a foot's channel: only a plan that walks has them.
    pub fn is_foot(self) -> bool {
        matches!(self, Self::FootRight | Self::FootLeft)
    }

    /// Whether this is one of the 3D view's channels.
    pub fn is_view3d(self) -> bool {
        matches!(self, Self::Transforms | Self::Scene | Self::Markers)
    }
}

/// The version of [`PlanMetadata`] this code writes. Files without `format_version` were
/// written before it was recorded: version 1, which carries no `task_spec`.
pub const PLAN_FORMAT_VERSION: u32 = 2;

fn version_1() -> u32 {
    1
}

/// What a compiled file plans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PlanKind {
    /// Pushing an object (+x).
    Push,
    /// Pulling it (−x).
    Pull,
    /// The RMC experiment's kick.
    Kick,
    /// A walk (no object).
    Walk,
}

impl PlanKind {
    /// The `task_kind` as written.
    pub fn name(self) -> &'static str {
        match self {
            Self::Push => "push",
            Self::Pull => "pull",
            Self::Kick => "kick",
            Self::Walk => "walk",
        }
    }

    /// A kick or a walk: a file of the CoM and the feet (read as a [`super::KickFile`]), with
    /// no hands, force or object.
    pub fn is_steps(self) -> bool {
        matches!(self, Self::Kick | Self::Walk)
    }

    /// The task's key frame, from a kick's or a walk's task source (`name` for messages).
    pub fn steps_initial_key(
        self,
        source: &str,
        name: &str,
    ) -> Result<String, crate::task_file::TaskError> {
        Ok(match self {
            Self::Walk => crate::walk::WalkSpec::from_toml(source, name)?.initial_key,
            _ => crate::kick::KickSpec::from_toml(source, name)?.initial_key,
        })
    }
}

impl From<TaskKind> for PlanKind {
    fn from(k: TaskKind) -> Self {
        match k {
            TaskKind::Push => Self::Push,
            TaskKind::Pull => Self::Pull,
        }
    }
}

/// The `wbc.compile` metadata record of a compiled file, written before any message. One
/// key per field; the fields marked "push and pull" are absent from kick files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanMetadata {
    /// The layout of this record ([`PLAN_FORMAT_VERSION`]; 1 when absent).
    #[serde(default = "version_1")]
    pub format_version: u32,
    /// The task's name.
    pub task_name: String,
    /// `push`, `pull` or `kick`.
    pub task_kind: PlanKind,
    /// The task file's full text.
    pub task_source: String,
    /// Its SHA-256, hex.
    pub task_sha256: String,
    /// The version of `wbc compile` that wrote the file.
    pub compiler_version: String,
    /// Control period [s].
    pub dt_s: f64,
    /// Time of the last sample [s].
    pub duration_s: f64,
    /// The robot model's name.
    pub model_name: String,
    /// SHA-256 of the model file, hex.
    pub model_sha256: String,
    /// The robot's mass [kg].
    pub robot_mass_kg: f64,
    /// Push and pull: the task as compiled (defaults filled in).
    pub task_spec: Option<TaskSpec>,
    /// Push and pull: CoM height [m].
    pub com_height_m: Option<f64>,
    /// Push and pull: hand height at the contact [m].
    pub hand_height_m: Option<f64>,
    /// Push and pull: the hand-speed limiter's horizon (Eq. 70) [s].
    pub limiter_horizon_s: Option<f64>,
    /// Push and pull: preview control's weights and horizon.
    pub preview: Option<PreviewSpec>,
    /// Push and pull: the planner's gains and support polygon.
    pub gains: Option<Gains>,
    /// The phases, in time order.
    #[serde(default)]
    pub phases: Vec<Phase>,
    /// Push and pull: the planner's warnings.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Push and pull: x_hand^ref of Eq. (70), the farthest x an active hand reaches along the
    /// task direction on the straight part [m] (absent when no hand touches).
    pub hand_goal_x_m: Option<f64>,
}

impl PlanMetadata {
    /// The fields every compiled file carries: the task (`source` and its SHA-256), the
    /// compiler version, dt [s], duration [s] and the robot.
    pub fn new(
        kind: PlanKind,
        name: &str,
        source: &str,
        dt: f64,
        duration: f64,
        robot: &RobotDescription,
    ) -> Self {
        Self {
            format_version: PLAN_FORMAT_VERSION,
            task_name: name.to_string(),
            task_kind: kind,
            task_source: source.to_string(),
            task_sha256: sha256_hex(source.as_bytes()),
            compiler_version: env!("CARGO_PKG_VERSION").to_string(),
            dt_s: dt,
            duration_s: duration,
            model_name: robot.model_name.clone(),
            model_sha256: robot.model_sha256.clone(),
            robot_mass_kg: robot.mass_kg,
            task_spec: None,
            com_height_m: None,
            hand_height_m: None,
            limiter_horizon_s: None,
            preview: None,
            gains: None,
            phases: Vec::new(),
            warnings: Vec::new(),
            hand_goal_x_m: None,
        }
    }

    /// The record of a compiled push or pull plan.
    pub fn for_motion(
        spec: &TaskSpec,
        source: &str,
        robot: &RobotDescription,
        traj: &Trajectory,
    ) -> Self {
        let duration = traj.samples.last().map_or(0.0, |s| s.t);
        Self {
            task_spec: Some(spec.clone()),
            com_height_m: Some(spec.com.height_m),
            hand_height_m: Some(spec.hands.height_m),
            limiter_horizon_s: Some(spec.limiter_horizon_s()),
            preview: Some(spec.preview.clone()),
            gains: Some(traj.gains.clone()),
            phases: traj.phases.clone(),
            warnings: traj.warnings.clone(),
            hand_goal_x_m: hand_goal_x(spec, traj),
            ..Self::new(
                spec.kind.into(),
                &spec.name,
                source,
                traj.dt,
                duration,
                robot,
            )
        }
    }

    /// The record's keys and values.
    pub fn to_record(&self) -> Result<BTreeMap<String, String>, MetadataError> {
        to_metadata(self)
    }

    /// Reads a record. A version-1 push or pull file gets its `task_spec` from its
    /// `task_source` (left `None` when that no longer reads as a task); a newer version than
    /// this code's is an error.
    pub fn from_record(record: &BTreeMap<String, String>) -> Result<Self, MetadataError> {
        let mut m: Self = from_metadata(record)?;
        if m.format_version > PLAN_FORMAT_VERSION {
            return Err(MetadataError::Field {
                key: "format_version".into(),
                value: m.format_version.to_string(),
                message: format!(
                    "written by a newer wbc (this one reads versions up to {PLAN_FORMAT_VERSION})"
                ),
            });
        }
        if m.format_version == 1 && m.task_spec.is_none() && !m.task_kind.is_steps() {
            m.task_spec = TaskSpec::from_toml(&m.task_source, "task_source").ok();
        }
        Ok(m)
    }

    /// Whether the plan walks (a push or pull with a `[walk]`): its samples then have feet.
    pub fn walks(&self) -> bool {
        self.task_spec.as_ref().is_some_and(|s| s.walk.is_some())
    }

    /// The task spec of a push or pull plan.
    pub fn spec(&self) -> Result<&TaskSpec, MetadataError> {
        self.task_spec.as_ref().ok_or_else(|| MetadataError::Field {
            key: "task_spec".into(),
            value: "(absent)".into(),
            message: match self.task_kind {
                PlanKind::Kick => "a kick plan has no push or pull task".into(),
                PlanKind::Walk => "a walk plan has no push or pull task".into(),
                _ => "missing, and task_source does not read as a task: recompile the plan \
                      with this version of `wbc compile`"
                    .into(),
            },
        })
    }
}

/// x_hand^ref of Eq. (70): the farthest x an active hand reaches along the push (or pull)
/// direction while on the straight part of the motion [m].
pub fn hand_goal_x(spec: &TaskSpec, traj: &Trajectory) -> Option<f64> {
    let sign = spec.kind.sign();
    traj.samples
        .iter()
        .filter(|s| s.object.hinge_angle == 0.0)
        .flat_map(|s| s.hands.iter().filter(|h| h.active && h.contact))
        .map(|h| h.pos[0])
        .max_by(|a, b| (sign * a).total_cmp(&(sign * b)))
}

impl Writer<PlanChannel> {
    /// A plan file with this metadata record, its 3D channels declared if `view`, its feet's
    /// if the plan walks (`metadata`'s task has a `[walk]`).
    pub fn plan(
        metadata: &PlanMetadata,
        compression: Compression,
        view: bool,
    ) -> Result<Self, FormatError> {
        let record = metadata
            .to_record()
            .map_err(|e| FormatError::Write(e.to_string()))?;
        let walks = metadata.walks();
        let declared = |c: PlanChannel| (view || !c.is_view3d()) && (walks || !c.is_foot());
        Self::with_channels(PLAN_METADATA, record, Output::file(compression), declared)
    }

    /// Writes one sample: a message on every channel but `/phase`, at the sample's time.
    pub fn write_sample(&mut self, s: &Sample) -> Result<(), FormatError> {
        self.write(COM, s.t, &s.com)?;
        self.write(ZMP, s.t, &s.zmp)?;
        self.write(FORCE, s.t, &s.force)?;
        self.write(HAND_RIGHT, s.t, &s.hands[0])?;
        self.write(HAND_LEFT, s.t, &s.hands[1])?;
        self.write(OBJECT, s.t, &s.object)?;
        if let Some(feet) = &s.feet {
            self.write(FOOT_RIGHT, s.t, &feet[0])?;
            self.write(FOOT_LEFT, s.t, &feet[1])?;
        }
        Ok(())
    }
}

/// The compiled plan's bytes (deterministic): every sample, and the 3D view of the robot as
/// the controller commands it when the plan has one.
pub fn plan_bytes(
    m: &MotionPlan,
    source: &str,
    robot: &RobotDescription,
    compression: Compression,
) -> Result<Vec<u8>, FormatError> {
    let (spec, traj) = (&m.spec, &m.traj);
    let mut f = Writer::plan(
        &PlanMetadata::for_motion(spec, source, robot, traj),
        compression,
        m.view.is_some(),
    )?;
    let view = m
        .view
        .as_ref()
        .map(|v| (v, View3d::new(&v.model, Vec::new())));
    let mut postures = view.iter().flat_map(|(v, _)| v.postures.iter()).peekable();
    let mut phase = 0;
    for (k, s) in traj.samples.iter().enumerate() {
        while phase < traj.phases.len() && traj.phases[phase].start <= s.t + 1e-12 {
            f.write(PHASE, s.t, &traj.phases[phase])?;
            phase += 1;
        }
        f.write_sample(s)?;
        if let Some((v, view3d)) = &view {
            if k == 0 {
                f.write(SCENE, s.t, &view3d.scene(&v.model, s.t))?;
            }
            if let Some((_, state)) = postures.next_if(|(t, _)| (t - s.t).abs() < 1e-9) {
                f.write(
                    TRANSFORMS,
                    s.t,
                    &view3d.transforms(&v.model, state, &[], s.t),
                )?;
                let markers = plan_markers(spec, traj, s, &v.model, state);
                f.write(MARKERS, s.t, &view3d.markers(&markers, s.t))?;
            }
        }
    }
    f.finish()
}

/// What a plan's markers show at sample `s`: the planned force shared by the hands in
/// contact, at the commanded hands; the planned ZMP; the support polygon.
fn plan_markers(
    spec: &TaskSpec,
    traj: &Trajectory,
    s: &Sample,
    model: &wbc_model::RobotModel,
    state: &wbc_model::RobotState,
) -> Markers {
    use wbc_model::kinematics::{KinematicsData, forward_kinematics, site_pose};
    let mut data = KinematicsData::new(model);
    forward_kinematics(model, state, &mut data);
    let touching: Vec<usize> = (0..2)
        .filter(|&i| s.hands[i].active && s.hands[i].contact)
        .collect();
    let share = s.force.planned / touching.len().max(1) as f64;
    let hand_forces = [0, 1].map(|i| {
        let site = model.site_id(["r_hand", "l_hand"][i])?;
        let at = site_pose(model, &data, site).0;
        touching.contains(&i).then(|| {
            (
                at,
                nalgebra::Vector3::new(spec.kind.sign() * share, 0.0, 0.0),
            )
        })
    });
    Markers {
        hand_forces,
        zmp_measured: None,
        zmp_planned: Some(s.zmp.planned),
        gzmp: None,
        support: traj.gains.support_polygon.clone(),
    }
}

/// The metadata record of a compiled file, `kind` naming what is wanted in messages.
pub(crate) fn plan_metadata(raw: &RawFile, kind: &str) -> Result<PlanMetadata, FormatError> {
    raw.record(PLAN_METADATA, PlanMetadata::from_record)?
        .ok_or_else(|| FormatError::WrongKind {
            path: raw.path.clone(),
            message: format!(
                "no {PLAN_METADATA} metadata record: not {kind} written by `wbc compile`"
            ),
        })
}

/// A whole push or pull plan, read: (t [s], message) per channel.
#[derive(Debug, Clone)]
pub struct PlanFile {
    /// The `wbc.compile` record.
    pub metadata: PlanMetadata,
    /// What the file holds, by topic.
    pub channels: Vec<ChannelInfo>,
    /// `/com`.
    pub com: Vec<(f64, ComRef)>,
    /// `/zmp`.
    pub zmp: Vec<(f64, ZmpRef)>,
    /// `/force`.
    pub force: Vec<(f64, ForceRef)>,
    /// `/hand/right`, `/hand/left`.
    pub hands: [Vec<(f64, HandRef)>; 2],
    /// `/object`.
    pub object: Vec<(f64, ObjectRef)>,
    /// `/foot/right`, `/foot/left` (a plan that walks; empty otherwise).
    pub feet: [Vec<(f64, FootRef)>; 2],
    /// `/phase`.
    pub phases: Vec<(f64, Phase)>,
}

impl PlanFile {
    /// The plan's samples, the channels side by side (as long as the shortest of them).
    pub fn samples(&self) -> Vec<crate::trajectory::Sample> {
        let n = [
            self.com.len(),
            self.zmp.len(),
            self.force.len(),
            self.hands[0].len(),
            self.hands[1].len(),
            self.object.len(),
        ]
        .into_iter()
        .min()
        .unwrap_or(0);
        (0..n)
            .map(|k| crate::trajectory::Sample {
                t: self.com[k].0,
                com: self.com[k].1,
                zmp: self.zmp[k].1,
                force: self.force[k].1,
                hands: [self.hands[0][k].1, self.hands[1][k].1],
                object: self.object[k].1,
                feet: match (self.feet[0].get(k), self.feet[1].get(k)) {
                    (Some(r), Some(l)) => Some([r.1, l.1]),
                    _ => None,
                },
            })
            .collect()
    }

    /// Reads a push or pull plan. Another kind of file is an error.
    pub fn read(path: &Path) -> Result<Self, FormatError> {
        Self::from_raw(&RawFile::read(path)?)
    }

    /// Reads one from bytes; `path` is only used in messages.
    pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Self, FormatError> {
        Self::from_raw(&RawFile::from_bytes(bytes, path)?)
    }

    pub(crate) fn from_raw(raw: &RawFile) -> Result<Self, FormatError> {
        let metadata = plan_metadata(raw, "a push or pull plan")?;
        if metadata.task_kind.is_steps() {
            return Err(FormatError::WrongKind {
                path: raw.path.clone(),
                message: format!(
                    "task_kind {}: not a push or pull plan",
                    metadata.task_kind.name()
                ),
            });
        }
        Ok(Self {
            channels: raw.channel_infos(),
            com: raw.decode(COM)?,
            zmp: raw.decode(ZMP)?,
            force: raw.decode(FORCE)?,
            hands: [raw.decode(HAND_RIGHT)?, raw.decode(HAND_LEFT)?],
            object: raw.decode(OBJECT)?,
            feet: [raw.decode(FOOT_RIGHT)?, raw.decode(FOOT_LEFT)?],
            phases: raw.decode(PHASE)?,
            metadata,
        })
    }
}
