//! A quiet start (issue 34): HRP-4 settled on the floor under its servos before a run starts.
//!
//! A key frame puts the soles exactly on the floor, without the millimetre or two a soft
//! contact sinks under the robot's weight, and the joints exactly at their servo targets,
//! without the sag the position servos leave under gravity. Started there, the robot dropped
//! onto its soles: the measured ZMP rang ±25–30 mm for the first two seconds of every run. Here
//! the key frame is held for [`SETTLE_S`] of physics on the bundled floor scene (the robot
//! alone: no object's contacts take part in the solve) and the robot's joints — the free base
//! and every hinge — start the run where they came to rest, with the velocities they have
//! left. The settled state is computed once per thread and key frame and reused, so every run
//! of a key starts from the same state, whichever scene, object and thread it plays on.

use std::cell::RefCell;

use mujoco_rs::prelude::{MjData, MjModel, MjtJoint, MjtObjBase};

use super::SimError;
use super::scene::{Scene, key_id};

/// How long the key frame is held before a run [s]: the drop onto the soles has rung down to
/// about 2 mm of ZMP by then (measured: 2 s left 4 mm, 4 s 2.8 mm).
pub const SETTLE_S: f64 = 3.0;

/// A robot joint's settled position and velocity.
#[derive(Debug, Clone)]
struct SettledJoint {
    name: String,
    qpos: Vec<f64>,
    qvel: Vec<f64>,
}

/// The robot settled from one key frame at one physics step.
#[derive(Debug, Clone)]
struct Settled {
    key: String,
    timestep_bits: u64,
    joints: Vec<SettledJoint>,
}

thread_local! {
    static SETTLED: RefCell<Vec<Settled>> = const { RefCell::new(Vec::new()) };
}

/// Puts the robot in `data` (reset to key frame `key`) where it comes to rest from it: its
/// joints' positions and velocities after [`SETTLE_S`] of holding the key frame on the floor.
/// The scene's other bodies stay as they are. The simulation's time stays 0.
pub fn settle(data: &mut MjData<Box<MjModel>>, key: &str) -> Result<(), SimError> {
    let timestep_bits = data.model().ffi().opt.timestep.to_bits();
    let joints = SETTLED.with(|cache| -> Result<Vec<SettledJoint>, SimError> {
        if let Some(s) = cache
            .borrow()
            .iter()
            .find(|s| s.key == key && s.timestep_bits == timestep_bits)
        {
            return Ok(s.joints.clone());
        }
        let joints = settled_on_the_floor(key, f64::from_bits(timestep_bits))?;
        cache.borrow_mut().push(Settled {
            key: key.to_string(),
            timestep_bits,
            joints: joints.clone(),
        });
        Ok(joints)
    })?;
    let model = data.model();
    let places: Vec<(usize, usize, &SettledJoint)> = joints
        .iter()
        .filter_map(|j| {
            let id = model.name_to_id(MjtObjBase::mjOBJ_JOINT, &j.name)?;
            Some((
                model.jnt_qposadr()[id] as usize,
                model.jnt_dofadr()[id] as usize,
                j,
            ))
        })
        .collect();
    for (qa, _, j) in &places {
        data.qpos_mut()[*qa..*qa + j.qpos.len()].copy_from_slice(&j.qpos);
    }
    for (_, da, j) in &places {
        data.qvel_mut()[*da..*da + j.qvel.len()].copy_from_slice(&j.qvel);
    }
    data.forward();
    Ok(())
}

/// Holds key frame `key` on the bundled floor scene for [`SETTLE_S`] at a physics step of
/// `timestep` [s]; every joint's state then.
fn settled_on_the_floor(key: &str, timestep: f64) -> Result<Vec<SettledJoint>, SimError> {
    let mut model = super::load::load_bundled(Scene::Floor.asset())?;
    // SAFETY: a plain field of the model this function owns.
    unsafe { model.ffi_mut().opt.timestep = timestep };
    let id = key_id(&model, key)?;
    let mut data = MjData::new(Box::new(model));
    data.reset_keyframe(id).map_err(|e| SimError::Load {
        path: format!("key frame '{key}'"),
        message: e.to_string(),
    })?;
    data.forward();
    let steps = (SETTLE_S / timestep).round() as usize;
    for _ in 0..steps {
        data.step();
    }
    let model = data.model();
    let (qpos, qvel) = (data.qpos(), data.qvel());
    let n = model.ffi().njnt as usize;
    let mut joints = Vec::with_capacity(n);
    for id in 0..n {
        let Some(name) = model.id_to_name(MjtObjBase::mjOBJ_JOINT, id) else {
            continue;
        };
        let (qa, da) = (
            model.jnt_qposadr()[id] as usize,
            model.jnt_dofadr()[id] as usize,
        );
        let (nq, nv) = match model.jnt_type()[id] {
            MjtJoint::mjJNT_FREE => (7, 6),
            MjtJoint::mjJNT_BALL => (4, 3),
            _ => (1, 1),
        };
        joints.push(SettledJoint {
            name: name.to_string(),
            qpos: qpos[qa..qa + nq].to_vec(),
            qvel: qvel[da..da + nv].to_vec(),
        });
    }
    if !joints
        .iter()
        .flat_map(|j| j.qpos.iter().chain(&j.qvel))
        .all(|x| x.is_finite())
    {
        return Err(SimError::Load {
            path: format!("key frame '{key}'"),
            message: "the robot does not come to rest from it (non-finite state)".into(),
        });
    }
    Ok(joints)
}
