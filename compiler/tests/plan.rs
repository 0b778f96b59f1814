//! The planner as a library (thesis §4, Eqs. 58–66): what a compiled push or pull plan
//! satisfies, checked against the physics it claims rather than the planner's own formulas.

use std::path::{Path, PathBuf};

use wbc_compiler::motion_plan::MotionPlan;
use wbc_compiler::options::Solver;
use wbc_compiler::robot::RobotDescription;
use wbc_compiler::task::{G, TaskSpec};
use wbc_compiler::trajectory::Trajectory;
use wbc_compiler::{CompileOptions, TaskSource, compile};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// Compiles a task in-process with `opts`, as `wbc compile` does.
fn compiled_with(task: &str, opts: &CompileOptions) -> (MotionPlan, RobotDescription) {
    let c = compile(&TaskSource::read(&repo(task)).unwrap(), opts).unwrap();
    (c.motion().expect("a push or pull").clone(), c.robot)
}

/// Plans a task in-process, as `wbc compile` does.
fn planned(task: &str) -> (TaskSpec, RobotDescription, Trajectory) {
    let (m, desc) = compiled_with(task, &CompileOptions::default());
    (m.spec, desc, m.traj)
}

#[test]
fn push_box_10kg_leans_by_z_hand_f_over_mg_while_the_force_is_constant() {
    let (spec, desc, traj) = planned("tasks/push_box_10kg.toml");
    let m = desc.mass_kg;
    let f = spec.object.friction * spec.object.mass_kg * G; // 3 kgf = μ M g
    let expected = spec.hands.height_m * f / (m * G);
    // The box slides at constant speed from 4.4 s to 5.6 s: the force is μ M g there. The
    // CoM settles from the speed-up by 4.55 s; from about 4.8 s it already moves back ahead
    // of the release at 5.6 s (the cart-table's ZMP needs the CoM to move first).
    let mut checked = 0;
    for s in traj.samples.iter().filter(|s| s.t >= 4.55 && s.t <= 4.80) {
        assert!(
            (s.force.reference - f).abs() < 1e-9,
            "t = {}: F_ref {}",
            s.t,
            s.force.reference
        );
        let lean = s.com.pos[0] - s.zmp.reference[0];
        assert!(
            (lean - expected).abs() < 1e-3,
            "t = {:.3} s: lean {lean:.5} m, expected {expected:.5} m",
            s.t
        );
        checked += 1;
    }
    assert!(checked > 30);
}

#[test]
fn planned_zmp_settles_on_its_reference() {
    let (_, _, traj) = planned("tasks/push_box_10kg.toml");
    for s in traj
        .samples
        .iter()
        .filter(|s| s.t >= 4.6 && s.t <= 5.0 || s.t >= 6.8)
    {
        let e = ((s.zmp.planned[0] - s.zmp.reference[0]).powi(2)
            + (s.zmp.planned[1] - s.zmp.reference[1]).powi(2))
        .sqrt();
        assert!(
            e < 1e-3,
            "t = {:.3} s: planned ZMP {:?} vs reference {:?}",
            s.t,
            s.zmp.planned,
            s.zmp.reference
        );
    }
}

