//! MuJoCo alone, as the baselines of `wbc bench play`: a plan's scene, set up as `wbc play`
//! sets it up (the box where the task plans it, HRP-4 at its key frame), stepped one control
//! period at a time with nothing computed around the physics. What the play costs on top of
//! this is the loop's: sensors, controller, statistics.
//!
//! A [`Baseline`] steps when its caller says so, so that a bench can interleave it with a
//! play in blocks of a few milliseconds: both then run in the same seconds of a machine whose
//! speed drifts by ±30 % from one second to the next, and their ratio is that of their work.

use std::time::Instant;

use wbc_compiler::stream::ReferenceStream;
use wbc_model::RobotModel;

use super::error::PlayError;
use super::plant::MujocoPlant;
use super::scene::{Scene, prepare};
use crate::plant::{Command, Plant, Sensors};

/// What a baseline steps.
#[derive(Debug, Clone, PartialEq)]
pub enum BaselineKind {
    /// MuJoCo's bare `mj_step`, the servo targets held at the key frame.
    Held,
    /// The same through [`Plant::step`] (with the plant's own per-step work: the servo ramp,
    /// the wrist sensors' mean, the gyro).
    HeldPlant,
    /// A play's servo targets, one per control period, sent again through the plant (the
    /// same run and the same contacts: the hands on the box).
    Replay(Vec<Vec<f64>>),
}

/// One baseline of a plan's scene and the wall-clock time its steps took.
pub struct Baseline {
    plant: MujocoPlant,
    kind: BaselineKind,
    cycles: usize,
    wall_s: f64,
}

impl Baseline {
    /// The scene of the plan in `stream` at its key frame, stepped by its control period.
    pub fn new(stream: &ReferenceStream, kind: BaselineKind) -> Result<Self, PlayError> {
        Ok(Self {
            plant: scene_plant(stream)?,
            kind,
            cycles: 0,
            wall_s: 0.0,
        })
    }

    /// Steps `n` control periods (fewer when a replay runs out of targets), timed.
    pub fn step(&mut self, n: usize) -> Result<(), PlayError> {
        let t0 = Instant::now();
        for _ in 0..n {
            match &self.kind {
                BaselineKind::Held => self.plant.step_physics_only(),
                BaselineKind::HeldPlant => {
                    self.plant.step().map_err(crate::runtime::RunError::from)?
                }
                BaselineKind::Replay(targets) => {
                    let Some(q) = targets.get(self.cycles) else {
                        break;
                    };
                    self.plant.send(&Command {
                        q,
                        grasp: [false; 2],
                    });
                    self.plant.step().map_err(crate::runtime::RunError::from)?;
                }
            }
            self.cycles += 1;
        }
        self.wall_s += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// The time simulated so far [s].
    pub fn sim_s(&self) -> f64 {
        self.plant.time()
    }

    /// The wall-clock time the steps took so far [s].
    pub fn wall_s(&self) -> f64 {
        self.wall_s
    }

    /// Simulated over wall-clock time.
    pub fn realtime_factor(&self) -> f64 {
        self.sim_s() / self.wall_s.max(1e-9)
    }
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
