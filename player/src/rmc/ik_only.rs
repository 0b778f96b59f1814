//! The thesis's comparison for the kick (§6.1.1, Fig. 11b): inverse kinematics only. The base
//! moves with the CoM reference (ξ_B = ξ_com^ref, the assumption of Eq. 10), the limbs are put
//! on their targets by closed-form IK, and nothing else moves: no momentum solve, so nothing
//! answers the momentum of the swinging leg. This is step 1 of [`super::analytic`] alone.

use super::{RmcModel, StepReport, Targets};
use wbc_model::ik::IkError;
use wbc_model::{RobotModel, RobotState};

/// One control cycle of `dt` [s]: the base translates by `targets.com_velocity · dt` (its
/// rotation and the free joints hold), then the IK limbs solve for their targets. Joint
/// velocities are limited as in the RMC; the result is never NaN.
pub fn step(
    model: &RobotModel,
    rmc: &RmcModel,
    q0: &mut Vec<f64>,
    state: &mut RobotState,
    targets: &Targets,
    dt: f64,
) -> Result<StepReport, IkError> {
    let mut report = StepReport::default();
    q0.clear();
    q0.extend_from_slice(&state.q);
    let (p0, r0) = (state.base_pos, state.base_rot);
    // Eq. (10) with ξ_B = ξ_com^ref and θ̇_free = 0.
    state.base_pos = p0 + targets.com_velocity * dt;
    super::analytic::solve_limbs(model, rmc, state, targets, dt, &mut report)?;
    super::finish_cycle(model, state, q0, (p0, r0), dt, &mut report.clamped)?;
    report
        .base_twist
        .fixed_rows_mut::<3>(0)
        .copy_from(&targets.com_velocity);
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbc_model::ik::Pose;
    use wbc_model::kinematics::{KinematicsData, forward_kinematics, site_pose};

    /// The base follows the CoM reference exactly, the feet stay on their targets and the arms
    /// do not move.
    #[test]
    fn the_base_follows_the_com_reference_and_the_feet_stay() {
        let model = RobotModel::hrp4();
        let rmc = RmcModel::new(&model, false).unwrap();
        let key = model.keyframe("half_sitting").unwrap();
        let mut state = RobotState::from_qpos(&model, &key.qpos).unwrap();
        let mut kin = KinematicsData::new(&model);
        forward_kinematics(&model, &state, &mut kin);
        let pose = |kin: &KinematicsData, n: &str| {
            let (pos, rot) = site_pose(&model, kin, model.site_id(n).unwrap());
            Pose { pos, rot }
        };
        let feet = [pose(&kin, "r_sole"), pose(&kin, "l_sole")];
        let hands = [pose(&kin, "r_hand"), pose(&kin, "l_hand")];
        let base0 = state.base_pos;
        let v = nalgebra::Vector3::new(0.02, -0.05, 0.0);
        let targets = Targets {
            com_velocity: v,
            momentum: super::super::MomentumTarget::from_com_velocity(model.mass, v),
            feet,
            hands,
            limb_velocity: None,
        };
        let arm0: Vec<f64> = rmc.arms[0].joints.iter().map(|&j| state.q[j]).collect();
        let mut q0 = Vec::new();
        for _ in 0..100 {
            step(&model, &rmc, &mut q0, &mut state, &targets, 0.005).unwrap();
        }
        assert!((state.base_pos - (base0 + v * 0.5)).norm() < 1e-12);
        forward_kinematics(&model, &state, &mut kin);
        for (i, n) in ["r_sole", "l_sole"].iter().enumerate() {
            assert!((pose(&kin, n).pos - feet[i].pos).norm() < 1e-9, "{n}");
        }
        let arm: Vec<f64> = rmc.arms[0].joints.iter().map(|&j| state.q[j]).collect();
        assert_eq!(arm, arm0);
    }
}
