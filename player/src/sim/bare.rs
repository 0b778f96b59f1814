//! MuJoCo alone, as the baseline of `wbc bench play`: a plan's scene, set up as `wbc play`
//! sets it up (the box where the task plans it, HRP-4 at its key frame), stepped for the plan's
//! duration with the servo targets held at the key frame. What the play costs on top of this
//! is the loop's: sensors, controller, statistics.

use std::time::Instant;

use wbc_compiler::stream::ReferenceStream;
use wbc_model::RobotModel;

use super::plant::MujocoPlant;
use super::play::PlayError;
use super::scene::{Scene, prepare};
use crate::plant::Plant;

/// How fast the scene of the plan in `stream` steps on its own: (simulated, wall-clock) time
/// [s], the plan's duration at its control period. `plant_calls`: step through
/// [`Plant::step`] (with the plant's own per-step work: the servo ramp, the wrist sensors'
/// mean, the gyro) instead of MuJoCo's bare `mj_step`.
pub fn step_scene(stream: &ReferenceStream, plant_calls: bool) -> Result<(f64, f64), PlayError> {
    let mut plant = scene_plant(stream)?;
    let cycles = (stream.duration() / stream.dt()).round() as u64;
    let t0 = Instant::now();
    for _ in 0..cycles {
        if plant_calls {
            plant.step().map_err(crate::runtime::RunError::from)?;
        } else {
            plant.step_physics_only();
        }
    }
    Ok((cycles as f64 * stream.dt(), t0.elapsed().as_secs_f64()))
}

/// How fast MuJoCo replays a play of the plan in `stream`: the servo targets `targets` it
/// sent, one per control period, sent again through the plant with nothing else computed
/// (the same run and the same contacts, the controller and the statistics left out):
/// (simulated, wall-clock) time [s]. The box meets the play's mass and friction by default.
pub fn replay(stream: &ReferenceStream, targets: &[Vec<f64>]) -> Result<(f64, f64), PlayError> {
    let mut plant = scene_plant(stream)?;
    let t0 = Instant::now();
    for q in targets {
        plant.send(&crate::plant::Command {
            q,
            grasp: [false; 2],
        });
        plant.step().map_err(crate::runtime::RunError::from)?;
    }
    Ok((
        targets.len() as f64 * stream.dt(),
        t0.elapsed().as_secs_f64(),
    ))
}

/// The scene of the plan in `stream` as `wbc play` sets it up (the task's box, HRP-4 at its
/// key frame), stepped by the plan's control period.
fn scene_plant(stream: &ReferenceStream) -> Result<MujocoPlant, PlayError> {
    let spec = stream
        .plan()
        .spec()
        .map_err(|e| PlayError::Incompatible(e.to_string()))?;
    let setup = prepare(spec, Scene::for_task(spec), None, None)?;
    Ok(MujocoPlant::new(
        setup,
        &RobotModel::hrp4(),
        &spec.initial_key,
        stream.dt(),
    )?)
}
