//! The runtime half of wbc.
//!
//! - [`assets`]: the bundled HRP-4 model and scenes, compiled into the binary.
//! - [`sim`] (feature `mujoco`, on by default): the MuJoCo adapter — loading models, reading
//!   them, and simulating HRP-4. It is the only module that touches mujoco-rs; everything else
//!   in this crate is pure Rust so that it can run on a real robot.

pub mod assets;
pub mod bench;
pub mod ik;
pub mod kinematics;
pub mod model;
pub mod play;
pub mod probe;
pub mod rmc;
#[cfg(feature = "mujoco")]
pub mod sim;
