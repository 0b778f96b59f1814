//! What a `wbc play` run did: [`PlaySummary`], printed by `wbc play` and stored as the log's
//! last metadata record, [`SUMMARY_METADATA`].

use serde::{Deserialize, Serialize};

/// Name of the log's last metadata record: the play's summary, one key per field.
pub const SUMMARY_METADATA: &str = "wbc.play.summary";

/// Within this distance of the support polygon's edge the ZMP is "at the edge" (the summary's
/// `zmp_at_edge_s`) [m].
pub const ZMP_EDGE_M: f64 = 0.002;

/// A joint whose commanded motion ran at its velocity limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointAtSpeedLimit {
    /// The joint.
    pub joint: String,
    /// Control cycles in which its command moved by its limit.
    pub cycles: u64,
    /// Its velocity limit [rad/s].
    pub limit_rad_s: f64,
}

/// What happened. Lengths in metres, forces in newtons, times in seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaySummary {
    /// The task played.
    pub task: String,
    /// The scene.
    pub scene: String,
    /// The box's mass [kg] (`null`: fixed to the floor; absent in scenes with no box).
    pub object_mass_kg: Option<f64>,
    /// Box–floor friction coefficient.
    pub friction: Option<f64>,
    /// Whether the hand-speed limit of Eq. (70) was on.
    pub speed_limit: bool,
    /// The thesis's conventional method: the CoM held over the feet instead of leaning for
    /// the force (`wbc play --conventional`).
    #[serde(default)]
    pub conventional: bool,
    /// A body other than the feet touched the floor, or the waist came below 0.5 m.
    pub fell: bool,
    /// Why, when it fell.
    pub fall_reason: Option<String>,
    /// When [s].
    pub fall_time_s: Option<f64>,
    /// When the player abandoned the plan because the robot could not follow it (a leg or an
    /// arm out of reach, the ZMP on the sole's edge) and stood up again instead [s].
    #[serde(default)]
    pub aborted_at_s: Option<f64>,
    /// Why.
    #[serde(default)]
    pub abort_reason: Option<String>,
    /// How far the object moved [m]: the box along x, or the door's handle.
    pub object_displacement_m: f64,
    /// From when the object stayed within 1 mm of where it ended [s] (`null`: it never moved).
    #[serde(default)]
    pub object_settled_at_s: Option<f64>,
    /// Smallest distance of the measured ZMP (foot force sensors) inside the support polygon
    /// of the feet on the floor [m]; negative: it left it.
    pub zmp_margin_min_m: Option<f64>,
    /// When [s].
    pub zmp_margin_min_at_s: Option<f64>,
    /// Smallest signed margin of the generalized ZMP (Harada et al. 2006) inside its region,
    /// with the soles and the hands touching the object as contacts [m] (L̇_G taken as 0);
    /// `null` when it was never computed (a kick, or no cycle with the feet carrying the
    /// weight on a support polygon).
    pub gzmp_margin_min_m: Option<f64>,
    /// Time the ZMP spent within [`ZMP_EDGE_M`] of the support polygon's edge, where a foot
    /// starts to roll about its toe or heel [s].
    pub zmp_at_edge_s: f64,
    /// Largest force of the active hands together on the object along the task direction
    /// (push: +x, pull: −x), from the wrist force sensors [N].
    pub hand_force_peak_n: f64,
    /// Largest force through the measuring box's sensor (force_sensor scene) [N].
    pub sensor_force_peak_n: Option<f64>,
    /// First time the sensor force reached the task's breakaway force [s].
    pub sensor_force_reached_at_s: Option<f64>,
    /// The door's largest opening angle (fridge) [deg].
    pub door_angle_deg: Option<f64>,
    /// When the door passed 30° [s].
    pub door_open_30deg_at_s: Option<f64>,
    /// Largest commanded hand acceleration along x [m/s²] while on the object.
    pub hand_cmd_acc_peak_mps2: f64,
    /// Largest measured hand acceleration along x (encoder kinematics, 25 ms average) [m/s²].
    pub hand_acc_peak_mps2: f64,
    /// The hands' compliance along x used for the force lead (right, left) [mm/N].
    pub hand_compliance_mm_per_n: [f64; 2],
    /// Cycles in which Eq. (70) limited a hand.
    pub speed_limited_cycles: u64,
    /// Joint targets clamped to a joint's range before sending (the controller's own clamps
    /// at position and velocity limits are in `rmc_clamped`).
    pub joint_limit_clamps: u64,
    /// The joints that were clamped before sending.
    pub clamped_joints: Vec<String>,
    /// Joint clamps inside the RMC (position or velocity limit), summed over cycles.
    pub rmc_clamped: u64,
    /// The joints whose commanded motion ran at their velocity limit (the model's) before any
    /// fall, most cycles first (absent in logs written before it was counted).
    #[serde(default)]
    pub joints_at_speed_limit: Vec<JointAtSpeedLimit>,
    /// Cycles with a limb target out of reach.
    pub unreachable_cycles: u64,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Control cycles run.
    pub cycles: u64,
    /// Control period [s].
    pub dt_s: f64,
    /// Physics time step [s].
    pub physics_dt_s: f64,
    /// Simulated over wall-clock time.
    pub realtime_factor: f64,
    /// Controller compute time per cycle: median [µs].
    pub controller_us_p50: f64,
    /// 99th percentile [µs].
    pub controller_us_p99: f64,
    /// Largest [µs].
    pub controller_us_max: f64,
    /// RMS of the working hands' summed force (wrist sensors) minus the planned force
    /// (Eq. 64) during contact [N].
    #[serde(default)]
    pub force_tracking_rms_n: Option<f64>,
    /// Measured over planned force, summed over the contact [1].
    #[serde(default)]
    pub force_ratio: Option<f64>,
    /// Per-hand standard deviation of the wrist force (the sensor averaged over each control
    /// period, as the controller reads it) about its own centred 50 ms moving mean during contact,
    /// the larger hand's [N].
    #[serde(default)]
    pub force_chatter_n: Option<f64>,
    /// RMS distance of the measured ZMP (foot sensors) from the plan's ZMP during contact [m].
    #[serde(default)]
    pub zmp_tracking_rms_m: Option<f64>,
    /// Largest distance of the measured ZMP from the plan's during contact [m].
    #[serde(default)]
    pub zmp_deviation_max_m: Option<f64>,
    /// How far the object moved over the task's distance [1] (`null` along a door's arc).
    #[serde(default)]
    pub distance_ratio: Option<f64>,
    /// How the whole body followed the references: `rmc` (the thesis's method) or `ik-only`
    /// (`wbc play --method`; absent in older logs).
    #[serde(default)]
    pub method: Option<String>,
    /// A kick's outcome (thesis §6.1.1, Fig. 12); absent for pushes and pulls.
    #[serde(default, flatten)]
    pub kick: Option<KickOutcome>,
    /// A walk's outcome; absent for other plans.
    #[serde(default, flatten)]
    pub walk: Option<WalkOutcome>,
}

