//! The feet's vocabulary: which foot, and a motion of the CoM and both feet — a kick's
//! references, and a walk's (both written as a kick file's channels).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::trajectory::{ComRef, FootRef, Phase};

/// Which foot stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    /// The right foot.
    Right,
    /// The left foot.
    Left,
}

/// One sample of the kick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KickSample {
    /// Time [s].
    pub t: f64,
    /// CoM.
    pub com: ComRef,
    /// ZMP of the cart-table model, (x, y) [m].
    pub zmp: [f64; 2],
    /// The ZMP reference (x, y) [m] (a walk's).
    pub zmp_ref: Option<[f64; 2]>,
    /// Right, left foot.
    pub feet: [FootRef; 2],
}

/// The planned kick.
#[derive(Debug, Clone, PartialEq)]
pub struct KickTrajectory {
    /// Control period [s].
    pub dt: f64,
    /// Samples from t = 0.
    pub samples: Vec<KickSample>,
    /// Phases.
    pub phases: Vec<Phase>,
}
