//! The seam between the controller and what it controls: a [`Plant`] is HRP-4 in MuJoCo
//! ([`crate::sim::MujocoPlant`]) or, one day, the robot itself. The play loop
//! ([`crate::runtime`]) reads the plant's sensors, sends it joint targets and steps it; it
//! never reads anything a robot would not have, except through [`Plant::truth`], which only
//! a simulation answers and which feeds the log and the fall test alone.
//!
//! Frames: world coordinates, z up; forces in newtons, lengths in metres, angles in radians.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wbc_compiler::balance::{BalanceError, ConvexPolygon, Wrench};
use wbc_compiler::format::view3d::{BodyPose, SceneryBody};

/// What the controller sends each control period.
#[derive(Debug, Clone, Copy)]
pub struct Command<'a> {
    /// Joint position targets in model order [rad], already within the joint ranges.
    pub q: &'a [f64],
    /// Per hand (right, left): hold on to what it touches (a hook or a closed hand).
    pub grasp: [bool; 2],
}

/// Why the plant could not go on.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// The simulation produced a non-finite state.
    #[error("the simulation diverged at t = {time_s:.4} s (non-finite state)")]
    Diverged {
        /// Plant time [s].
        time_s: f64,
    },
    /// Rendering the run (a simulation's pictures).
    #[error("{0}")]
    Recording(String),
}

/// The scene object's state, as a simulation knows it (for the log).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjectTruth {
    /// Position of its body [m].
    pub pos: Vector3<f64>,
    /// How far it moved: the box along x, the door's handle along its arc [m].
    pub displacement: f64,
    /// The door's opening angle [deg] (a door).
    pub door_angle_deg: Option<f64>,
    /// The force through the measuring box's sensor, into the box [N] (a measuring box).
    pub sensor_force_n: Option<f64>,
}

/// What a simulation knows and a robot does not: for the log and for telling a fall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth<'a> {
    /// The floating base's position [m].
    pub waist: Vector3<f64>,
    /// The floating base's pose now (the generalized positions, as the encoders read the
    /// joints): position [m], orientation.
    pub base: (Vector3<f64>, UnitQuaternion<f64>),
    /// The whole-body CoM [m].
    pub com: Vector3<f64>,
    /// The hand sites (right, left) [m].
    pub hands: [Vector3<f64>; 2],
    /// The sole sites (right, left) [m].
    pub feet: [Vector3<f64>; 2],
    /// A body other than the feet that touches the floor, by name.
    pub other_body_on_floor: Option<&'a str>,
    /// The scene's object.
    pub object: Option<ObjectTruth>,
    /// The simulation's generalized positions (for re-rendering a logged run).
    pub qpos: &'a [f64],
}

/// What can be read off HRP-4, simulated or real: its sensors and its clock. The observers
/// (statistics, the log) see only this, so they can be handed a copy of it taken once a
/// period ([`crate::runtime::readings::Readings`]) and run on a thread of their own.
pub trait Sensors {
    /// Plant time [s].
    fn time(&self) -> f64;
    /// The control period the plant steps by [s].
    fn period(&self) -> f64;
    /// The joint encoders, in model order [rad].
    fn encoders(&self, q: &mut [f64]);
    /// What each hand (right, left) exerts on what it touches, from the wrist force/torque
    /// sensors with the weight of the hand below them added back [N].
    fn wrist_forces(&self) -> [Vector3<f64>; 2];
    /// The same, averaged over the last control period at the sensors' own rate [N].
    fn wrist_forces_mean(&self) -> [Vector3<f64>; 2];
    /// The ground's wrench on each foot (right, left), from the ankle force/torque sensors.
    fn foot_wrenches(&self) -> [Wrench; 2];
    /// The support polygon of the feet on the floor, into `out`; which feet touch it.
    fn support_polygon(&self, out: &mut ConvexPolygon) -> Result<[bool; 2], BalanceError>;
    /// Height of the floor [m].
    fn floor_height(&self) -> f64;
    /// The base's orientation as the IMU estimates it.
    fn base_attitude(&self) -> Matrix3<f64>;
    /// The simulation's view of the state; `None` on a robot.
    fn truth(&self) -> Option<Truth<'_>>;
    /// The scene's bodies' world poses now (the box, a door; in the order of
    /// [`Plant::scenery`]), into `out`.
    fn scenery_poses(&self, out: &mut Vec<BodyPose>) {
        out.clear();
    }
}

/// HRP-4, simulated or real: its sensors, its servos and its clock.
pub trait Plant: Sensors {
    /// The mass below each wrist sensor [kg].
    fn hand_masses(&self) -> [f64; 2];
    /// Each hand's compliance along x at the present posture [m/N]: Σ_j J_xj² / k_p,j over
    /// the servos that move it.
    fn hand_compliance_x(&self) -> [f64; 2];
    /// Sends the targets to the servos.
    fn send(&mut self, cmd: &Command);
    /// Runs one control period.
    fn step(&mut self) -> Result<(), PlantError>;
    /// The scene's bodies other than the robot (the box, a door), as the 3D view draws them,
    /// in the order of [`Sensors::scenery_poses`]; none on a robot, which does not know them.
    fn scenery(&self) -> Vec<SceneryBody> {
        Vec::new()
    }
}