/// The box moves as the planned CoM pushes it, checked from the CoM and the ZMP reference
/// alone: the cart-table balance (Eq. 64), F = m g (x_G − (z_G / g) ẍ_G − p_ref) / z_hand,
/// gives the force the hands exert; Coulomb friction (Eq. 63), M ẍ = F − μ M g, how the box
/// slides; and the box's speed and displacement integrate its acceleration.
#[test]
fn the_box_moves_as_the_planned_com_pushes_it() {
    let (spec, desc, traj) = planned("tasks/push_box_10kg.toml");
    let (m, mass, mu) = (desc.mass_kg, spec.object.mass_kg, spec.object.friction);
    let (z_c, z_h, dt) = (spec.com.height_m, spec.hands.height_m, traj.dt);
    assert_eq!(traj.samples[0].object.velocity, 0.0);
    let mut sliding = 0;
    for w in traj.samples.windows(2) {
        let (s, n) = (&w[0], &w[1]);
        let f = m * G * (s.com.pos[0] - z_c / G * s.com.acc[0] - s.zmp.reference[0]) / z_h;
        let a = s.object.acceleration;
        if s.hands[0].contact && s.object.moving && s.object.velocity > 0.0 {
            let a_coulomb = (f - mu * mass * G) / mass;
            assert!(
                (a - a_coulomb).abs() < 1e-6,
                "t = {:.3} s: the box accelerates at {a} m/s², the CoM's force {f:.3} N gives {a_coulomb} m/s²",
                s.t
            );
            sliding += 1;
        } else if !s.object.moving {
            assert_eq!(a, 0.0, "t = {:.3} s: at rest but accelerating", s.t);
            assert!(
                s.object.velocity == 0.0,
                "t = {:.3} s: at rest but moving",
                s.t
            );
        }
        // Speed and displacement integrate the acceleration (within one step's rounding).
        let dv = n.object.velocity - s.object.velocity;
        let (lo, hi) = (a.min(n.object.acceleration), a.max(n.object.acceleration));
        assert!(
            dv >= lo * dt - 1e-12 && dv <= hi * dt + 1e-12,
            "t = {:.3} s: Δv = {dv} m/s over a step with a in [{lo}, {hi}] m/s²",
            s.t
        );
        let dx = n.object.displacement - s.object.displacement;
        let (vlo, vhi) = (
            s.object.velocity.min(n.object.velocity),
            s.object.velocity.max(n.object.velocity),
        );
        assert!(
            dx >= vlo * dt - 1e-12 && dx <= vhi * dt + 1e-12,
            "t = {:.3} s: Δx = {dx} m",
            s.t
        );
        // The hand in contact moves with the box.
        if s.hands[0].contact && n.hands[0].contact && s.object.hinge_angle == 0.0 {
            let hand_dx = n.hands[0].pos[0] - s.hands[0].pos[0];
            assert!(
                (hand_dx - dx).abs() < 1e-9,
                "t = {:.3} s: hand {hand_dx} m, box {dx} m",
                s.t
            );
        }
    }
    assert!(
        sliding > 100,
        "the box should slide for a while ({sliding} samples)"
    );
    let end = traj.samples.last().unwrap();
    // It comes to rest at distance_m: the move leaves room for the release's slide.
    let slid = end.object.displacement;
    assert!(
        (slid - spec.phases.distance_m).abs() < 5e-4,
        "slid {slid} m"
    );
    assert!(end.object.velocity.abs() < 1e-9);
}

#[test]
fn push_box_10kg_ends_by_6_s() {
    let (_, _, traj) = planned("tasks/push_box_10kg.toml");
    let release = traj.phases.iter().find(|p| p.name == "release").unwrap();
    assert!(
        release.end <= 6.0 + 1e-9,
        "the push ends at {} s",
        release.end
    );
    // The box is at rest by then, the hands too.
    let at_6 = traj.samples.iter().find(|s| s.t >= 6.0 - 1e-9).unwrap();
    assert_eq!(at_6.object.velocity, 0.0);
    assert!(at_6.hands.iter().all(|h| h.vel.iter().all(|v| *v == 0.0)));
}

#[test]
fn qp_keeps_the_zmp_inside_the_margin_and_stays_close_to_lq() {
    let (m, _) = compiled_with(
        "tasks/push_box_10kg.toml",
        &CompileOptions {
            solver: Solver::Qp,
            allow_infeasible: false,
            ..CompileOptions::default()
        },
    );
    let (spec, range, qp) = (m.spec, m.com_x_range, m.traj);
    let lq = m.lq.expect("the QP plan comes with its LQ plan");
    assert_eq!(qp.gains.solver, "qp");
    for s in &qp.samples {
        assert!(
            s.zmp.support_margin >= spec.stance.margin_m - 1e-6,
            "t = {}: margin {}",
            s.t,
            s.zmp.support_margin
        );
        assert!(s.com.pos[0] <= range.1 + 1e-6);
    }
    let diff = lq
        .samples
        .iter()
        .zip(&qp.samples)
        .map(|(a, b)| (a.com.pos[0] - b.com.pos[0]).abs())
        .fold(0.0, f64::max);
    assert!(
        diff < 0.01,
        "QP and LQ CoM differ by {diff} m on an easy task"
    );
}

