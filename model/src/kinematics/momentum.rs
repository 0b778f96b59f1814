use nalgebra::{Matrix3, Vector3};

use super::{KinematicsData, Matrix3xN, skew};
use crate::RobotModel;

/// The momentum matrices of thesis Eq. (1):
/// P = m v_B − m [r_B→C]× ω_B + M_θ θ̇ and L = Ĩ ω_B + H_θ θ̇, with L about the whole-body CoM.
#[derive(Debug, Clone)]
pub struct Momentum {
    /// Total mass m [kg].
    pub mass: f64,
    /// r_B→C: from the base origin to the CoM, world [m].
    pub r_b_to_c: Vector3<f64>,
    /// Ĩ: inertia of the whole body about its CoM, world axes [kg m²].
    pub inertia: Matrix3<f64>,
    /// M_θ (3 × n): linear momentum per unit joint velocity [kg m].
    pub m_theta: Matrix3xN,
    /// H_θ (3 × n): angular momentum about the CoM per unit joint velocity [kg m²].
    pub h_theta: Matrix3xN,
}

impl Momentum {
    /// Zeroed buffers for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.nq();
        Self {
            mass: 0.0,
            r_b_to_c: Vector3::zeros(),
            inertia: Matrix3::zeros(),
            m_theta: Matrix3xN::zeros(n),
            h_theta: Matrix3xN::zeros(n),
        }
    }
}

/// Fills `out` from the subtree quantities of [`super::forward_kinematics`].
///
/// Joint j turning at unit speed rotates its subtree (mass m_s, CoM c_s, inertia I_s about c_s)
/// about the axis a through the joint's origin p: the subtree's CoM moves at a × (c_s − p), so
/// M_θ,j = m_s a × (c_s − p) and H_θ,j = I_s a + m_s (c_s − C) × (a × (c_s − p)).
pub fn momentum_matrices(model: &RobotModel, data: &KinematicsData, out: &mut Momentum) {
    let com = data.subtree_com[0];
    out.mass = data.subtree_mass[0];
    out.r_b_to_c = com - data.link_pos[0];
    out.inertia = data.subtree_inertia[0];
    for (j, joint) in model.joints.iter().enumerate() {
        let l = joint.link;
        let a = data.joint_axis[j];
        let (m_s, c_s) = (data.subtree_mass[l], data.subtree_com[l]);
        let v = a.cross(&(c_s - data.link_pos[l]));
        let p = v * m_s;
        let h = data.subtree_inertia[l] * a + skew(&(c_s - com)) * p;
        out.m_theta.fixed_view_mut::<3, 1>(0, j).copy_from(&p);
        out.h_theta.fixed_view_mut::<3, 1>(0, j).copy_from(&h);
    }
}
