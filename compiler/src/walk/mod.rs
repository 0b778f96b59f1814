//! Walking (beyond the thesis, whose pushes keep the feet planted): footsteps, the ZMP walking
//! from foot to foot, the CoM by preview control, the swing feet.
//!
//! - [`spec`]: the `[walk]` section and the walking-only task (`kind = "walk"`).
//! - [`footsteps`]: where the feet land.
//! - [`gait`]: the references: ZMP, CoM, feet.
//! - [`push`]: pushing or pulling while walking.

pub mod footsteps;
pub mod gait;
pub mod push;
pub mod spec;

pub use gait::{Gait, GaitError, GaitSample, Step};
pub use spec::{FootstepSpec, WalkMotion, WalkSpec};
