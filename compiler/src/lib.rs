//! The planning half of wbc, in pure Rust with no MuJoCo dependency.
//!
//! - [`compile()`]: a task → a compiled plan, the entry point (`wbc compile`, benches, probe).
//! - [`bundled`]: the bundled task files, compiled into the binary.
//! - [`task`]: task specs (TOML) — what the user knows about the object and the motion.
//! - [`task_file`]: what every task file shares: its `kind`, TOML with line and column, range
//!   checks, [`task_file::TaskError`].
//! - [`preview`]: preview control of the cart-table model (thesis Eqs. 59–62).
//! - [`qp`]: the same plan as a constrained QP over the whole horizon (clarabel).
//! - [`plan`]: spec → reference trajectories: force profile, CoM, hands (thesis §4).
//! - [`trajectory`]: the compiled samples.
//! - [`motion_plan`]: a compiled push or pull and what it was made from (what
//!   [`format::plan`] writes).
//! - [`kick`]: the kicking motion of the RMC experiment (thesis §6.1).
//! - [`verify`]: the seam for the whole-body check that the player's controller runs.
//! - [`diff`]: field-by-field comparison of two files (`wbc diff`).
//! - [`format`]: the files, defined once: channels, typed metadata, writers and readers.
//! - [`mcap_io`]: any MCAP file of JSON channels as JSON values (for [`diff`]).
//! - [`stream`]: a compiled plan read one sample at a time (`wbc play`).
//! - [`robot`]: what the planner needs to know about the robot, from its model.
//! - [`balance`]: support polygons and the ZMP.

pub mod balance;
pub mod bundled;
pub mod compile;
pub mod diff;
pub mod feet;
pub mod format;
pub mod kick;
pub mod mcap_io;
pub mod motion_plan;
pub mod plan;
pub mod preview;
pub mod profile;
pub mod qp;
pub mod robot;
pub mod stream;
pub mod task;
pub mod task_file;
pub mod trajectory;
pub mod verify;
pub mod walk;

pub use compile::{CompileError, CompileOptions, Compiled, TaskSource, compile, compile_with};
