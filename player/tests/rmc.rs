//! Resolved Momentum Control with closed-form IK (thesis Eqs. 10–13): zero motion stays put,
//! a CoM translation with the feet planted gives that CoM velocity, and with the arms free
//! the angular momentum stays at zero.

use nalgebra::Vector3;
use wbc_model::ik::Pose;
use wbc_model::kinematics::{KinematicsData, forward_kinematics, site_pose};
use wbc_model::{RobotModel, RobotState};
use wbc_player::rmc::{MomentumTarget, RmcModel, Targets, analytic};

const DT: f64 = 0.005;

fn half_sitting(model: &RobotModel) -> RobotState {
    RobotState::from_qpos(model, &model.keyframe("half_sitting").unwrap().qpos).unwrap()
}

/// The current sole and hand poses, as targets that hold them.
fn holding(model: &RobotModel, state: &RobotState) -> Targets {
    let mut kin = KinematicsData::new(model);
    forward_kinematics(model, state, &mut kin);
    let pose = |name: &str| {
        let (pos, rot) = site_pose(model, &kin, model.site_id(name).unwrap());
        Pose { pos, rot }
    };
    Targets {
        com_velocity: Vector3::zeros(),
        momentum: MomentumTarget::from_com_velocity(model.mass, Vector3::zeros()),
        feet: [pose("r_sole"), pose("l_sole")],
        hands: [pose("r_hand"), pose("l_hand")],
        limb_velocity: None,
    }
}

/// P and L (about the CoM) produced by the step from `before` to `after` over DT.
fn momentum_of_step(
    model: &RobotModel,
    before: &RobotState,
    after: &RobotState,
    twist: &nalgebra::Vector6<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    wbc_player::bench::step_momentum(model, before, after, twist, DT)
}

fn feet_error(model: &RobotModel, state: &RobotState, targets: &Targets) -> f64 {
    let mut kin = KinematicsData::new(model);
    forward_kinematics(model, state, &mut kin);
    ["r_sole", "l_sole"]
        .iter()
        .zip(&targets.feet)
        .map(|(n, t)| {
            let (pos, rot) = site_pose(model, &kin, model.site_id(n).unwrap());
            let (ep, er) = t.error_to(&Pose { pos, rot });
            ep.max(er)
        })
        .fold(0.0, f64::max)
}

