//! Static joint torques of a configuration (thesis §6.4 names motor torque as the limit):
//! τ_j = g(q)_j + (J_jᵀ F)_j, each joint holding what lies beyond it in the kinematic tree —
//! the links' weight and the contact forces on that side. The tree is rooted at the waist,
//! so an arm or chest joint holds the links and hands beyond it, and a leg joint the links
//! down to its sole and the floor's reaction on it. Quasi-static: no inertial torques.

use nalgebra::Vector3;
use wbc_model::kinematics::KinematicsData;
use wbc_model::{G, RobotModel};

/// A force on the robot at a site [N], at the site's world position [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// Where [m].
    pub at: Vector3<f64>,
    /// The force on the robot [N].
    pub force: Vector3<f64>,
}

/// Which contact sites each joint holds: per joint, per site of `sites`, whether the site's
/// link is beyond the joint.
#[derive(Debug, Clone)]
pub struct Beyond(Vec<Vec<bool>>);

impl Beyond {
    /// For the sites `sites` of `model`.
    pub fn new(model: &RobotModel, sites: &[usize]) -> Self {
        Self(
            model
                .joints
                .iter()
                .map(|j| {
                    sites
                        .iter()
                        .map(|&s| model.is_ancestor(j.link, model.sites[s].link))
                        .collect()
                })
                .collect(),
        )
    }
}

/// The static torque of every joint [N m] into `tau`, for the kinematics `kin` of `model`
/// and `forces` on the robot at the sites that `beyond` was made for (in its order).
pub fn static_torques(
    model: &RobotModel,
    kin: &KinematicsData,
    beyond: &Beyond,
    forces: &[PointForce],
    tau: &mut [f64],
) {
    let gravity = Vector3::new(0.0, 0.0, -G);
    for (j, joint) in model.joints.iter().enumerate() {
        let l = joint.link;
        let p = kin.link_pos[l];
        let mut moment = (kin.subtree_com[l] - p).cross(&(gravity * kin.subtree_mass[l]));
        for (f, holds) in forces.iter().zip(&beyond.0[j]) {
            if *holds {
                moment += (f.at - p).cross(&f.force);
            }
        }
        // The servo balances the moment of what lies beyond it about its axis.
        tau[j] = -kin.joint_axis[j].dot(&moment);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbc_model::RobotState;
    use wbc_model::kinematics::{forward_kinematics, site_pose};

    #[test]
    fn an_arm_held_out_and_a_push_load_the_shoulder_as_levers_say() {
        let model = RobotModel::hrp4();
        let key = model
            .keyframe("half_sitting")
            .or_else(|| model.keyframes.first())
            .unwrap();
        let mut state = RobotState::from_qpos(&model, &key.qpos).unwrap();
        let sp = model.joint_id("R_SHOULDER_P").unwrap();
        let elbow = model.joint_id("R_ELBOW_P").unwrap();
        // The right arm straight out forward (shoulder pitch −90°, elbow straight).
        state.q[sp] = -std::f64::consts::FRAC_PI_2;
        state.q[elbow] = 0.0;
        let mut kin = KinematicsData::new(&model);
        forward_kinematics(&model, &state, &mut kin);
        let hand = model.site_id("r_hand").unwrap();
        let beyond = Beyond::new(&model, &[hand]);
        let mut tau = vec![0.0; model.nq()];
        static_torques(&model, &kin, &beyond, &[], &mut tau);
        // Gravity alone: the arm's weight times its CoM's horizontal lever about the
        // shoulder's axis.
        let l = model.joints[sp].link;
        let lever = kin.subtree_com[l] - kin.link_pos[l];
        let expected = kin.subtree_mass[l] * G * lever.x.abs();
        assert!(
            (tau[sp].abs() - expected).abs() < 0.05 * expected,
            "{} vs {expected}",
            tau[sp]
        );
        // 10 N pressing down on the hand adds 10 N times its reach ahead of the shoulder.
        let (h, _) = site_pose(&model, &kin, hand);
        let push = PointForce {
            at: h,
            force: Vector3::new(0.0, 0.0, -10.0),
        };
        let mut with = vec![0.0; model.nq()];
        static_torques(&model, &kin, &beyond, &[push], &mut with);
        let dx = h.x - kin.link_pos[l].x;
        assert!(dx > 0.3, "the arm reaches forward: {dx}");
        let added = (with[sp] - tau[sp]).abs();
        assert!(
            (added - 10.0 * dx).abs() < 0.02 * 10.0 * dx,
            "{added} vs {}",
            10.0 * dx
        );
        // Joints off the arm's path hold nothing of it.
        let left = model.joint_id("L_ELBOW_P").unwrap();
        assert_eq!(with[left], tau[left]);
    }
}
