//! models/hrp4.xml against HRP-4's reference numbers: total mass, and every joint's axis,
//! position limits, velocity limit and effort limit (the table below holds the reference
//! values, transcribed from HRP-4's URDF description).

use std::path::Path;

use wbc_player::sim::{info, load};

/// Sum of the reference link masses [kg].
const REFERENCE_MASS_KG: f64 = 38.05487735;

/// (joint, axis, lower [rad], upper [rad], velocity [rad/s], effort [N m])
type JointRow = (&'static str, [f64; 3], f64, f64, f64, f64);

/// The reference values as published; 1.5707963 is HRP-4's hand limit, not π/2.
#[rustfmt::skip]
#[allow(clippy::approx_constant)]
const REFERENCE_JOINTS: &[JointRow] = &[
("R_HIP_Y", [0.0, 0.0, 1.0], -0.78539815, 0.78539815, 5.0789081233, 41.65),
    ("R_HIP_R", [1.0, 0.0, 0.0], -0.436332305555556, 0.436332305555556, 2.82743338823, 224.91),
    ("R_HIP_P", [0.0, 1.0, 0.0], -1.34390350111111, 0.418879013333333, 5.51873109481, 114.95),
    ("R_KNEE_P", [0.0, 1.0, 0.0], 0.0122173045555556, 2.17642554011111, 2.61799387799, 242.76),
    ("R_ANKLE_P", [0.0, 1.0, 0.0], -0.989601669, 0.267035371, 4.71238898038, 163.41),
    ("R_ANKLE_R", [1.0, 0.0, 0.0], -0.593411935555556, 0.593411935555556, 5.02654824574, 42.07),
    ("L_HIP_Y", [0.0, 0.0, 1.0], -0.78539815, 0.78539815, 5.0789081233, 41.65),
    ("L_HIP_R", [1.0, 0.0, 0.0], -0.436332305555556, 0.436332305555556, 2.82743338823, 224.91),
    ("L_HIP_P", [0.0, 1.0, 0.0], -1.34390350111111, 0.418879013333333, 5.51873109481, 114.95),
    ("L_KNEE_P", [0.0, 1.0, 0.0], 0.0122173045555556, 2.17642554011111, 2.61799387799, 242.76),
    ("L_ANKLE_P", [0.0, 1.0, 0.0], -0.989601669, 0.267035371, 4.71238898038, 163.41),
    ("L_ANKLE_R", [1.0, 0.0, 0.0], -0.593411935555556, 0.593411935555556, 5.02654824574, 42.07),
    ("CHEST_P", [0.0, 1.0, 0.0], -0.209439506666667, 0.523598766666667, 5.51873109481, 114.95),
    ("CHEST_Y", [0.0, 0.0, 1.0], -0.610865227777778, 0.610865227777778, 5.92713813977, 107.1),
    ("NECK_Y", [0.0, 0.0, 1.0], -1.22173045555556, 1.22173045555556, 4.1154863762, 12.4),
    ("NECK_P", [0.0, 1.0, 0.0], -0.523598766666667, 0.436332305555556, 4.1154863762, 12.4),
    ("R_SHOULDER_P", [0.0, 1.0, 0.0], -2.56563395666667, 1.04719753333333, 2.96356906989, 214.2),
    ("R_SHOULDER_R", [1.0, 0.0, 0.0], -1.55334300777778, 0.174532922222222, 2.05250720035, 60.6),
    ("R_SHOULDER_Y", [0.0, 0.0, 1.0], -1.60570288444444, 1.60570288444444, 2.94262511886, 63.82),
    ("R_ELBOW_P", [0.0, 1.0, 0.0], -2.14675494333333, 0.0349065844444444, 2.64940980453, 46.99),
    ("R_WRIST_Y", [0.0, 0.0, 1.0], -1.60570288444444, 1.60570288444444, 4.1154863762, 12.4),
    ("R_WRIST_P", [0.0, 1.0, 0.0], -0.715584981111111, 0.715584981111111, 4.1154863762, 12.4),
    ("R_WRIST_R", [1.0, 0.0, 0.0], -1.60570288444444, 1.60570288444444, 4.1154863762, 12.4),
    ("R_HAND_J0", [0.0, 0.0, 1.0], 0.0, 1.5707963, 16.9541283539, 1.06),
    ("R_HAND_J1", [1.0, 0.0, 0.0], -0.174532922222222, 1.5707963, 11.2992615774, 1.59),
    ("L_SHOULDER_P", [0.0, 1.0, 0.0], -2.56563395666667, 1.04719753333333, 2.96356906989, 214.2),
    ("L_SHOULDER_R", [1.0, 0.0, 0.0], -0.174532922222222, 1.55334300777778, 2.05250720035, 60.6),
    ("L_SHOULDER_Y", [0.0, 0.0, 1.0], -1.60570288444444, 1.60570288444444, 2.94262511886, 63.82),
    ("L_ELBOW_P", [0.0, 1.0, 0.0], -2.14675494333333, 0.0349065844444444, 2.64940980453, 46.99),
    ("L_WRIST_Y", [0.0, 0.0, 1.0], -1.60570288444444, 1.60570288444444, 4.1154863762, 12.4),
    ("L_WRIST_P", [0.0, 1.0, 0.0], -0.715584981111111, 0.715584981111111, 4.1154863762, 12.4),
    ("L_WRIST_R", [1.0, 0.0, 0.0], -1.60570288444444, 1.60570288444444, 4.1154863762, 12.4),
    ("L_HAND_J0", [0.0, 0.0, 1.0], -1.5707963, 0.0, 16.9541283539, 1.06),
    ("L_HAND_J1", [1.0, 0.0, 0.0], -1.5707963, 0.174532922222222, 11.2992615774, 1.59),
];

fn hrp4() -> info::ModelInfo {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/hrp4.xml");
    info::model_info(&load::load_file(&path).expect("models/hrp4.xml loads")).unwrap()
}

#[test]
fn total_mass_matches_the_reference() {
    let m = hrp4().mass_kg;
    assert!(
        (m - REFERENCE_MASS_KG).abs() < 0.01,
        "mass {m} kg, reference {REFERENCE_MASS_KG} kg"
    );
    // Nothing lost in lumping the fingers and ankle plates: equal to rounding.
    assert!((m - REFERENCE_MASS_KG).abs() < 1e-9, "mass {m} kg");
}

#[test]
fn every_joint_matches_the_reference() {
    let info = hrp4();
    let hinges: Vec<_> = info.joints.iter().filter(|j| j.kind == "hinge").collect();
    assert_eq!(
        hinges.len(),
        REFERENCE_JOINTS.len(),
        "number of hinge joints"
    );
    for &(name, axis, lo, hi, vel, effort) in REFERENCE_JOINTS {
        let j = hinges
            .iter()
            .find(|j| j.name == name)
            .unwrap_or_else(|| panic!("joint {name} missing from models/hrp4.xml"));
        assert_eq!(j.axis, axis, "{name} axis");
        let range = j.range.unwrap_or_else(|| panic!("{name} has no range"));
        assert!(
            (range[0] - lo).abs() < 1e-12,
            "{name} lower {} vs {lo}",
            range[0]
        );
        assert!(
            (range[1] - hi).abs() < 1e-12,
            "{name} upper {} vs {hi}",
            range[1]
        );
        let v = j
            .velocity_limit
            .unwrap_or_else(|| panic!("{name} has no velocity limit"));
        assert!((v - vel).abs() < 1e-9, "{name} velocity {v} vs {vel}");
        let e = j
            .effort_limit
            .unwrap_or_else(|| panic!("{name} has no effort limit"));
        assert!((e - effort).abs() < 1e-9, "{name} effort {e} vs {effort}");
    }
}

#[test]
fn structure_and_half_sitting() {
    let info = hrp4();
    assert_eq!(info.dof, 6 + 34, "floating base + 34 joints");
    assert_eq!(info.actuators, 34, "a position servo on every joint");
    assert_eq!(info.key.as_deref(), Some("half_sitting"));
    let [x, y, z] = info.com_m;
    assert!((z - 0.76).abs() < 0.005, "half-sitting CoM height {z} m");
    // Above the centre of the soles (the world origin).
    assert!(x.abs() < 0.005 && y.abs() < 0.005, "CoM ({x}, {y}) m");
    for s in [
        "r_foot_force",
        "r_foot_torque",
        "l_foot_force",
        "l_foot_torque",
    ] {
        assert!(info.sensor_names.iter().any(|n| n == s), "sensor {s}");
    }
    for s in [
        "r_wrist_force",
        "r_wrist_torque",
        "l_wrist_force",
        "l_wrist_torque",
    ] {
        assert!(info.sensor_names.iter().any(|n| n == s), "sensor {s}");
    }
    for s in ["waist", "r_sole", "l_sole", "r_hand", "l_hand"] {
        assert!(info.site_names.iter().any(|n| n == s), "site {s}");
    }
}