#[test]
fn the_planned_hand_poses_are_reachable_by_the_arms() {
    // Every contact pose of the bundled push and pull plans has an in-limit arm solution
    // (with the torso where the initial posture has it, and moved with the planned CoM lean).
    use wbc_model::ik::{Pose, Side, arm};
    use wbc_model::kinematics::{KinematicsData, forward_kinematics};
    let model = wbc_model::RobotModel::hrp4();
    let start =
        wbc_model::RobotState::from_qpos(&model, &model.keyframe("half_sitting").unwrap().qpos)
            .unwrap();
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &start, &mut kin);
    for task in [
        "tasks/push_box_10kg.toml",
        "tasks/pull_fridge_door.toml",
        "tasks/push_force_sensor_10kg.toml",
    ] {
        let (_, _, traj) = planned(task);
        for (i, side) in [Side::Right, Side::Left].into_iter().enumerate() {
            let g = arm::ArmGeometry::from_model(&model, side).unwrap();
            let torso0 = Pose {
                pos: kin.link_pos[g.base_link],
                rot: kin.link_rot[g.base_link],
            };
            let contact = traj.samples.iter().find(|s| s.hands[i].contact);
            let Some(s) = contact else { continue };
            let h = s.hands[i];
            let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                h.quat[0], h.quat[1], h.quat[2], h.quat[3],
            ));
            // The torso moves with the CoM (the lean), upright.
            let mut torso = torso0;
            torso.pos.x += s.com.pos[0] - traj.samples[0].com.pos[0];
            torso.pos.z += s.com.pos[2] - traj.samples[0].com.pos[2];
            let target = torso.inverse().compose(&Pose {
                pos: nalgebra::Vector3::from(h.pos),
                rot: *q.to_rotation_matrix().matrix(),
            });
            let r = arm::solve(&g, &target, &[0.0; 7], arm::PsiPreference::Current);
            assert!(
                r.is_ok(),
                "{task}: {side:?} hand at contact unreachable: {r:?}"
            );
        }
    }
}

/// The fridge door, let go by its latch at 14.7 N, lurches open (the planned force over its
/// 3 kg): the hand holding it brakes it to rest at the straight pull's 0.03 m, then the arc
/// starts from rest. Without the braking it reached the distance at 0.28 m/s and stopped
/// within one sample: the hand's reference changed speed at 55 m/s² there.
#[test]
fn the_fridge_door_is_braked_to_rest_at_its_distance() {
    for task in [
        "tasks/pull_fridge_door.toml",
        "tasks/pull_fridge_door_fastest.toml",
    ] {
        let (spec, _, traj) = planned(task);
        let dt = traj.dt;
        let mut peak: f64 = 0.0;
        for w in traj.samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let step = (b.hands[0].vel[0] - a.hands[0].vel[0]).abs() / dt;
            // The lurch itself: the latch's force over the door's mass, about 5 m/s².
            assert!(
                step < 6.0,
                "{task}: the hand's speed steps at {step} m/s² at {} s",
                a.t
            );
            peak = peak.max(a.object.velocity.abs());
        }
        assert!(peak > 0.1, "{task}: the door lurches open ({peak} m/s)");
        let arc = traj.phases.iter().find(|p| p.name == "arc").unwrap();
        let at_arc = traj.samples.iter().find(|s| s.t >= arc.start).unwrap();
        assert_eq!(at_arc.object.velocity, 0.0, "{task}");
        let d = at_arc.object.displacement.abs();
        assert!(
            (d - spec.phases.distance_m).abs() < 1e-9,
            "{task}: the door's straight pull ends at {d} m"
        );
    }
}
