//! The MuJoCo adapter: the only module of wbc that touches mujoco-rs.
//!
//! - [`load`]: MJCF files and the bundled scenes → `MjModel`, with errors that say what is wrong.
//! - [`info`]: what a model contains (`wbc model info`).
//! - [`robot`]: the named parts of HRP-4 that the simulation reads (feet, sensors, waist).
//! - [`measure`]: what the simulation measures from those parts (ZMP, support polygon, falls).
//! - [`plant`]: HRP-4 in a scene as the play loop's [`crate::plant::Plant`].
//! - [`objects`]: the scenes' objects and their behaviour (box, door latch and hook).
//! - [`scene`]: which scene, and where its object goes.
//! - [`scenery`]: the scene's bodies other than the robot, as the 3D view draws them.
//! - [`play`]: `wbc play` against a scene: the scene set up, then the play loop.
//! - [`kick`]: `wbc play` of a kick on the floor scene, by RMC or IK only.
//! - [`probe`]: `wbc probe` against a scene (the probe's model changes, then the loop).
//! - [`imu`]: the base attitude from the gyro.
//! - [`bare`]: MuJoCo alone on a play's scene, the baseline of `wbc bench play`.
//! - [`render`], [`record`]: pictures of runs.
//! - [`stand`]: HRP-4 holding a key-frame posture (`wbc sim stand`).

pub mod bare;
pub mod error;
pub mod imu;
pub mod info;
pub mod kick;
pub mod load;
pub mod measure;
pub mod objects;
pub mod plant;
pub mod play;
pub mod probe;
pub mod record;
pub mod render;
pub mod robot;
pub mod scene;
pub mod scenery;
pub mod settle;
pub mod stand;
pub mod trial;

pub use mujoco_rs::prelude::{MjData, MjModel};
pub use plant::MujocoPlant;

/// Errors of the simulation adapter. Each names the file, element or argument at fault.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The model file cannot be read.
    #[error("cannot read {path}: {cause}")]
    Read {
        /// The file.
        path: String,
        /// What the OS said, or why the file was not read ([`wbc_model::input`]).
        cause: wbc_model::input::InputError,
    },
    /// MuJoCo refused the model.
    #[error("MuJoCo cannot load {path}: {message}")]
    Load {
        /// The file (or bundled scene).
        path: String,
        /// MuJoCo's message, on one line.
        message: String,
    },
    /// The model lacks an element that wbc needs.
    #[error("the model has no {kind} named '{name}' ({why})")]
    Missing {
        /// Element kind: body, site, sensor, geom, key frame…
        kind: &'static str,
        /// The name looked for.
        name: String,
        /// What it is needed for.
        why: &'static str,
    },
    /// An argument is outside its allowed range.
    #[error("{field} = {value} is outside the allowed range {allowed}")]
    OutOfRange {
        /// The argument's name as the user wrote it.
        field: &'static str,
        /// The value given.
        value: String,
        /// The allowed range, with units.
        allowed: &'static str,
    },
    /// A name that is not among the allowed ones.
    #[error("{field} '{value}' is not one of: {allowed}")]
    Unknown {
        /// The argument's name as the user wrote it.
        field: &'static str,
        /// The value given.
        value: String,
        /// The names allowed.
        allowed: String,
    },
    /// A control period the physics cannot step by.
    #[error(
        "dt_s = {period} s: the control period must be a multiple of the physics step {physics_dt} s, at most 0.05 s"
    )]
    Period {
        /// The plan's control period [s].
        period: f64,
        /// The model's physics step [s].
        physics_dt: f64,
    },
    /// The simulation produced a non-finite state (it diverged).
    #[error("the simulation diverged at t = {time_s:.4} s (non-finite state)")]
    Diverged {
        /// Simulated time [s].
        time_s: f64,
    },
}

/// Resolves a named element of a model, or says which one is missing and what it is for.
pub fn need(
    model: &MjModel,
    kind: mujoco_rs::prelude::MjtObjBase,
    label: &'static str,
    name: &str,
    why: &'static str,
) -> Result<usize, SimError> {
    model
        .name_to_id(kind, name)
        .ok_or_else(|| SimError::Missing {
            kind: label,
            name: name.to_string(),
            why,
        })
}
