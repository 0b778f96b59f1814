//! A `wbc play --log` log: one message per channel per control cycle, at the plan's time;
//! the metadata record `wbc.play` first ([`PlayMetadata`]: the plan's record and how it was
//! played), the summary `wbc.play.summary` last ([`PlaySummary`]).

use std::collections::BTreeMap;
use std::path::Path;

use foxglove::schemas::{FrameTransforms, SceneUpdate};
use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::channel::{Codec, EncodeOptions, Typed, file_channels};
use super::metadata::{MetadataError, from_metadata, to_metadata};
use super::plan::PlanMetadata;
use super::reader::{ChannelInfo, RawFile};
use super::summary::{PlaySummary, SUMMARY_METADATA};
use super::writer::{Output, Writer};
use super::{FormatError, PLAY_METADATA};

/// Joint targets sent and angles measured, in model order [rad] (`/play/joints`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogJoints {
    /// Targets sent to the position servos [rad].
    pub target: Vec<f64>,
    /// Encoder angles [rad].
    pub measured: Vec<f64>,
}

/// The CoM [m] (`/play/com`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogCom {
    /// The plan's [m].
    pub reference: [f64; 3],
    /// Of the commanded configuration [m].
    pub controller: [f64; 3],
    /// In the simulation [m].
    pub actual: [f64; 3],
}

/// The ZMP from the foot force sensors (`/play/zmp`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogZmp {
    /// (x, y) [m]; `null` while the feet carry less than a tenth of the weight.
    pub measured: Option<[f64; 2]>,
    /// Signed distance inside the support polygon [m].
    pub margin: Option<f64>,
    /// Vertical force on the feet [N].
    pub support_n: f64,
    /// The plan's ZMP (x, y) [m] (absent in older logs).
    #[serde(default)]
    pub planned: Option<[f64; 2]>,
}

/// The soles, (right, left) (`/play/feet`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogFeet {
    /// The controller's targets: where they stand, or the plan's (a kick) [m].
    pub target: [[f64; 3]; 2],
    /// Positions in the simulation [m].
    pub actual: [[f64; 3]; 2],
    /// Whether the plan has each foot on the floor.
    pub support: [bool; 2],
}

/// The floating base's attitude as roll, pitch, yaw (Z-Y-X Euler angles) [rad]
/// (`/play/base`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogBase {
    /// The controller's reference configuration [rad].
    pub controller_rpy: [f64; 3],
    /// The IMU's estimate [rad].
    pub imu_rpy: [f64; 3],
}

/// The hands, (right, left) (`/play/hands`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogHands {
    /// Commanded positions [m].
    pub command: [[f64; 3]; 2],
    /// Positions in the simulation [m].
    pub actual: [[f64; 3]; 2],
    /// Force on the object from the wrist sensors [N].
    pub force: [[f64; 3]; 2],
    /// Commanded velocity along x [m/s].
    pub cmd_vel_x: [f64; 2],
    /// Commanded acceleration along x [m/s²].
    pub cmd_acc_x: [f64; 2],
    /// Measured acceleration along x (encoders) [m/s²].
    pub acc_x: [f64; 2],
    /// Whether Eq. (70) limited the hand.
    pub limited: [bool; 2],
}

/// The object (`/play/object`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogObject {
    /// Position [m].
    pub pos: [f64; 3],
    /// Displacement since the start [m]: the box along x, the door's handle.
    pub displacement: f64,
    /// The door's opening angle (fridge) [deg].
    pub door_angle_deg: Option<f64>,
    /// Force into the box through its sensor (force_sensor) [N].
    pub sensor_force_n: Option<f64>,
}

/// The generalized ZMP (Harada et al. 2006) of the simulated motion, the feet and the hands
/// that touch the object as contacts (`/play/gzmp`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogGzmp {
    /// (x, y) on the floor [m].
    pub gzmp: Option<[f64; 2]>,
    /// Signed distance inside the GZMP region [m].
    pub margin: Option<f64>,
    /// Whether it lies inside the region.
    pub balanced: Option<bool>,
    /// Hand contacts counted.
    pub hands: usize,
}

/// The simulation's generalized positions (MuJoCo qpos: robot base, joints, the object's
/// joints), for `wbc render` (`/play/state`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogState {
    /// MuJoCo's qpos [m, rad, quaternions].
    pub qpos: Vec<f64>,
}

/// The controller's compute time (`/play/timing`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LogTiming {
    /// Wall-clock time of the controller's cycle [µs].
    pub controller_us: f64,
    /// Joint clamps inside the RMC this cycle.
    pub rmc_clamped: usize,
    /// Limb targets out of reach this cycle.
    pub unreachable: usize,
}

