//! The runtime half of wbc.
//!
//! - [`rmc`]: Resolved Momentum Control (the thesis's analytic method, the original Jacobian one).
//! - [`play`]: the controller (pure Rust): references → hand commands → RMC → joint targets.
//! - [`probe`]: the probe's phases and the mass/friction fit.
//! - [`bench`]: workloads for `wbc bench`.
//! - [`sim`] (feature `mujoco`, on by default): the MuJoCo adapter. It is the only module that
//!   touches mujoco-rs; everything else in this crate is pure Rust so that it can run on a
//!   real robot.

pub mod bench;
pub mod play;
pub mod probe;
pub mod rmc;
#[cfg(feature = "mujoco")]
pub mod sim;
