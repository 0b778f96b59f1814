//! The controller, in pure Rust (no MuJoCo): what would run on the robot.
//!
//! - [`hand`]: hand control by acceleration with the hand-speed limit of Eq. (70).
//! - [`controller`]: one control cycle — references → hand commands → RMC → joint targets.
//! - [`stabilizer`]: balance feedback for walking from the measured CoM and ZMP.
//! - [`heading`]: the waist's heading while the feet turn.
//! - [`estimator`]: where the soles stand in the world, the leg odometry's anchors.
//! - [`capture`]: capture-point stepping, the next footstep moved by the DCM's error.

pub mod capture;
pub mod controller;
pub mod estimator;
pub mod hand;
pub mod heading;
pub mod stabilizer;

pub use controller::{
    ControlError, Controller, ControllerOptions, CycleReport, HandVelocity, Method, foot_pose,
};
