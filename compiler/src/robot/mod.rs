//! What the planner needs to know about the robot: a [`RobotDescription`] made from the
//! robot model ([`describe`]) and the CoM lean its legs allow ([`lean_available`]).

mod describe;

use nalgebra::{Vector2, Vector3};

pub use describe::{DescribeError, describe, lean_available};

/// A sole's contact outline: a rectangle in the sole frame (axes aligned with the world when
/// the foot is flat and not yawed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoleOutline {
    /// Rectangle centre in the sole frame [m].
    pub centre: Vector2<f64>,
    /// Half length (x) and half width (y) [m].
    pub half: Vector2<f64>,
}

impl SoleOutline {
    /// The four corners with the sole frame's origin at `origin` [m].
    pub fn corners(&self, origin: &Vector2<f64>) -> [Vector2<f64>; 4] {
        self.corners_turned(origin, 0.0)
    }

    /// The four corners with the sole frame's origin at `origin` [m], the foot turned by `yaw`
    /// [rad] about the vertical.
    pub fn corners_turned(&self, origin: &Vector2<f64>, yaw: f64) -> [Vector2<f64>; 4] {
        let r = nalgebra::Rotation2::new(yaw);
        let c = origin + r * self.centre;
        let (hx, hy) = (self.half.x, self.half.y);
        [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)].map(|(x, y)| c + r * Vector2::new(x, y))
    }

    /// The outline's centre with the sole frame's origin at `origin` [m], turned by `yaw` [rad].
    pub fn centre_turned(&self, origin: &Vector2<f64>, yaw: f64) -> Vector2<f64> {
        origin + nalgebra::Rotation2::new(yaw) * self.centre
    }
}

/// The unit quaternion (w, x, y, z) of a turn by `yaw` [rad] about the vertical.
pub fn yaw_quat(yaw: f64) -> [f64; 4] {
    let (s, c) = (0.5 * yaw).sin_cos();
    [c, 0.0, 0.0, s]
}

/// The turn about the vertical [rad] of the unit quaternion `q` (w, x, y, z).
pub fn quat_yaw(q: &[f64; 4]) -> f64 {
    let [w, x, y, z] = *q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// A hand's pose: position [m] and orientation as a unit quaternion (w, x, y, z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandPose {
    /// Position [m].
    pub pos: Vector3<f64>,
    /// Orientation (w, x, y, z).
    pub quat: [f64; 4],
}

/// The robot, as the planner sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// Model name.
    pub model_name: String,
    /// SHA-256 of the model file (hex), so a compiled file names the robot it was made for.
    pub model_sha256: String,
    /// Total mass m [kg].
    pub mass_kg: f64,
    /// Right, left sole outlines.
    pub soles: [SoleOutline; 2],
    /// Right, left sole frame origins (x, y) in the initial posture [m].
    pub initial_feet: [Vector2<f64>; 2],
    /// Right, left sole frame heights in the initial posture [m].
    pub initial_sole_height: [f64; 2],
    /// Whole-body CoM in the initial posture [m].
    pub initial_com: Vector3<f64>,
    /// Right, left hand poses in the initial posture.
    pub initial_hands: [HandPose; 2],
}
