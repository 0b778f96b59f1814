//! FK(IK(x)) = x for the closed-form limb solvers, on seeded random targets made by whole-body
//! forward kinematics of random in-limit configurations: 100 000 per limb, every one solved,
//! within 1e-9 m and 1e-9 rad, no joint limit violated.

use wbc_model::ik::{Pose, Side, arm, leg};
use wbc_model::kinematics::{KinematicsData, forward_kinematics, site_pose};
use wbc_model::{RobotModel, RobotState};

const TARGETS: usize = 100_000;
const TOL: f64 = 1e-9;

use wbc_model::workloads::Rng;

#[test]
fn legs_round_trip() {
    let model = RobotModel::hrp4();
    let mut data = KinematicsData::new(&model);
    for (side, seed) in [(Side::Right, 11), (Side::Left, 12)] {
        let g = leg::LegGeometry::from_model(&model, side).unwrap();
        let sole = model
            .site_id(&format!("{}_sole", side.site_prefix()))
            .unwrap();
        let mut rng = Rng(seed);
        let mut state = RobotState::zero(&model);
        let (mut worst_p, mut worst_r) = (0.0f64, 0.0f64);
        for k in 0..TARGETS {
            for (i, &j) in g.joints.iter().enumerate() {
                state.q[j] = rng.range(g.lower[i], g.upper[i]);
            }
            forward_kinematics(&model, &state, &mut data);
            let (p, r) = site_pose(&model, &data, sole);
            let target = Pose { pos: p, rot: r };
            let q = leg::solve(&g, &target).unwrap_or_else(|e| panic!("{side:?} target {k}: {e}"));
            for (i, qi) in q.iter().enumerate() {
                assert!(
                    *qi >= g.lower[i] && *qi <= g.upper[i],
                    "{side:?} target {k}: joint {i} = {qi}"
                );
            }
            let mut check = RobotState::zero(&model);
            for (i, &j) in g.joints.iter().enumerate() {
                check.q[j] = q[i];
            }
            forward_kinematics(&model, &check, &mut data);
            let (p2, r2) = site_pose(&model, &data, sole);
            let (ep, er) = target.error_to(&Pose { pos: p2, rot: r2 });
            worst_p = worst_p.max(ep);
            worst_r = worst_r.max(er);
        }
        println!("{side:?} leg: worst {worst_p:.2e} m, {worst_r:.2e} rad over {TARGETS} targets");
        assert!(
            worst_p < TOL && worst_r < TOL,
            "{side:?} leg: {worst_p:.2e} m, {worst_r:.2e} rad"
        );
    }
}

#[test]
fn arms_round_trip() {
    let model = RobotModel::hrp4();
    let mut data = KinematicsData::new(&model);
    for (side, seed) in [(Side::Right, 21), (Side::Left, 22)] {
        let g = arm::ArmGeometry::from_model(&model, side).unwrap();
        let hand = model
            .site_id(&format!("{}_hand", side.site_prefix()))
            .unwrap();
        let torso = g.base_link;
        let mut rng = Rng(seed);
        let mut state = RobotState::zero(&model);
        let mut check = RobotState::zero(&model);
        let (mut worst_p, mut worst_r, mut worst_same) = (0.0f64, 0.0f64, 0.0f64);
        let mut current = [0.0; 7];
        for k in 0..TARGETS {
            let mut q0 = [0.0; 7];
            for (i, &j) in g.joints.iter().enumerate() {
                q0[i] = rng.range(g.lower[i], g.upper[i]);
                state.q[j] = q0[i];
            }
            forward_kinematics(&model, &state, &mut data);
            let (p, r) = site_pose(&model, &data, hand);
            let base = Pose {
                pos: data.link_pos[torso],
                rot: data.link_rot[torso],
            };
            let target = base.inverse().compose(&Pose { pos: p, rot: r });
            // ψ free: prefer the elbow of the previous solution, as a control loop would.
            let s = arm::solve(&g, &target, &current, arm::PsiPreference::Current)
                .unwrap_or_else(|e| panic!("{side:?} target {k} (q = {q0:?}): {e}"));
            for (i, qi) in s.q.iter().enumerate() {
                assert!(
                    *qi >= g.lower[i] && *qi <= g.upper[i],
                    "{side:?} target {k}: joint {i} = {qi} outside [{}, {}]",
                    g.lower[i],
                    g.upper[i]
                );
            }
            for (i, &j) in g.joints.iter().enumerate() {
                check.q[j] = s.q[i];
            }
            forward_kinematics(&model, &check, &mut data);
            let (p2, r2) = site_pose(&model, &data, hand);
            let base2 = Pose {
                pos: data.link_pos[torso],
                rot: data.link_rot[torso],
            };
            let got = base2.inverse().compose(&Pose { pos: p2, rot: r2 });
            let (ep, er) = target.error_to(&got);
            assert!(
                ep < TOL && er < TOL,
                "{side:?} target {k} (q = {q0:?}): {ep:.2e} m, {er:.2e} rad, solution {:?}",
                s.q
            );
            worst_p = worst_p.max(ep);
            worst_r = worst_r.max(er);
            // The original configuration's own ψ, starting from it, gives it back.
            let psi0 = arm::arm_angle(&g, &q0);
            let same = arm::solve(&g, &target, &q0, arm::PsiPreference::Value(psi0)).unwrap();
            let d = same
                .q
                .iter()
                .zip(&q0)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            worst_same = worst_same.max(d);
            current = s.q;
        }
        println!(
            "{side:?} arm: worst {worst_p:.2e} m, {worst_r:.2e} rad; own ψ back to within {worst_same:.2e} rad; {TARGETS} targets"
        );
        assert!(
            worst_same < 1e-7,
            "{side:?}: solving at a configuration's own ψ moved it by {worst_same:.2e} rad"
        );
    }
}
