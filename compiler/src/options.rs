//! What the planner is told beyond the task: the solver and the legs' reach
//! ([`PlanOptions`]), and how much of the planned force the player's hands may deliver
//! ([`FORCE_FRACTION_RANGE`]).

/// How the CoM is planned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Preview control (the thesis's method): fast, unconstrained; warns when its ZMP comes
    /// near the support polygon's edge.
    #[default]
    Lq,
    /// The same cost as a QP over the whole horizon with the ZMP kept inside the support
    /// polygon minus the margin and the CoM within the legs' reach.
    Qp,
}

/// What the caller knows beyond the spec.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanOptions {
    /// LQ preview control or the constrained QP.
    pub solver: Solver,
    /// The range of CoM x (min, max) the legs reach with the feet at the stance and the CoM
    /// at its height [m] (from the robot's kinematics and joint limits). `None`: not checked.
    pub com_x_range_m: Option<(f64, f64)>,
    /// Leave out the blanket force-range check ([`FORCE_FRACTION_RANGE`]): the plan will be
    /// played in MuJoCo against the ends of its mass tolerance instead (issue 32).
    pub played_tolerance: bool,
}

/// The fraction of the planned force that the player's hands may deliver, (low, high) [1]:
/// the plan must keep the ZMP inside the support polygon for any force in this range. High:
/// a box 1.5 times heavier than planned (thesis §6.3.2). Low: during the preload's ramp the
/// wrists of HRP-4 in MuJoCo read 15–60 % of the plan while the contact chatters (issue 15).
/// 0.4 is calibrated, not derived: it caps the lean z_hand F / (m g) at 0.183 m with HRP-4's
/// feet, about the largest for which no seeded random push task stood on a toe for seconds,
/// and it keeps the bundled push_box_20kg (0.182 m), which plays against 10–30 kg and a fixed
/// box (`docs/results/contract.md`).
pub const FORCE_FRACTION_RANGE: (f64, f64) = (0.4, 1.5);
