use nalgebra::{Matrix3, Vector3};

use crate::RobotModel;

/// The configuration of the robot in one control cycle: floating-base pose and joint angles.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    /// Base (waist) position in the world [m].
    pub base_pos: Vector3<f64>,
    /// Base orientation in the world.
    pub base_rot: Matrix3<f64>,
    /// Joint angles [rad], one per [`RobotModel::joints`].
    pub q: Vec<f64>,
}

impl RobotState {
    /// The base at the origin, level, every joint at zero.
    pub fn zero(model: &RobotModel) -> Self {
        Self {
            base_pos: Vector3::zeros(),
            base_rot: Matrix3::identity(),
            q: vec![0.0; model.nq()],
        }
    }

    /// From MuJoCo's `qpos` layout: base position, base quaternion (w, x, y, z), joint angles.
    pub fn from_qpos(model: &RobotModel, qpos: &[f64]) -> Option<Self> {
        if qpos.len() != 7 + model.nq() {
            return None;
        }
        let quat = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            qpos[3], qpos[4], qpos[5], qpos[6],
        ));
        Some(Self {
            base_pos: Vector3::new(qpos[0], qpos[1], qpos[2]),
            base_rot: quat.to_rotation_matrix().into_inner(),
            q: qpos[7..].to_vec(),
        })
    }
}
