//! HRP-4 standing in the real MuJoCo, headless: the `wbc sim stand` acceptance run, and the
//! measurements it rests on (ZMP from the foot sensors, fall detection).

use std::process::Command;

use nalgebra::Vector3;
use wbc_model::assets;
use wbc_player::sim::{load, measure, robot::SimRobot};

#[test]
fn hrp4_holds_half_sitting_for_10_s() {
    let o = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(["sim", "stand", "--seconds", "10", "--json"])
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["fell"], false, "{r}");
    assert!((r["duration_s"].as_f64().unwrap() - 10.0).abs() < 1e-9);
    let drift = r["waist_drift_m"].as_f64().unwrap();
    assert!(drift < 0.01, "waist drift {drift} m");
    let margin = r["zmp_margin_min_m"].as_f64().unwrap();
    assert!(margin > 0.02, "ZMP margin {margin} m");
    // The feet carry the whole weight at the end.
    let (f, w) = (
        r["support_force_n"].as_f64().unwrap(),
        r["weight_n"].as_f64().unwrap(),
    );
    assert!((f - w).abs() < 0.01 * w, "support {f} N vs weight {w} N");
    assert!(r["realtime_factor"].as_f64().unwrap() > 0.0);
}

#[test]
fn half_sitting_has_the_soles_flat_on_the_floor() {
    let model = load::load_bundled(assets::SCENE_FLOOR).unwrap();
    let robot = SimRobot::resolve(&model).unwrap();
    let mut data = model.make_data();
    data.reset_keyframe(0).unwrap();
    data.forward();
    for foot in &robot.feet {
        let z = data.site_xpos()[foot.sole_site][2];
        assert!(z.abs() < 1e-6, "sole height {z} m");
        let r = data.site_xmat()[foot.sole_site];
        assert!((r[8] - 1.0).abs() < 1e-9, "sole normal not vertical: {r:?}");
    }
}

#[test]
fn zmp_from_the_foot_sensors_matches_the_contact_forces() {
    let model = load::load_bundled(assets::SCENE_FLOOR).unwrap();
    let robot = SimRobot::resolve(&model).unwrap();
    let mut data = model.make_data();
    data.reset_keyframe(0).unwrap();
    // Lean on the robot so that the ZMP moves off the centre; compare while it moves.
    let waist = robot.waist_body;
    let mut compared = 0;
    for i in 0..3000 {
        let push = if (500..1500).contains(&i) { 15.0 } else { 0.0 };
        data.xfrc_applied_mut()[waist] = [push, -0.5 * push, 0.0, 0.0, 0.0, 0.0];
        data.step();
        if i % 100 == 99 {
            // Sensors and contacts of the same state: recompute both at the current qpos.
            data.forward();
            let a = measure::zmp_from_sensors(&data, &robot).unwrap();
            let b = measure::zmp_from_contacts(&data, &robot).unwrap();
            assert!(
                (a - b).norm() < 2e-3,
                "t = {:.2} s: sensors {a:?}, contacts {b:?}",
                data.time()
            );
            let weight = model.body_subtreemass()[0] * 9.81;
            let fz = measure::support_force(&data, &robot);
            assert!(
                (fz - weight).abs() < 0.1 * weight,
                "support {fz} N vs weight {weight} N"
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 30);
}

#[test]
fn a_hard_shove_is_detected_as_a_fall() {
    let model = load::load_bundled(assets::SCENE_FLOOR).unwrap();
    let robot = SimRobot::resolve(&model).unwrap();
    let mut data = model.make_data();
    data.reset_keyframe(0).unwrap();
    let mut fell_at = None;
    for i in 0..5000 {
        let push = if (200..600).contains(&i) { 150.0 } else { 0.0 };
        data.xfrc_applied_mut()[robot.waist_body] = [push, 0.0, 0.0, 0.0, 0.0, 0.0];
        data.step();
        let c = measure::floor_contacts(&data, &robot);
        let waist = Vector3::from(data.xpos()[robot.waist_body]);
        if c.other_body.is_some() || waist.z < 0.5 {
            fell_at = Some(data.time());
            break;
        }
    }
    assert!(
        fell_at.is_some(),
        "a 150 N shove for 0.4 s must topple HRP-4"
    );
}

#[test]
fn standing_still_no_body_but_the_feet_touches_the_floor() {
    let model = load::load_bundled(assets::SCENE_FLOOR).unwrap();
    let robot = SimRobot::resolve(&model).unwrap();
    let mut data = model.make_data();
    data.reset_keyframe(0).unwrap();
    for _ in 0..1000 {
        data.step();
    }
    let c = measure::floor_contacts(&data, &robot);
    assert_eq!(c.feet, [true, true]);
    assert_eq!(c.other_body, None);
}
