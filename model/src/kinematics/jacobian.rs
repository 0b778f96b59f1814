use nalgebra::Vector3;

use super::{KinematicsData, Matrix6xN, skew};
use crate::RobotModel;

/// Jacobian of a point fixed to link `link`, at world position `point` [m]: rows are the
/// point's linear velocity then the link's angular velocity (world), columns ξ_B then the
/// joints. Written into `out` (6 × (6 + n)); joints off the link's path to the base get 0.
pub fn point_jacobian(
    model: &RobotModel,
    data: &KinematicsData,
    link: usize,
    point: &Vector3<f64>,
    out: &mut Matrix6xN,
) {
    out.fill(0.0);
    // Base: v = v_B + ω_B × (p − p_B) = v_B − [p − p_B]× ω_B.
    let r = point - data.link_pos[0];
    let mut lin = out.fixed_view_mut::<3, 3>(0, 0);
    lin.fill_with_identity();
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&r)));
    out.fixed_view_mut::<3, 3>(3, 3).fill_with_identity();
    let mut l = link;
    while let Some(parent) = model.links[l].parent {
        if let Some(j) = model.links[l].joint {
            let a = data.joint_axis[j];
            let col = 6 + j;
            out.fixed_view_mut::<3, 1>(0, col)
                .copy_from(&a.cross(&(point - data.link_pos[l])));
            out.fixed_view_mut::<3, 1>(3, col).copy_from(&a);
        }
        l = parent;
    }
}

/// Jacobian of link `link`'s frame origin (see [`point_jacobian`]).
pub fn link_jacobian(model: &RobotModel, data: &KinematicsData, link: usize, out: &mut Matrix6xN) {
    let p = data.link_pos[link];
    point_jacobian(model, data, link, &p, out);
}
