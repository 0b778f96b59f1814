//! Test (a) of the GZMP analysis (Harada et al. 2006): with no hand contact, the region of the
//! GZMP is the feet's support polygon and the GZMP is the classic cart-table ZMP, for random
//! CoG motions of HRP-4 standing on its real soles (from `models/hrp4.xml`).

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use wbc_compiler::balance::{
    Contact, ConvexPolygon, GzmpInput, RegionOptions, STANDARD_GRAVITY, Side, Wrench, analyze,
    zmp_on_plane,
};
use wbc_model::kinematics::{KinematicsData, forward_kinematics};
use wbc_model::workloads::Rng;
use wbc_model::{RobotModel, RobotState};

/// HRP-4 in half-sitting: the bottom corners of both sole boxes [m], its mass [kg] and CoM [m].
fn half_sitting() -> (Vec<Vector3<f64>>, f64, Vector3<f64>) {
    let model = RobotModel::hrp4();
    let key = model
        .keyframe("half_sitting")
        .expect("key frame half_sitting");
    let state = RobotState::from_qpos(&model, &key.qpos).unwrap();
    let mut data = KinematicsData::new(&model);
    forward_kinematics(&model, &state, &mut data);
    let mut corners = Vec::new();
    for name in ["r_foot", "l_foot"] {
        let b = model
            .boxes
            .iter()
            .find(|b| b.name == name)
            .expect("sole box");
        let (p, r) = (data.link_pos[b.link], data.link_rot[b.link]);
        let (c, rot) = (p + r * b.pos, r * b.rot);
        for (dx, dy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
            corners.push(c + rot * Vector3::new(dx * b.half.x, dy * b.half.y, -b.half.z));
        }
    }
    (corners, model.mass, data.com())
}

#[test]
fn without_hands_region_is_the_feet_polygon_and_gzmp_the_cart_table_zmp() {
    let (soles, mass, com) = half_sitting();
    assert!(
        soles.iter().all(|c| c.z.abs() < 1e-6),
        "soles flat on z = 0"
    );
    let mut rng = Rng(2006);
    let (mut inside, mut outside) = (0, 0);
    for trial in 0..2000 {
        // A step: move the left foot (corners 4..8) by up to ±0.15 m and turn it by ±0.4 rad.
        let mut corners = soles.clone();
        if trial % 2 == 1 {
            let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), rng.range(-0.4, 0.4));
            let shift = Vector3::new(rng.range(-0.15, 0.15), rng.range(0.0, 0.1), 0.0);
            let centre = corners[4..8].iter().sum::<Vector3<f64>>() / 4.0;
            for c in &mut corners[4..8] {
                *c = centre + shift + turn * (*c - centre);
            }
        }
        let contacts: Vec<Contact> = corners.iter().map(|&p| Contact::floor(p)).collect();
        let input = GzmpInput {
            mass,
            p_g: com
                + Vector3::new(
                    rng.range(-0.1, 0.1),
                    rng.range(-0.1, 0.1),
                    rng.range(-0.2, 0.1),
                ),
            p_g_ddot: Vector3::new(
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            ),
            l_dot_g: Vector3::new(
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
            ),
            gravity: STANDARD_GRAVITY,
        };
        let r = analyze(&contacts, &input, &RegionOptions::default()).unwrap();

        // The GZMP is the cart-table ZMP x = x_G − z_G ẍ_G/(z̈_G + g) − L̇_Gy/(M (z̈_G + g)) …
        let (p, a, l) = (input.p_g, input.p_g_ddot, input.l_dot_g);
        let w = a.z + STANDARD_GRAVITY;
        let cart_table = Vector2::new(
            p.x - p.z * a.x / w - l.y / (mass * w),
            p.y - p.z * a.y / w + l.x / (mass * w),
        );
        assert!(
            (r.gzmp - cart_table).norm() < 1e-12,
            "{:?} vs {cart_table:?}",
            r.gzmp
        );
        // … and the ZMP of the reaction wrench (force M (p̈_G − g), moment L̇_G about p_G).
        let wrench = Wrench {
            point: p,
            force: mass * (a + Vector3::new(0.0, 0.0, STANDARD_GRAVITY)),
            moment: l,
        };
        let zmp = zmp_on_plane(&[wrench], 0.0, 1.0).unwrap();
        assert!((r.gzmp - zmp).norm() < 1e-12);

        // The region is the feet's 2-D convex hull, whole.
        let feet =
            ConvexPolygon::hull_of(&corners.iter().map(|c| c.xy()).collect::<Vec<_>>()).unwrap();
        let region = r.region.polygon.as_ref().expect("a region");
        assert!(!r.region.clipped);
        assert_eq!(
            region.vertices().len(),
            feet.vertices().len(),
            "trial {trial}"
        );
        for v in feet.vertices() {
            assert!(
                region.vertices().iter().any(|q| (q - v).norm() < 1e-9),
                "trial {trial}: corner {v:?} missing from {:?}",
                region.vertices()
            );
        }
        assert!(r.region.sides.iter().all(|s| matches!(s, Side::Edge(_))));
        // Balanced exactly when the ZMP is inside; the margin is its signed distance.
        let sd = feet.signed_distance(&zmp);
        assert!(
            (r.margin - sd).abs() < 1e-9,
            "trial {trial}: margin {} vs {sd}",
            r.margin
        );
        assert_eq!(r.balanced, sd > 0.0, "trial {trial}");
        // Rotation about a floor edge lifts the CoG only further: the robot falls (Prop. 2).
        assert!(r.region.boundary_accelerates);
        if r.balanced {
            inside += 1
        } else {
            outside += 1
        }
    }
    // Both outcomes were exercised.
    assert!(
        inside > 300 && outside > 300,
        "{inside} inside, {outside} outside"
    );
}

#[test]
fn turning_the_world_about_z_turns_the_gzmp_and_keeps_the_verdict() {
    // The same stance and motion, expressed after a yaw of the world about z: the region turns
    // with it and the verdict is the same.
    let (soles, mass, com) = half_sitting();
    let yaw = Matrix3::from(Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7));
    let input = GzmpInput {
        mass,
        p_g: com,
        p_g_ddot: Vector3::new(0.8, -0.5, 0.3),
        l_dot_g: Vector3::new(1.0, 2.0, -1.0),
        gravity: STANDARD_GRAVITY,
    };
    let turned = GzmpInput {
        p_g: yaw * input.p_g,
        p_g_ddot: yaw * input.p_g_ddot,
        l_dot_g: yaw * input.l_dot_g,
        ..input
    };
    let c: Vec<_> = soles.iter().map(|&p| Contact::floor(p)).collect();
    let ct: Vec<_> = soles.iter().map(|&p| Contact::floor(yaw * p)).collect();
    let a = analyze(&c, &input, &RegionOptions::default()).unwrap();
    let b = analyze(&ct, &turned, &RegionOptions::default()).unwrap();
    let y2 = yaw.fixed_view::<2, 2>(0, 0).into_owned();
    assert!((y2 * a.gzmp - b.gzmp).norm() < 1e-12);
    let (pa, pb) = (a.region.polygon.unwrap(), b.region.polygon.unwrap());
    assert_eq!(pa.vertices().len(), pb.vertices().len());
    for v in pa.vertices() {
        assert!(pb.vertices().iter().any(|w| (y2 * v - w).norm() < 1e-12));
    }
    assert!((a.margin - b.margin).abs() < 1e-12);
    assert_eq!(a.balanced, b.balanced);
}