file_channels! {
    /// The channels of a play log, in the order they appear within a cycle.
    pub enum LogChannel {
        /// Joint targets and angles.
        Joints => JOINTS: Json LogJoints, "/play/joints", "wbc.PlayJoints";
        /// The CoM.
        Com => COM: Json LogCom, "/play/com", "wbc.PlayCom";
        /// The measured ZMP.
        Zmp => ZMP: Json LogZmp, "/play/zmp", "wbc.PlayZmp";
        /// The hands.
        Hands => HANDS: Json LogHands, "/play/hands", "wbc.PlayHands";
        /// The soles.
        Feet => FEET: Json LogFeet, "/play/feet", "wbc.PlayFeet";
        /// The base's attitude.
        Base => BASE: Json LogBase, "/play/base", "wbc.PlayBase";
        /// The object.
        Object => OBJECT: Json LogObject, "/play/object", "wbc.PlayObject";
        /// The generalized ZMP.
        Gzmp => GZMP: Json LogGzmp, "/play/gzmp", "wbc.PlayGzmp";
        /// The simulation's state.
        State => STATE: Json LogState, "/play/state", "wbc.PlayState";
        /// The controller's compute time.
        Timing => TIMING: Json LogTiming, "/play/timing", "wbc.PlayTiming";
        /// The 3D view's frames (every [`super::view3d::VIEW_PERIOD_S`]).
        Transforms => TRANSFORMS: Protobuf FrameTransforms, "/tf", "foxglove.FrameTransforms";
        /// The robot's and the scenery's geoms (once, at the start).
        Scene => SCENE: Protobuf SceneUpdate, "/scene/robot", "foxglove.SceneUpdate";
        /// Forces, ZMPs and the support polygon (with every `/tf`).
        Markers => MARKERS: Protobuf SceneUpdate, "/scene/markers", "foxglove.SceneUpdate";
    }
}

/// The box's mass in a play: kilograms, or fixed to the floor (`inf` in the record).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlayedMass {
    /// This mass [kg].
    Kg(f64),
    /// Fixed to the floor.
    Fixed,
}

impl Serialize for PlayedMass {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Kg(m) => s.serialize_f64(*m),
            Self::Fixed => s.serialize_str("inf"),
        }
    }
}

