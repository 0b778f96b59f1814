//! The planning half of wbc, in pure Rust with no MuJoCo dependency.
//!
//! - [`compile()`]: a task → a compiled plan, the entry point (`wbc compile`, benches, probe).
//! - [`bundled`]: the bundled task files, compiled into the binary.
//! - [`task`]: task specs (TOML) — what the user knows about the object and the motion.
//! - [`task_file`]: what every task file shares: its `kind`, TOML with line and column, range
//!   checks, [`task_file::TaskError`].
//! - [`options`]: what the planner is told beyond the task: the solver, the legs' reach, the
//!   share of the planned force the player's hands deliver.
//! - [`error`]: why no plan was made.
//! - [`preview`]: preview control of the cart-table model (thesis Eqs. 59–62).
//! - [`qp`]: the same plan as a constrained QP over the whole horizon (clarabel).
//! - [`profile`]: time profiles (minimum jerk).
//! - [`plan`]: spec → reference trajectories: force profile, CoM, hands (thesis §4). Its
//!   parts, which the walking push ([`walk::push`]) shares: the push's timeline (`timeline`),
//!   the hands' force (`force`, Eqs. 63, 64, 66), the object (`object`, Eqs. 63–65), the
//!   hands ([`hands`]), the stance ([`stance`]).
//! - [`trajectory`]: the compiled samples.
//! - [`motion_plan`]: a compiled push or pull and what it was made from (what
//!   [`format::plan`] writes).
//! - [`feet`]: which foot, and the references of the CoM and both feet (a kick's, a walk's).
//! - [`kick`]: the kicking motion of the RMC experiment (thesis §6.1).
//! - [`walk`]: walking, and pushing while walking.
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
pub mod error;
pub mod feet;
pub(crate) mod force;
pub mod format;
pub mod hands;
pub mod kick;
pub mod mcap_io;
pub mod motion_plan;
pub(crate) mod object;
pub mod options;
pub mod plan;
pub mod preview;
pub mod profile;
pub mod qp;
pub mod robot;
pub mod stance;
pub mod stream;
pub mod task;
pub mod task_file;
pub(crate) mod timeline;
pub mod timing;
pub mod trajectory;
pub mod verify;
pub mod walk;

pub use compile::{CompileError, CompileOptions, Compiled, TaskSource, compile, compile_with};
