//! Why no plan was made: [`PlanError`], and a walking push's own refusals
//! ([`WalkPushError`]).

use crate::balance::BalanceError;
use crate::options::FORCE_FRACTION_RANGE;
use crate::preview::PreviewError;

/// Why no plan was made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The preview gains could not be computed.
    #[error(transparent)]
    Preview(#[from] PreviewError),
    /// The constrained QP found no plan.
    #[error(transparent)]
    Qp(#[from] crate::qp::QpError),
    /// A walk's footsteps or gait.
    #[error(transparent)]
    Walk(#[from] crate::walk::GaitError),
    /// A push with a walk.
    #[error(transparent)]
    WalkPush(#[from] WalkPushError),
    /// The stance gives no support polygon.
    #[error("stance: {0}")]
    Stance(#[from] BalanceError),
    /// Balancing the force needs the CoM farther from the ZMP than the legs allow.
    #[error(
        "infeasible lean: balancing {force_n:.1} N at the hands {z_hand_m:.2} m high needs the CoM {needed_m:.3} m {direction} of the ZMP, \
         but the robot can lean only {available_m:.3} m that way; lower the hands, raise the CoM, or widen the stance (thesis §6.4.3)"
    )]
    InfeasibleLean {
        /// The largest force to balance [N].
        force_n: f64,
        /// Hand height [m].
        z_hand_m: f64,
        /// The lean the plan needs [m].
        needed_m: f64,
        /// The lean available [m].
        available_m: f64,
        /// `ahead` or `behind`.
        direction: &'static str,
    },
    /// An object that gives way at more than its sliding force (a latch) drops the force at
    /// once while the CoM still leans for it.
    #[error(
        "at t = {t_s:.3} s the object gives way: the hands' force falls from {force_n:.1} N to {after_n:.1} N at once while the CoM \
         still leans {lean_m:.3} m for it, and the ZMP jumps {shift_m:.3} m {direction}, past the feet's edge {room_m:.3} m away; \
         lower the breakaway force or the hands"
    )]
    BreakawayDrop {
        /// When [s].
        t_s: f64,
        /// The planned force at the breakaway [N].
        force_n: f64,
        /// The force right after it (the sliding force) [N].
        after_n: f64,
        /// The lean for the force then [m].
        lean_m: f64,
        /// The ZMP's jump [m].
        shift_m: f64,
        /// `forward` or `backward`.
        direction: &'static str,
        /// The room the feet give that way [m].
        room_m: f64,
    },
    /// The plan's own ZMP leaves the support polygon (preview control is unconstrained).
    #[error(
        "the planned ZMP leaves the support polygon by {depth_m:.3} m at t = {t_s:.3} s: the plan itself tips the robot over; \
         give the approach or the force ramp more time, or compile with --solver qp (which keeps the ZMP inside)",
        depth_m = -margin_m
    )]
    ZmpOutside {
        /// When it is deepest outside [s].
        t_s: f64,
        /// Its signed margin then (< 0) [m].
        margin_m: f64,
    },
    /// With the hands delivering a fraction of the planned force within
    /// [`FORCE_FRACTION_RANGE`], the ZMP would leave the support polygon.
    #[error(
        "the plan balances {force_n:.1} N at the hands {z_hand_m:.2} m high at t = {t_s:.3} s by leaning the CoM {lean_m:.3} m; \
         if the hands deliver {percent:.0} % of it (the player delivers {low:.0}–{high:.0} % of the planned force, measured), \
         the ZMP moves {shift_m:.3} m {direction}, past the feet's edge {room_m:.3} m away; \
         lower the force or the hands (a lean of {lean_ok_m:.3} m is safe)",
        percent = fraction * 100.0, low = FORCE_FRACTION_RANGE.0 * 100.0, high = FORCE_FRACTION_RANGE.1 * 100.0
    )]
    ForceSensitive {
        /// The planned force then [N].
        force_n: f64,
        /// Hand height [m].
        z_hand_m: f64,
        /// When [s].
        t_s: f64,
        /// The CoM lean that balances it, z_hand F / (m g) [m].
        lean_m: f64,
        /// The fraction of the force delivered [1].
        fraction: f64,
        /// How far the ZMP moves [m].
        shift_m: f64,
        /// `forward` or `backward`.
        direction: &'static str,
        /// The room from the ZMP reference to the polygon's edge [m].
        room_m: f64,
        /// The largest lean that keeps the ZMP inside at both ends of the range [m].
        lean_ok_m: f64,
    },
}

/// Why a walking push was refused, beyond [`PlanError`]'s push reasons.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WalkPushError {
    /// Keeping up with the object needs longer steps than allowed.
    #[error(
        "step {step} (lifting off at {t_s:.3} s) would land {lead_m:.3} m ahead of the other foot to keep up with the object, beyond walk.step_length_m = {limit_m} m; give the move more time (phases.move_s), shorten walk.step_s, or allow longer steps"
    )]
    StepTooLong {
        /// Footstep number, from 1.
        step: usize,
        /// Its lift-off [s].
        t_s: f64,
        /// How far ahead of the other foot it lands [m].
        lead_m: f64,
        /// walk.step_length_m [m].
        limit_m: f64,
    },
    /// The steps do not end before the plan does.
    #[error(
        "the walk ends at {walk_end_s:.3} s, after the plan's end at {end_s:.3} s; give phases.hold_s more time"
    )]
    EndsLate {
        /// When the ZMP is back between the feet [s].
        walk_end_s: f64,
        /// The plan's end [s].
        end_s: f64,
    },
    /// The QP solver plans pushes with the feet planted only.
    #[error(
        "--solver qp plans pushes with the feet planted; a push with [walk] is planned by preview control (--solver lq)"
    )]
    Solver,
}
