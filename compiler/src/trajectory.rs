//! The compiled reference: one sample per control period. These are also the JSON messages
//! of the MCAP file's channels (see [`crate::format::plan`]).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// CoM reference (`/com`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ComRef {
    /// Position [m].
    pub pos: [f64; 3],
    /// Velocity [m/s].
    pub vel: [f64; 3],
    /// Acceleration [m/s²].
    pub acc: [f64; 3],
}

/// Planned ZMP (`/zmp`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct ZmpRef {
    /// The ZMP the plan produces when the hands exert the reference force [m].
    pub planned: [f64; 2],
    /// The ZMP reference [m].
    pub reference: [f64; 2],
    /// Signed distance of `planned` inside the support polygon [m] (negative: outside).
    pub support_margin: f64,
}

/// Hand force along x, on the object (`/force`): push > 0, pull < 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct ForceRef {
    /// The force profile [N] (Eq. 66 ramp, then μ M g + M a while the object moves).
    pub reference: f64,
    /// The force the planned CoM motion balances with the ZMP at its reference [N] (Eq. 64).
    pub planned: f64,
}

/// One hand's reference (`/hand/right`, `/hand/left`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct HandRef {
    /// Position [m].
    pub pos: [f64; 3],
    /// Orientation, unit quaternion (w, x, y, z).
    pub quat: [f64; 4],
    /// Velocity [m/s].
    pub vel: [f64; 3],
    /// Acceleration [m/s²].
    pub acc: [f64; 3],
    /// Whether this hand works on the object in this task.
    pub active: bool,
    /// Whether it is in contact with the object now.
    pub contact: bool,
}

/// A foot's reference (`/foot/right`, `/foot/left`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FootRef {
    /// Sole frame position [m].
    pub pos: [f64; 3],
    /// Orientation (w, x, y, z).
    pub quat: [f64; 4],
    /// Velocity [m/s].
    pub vel: [f64; 3],
    /// Acceleration [m/s²].
    pub acc: [f64; 3],
    /// Whether the foot is on the ground.
    pub support: bool,
}

/// The object's planned state (`/object`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct ObjectRef {
    /// Displacement of the contact point along x since the start [m] (the straight part).
    pub displacement: f64,
    /// Its velocity [m/s].
    pub velocity: f64,
    /// Its acceleration [m/s²] (Eq. 65 while it slides, 0 at rest).
    pub acceleration: f64,
    /// Whether it is sliding.
    pub moving: bool,
    /// Angle about the hinge during an arc [rad] (0 otherwise).
    pub hinge_angle: f64,
}

/// One control period's references.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Trajectory time [s].
    pub t: f64,
    /// CoM.
    pub com: ComRef,
    /// ZMP.
    pub zmp: ZmpRef,
    /// Hand force.
    pub force: ForceRef,
    /// Right, left hands.
    pub hands: [HandRef; 2],
    /// Object.
    pub object: ObjectRef,
    /// Right, left foot, when the plan moves them (a kick); `None`: both stay where they
    /// start (a push or pull plan).
    pub feet: Option<[FootRef; 2]>,
}

/// A phase of the motion (`/phase`, one message at each phase's start).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Phase {
    /// `approach`, `preload`, `move`, `arc`, `release`, `hold`.
    pub name: String,
    /// Start [s].
    pub start: f64,
    /// End [s].
    pub end: f64,
}

/// A compiled trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Control period [s].
    pub dt: f64,
    /// One sample per period, from t = 0.
    pub samples: Vec<Sample>,
    /// The phases, in time order.
    pub phases: Vec<Phase>,
    /// Controller gains and planning facts, for the metadata record.
    pub gains: Gains,
    /// Warnings (e.g. the LQ plan's ZMP leaving the support polygon).
    pub warnings: Vec<String>,
}

/// The planner's constants, recorded in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Gains {
    /// `lq` (preview control) or `qp`.
    pub solver: String,
    /// Preview integral gain G_I.
    pub g_i: f64,
    /// Preview state gain G_x.
    pub g_x: [f64; 3],
    /// Preview gains G_p(1..N).
    pub g_p: Vec<f64>,
    /// Robot mass used [kg].
    pub robot_mass_kg: f64,
    /// Support polygon vertices (x, y) [m], counter-clockwise.
    pub support_polygon: Vec<[f64; 2]>,
    /// The largest forward (push) or backward (pull) CoM offset from the ZMP reference [m].
    pub lean_max_m: f64,
}
