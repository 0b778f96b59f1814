//! The limb solvers at the edges: out of reach, joint limits, singular arms, bad input, and
//! the iterative baseline.

use nalgebra::{Matrix3, Rotation3, Vector3};
use wbc_model::RobotModel;
use wbc_model::ik::{IkError, Pose, Side, arm, leg, numeric};

fn hrp4() -> RobotModel {
    RobotModel::hrp4()
}

fn finite(q: &[f64]) -> bool {
    q.iter().all(|x| x.is_finite())
}

#[test]
fn leg_out_of_reach_says_by_how_much_and_stretches() {
    let g = leg::LegGeometry::from_model(&hrp4(), Side::Right).unwrap();
    let straight = leg::forward(&g, &[0.0, 0.0, 0.0, g.lower[3], 0.0, 0.0]);
    let mut target = straight;
    target.pos.z -= 0.2;
    match leg::solve(&g, &target) {
        Err(IkError::OutOfReach { beyond_m }) => {
            assert!((beyond_m - 0.2).abs() < 1e-3, "{beyond_m}")
        }
        other => panic!("expected out of reach, got {other:?}"),
    }
    let s = leg::solve_nearest(&g, &target).unwrap();
    assert!(finite(&s.q));
    assert_eq!(s.q[3], g.lower[3], "knee clamped at its limit");
    assert!((s.beyond_reach_m - 0.2).abs() < 1e-3);
    // Pointing at the target: the sole lands straight above it.
    let got = leg::forward(&g, &s.q);
    assert!(
        (got.pos.xy() - target.pos.xy()).norm() < 1e-3,
        "{:?} vs {:?}",
        got.pos,
        target.pos
    );
}

#[test]
fn leg_beyond_a_joint_limit_names_the_joint() {
    let model = hrp4();
    let g = leg::LegGeometry::from_model(&model, Side::Left).unwrap();
    let mut target = leg::forward(&g, &[0.0, 0.0, -0.4, 0.8, -0.4, 0.0]);
    target.rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.2).into_inner() * target.rot;
    match leg::solve(&g, &target) {
        Err(IkError::JointLimits { joint, .. }) => assert_eq!(model.joints[joint].name, "L_HIP_Y"),
        other => panic!("expected a joint-limit error, got {other:?}"),
    }
    let s = leg::solve_nearest(&g, &target).unwrap();
    assert!(s.clamped && finite(&s.q) && s.q[0] == g.upper[0]);
}

#[test]
fn arm_out_of_reach_says_by_how_much() {
    let g = arm::ArmGeometry::from_model(&hrp4(), Side::Right).unwrap();
    let mut target = arm::forward(&g, &[0.0, -0.3, 0.0, -0.5, 0.0, 0.0, 0.0]);
    target.pos += Vector3::new(1.0, 0.0, 0.0);
    let cur = [0.0; 7];
    assert!(matches!(
        arm::solve(&g, &target, &cur, arm::PsiPreference::Current),
        Err(IkError::OutOfReach { beyond_m }) if beyond_m > 0.3
    ));
    let s = arm::solve_nearest(&g, &target, &cur, arm::PsiPreference::Current).unwrap();
    assert!(finite(&s.q) && s.beyond_reach_m > 0.3);
    for i in 0..7 {
        assert!(s.q[i] >= g.lower[i] && s.q[i] <= g.upper[i]);
    }
}

#[test]
fn straight_elbow_is_solved_without_nan() {
    let g = arm::ArmGeometry::from_model(&hrp4(), Side::Left).unwrap();
    for elbow in [0.0, -1e-9, -1e-6] {
        let q0 = [-0.5, 0.2, 0.3, elbow, 0.1, 0.2, -0.1];
        let target = arm::forward(&g, &q0);
        let s = arm::solve(&g, &target, &q0, arm::PsiPreference::Current).unwrap();
        assert!(finite(&s.q) && s.psi.is_finite());
        let (ep, er) = target.error_to(&arm::forward(&g, &s.q));
        assert!(
            ep < 1e-9 && er < 1e-9,
            "elbow {elbow}: {ep:.2e} m, {er:.2e} rad"
        );
    }
}

#[test]
fn an_orientation_no_arm_angle_allows_is_a_joint_limit_error() {
    let g = arm::ArmGeometry::from_model(&hrp4(), Side::Right).unwrap();
    // Arm hanging straight down, hand pitched 1.5 rad: only the wrist can pitch it, and its
    // range is ±0.72 rad, whatever ψ.
    let mut target = arm::forward(&g, &[0.0; 7]);
    target.rot = Rotation3::from_axis_angle(&Vector3::y_axis(), 1.5).into_inner();
    target.pos = g.shoulder + Vector3::new(0.0, 0.0, -(g.d_se + g.d_ew)) + target.rot * g.hand.pos;
    assert!(matches!(
        arm::solve(&g, &target, &[0.0; 7], arm::PsiPreference::Current),
        Err(IkError::JointLimits { .. })
    ));
    let s = arm::solve_nearest(&g, &target, &[0.0; 7], arm::PsiPreference::Current).unwrap();
    assert!(s.clamped && finite(&s.q));
    for i in 0..7 {
        assert!(s.q[i] >= g.lower[i] && s.q[i] <= g.upper[i]);
    }
}

