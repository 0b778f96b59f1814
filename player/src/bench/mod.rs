//! Workloads, timing harnesses and results of `wbc bench` and the criterion benches, one module
//! per benchmark; the CLI only parses the arguments and prints what these return.
//!
//! - [`stats`]: the timing harness (per-call times less the clock's cost), medians, peak memory.
//! - [`ik`]: `wbc bench ik`, the closed-form limb IK, the iterative baseline, whole-body FK with
//!   the momentum matrices.
//! - [`rmc`]: `wbc bench rmc`, one RMC cycle by method, and the kick.
//! - [`kick`]: the kicking experiment (thesis §6.1), its rows and their markdown.
//! - [`compile`]: `wbc bench compile`, planning push_box_10kg, and the peak memory.
//! - [`fastest`] (feature `mujoco`): the timing search's cost, in `wbc bench compile`.
//! - [`play`] (feature `mujoco`): `wbc bench play`, the realtime factor of `wbc play` against
//!   MuJoCo's alone.
//! - [`sweep`] (feature `mujoco`): `wbc bench sweep`, a sweep on one thread and on every core.

#[macro_use]
mod text;

pub mod compile;
#[cfg(feature = "mujoco")]
pub mod fastest;
pub mod ik;
pub mod kick;
#[cfg(feature = "mujoco")]
pub mod play;
pub mod rmc;
pub mod stats;
#[cfg(feature = "mujoco")]
pub mod sweep;

pub use ik::{NumericPoint, analytic_roundtrip, fk_momentum, numeric_point};
pub use kick::{KickFeedback, KickResult, RmcMethod, kick_experiment};
pub use rmc::{rmc_inputs, step_momentum};
pub use stats::{Timing, time_calls};
