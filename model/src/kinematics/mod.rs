//! Kinematics and momentum as free functions over a [`RobotModel`](crate::RobotModel), a
//! [`RobotState`](crate::RobotState) and a preallocated [`KinematicsData`] (Pinocchio's
//! model / data split). Nothing here allocates
//! once the data exists.
//!
//! Velocities of the floating base are ξ_B = [v_B; ω_B] (thesis Eq. 1): the linear velocity of
//! the base origin and the angular velocity, both in world coordinates. Jacobians have 6 + n
//! columns: the 6 of ξ_B, then one per joint.

mod fk;
mod jacobian;
mod momentum;

use nalgebra::{Dyn, Matrix3, OMatrix, U3, U6, Vector3};

pub use fk::{forward_kinematics, frames_and_com, link_pose, site_pose};
pub use jacobian::{link_jacobian, point_jacobian};
pub use momentum::{Momentum, momentum_matrices};

use crate::RobotModel;

/// A 3 × (6 + n) matrix.
pub type Matrix3xN = OMatrix<f64, U3, Dyn>;
/// A 6 × (6 + n) matrix.
pub type Matrix6xN = OMatrix<f64, U6, Dyn>;

/// Per-cycle results, sized for one model.
#[derive(Debug, Clone)]
pub struct KinematicsData {
    /// World position of each link frame [m].
    pub link_pos: Vec<Vector3<f64>>,
    /// World orientation of each link frame.
    pub link_rot: Vec<Matrix3<f64>>,
    /// World rotation axis of each joint (unit).
    pub joint_axis: Vec<Vector3<f64>>,
    /// Mass of the subtree rooted at each link [kg].
    pub subtree_mass: Vec<f64>,
    /// Centre of mass of the subtree rooted at each link, world [m].
    pub subtree_com: Vec<Vector3<f64>>,
    /// Inertia of the subtree rooted at each link about its own CoM, world axes [kg m²].
    pub subtree_inertia: Vec<Matrix3<f64>>,
}

impl KinematicsData {
    /// Buffers for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.links.len();
        Self {
            link_pos: vec![Vector3::zeros(); n],
            link_rot: vec![Matrix3::identity(); n],
            joint_axis: vec![Vector3::zeros(); model.joints.len()],
            subtree_mass: vec![0.0; n],
            subtree_com: vec![Vector3::zeros(); n],
            subtree_inertia: vec![Matrix3::zeros(); n],
        }
    }

    /// Whole-body centre of mass [m] (after [`forward_kinematics`]).
    pub fn com(&self) -> Vector3<f64> {
        self.subtree_com[0]
    }
}

/// The rotation vector (axis × angle) of rotation matrix `r` [rad], by atan2 of its skew and
/// symmetric parts: exact for small angles, where an acos of the trace is not.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) / 2.0;
    let s = v.norm();
    let angle = s.atan2((r.trace() - 1.0) / 2.0);
    if s > 1e-300 { v * (angle / s) } else { v }
}

/// The skew-symmetric matrix [v]× with [v]× w = v × w.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}
