use nalgebra::{Matrix3, Vector3};

use super::{KinematicsData, skew};
use crate::{RobotModel, RobotState};

/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// Link poses, joint axes, and subtree masses, CoMs and inertias, all in world coordinates.
///
/// Subtree quantities come from one backward pass (composite rigid bodies), so the whole-body
/// CoM is [`KinematicsData::com`] and the momentum matrices need no further pass over links.
pub fn forward_kinematics(model: &RobotModel, state: &RobotState, data: &mut KinematicsData) {
    let base = state.base_pos;
    for (i, link) in model.links.iter().enumerate() {
        let (p, r) = match link.parent {
            None => (state.base_pos, state.base_rot),
            Some(parent) => {
                let (pp, pr) = (data.link_pos[parent], data.link_rot[parent]);
                let mut r = pr * link.rot;
                if let Some(j) = link.joint {
                    let axis = &model.joints[j].axis;
                    data.joint_axis[j] = r * axis;
                    r *= axis_rotation(axis, state.q[j]);
                }
                (pp + pr * link.pos, r)
            }
        };
        data.link_pos[i] = p;
        data.link_rot[i] = r;
        // Seed the subtree sums with the link itself, relative to the base origin for accuracy:
        // first moment m c, and inertia about the base origin.
        let c = p + r * link.com - base;
        data.subtree_mass[i] = link.mass;
        data.subtree_com[i] = c * link.mass;
        data.subtree_inertia[i] = r * link.inertia * r.transpose()
            + link.mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
    }
    for i in (1..model.links.len()).rev() {
        let parent = model.links[i]
            .parent
            .expect("links other than 0 have a parent");
        data.subtree_mass[parent] += data.subtree_mass[i];
        let (m_c, inertia) = (data.subtree_com[i], data.subtree_inertia[i]);
        data.subtree_com[parent] += m_c;
        data.subtree_inertia[parent] += inertia;
    }
    for i in 0..model.links.len() {
        let m = data.subtree_mass[i];
        let c = if m > 0.0 {
            data.subtree_com[i] / m
        } else {
            data.link_pos[i] - base
        };
        // Parallel axis: from the base origin to the subtree's own CoM.
        data.subtree_inertia[i] -= m * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
        data.subtree_com[i] = c + base;
    }
}

/// World pose of site `site` (position [m], orientation) after [`forward_kinematics`].
pub fn site_pose(
    model: &RobotModel,
    data: &KinematicsData,
    site: usize,
) -> (Vector3<f64>, Matrix3<f64>) {
    let s = &model.sites[site];
    let (p, r) = (data.link_pos[s.link], data.link_rot[s.link]);
    (p + r * s.pos, r * s.rot)
}

/// World pose of link `link` alone, composed along its path from the base: cheaper than
/// [`forward_kinematics`] when only one frame is needed (e.g. the torso the arms hang from).
pub fn link_pose(
    model: &RobotModel,
    state: &RobotState,
    link: usize,
) -> (Vector3<f64>, Matrix3<f64>) {
    // Walk up to the base, then compose downwards: at most the tree's depth (≤ 16 for HRP-4).
    let mut path = [0usize; 32];
    let mut n = 0;
    let mut l = link;
    while let Some(parent) = model.links[l].parent {
        if n == path.len() {
            break;
        }
        path[n] = l;
        n += 1;
        l = parent;
    }
    let (mut p, mut r) = (state.base_pos, state.base_rot);
    for &i in path[..n].iter().rev() {
        let lk = &model.links[i];
        p += r * lk.pos;
        r *= lk.rot;
        if let Some(j) = lk.joint {
            r *= axis_rotation(&model.joints[j].axis, state.q[j]);
        }
    }
    (p, r)
}