impl<'de> Deserialize<'de> for PlayedMass {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = PlayedMass;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a mass in kilograms, or \"inf\"")
            }
            fn visit_f64<E: serde::de::Error>(self, m: f64) -> Result<PlayedMass, E> {
                Ok(PlayedMass::Kg(m))
            }
            fn visit_u64<E: serde::de::Error>(self, m: u64) -> Result<PlayedMass, E> {
                Ok(PlayedMass::Kg(m as f64))
            }
            fn visit_i64<E: serde::de::Error>(self, m: i64) -> Result<PlayedMass, E> {
                Ok(PlayedMass::Kg(m as f64))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<PlayedMass, E> {
                match s {
                    "inf" => Ok(PlayedMass::Fixed),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(s), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// How a plan was played: the `play_*` keys of the `wbc.play` record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaySettings {
    /// The scene's name (`push_box`, `fridge`, `force_sensor`, `floor`).
    #[serde(rename = "play_scene")]
    pub scene: String,
    /// Whether the hand-speed limit of Eq. (70) was on.
    #[serde(rename = "play_speed_limit")]
    pub speed_limit: bool,
    /// The box's mass (the task's unless changed) [kg].
    #[serde(rename = "play_object_mass_kg")]
    pub object_mass_kg: PlayedMass,
    /// The box–floor friction coefficient (the task's unless changed).
    #[serde(rename = "play_friction")]
    pub friction: f64,
    /// Physics time step [s].
    #[serde(rename = "play_physics_dt_s")]
    pub physics_dt_s: f64,
}

/// The `wbc.play` record: the plan's `wbc.compile` record and the `play_*` keys, side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayMetadata {
    /// The plan played.
    pub plan: PlanMetadata,
    /// How.
    pub play: PlaySettings,
}

impl PlayMetadata {
    /// The record's keys and values.
    pub fn to_record(&self) -> Result<BTreeMap<String, String>, MetadataError> {
        let mut m = self.plan.to_record()?;
        m.extend(to_metadata(&self.play)?);
        Ok(m)
    }

    /// Reads a record (see [`PlanMetadata::from_record`]).
    pub fn from_record(record: &BTreeMap<String, String>) -> Result<Self, MetadataError> {
        Ok(Self {
            plan: PlanMetadata::from_record(record)?,
            play: from_metadata(record)?,
        })
    }
}

/// A log's numbers are written to this many decimals: a resolution of 1 nm, 1 nrad, 1 nN
/// (in each field's SI unit), a thousand times finer than HRP-4's encoders and force sensors
/// resolve and than the simulation's own error, and a third of the bytes of every digit of
/// an f64 once compressed. Plans keep every digit: they are what the robot plays.
pub const LOG_DECIMALS: u8 = 9;

/// A play log being written in memory.
pub struct PlayLogWriter {
    w: Writer<LogChannel>,
}

impl PlayLogWriter {
    /// A log declaring every [`LogChannel`], then the `wbc.play` record, to `output`.
    pub fn new(metadata: &PlayMetadata, output: Output) -> Result<Self, FormatError> {
        let record = metadata
            .to_record()
            .map_err(|e| FormatError::Write(e.to_string()))?;
        let mut w = Writer::new(PLAY_METADATA, record, output)?;
        w.set_encoding(EncodeOptions {
            json_decimals: Some(LOG_DECIMALS),
        });
        // A play's loop hands its records to a writer thread (zstd costs it a quarter of its
        // speed in line).
        w.write_on_thread();
        Ok(Self { w })
    }

    /// Writes `msg` on its channel at trajectory time `t` [s].
    pub fn write<M, E: Codec<M>>(
        &mut self,
        channel: Typed<LogChannel, M, E>,
        t: f64,
        msg: &M,
    ) -> Result<(), FormatError> {
        self.w.write(channel, t, msg)
    }

    /// Ends the log with the summary record; its bytes.
    pub fn finish(mut self, summary: &PlaySummary) -> Result<Vec<u8>, FormatError> {
        let record = to_metadata(summary).map_err(|e| FormatError::Write(e.to_string()))?;
        self.w.metadata(SUMMARY_METADATA, record)?;
        self.w.finish()
    }
}

/// A whole play log, read: (t [s], message) per channel (empty for a channel the log lacks,
/// as older logs lack `/play/state`).
#[derive(Debug, Clone)]
pub struct PlayLog {
    /// The `wbc.play` record.
    pub metadata: PlayMetadata,
    /// The summary, when the log has one.
    pub summary: Option<PlaySummary>,
    /// What the log holds, by topic.
    pub channels: Vec<ChannelInfo>,
    /// `/play/joints`.
    pub joints: Vec<(f64, LogJoints)>,
    /// `/play/com`.
    pub com: Vec<(f64, LogCom)>,
    /// `/play/zmp`.
    pub zmp: Vec<(f64, LogZmp)>,
    /// `/play/hands`.
    pub hands: Vec<(f64, LogHands)>,
    /// `/play/feet`.
    pub feet: Vec<(f64, LogFeet)>,
    /// `/play/base`.
    pub base: Vec<(f64, LogBase)>,
    /// `/play/object`.
    pub object: Vec<(f64, LogObject)>,
    /// `/play/gzmp`.
    pub gzmp: Vec<(f64, LogGzmp)>,
    /// `/play/state`.
    pub state: Vec<(f64, LogState)>,
    /// `/play/timing`.
    pub timing: Vec<(f64, LogTiming)>,
    /// `/tf` (empty in older logs).
    pub transforms: Vec<(f64, FrameTransforms)>,
    /// `/scene/robot`.
    pub scene: Vec<(f64, SceneUpdate)>,
    /// `/scene/markers`.
    pub markers: Vec<(f64, SceneUpdate)>,
}

impl PlayLog {
    /// Reads a log. Another kind of file is an error.
    pub fn read(path: &Path) -> Result<Self, FormatError> {
        Self::from_raw(&RawFile::read(path)?)
    }

    /// Reads one from bytes; `path` is only used in messages.
    pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Self, FormatError> {
        Self::from_raw(&RawFile::from_bytes(bytes, path)?)
    }

    pub(crate) fn from_raw(raw: &RawFile) -> Result<Self, FormatError> {
        let metadata = raw
            .record(PLAY_METADATA, PlayMetadata::from_record)?
            .ok_or_else(|| FormatError::WrongKind {
                path: raw.path.clone(),
                message: format!(
                    "no {PLAY_METADATA} metadata record: not a log from `wbc play --log`"
                ),
            })?;
        Ok(Self {
            metadata,
            summary: raw.typed_record(SUMMARY_METADATA)?,
            channels: raw.channel_infos(),
            joints: raw.decode(JOINTS)?,
            com: raw.decode(COM)?,
            zmp: raw.decode(ZMP)?,
            hands: raw.decode(HANDS)?,
            feet: raw.decode(FEET)?,
            base: raw.decode(BASE)?,
            object: raw.decode(OBJECT)?,
            gzmp: raw.decode(GZMP)?,
            state: raw.decode(STATE)?,
            timing: raw.decode(TIMING)?,
            transforms: raw.decode(TRANSFORMS)?,
            scene: raw.decode(SCENE)?,
            markers: raw.decode(MARKERS)?,
        })
    }
}
