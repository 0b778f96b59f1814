//! The runtime half of wbc.
//!
//! - [`rmc`]: Resolved Momentum Control (the thesis's analytic method, the original Jacobian one).
//! - [`control`]: the controller: references → hand commands → RMC → joint targets.
//! - [`plant`]: the seam to the robot or its simulation ([`plant::Plant`]).
//! - [`runtime`]: the one play loop over a plant, for `wbc play` and `wbc probe`.
//! - [`probe`]: the probe's phases and the mass/friction fit.
//! - [`contract`]: the plan-to-play contract, a plan's dry run through the controller.
//! - [`fastest`]: `wbc compile`'s timing search and the plays against the mass tolerance
//!   (through the seam `fastest::trial::Trial`, which `sim` implements in MuJoCo).
//! - [`bench`]: `wbc bench`'s benchmarks, one module each: workloads, timing and results.
//! - [`sim`] (feature `mujoco`, on by default): the MuJoCo adapter. It is the only module that
//!   touches mujoco-rs; everything else in this crate is pure Rust so that it can run on a
//!   real robot.
//! - [`sweep`] (feature `mujoco`): `wbc sweep`, plans played against what differs from their
//!   prior knowledge, in parallel and in shards.

pub mod bench;
pub mod contract;
pub mod control;
pub mod fastest;
pub mod plant;
pub mod probe;
pub mod rmc;
pub mod runtime;
#[cfg(feature = "mujoco")]
pub mod sim;
#[cfg(feature = "mujoco")]
pub mod sweep;