#[test]
fn zero_motion_gives_zero_velocities() {
    let model = RobotModel::hrp4();
    for arms_ik in [true, false] {
        let rmc = RmcModel::new(&model, arms_ik).unwrap();
        let mut work = analytic::Workspace::new(&model, &rmc);
        let start = half_sitting(&model);
        let mut state = start.clone();
        let targets = holding(&model, &state);
        let r = analytic::step(
            &model,
            &rmc,
            &mut work,
            &mut state,
            &targets,
            DT,
            &analytic::Options::default(),
        )
        .unwrap();
        assert!(r.base_twist.norm() < 1e-9, "base twist {:?}", r.base_twist);
        let dq = state
            .q
            .iter()
            .zip(&start.q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(dq < 1e-9, "joints moved by {dq} rad");
        assert_eq!(r.clamped, 0);
    }
}

#[test]
fn com_translation_with_feet_planted() {
    // The feet land exactly on their targets (closed-form IK); the momentum solve with the
    // limbs' Jacobians tracks the CoM velocity much better than the thesis's step 2, and with
    // a few corrections reaches 1e-6 m/s.
    let model = RobotModel::hrp4();
    let rmc = RmcModel::new(&model, true).unwrap();
    let mut work = analytic::Workspace::new(&model, &rmc);
    let v_ref = Vector3::new(0.05, -0.03, 0.0);
    let mut errors = Vec::new();
    for momentum in [
        analytic::MomentumSolve::Thesis,
        analytic::MomentumSolve::LimbJacobians,
    ] {
        let mut state = half_sitting(&model);
        let mut targets = holding(&model, &state);
        targets.com_velocity = v_ref;
        targets.momentum = MomentumTarget::from_com_velocity(model.mass, v_ref);
        let before = state.clone();
        let opts = analytic::Options {
            momentum,
            ..Default::default()
        };
        let r = analytic::step(&model, &rmc, &mut work, &mut state, &targets, DT, &opts).unwrap();
        let (p, _) = momentum_of_step(&model, &before, &state, &r.base_twist);
        let e = (p / model.mass - v_ref).norm();
        println!("{momentum:?}: CoM velocity error {e:.3e} m/s");
        assert!(
            feet_error(&model, &state, &targets) < 1e-9,
            "{momentum:?}: feet moved"
        );
        errors.push(e);
    }
    assert!(
        errors[1] < errors[0] / 3.0,
        "limb Jacobians {:.3e} vs thesis {:.3e} m/s",
        errors[1],
        errors[0]
    );
    let mut state = half_sitting(&model);
    let mut targets = holding(&model, &state);
    targets.com_velocity = v_ref;
    targets.momentum = MomentumTarget::from_com_velocity(model.mass, v_ref);
    let before = state.clone();
    let opts = analytic::Options {
        momentum: analytic::MomentumSolve::LimbJacobians,
        refinements: 6,
        ..Default::default()
    };
    let r = analytic::step(&model, &rmc, &mut work, &mut state, &targets, DT, &opts).unwrap();
    let (p, l) = momentum_of_step(&model, &before, &state, &r.base_twist);
    let e = (p / model.mass - v_ref).norm();
    println!(
        "limb Jacobians, 6 corrections: CoM velocity error {e:.3e} m/s, |L| {:.3e}",
        l.norm()
    );
    assert!(e < 1e-6, "CoM velocity error {e:e} m/s");
    assert!(l.norm() < 1e-6, "|L| {:e}", l.norm());
    assert!(feet_error(&model, &state, &targets) < 1e-9);
}

#[test]
fn with_the_arms_free_the_angular_momentum_stays_zero() {
    let model = RobotModel::hrp4();
    let rmc = RmcModel::new(&model, false).unwrap();
    let mut work = analytic::Workspace::new(&model, &rmc);
    let mut state = half_sitting(&model);
    let targets0 = holding(&model, &state);
    // Swing the left foot up and forward while the arms and chest are free.
    let mut worst: f64 = 0.0;
    for k in 0..100 {
        let mut targets = targets0;
        let s = (k as f64 + 1.0) / 100.0;
        targets.feet[1].pos += Vector3::new(0.10 * s, 0.0, 0.05 * s);
        let before = state.clone();
        let opts = analytic::Options {
            momentum: analytic::MomentumSolve::LimbJacobians,
            refinements: 6,
            ..Default::default()
        };
        let r = analytic::step(&model, &rmc, &mut work, &mut state, &targets, DT, &opts).unwrap();
        let (_, l) = momentum_of_step(&model, &before, &state, &r.base_twist);
        worst = worst.max(l.norm());
        assert!(feet_error(&model, &state, &targets) < 1e-9);
    }
    println!("worst |L| {worst:.3e} kg m²/s");
    assert!(worst < 1e-6, "|L| reached {worst:e} kg m²/s");
}

#[test]
fn link_pose_matches_forward_kinematics() {
    let model = RobotModel::hrp4();
    let mut kin = KinematicsData::new(&model);
    for s in wbc_model::workloads::states(&model, 50, 77) {
        forward_kinematics(&model, &s, &mut kin);
        for l in 0..model.links.len() {
            let (p, r) = wbc_model::kinematics::link_pose(&model, &s, l);
            assert!(
                (p - kin.link_pos[l]).norm() < 1e-12 && (r - kin.link_rot[l]).norm() < 1e-12,
                "link {l}"
            );
        }
    }
}

#[test]
fn jacobian_rmc_holds_still_and_translates_the_com() {
    use wbc_player::rmc::jacobian;
    let model = RobotModel::hrp4();
    for arms_ik in [true, false] {
        let rmc = RmcModel::new(&model, arms_ik).unwrap();
        let mut work = jacobian::Workspace::new(&model, &rmc);
        // Zero motion.
        let start = half_sitting(&model);
        let mut state = start.clone();
        let targets = holding(&model, &state);
        let r = jacobian::step(
            &model,
            &rmc,
            &mut work,
            &mut state,
            &targets,
            DT,
            &jacobian::Options::default(),
        )
        .unwrap();
        assert!(r.step.base_twist.norm() < 1e-9, "{:?}", r.step.base_twist);
        // A CoM translation with the limbs held: converges within the cycle.
        let v_ref = Vector3::new(0.05, -0.03, 0.0);
        let mut targets = holding(&model, &start);
        targets.com_velocity = v_ref;
        targets.momentum = MomentumTarget::from_com_velocity(model.mass, v_ref);
        let mut state = start.clone();
        let opts = jacobian::Options {
            gain: 1.0,
            max_iterations: 30,
            ..Default::default()
        };
        let r = jacobian::step(&model, &rmc, &mut work, &mut state, &targets, DT, &opts).unwrap();
        let (p, l) = momentum_of_step(&model, &start, &state, &r.step.base_twist);
        let e = (p / model.mass - v_ref).norm();
        println!(
            "arms IK {arms_ik}: {} iterations, limb error {:.2e}, CoM velocity error {e:.2e} m/s, |L| {:.2e}",
            r.iterations,
            r.limb_error,
            l.norm()
        );
        assert!(r.limb_error < 1e-9, "limb error {:e}", r.limb_error);
        assert!(feet_error(&model, &state, &targets) < 1e-9);
        assert!(e < 1e-6, "CoM velocity error {e:e} m/s");
        assert!(l.norm() < 1e-6, "|L| {:e}", l.norm());
    }
}

#[test]
fn the_kick_stays_on_its_references() {
    use wbc_player::bench::{KickFeedback, KickResult, RmcMethod, kick_experiment};
    use wbc_player::rmc::jacobian;
    let worst = |e: &[[f64; 3]; 4]| e.iter().flatten().fold(0.0f64, |a, b| a.max(*b));
    let jacobian_run = |gain: f64, limb_feedforward: bool| -> KickResult {
        kick_experiment(
            RmcMethod::Jacobian(jacobian::Options {
                max_iterations: 10,
                gain,
                base_rotation_weight: 0.1,
                ..Default::default()
            }),
            KickFeedback {
                limb_feedforward,
                ..KickFeedback::PLAYER
            },
        )
    };
    // The thesis's method: the swing foot exact, the CoM within millimetres.
    let thesis = RmcMethod::Analytic(analytic::Options::default());
    let r = kick_experiment(thesis, KickFeedback::PLAYER);
    assert!(!r.diverged && r.failures == 0, "{r:?}");
    let foot = worst(&r.swing_foot_max_err_m);
    let com = r
        .com_max_err_m
        .iter()
        .flatten()
        .fold(0.0f64, |a, b| a.max(*b));
    assert!(foot < 1e-9, "swing foot off by {foot} m");
    assert!(com < 5e-3, "CoM off by {com} m");
    // Table 6: with a deadbeat CoM gain (K = 1 / dt) within 2× of the thesis's per interval,
    // but for y at 1–2 s (its 4.0 µm), and 0.5 mm at worst.
    let deadbeat = kick_experiment(
        thesis,
        KickFeedback {
            gain_per_s: 200.0,
            ..KickFeedback::PLAYER
        },
    );
    let thesis_um = [[7.9, 142.7], [88.6, 4.0], [94.4, 6.2], [231.1, 57.2]];
    for (k, (ours, theirs)) in deadbeat.com_max_err_m.iter().zip(thesis_um).enumerate() {
        for axis in 0..2 {
            let (o, t) = (ours[axis] * 1e6, theirs[axis]);
            assert!(o <= 500.0, "interval {k}, axis {axis}: {o} µm");
            if (k, axis) != (1, 1) {
                assert!(
                    o <= 2.0 * t,
                    "interval {k}, axis {axis}: {o} µm vs the thesis's {t}"
                );
            }
        }
    }
    // The Jacobian RMC with the waist's rotation weighted down converges too.
    let j = jacobian_run(1.0, true);
    assert!(!j.diverged && j.failures == 0, "{j:?}");
    let foot = worst(&j.swing_foot_max_err_m);
    assert!(foot < 1e-6, "Jacobian RMC swing foot off by {foot} m");
    // Table 5: the thesis's K_p = 0.1 and 10 iterations keep the swing foot within
    // micrometres when ξ_IK^ref is fed forward (Algorithm 1), within millimetres without.
    let with = worst(&jacobian_run(0.1, true).swing_foot_max_err_m);
    let without = worst(&jacobian_run(0.1, false).swing_foot_max_err_m);
    assert!(with < 20e-6, "with ξ_IK^ref: {with} m");
    assert!(
        without > 100.0 * with,
        "without: {without} m, with: {with} m"
    );
}