#[test]
fn every_feasible_arm_angle_gives_the_same_hand_pose() {
    let g = arm::ArmGeometry::from_model(&hrp4(), Side::Right).unwrap();
    let q0 = [-0.8, -0.4, 0.2, -1.2, 0.3, 0.1, 0.2];
    let target = arm::forward(&g, &q0);
    let mut distinct = 0;
    let mut last: Option<f64> = None;
    for k in -30..=30 {
        let psi = k as f64 * 0.1;
        let s = arm::solve(&g, &target, &q0, arm::PsiPreference::Value(psi)).unwrap();
        let (ep, er) = target.error_to(&arm::forward(&g, &s.q));
        assert!(
            ep < 1e-9 && er < 1e-9,
            "ψ = {psi}: {ep:.2e} m, {er:.2e} rad"
        );
        if last.is_none_or(|l| (l - s.psi).abs() > 1e-6) {
            distinct += 1;
        }
        last = Some(s.psi);
    }
    assert!(
        distinct > 10,
        "the elbow should swing over a range of ψ ({distinct} distinct)"
    );
}

#[test]
fn non_finite_targets_are_refused() {
    let model = hrp4();
    let ga = arm::ArmGeometry::from_model(&model, Side::Right).unwrap();
    let gl = leg::LegGeometry::from_model(&model, Side::Right).unwrap();
    let mut t = Pose::identity();
    t.pos.x = f64::NAN;
    assert_eq!(
        arm::solve(&ga, &t, &[0.0; 7], arm::PsiPreference::Current),
        Err(IkError::NonFinite)
    );
    assert_eq!(leg::solve(&gl, &t), Err(IkError::NonFinite));
    t.pos.x = 0.0;
    t.rot = Matrix3::from_element(f64::INFINITY);
    assert!(matches!(
        leg::solve_nearest(&gl, &t),
        Err(IkError::NonFinite)
    ));
}

#[test]
fn numeric_baseline_converges_from_nearby() {
    let model = hrp4();
    let g = arm::ArmGeometry::from_model(&model, Side::Right).unwrap();
    let q_star = [-0.6, -0.3, 0.2, -1.0, 0.2, 0.1, -0.2];
    let target = arm::forward(&g, &q_star);
    let start = q_star.map(|q| q + 0.05);
    let r = numeric::solve(&g, &target, &start, &numeric::NumericIk::default());
    assert!(r.converged, "{r:?}");
    assert!(r.iterations <= 20, "{} iterations", r.iterations);
    let (ep, er) = target.error_to(&arm::forward(&g, &r.q));
    assert!(ep < 1e-9 && er < 1e-9);
    // The thesis's gain of 0.1 converges slowly: far from 1e-9 after 10 iterations.
    let slow = numeric::NumericIk {
        max_iterations: 10,
        gain: 0.1,
        ..Default::default()
    };
    let r = numeric::solve(&g, &target, &start, &slow);
    assert!(!r.converged && r.position_error_m > 1e-4, "{r:?}");

    let gl = leg::LegGeometry::from_model(&model, Side::Left).unwrap();
    let ql = [0.1, 0.05, -0.5, 0.9, -0.4, -0.05];
    let target = leg::forward(&gl, &ql);
    let r = numeric::solve(
        &gl,
        &target,
        &ql.map(|q| q - 0.05),
        &numeric::NumericIk::default(),
    );
    assert!(r.converged, "{r:?}");
}

#[test]
fn a_model_without_the_assumed_arm_is_refused() {
    let mut model = hrp4();
    let j = model.joint_id("R_WRIST_P").unwrap();
    model.joints[j].axis = Vector3::x();
    let e = arm::ArmGeometry::from_model(&model, Side::Right).unwrap_err();
    assert_eq!(e.joint, "R_WRIST_P");
}

/// A hand pulled in towards the shoulder past the elbow's fold limit, a millimetre per
/// control cycle (a torso leaning onto hands that rest on a box): the tracking solution
/// slides along the limit, it does not hop between arm angles from one cycle to the next
/// (the probe's arms chattered so, and the contact with them).
#[test]
fn an_arm_folded_past_its_elbow_limit_moves_smoothly() {
    let model = hrp4();
    let g = arm::ArmGeometry::from_model(&model, Side::Right).unwrap();
    let mut q = [-0.45, -0.2, 0.1, g.lower[3] + 0.05, 0.0, 0.7, 0.0];
    let start = arm::forward(&g, &q);
    let dt = 0.005;
    let max_step = g.joints.map(|j| model.joints[j].velocity_limit * dt);
    let mut worst: f64 = 0.0;
    for k in 1..=60 {
        let mut target = start;
        // Towards the shoulder (the arm's base origin) and on past the fold limit.
        let inward = (start.pos - g.shoulder).normalize();
        target.pos -= inward * (0.001 * k as f64);
        let s = arm::solve_tracking(&g, &target, &q, &max_step).unwrap();
        let step =
            s.q.iter()
                .zip(&q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        worst = worst.max(step);
        q = s.q;
    }
    assert!(
        q[3] <= g.lower[3] + 1e-9,
        "the elbow reached its limit: {q:?}"
    );
    assert!(worst < 0.05, "a joint jumped by {worst} rad in one cycle");
}