/// What a walk played in MuJoCo did (the `walk_*` keys of the summary). Lengths in metres,
/// angles in degrees; per-footstep lists in the plan's order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkOutcome {
    /// Footsteps the plan has (a walk), or that lifted in the play (a push that walks).
    pub walk_steps: usize,
    /// Per footstep landed: the horizontal distance of the simulated sole from its planned
    /// landing point at the planned landing time [m].
    pub walk_landing_error_m: Vec<f64>,
    /// The largest of them [m] (`null` when no foot landed).
    pub walk_landing_error_max_m: Option<f64>,
    /// Per footstep: the smallest signed margin of the measured ZMP inside the support
    /// polygon from its lift-off to the next lift-off (or the end) [m] (`null`: no reading).
    pub walk_step_zmp_margin_min_m: Vec<Option<f64>>,
    /// How far the soles moved along x, the mean of both, start to end [m].
    pub walk_distance_m: f64,
    /// Largest horizontal distance of the simulated CoM from its reference [m].
    pub walk_com_error_max_m: f64,
    /// Largest yaw of the base (IMU) from its start [deg].
    pub walk_waist_yaw_max_deg: f64,
    /// Where the simulated base (the waist's free joint) ended, (x, y) in the world [m]
    /// (absent in older summaries).
    #[serde(default)]
    pub base_xy_final_m: Option<[f64; 2]>,
    /// Its heading then, the turn of its x axis about the vertical [rad], in (−π, π].
    #[serde(default)]
    pub base_yaw_final_rad: Option<f64>,
    /// Capture-point stepping: how many landings it moved from their plan (`null`: off, or
    /// not a walk; absent in older summaries).
    #[serde(default)]
    pub walk_landings_moved: Option<usize>,
    /// The largest move of a landing from its plan [m] (`null`: off).
    #[serde(default)]
    pub walk_landing_move_max_m: Option<f64>,
}

/// What a kick played in MuJoCo did (the `kick_*` keys of the summary). Lengths in metres,
/// angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KickOutcome {
    /// The kick's end, where Fig. 12's "after 4 s" starts [s].
    pub kick_end_s: f64,
    /// The measured ZMP's deflection after the kick: its range (largest − smallest) per axis
    /// (x, y) from the kick's end to the play's end [m].
    pub kick_zmp_deflection_after_m: [f64; 2],
    /// The same over the whole time on one foot [m].
    pub kick_zmp_deflection_single_support_m: [f64; 2],
    /// Largest distance of the measured ZMP from the plan's (the cart-table ZMP of the CoM
    /// reference) per axis, on one foot [m].
    pub kick_zmp_off_plan_max_m: [f64; 2],
    /// Largest distance of the simulated swing sole from its reference [m].
    pub kick_swing_foot_error_max_m: f64,
    /// Largest horizontal distance of the simulated CoM from its reference [m].
    pub kick_com_error_max_m: f64,
    /// Largest yaw of the base (IMU) from its start [deg].
    pub kick_waist_yaw_max_deg: f64,
    /// Largest tilt of the base (IMU) from upright [deg].
    pub kick_waist_tilt_max_deg: f64,
}
