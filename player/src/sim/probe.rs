//! `wbc probe` against MuJoCo: HRP-4 pushes a box of unknown mass and friction slowly with
//! force feedback ([`crate::probe`]), then writes a task file with what it learned.
//!
//! The scene's box gets the hidden mass and friction; the probe sees only the robot's own
//! sensors through the [`crate::plant::Plant`]: the wrist force/torque sensors (read at the
//! physics rate and averaged over each control cycle), the joint encoders, the IMU's gyro and
//! the foot force sensors. This module only prepares the scene: the probe's model differs
//! from `wbc play`'s in its hands and friction solver, each for a measured reason (see
//! [`probing_model`]), and the box stands a little beyond the planned contact.

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use wbc_compiler::task::TaskSpec;
use wbc_model::RobotModel;

use super::SimError;
use super::objects::SceneObject;
use super::plant::MujocoPlant;
use super::play::PlayError;
use super::scene::{ObjectMass, Scene};
use crate::probe::{ProbeReport, ProbeTask};

/// How far beyond the template's contact point the object's face is placed [m]: the hands find
/// it by feel (the guarded move), not by the plan.
pub const FACE_BEYOND_CONTACT_M: f64 = 0.01;

/// What to probe.
#[derive(Debug, Clone)]
pub struct ProbeSetup {
    /// The task whose geometry (stance, hands, CoM height) the probe and the learned task
    /// use; its object values are ignored.
    pub template: TaskSpec,
    /// The template's TOML text (the learned file keeps its other settings).
    pub template_source: String,
    /// The scene (push_box or force_sensor).
    pub scene: Scene,
    /// The object's true mass, for the scene only.
    pub object_mass: Option<ObjectMass>,
    /// The object's true friction, for the scene only.
    pub friction: Option<f64>,
}

/// The probe's copy of the scene model. Three differences from `wbc play`'s, each measured:
/// - the fingers do not collide: their servos (1.1–1.6 N m) fold under a push of a few
///   newtons, so the wrist block takes the contact, as the thesis's hook does; and their servos
///   are damped (kv 0.2 → 1.0 N m s/rad): underdamped, they shook the wrist sensors;
/// - the wrist blocks are frictionless pads (condim 1, priority over the box): with friction,
///   the hands' small vertical motions on the box face load and unload it on the floor, which
///   changes its friction in step with the push and biased M by tens of per cent (−73 % for
///   a 20 kg box);
/// - the no-slip solver (10 iterations): without it MuJoCo's soft friction lets a box creep
///   under less than μ N at the probe's slow speeds.
pub fn probing_model(model: &mut MjModel) {
    for name in ["R_HAND_J0", "R_HAND_J1", "L_HAND_J0", "L_HAND_J1"] {
        if let Some(body) = model.name_to_id(MjtObjBase::mjOBJ_BODY, &format!("{name}_LINK")) {
            for g in 0..model.ffi().ngeom as usize {
                if model.geom_bodyid()[g] as usize == body {
                    model.geom_contype_mut()[g] = 0;
                    model.geom_conaffinity_mut()[g] = 0;
                }
            }
        }
        if let Some(a) = model.name_to_id(MjtObjBase::mjOBJ_ACTUATOR, name) {
            model.actuator_biasprm_mut()[a][2] = -1.0;
        }
    }
    for b in ["r_wrist", "l_wrist"] {
        if let Some(body) = model.name_to_id(MjtObjBase::mjOBJ_BODY, b) {
            for g in 0..model.ffi().ngeom as usize {
                if model.geom_bodyid()[g] as usize == body {
                    model.geom_priority_mut()[g] = 2;
                    // SAFETY: condim is read by the collision pass of each step; changing it
                    // before any data is made from the model sizes nothing.
                    unsafe { model.geom_condim_mut()[g] = 1 };
                }
            }
        }
    }
    model.opt_mut().noslip_iterations = 10;
}

/// Runs the probe. `progress` gets (simulated time, phase name) after every cycle.
pub fn probe(
    setup: &ProbeSetup,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<ProbeReport, PlayError> {
    let spec = &setup.template;
    if !matches!(setup.scene, Scene::PushBox | Scene::ForceSensor) {
        return Err(SimError::Unknown {
            field: "--scene",
            value: setup.scene.name().to_string(),
            allowed: "push_box, force_sensor".into(),
        }
        .into());
    }
    // The scene with the hidden object, its face a little beyond the planned contact.
    let mut loaded = super::load::load_bundled(setup.scene.asset())?;
    probing_model(&mut loaded);
    let mut sc =
        super::scene::prepare_loaded(loaded, spec, setup.scene, setup.object_mass, setup.friction)?;
    if let Some(SceneObject::Box(b)) = sc.object.as_mut() {
        b.start.x += FACE_BEYOND_CONTACT_M;
        sc.model.body_pos_mut()[b.body][0] += FACE_BEYOND_CONTACT_M;
    }
    let robot = RobotModel::hrp4();
    let mut plant = MujocoPlant::new(sc, &robot, &spec.initial_key, spec.dt_s)?;
    let task = ProbeTask {
        template: spec.clone(),
        template_source: setup.template_source.clone(),
        scene: setup.scene.name().to_string(),
    };
    Ok(crate::probe::probe(&mut plant, &task, progress)?)
}
