//! A compiled push or pull plan and what it was made from: what `compile` makes and the plan
//! file's format (`format::plan`) writes, in a room of its own so that the format does not
//! know the compile step.

use crate::task::TaskSpec;
use crate::trajectory::Trajectory;

/// A compiled push or pull plan and what it was made from.
#[derive(Debug, Clone)]
pub struct MotionPlan {
    /// The spec.
    pub spec: TaskSpec,
    /// The plan.
    pub traj: Trajectory,
    /// The CoM x range the legs reach (min, max) [m].
    pub com_x_range: (f64, f64),
    /// With the QP solver: the LQ plan of the same task, to compare with.
    pub lq: Option<Trajectory>,
    /// The robot as the verifier's controller commands it, for the file's 3D view (none
    /// without a verifier, or for a plan it refused).
    pub view: Option<PlanView>,
}

/// The robot of a plan's 3D view: its model and the commanded configurations.
#[derive(Debug, Clone)]
pub struct PlanView {
    /// The robot model.
    pub model: wbc_model::RobotModel,
    /// (time [s], configuration), every [`crate::format::view3d::VIEW_PERIOD_S`].
    pub postures: Vec<(f64, wbc_model::RobotState)>,
}
