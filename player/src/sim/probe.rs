//! `wbc probe` against MuJoCo: HRP-4 pushes a box of unknown mass and friction slowly with
//! force feedback ([`crate::probe`]), then writes a task file with what it learned.
//!
//! The scene's box gets the hidden mass and friction; the probe sees only the robot's own
//! sensors through the [`crate::plant::Plant`]: the wrist force/torque sensors (read at the
//! physics rate and averaged over each control cycle), the joint encoders, the IMU's gyro and
//! the foot force sensors. This module only prepares the scene: the same HRP-4 model as
//! `wbc play`'s (palms that push, fingers that do not touch, the no-slip solver; see
//! `models/hrp4.xml`), with the box a little beyond the planned contact.

use wbc_compiler::task::TaskSpec;
use wbc_model::RobotModel;

use super::SimError;
use super::error::PlayError;
use super::objects::SceneObject;
use super::plant::MujocoPlant;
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
    let loaded = super::load::load_bundled(setup.scene.asset())?;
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
