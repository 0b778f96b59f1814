//! The robot as the planner sees it ([`RobotDescription`]), and how far its CoM can lean with
//! the feet planted, both from the model and its kinematics.

use nalgebra::{Matrix3, UnitQuaternion, Vector2, Vector3};
use wbc_model::ik::{Pose, Side, leg};
use wbc_model::kinematics::{KinematicsData, forward_kinematics, site_pose};
use wbc_model::{RobotModel, RobotState};

use super::{HandPose, RobotDescription, SoleOutline};

/// Why the model cannot be described for planning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DescribeError {
    /// A named element the planner needs is missing.
    #[error("the model has no {kind} named '{name}' (needed for planning)")]
    Missing {
        /// Element kind.
        kind: &'static str,
        /// Name looked for.
        name: String,
    },
    /// Even the key-frame upper body cannot stand with the CoM at this height on these feet.
    #[error("the legs cannot hold the CoM at {z_com_m:.3} m with the soles at the stance")]
    Unreachable {
        /// The CoM height asked for [m].
        z_com_m: f64,
    },
    /// The leg geometry does not fit the closed-form IK.
    #[error("leg geometry: {0}")]
    Leg(#[from] wbc_model::ik::GeometryError),
}

fn missing(kind: &'static str, name: &str) -> DescribeError {
    DescribeError::Missing {
        kind,
        name: name.to_string(),
    }
}

fn state_at(model: &RobotModel, key: &str) -> Result<RobotState, DescribeError> {
    let k = model
        .keyframe(key)
        .ok_or_else(|| missing("key frame", key))?;
    RobotState::from_qpos(model, &k.qpos).ok_or_else(|| missing("key frame", key))
}

/// Mass, soles, and the CoM, feet and hands at key frame `key`. `model_text` is hashed into
/// the description so that compiled files name the model they were made for.
pub fn describe(
    model: &RobotModel,
    model_text: &str,
    key: &str,
) -> Result<RobotDescription, DescribeError> {
    let state = state_at(model, key)?;
    let mut data = KinematicsData::new(model);
    forward_kinematics(model, &state, &mut data);
    let site = |name: String| model.site_id(&name).ok_or_else(|| missing("site", &name));
    let mut soles = [SoleOutline {
        centre: Vector2::zeros(),
        half: Vector2::zeros(),
    }; 2];
    let mut feet = [Vector2::zeros(); 2];
    let mut sole_z = [0.0; 2];
    let mut hands = [HandPose {
        pos: Vector3::zeros(),
        quat: [1.0, 0.0, 0.0, 0.0],
    }; 2];
    for (i, s) in ["r", "l"].iter().enumerate() {
        let sole = site(format!("{s}_sole"))?;
        let geom_name = format!("{s}_foot");
        let b = model
            .boxes
            .iter()
            .find(|b| b.name == geom_name)
            .ok_or_else(|| missing("box geom", &geom_name))?;
        let sole_site = &model.sites[sole];
        // The box relative to the sole frame (both on the sole link).
        let centre = sole_site.rot.transpose() * (b.pos - sole_site.pos);
        soles[i] = SoleOutline {
            centre: centre.xy(),
            half: b.half.xy(),
        };
        let p_sole = site_pose(model, &data, sole).0;
        feet[i] = p_sole.xy();
        sole_z[i] = p_sole.z;
        let (p, r) = site_pose(model, &data, site(format!("{s}_hand"))?);
        let q = UnitQuaternion::from_matrix(&r);
        hands[i] = HandPose {
            pos: p,
            quat: [q.w, q.i, q.j, q.k],
        };
    }
    Ok(RobotDescription {
        model_name: model.name.clone(),
        model_sha256: crate::format::sha256_hex(model_text.as_bytes()),
        mass_kg: model.mass,
        soles,
        initial_feet: feet,
        initial_sole_height: sole_z,
        initial_com: data.com(),
        initial_hands: hands,
    })
}

/// The range of CoM x [m] reachable with the soles flat at `feet` (x, y) and the CoM at
/// height `z_com`, the upper body as in key frame `key`: the waist is slid forward and back
/// until a leg leaves its joint limits (closed-form leg IK, bisection to 0.1 mm).
pub fn lean_available(
    model: &RobotModel,
    key: &str,
    feet: [Vector2<f64>; 2],
    z_com: f64,
) -> Result<(f64, f64), DescribeError> {
    let key_state = state_at(model, key)?;
    let legs = [
        leg::LegGeometry::from_model(model, Side::Right)?,
        leg::LegGeometry::from_model(model, Side::Left)?,
    ];
    let mut data = KinematicsData::new(model);
    forward_kinematics(model, &key_state, &mut data);
    let dz = z_com - data.com().z;
    let sole_z = legs
        .iter()
        .zip(["r_sole", "l_sole"])
        .map(|(_, n)| model.site_id(n).map(|s| site_pose(model, &data, s).0.z));
    let sole_z: Vec<f64> = sole_z
        .map(|z| z.ok_or_else(|| missing("site", "r_sole/l_sole")))
        .collect::<Result<_, _>>()?;
    let mut state = key_state.clone();
    // CoM x with the waist moved by dx, or None if a leg cannot reach within its limits.
    let mut com_at = |dx: f64| -> Option<f64> {
        state.base_pos = key_state.base_pos + Vector3::new(dx, 0.0, dz);
        state.base_rot = Matrix3::identity();
        for (i, g) in legs.iter().enumerate() {
            let sole = Vector3::new(feet[i].x, feet[i].y, sole_z[i]);
            let target = Pose {
                pos: state.base_rot.transpose() * (sole - state.base_pos),
                rot: state.base_rot.transpose(),
            };
            let q = leg::solve(g, &target).ok()?;
            for (j, &id) in g.joints.iter().enumerate() {
                state.q[id] = q[j];
            }
        }
        forward_kinematics(model, &state, &mut data);
        Some(data.com().x)
    };
    let mut edge = |dir: f64| -> Option<f64> {
        let mut ok = com_at(0.0).map(|_| 0.0)?;
        let mut bad = dir * 0.6;
        if com_at(bad).is_some() {
            return com_at(bad);
        }
        while (bad - ok).abs() > 1e-4 {
            let mid = 0.5 * (ok + bad);
            if com_at(mid).is_some() {
                ok = mid
            } else {
                bad = mid
            }
        }
        com_at(ok)
    };
    match (edge(-1.0), edge(1.0)) {
        (Some(back), Some(fwd)) => Ok((back, fwd)),
        _ => Err(DescribeError::Unreachable { z_com_m: z_com }),
    }
}
