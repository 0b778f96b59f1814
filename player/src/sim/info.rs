//! What a MuJoCo model contains, as `wbc model info` prints it.

use mujoco_rs::prelude::{MjModel, MjtJoint, MjtObjBase};
use serde::Serialize;

use super::SimError;

/// One joint of the model.
#[derive(Debug, Clone, Serialize)]
pub struct JointInfo {
    /// Joint name.
    pub name: String,
    /// `free`, `ball`, `slide` or `hinge`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// Axis in the body frame (hinge and slide joints).
    pub axis: [f64; 3],
    /// Position limits [rad] for hinges, [m] for slides; `None` when unlimited.
    pub range: Option<[f64; 2]>,
    /// Velocity limit [rad/s] (the joint's first user value), when the model gives one.
    pub velocity_limit: Option<f64>,
    /// Limit on the total actuator torque [N m] (force [N] for slides), when limited.
    pub effort_limit: Option<f64>,
}

/// Summary of a model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelInfo {
    /// The model's name (`<mujoco model=…>`).
    pub name: String,
    /// Degrees of freedom, `nv` (6 of them for a floating base).
    pub dof: usize,
    /// Generalized coordinates, `nq`.
    pub nq: usize,
    /// Number of actuators.
    pub actuators: usize,
    /// Number of bodies, the world included.
    pub bodies: usize,
    /// Number of sensors.
    pub sensors: usize,
    /// Total mass [kg].
    pub mass_kg: f64,
    /// The key frame at which `com_m` is taken (the first one), if the model has any.
    pub key: Option<String>,
    /// Whole-body centre of mass [m] at that key frame, else at the model's reference pose.
    pub com_m: [f64; 3],
    /// Physics time step [s].
    pub timestep_s: f64,
    /// Every joint, in model order.
    pub joints: Vec<JointInfo>,
    /// Sensor names, in model order.
    pub sensor_names: Vec<String>,
    /// Site names, in model order.
    pub site_names: Vec<String>,
}

fn names(model: &MjModel, kind: MjtObjBase, n: usize) -> Vec<String> {
    (0..n)
        .map(|i| model.id_to_name(kind, i).unwrap_or("").to_string())
        .collect()
}

/// The model's name: the first 0-terminated string of MuJoCo's name buffer.
fn model_name(model: &MjModel) -> String {
    let bytes: Vec<u8> = model
        .names()
        .iter()
        .take_while(|c| **c != 0)
        .map(|c| *c as u8)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Reads a model's summary. The CoM is computed at the first key frame (kinematics only).
pub fn model_info(model: &MjModel) -> Result<ModelInfo, SimError> {
    let m = model.ffi();
    let (njnt, nkey) = (m.njnt as usize, m.nkey as usize);
    let mut data = model.make_data();
    let key = if nkey > 0 {
        data.reset_keyframe(0).map_err(|e| SimError::Load {
            path: "key frame 0".into(),
            message: e.to_string(),
        })?;
        Some(
            model
                .id_to_name(MjtObjBase::mjOBJ_KEY, 0)
                .unwrap_or("")
                .to_string(),
        )
    } else {
        None
    };
    data.kinematics();
    data.com_pos();

    let user = model.jnt_user();
    let joints = (0..njnt)
        .map(|j| {
            let kind = match model.jnt_type()[j] {
                MjtJoint::mjJNT_FREE => "free",
                MjtJoint::mjJNT_BALL => "ball",
                MjtJoint::mjJNT_SLIDE => "slide",
                _ => "hinge",
            };
            let limited = model.jnt_limited()[j];
            let frc_limited = model.jnt_actfrclimited()[j];
            let frc = model.jnt_actfrcrange()[j];
            JointInfo {
                name: model
                    .id_to_name(MjtObjBase::mjOBJ_JOINT, j)
                    .unwrap_or("")
                    .to_string(),
                kind,
                axis: model.jnt_axis()[j],
                range: limited.then(|| model.jnt_range()[j]),
                velocity_limit: (m.nuser_jnt > 0 && kind != "free")
                    .then(|| user[j * m.nuser_jnt as usize])
                    .filter(|v| *v > 0.0),
                effort_limit: frc_limited.then(|| frc[1].max(-frc[0])),
            }
        })
        .collect();

    Ok(ModelInfo {
        name: model_name(model),
        dof: m.nv as usize,
        nq: m.nq as usize,
        actuators: m.nu as usize,
        bodies: m.nbody as usize,
        sensors: m.nsensor as usize,
        mass_kg: model.body_subtreemass()[0],
        key,
        com_m: data.subtree_com()[0],
        timestep_s: m.opt.timestep,
        joints,
        sensor_names: names(model, MjtObjBase::mjOBJ_SENSOR, m.nsensor as usize),
        site_names: names(model, MjtObjBase::mjOBJ_SITE, m.nsite as usize),
    })
}
