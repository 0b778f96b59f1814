use nalgebra::{Matrix3, Vector3};

use super::{KinematicsData, skew};
use crate::{RobotModel, RobotState};

/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// `r` ← `r` R(axis, angle): a turn about a coordinate axis (every hinge of HRP-4) mixes two
/// columns of `r` (12 products); any other axis goes through [`axis_rotation`].
fn rotate_about(r: &mut Matrix3<f64>, axis: &Vector3<f64>, angle: f64) {
    let (s, c) = angle.sin_cos();
    // R_x = [1 0 0; 0 c −s; 0 s c] and its cyclic permutations: for the axis e_k, columns
    // (i, j) = (k+1, k+2) mod 3 turn as r_i ← c r_i + s r_j, r_j ← −s r_i + c r_j.
    let k = match (axis.x, axis.y, axis.z) {
        (1.0, 0.0, 0.0) => 0,
        (0.0, 1.0, 0.0) => 1,
        (0.0, 0.0, 1.0) => 2,
        _ => {
            *r *= axis_rotation(axis, angle);
            return;
        }
    };
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let (ri, rj) = (r.column(i).into_owned(), r.column(j).into_owned());
    r.set_column(i, &(ri * c + rj * s));
    r.set_column(j, &(rj * c - ri * s));
}

/// Link poses, joint axes, and subtree masses, CoMs and inertias, all in world coordinates.
///
/// Subtree quantities come from one backward pass (composite rigid bodies), so the whole-body
/// CoM is [`KinematicsData::com`] and the momentum matrices need no further pass over links.
pub fn forward_kinematics(model: &RobotModel, state: &RobotState, data: &mut KinematicsData) {
    kinematics::<true>(model, state, data);
}

/// [`forward_kinematics`] without the subtree inertias (left as they were): the link poses,
/// joint axes and subtree masses and CoMs, for the callers that need frames and the CoM but
/// no momentum matrix — about half the work.
pub fn frames_and_com(model: &RobotModel, state: &RobotState, data: &mut KinematicsData) {
    kinematics::<false>(model, state, data);
}

fn kinematics<const INERTIA: bool>(
    model: &RobotModel,
    state: &RobotState,
    data: &mut KinematicsData,
) {
    let base = state.base_pos;
    for (i, link) in model.links.iter().enumerate() {
        let (p, r) = match link.parent {
            None => (state.base_pos, state.base_rot),
            Some(parent) => {
                let (pp, pr) = (data.link_pos[parent], data.link_rot[parent]);
                let mut r = if link.rot == Matrix3::identity() {
                    pr
                } else {
                    pr * link.rot
                };
                if let Some(j) = link.joint {
                    let axis = &model.joints[j].axis;
                    data.joint_axis[j] = r * axis;
                    rotate_about(&mut r, axis, state.q[j]);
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
        if INERTIA {
            data.subtree_inertia[i] = r * link.inertia * r.transpose()
                + link.mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
        }
    }
    for i in (1..model.links.len()).rev() {
        let parent = model.links[i]
            .parent
            .expect("links other than 0 have a parent");
        data.subtree_mass[parent] += data.subtree_mass[i];
        let m_c = data.subtree_com[i];
        data.subtree_com[parent] += m_c;
        if INERTIA {
            let inertia = data.subtree_inertia[i];
            data.subtree_inertia[parent] += inertia;
        }
    }
    for i in 0..model.links.len() {
        let m = data.subtree_mass[i];
        let c = if m > 0.0 {
            data.subtree_com[i] / m
        } else {
            data.link_pos[i] - base
        };
        if INERTIA {
            // Parallel axis: from the base origin to the subtree's own CoM.
            data.subtree_inertia[i] -=
                m * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
        }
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
            rotate_about(&mut r, &model.joints[j].axis, state.q[j]);
        }
    }
    (p, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinate_axis_turns_match_rodrigues() {
        let r0 = axis_rotation(&Vector3::new(0.3, -0.5, 0.8).normalize(), 0.7);
        for axis in [Vector3::x(), Vector3::y(), Vector3::z(), -Vector3::y()] {
            for angle in [-2.9, -0.4, 0.0, 1e-9, 1.3] {
                let mut r = r0;
                rotate_about(&mut r, &axis, angle);
                let want = r0 * axis_rotation(&axis, angle);
                assert!((r - want).abs().max() < 1e-15, "{axis:?} {angle}");
            }
        }
    }

    #[test]
    fn frames_and_com_match_the_full_pass() {
        let model = RobotModel::hrp4();
        let mut state = RobotState::from_qpos(&model, &model.keyframes[0].qpos).unwrap();
        for (j, q) in state.q.iter_mut().enumerate() {
            *q += 0.1 * ((j as f64) * 0.7).sin();
        }
        let (mut full, mut frames) = (KinematicsData::new(&model), KinematicsData::new(&model));
        forward_kinematics(&model, &state, &mut full);
        frames_and_com(&model, &state, &mut frames);
        assert_eq!(full.link_pos, frames.link_pos);
        assert_eq!(full.link_rot, frames.link_rot);
        assert_eq!(full.joint_axis, frames.joint_axis);
        assert_eq!(full.subtree_com, frames.subtree_com);
        assert_eq!(full.subtree_mass, frames.subtree_mass);
        assert!(
            frames
                .subtree_inertia
                .iter()
                .all(|i| *i == Matrix3::zeros())
        );
        assert!(full.subtree_inertia[0].norm() > 1.0);
    }
}
