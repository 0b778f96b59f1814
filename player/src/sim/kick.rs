//! `wbc play` of a kick against MuJoCo (thesis §6.1.1, Figs. 11–12): HRP-4 on the floor scene,
//! the plan's CoM and feet through the play loop, by the RMC or by IK only.

use std::time::Instant;

use nalgebra::UnitQuaternion;
use wbc_compiler::format::KickFile;
use wbc_compiler::format::log::{PlayMetadata, PlaySettings, PlayedMass};
use wbc_compiler::format::{Compression, SharedMirror};
use wbc_compiler::trajectory::HandRef;
use wbc_model::kinematics::{KinematicsData, forward_kinematics, site_pose};
use wbc_model::{RobotModel, RobotState};

use super::error::PlayError;
use super::plant::MujocoPlant;
use super::play::{PlaySummary, Played, check_model, finish};
use super::scene::Scene;
use crate::control::{Controller, ControllerOptions};
use crate::runtime::balance::MIN_SUPPORT_SHARE;
use crate::runtime::kick::{KickObserver, KickReferences};
use crate::runtime::play::{PlayContext, PlayLogger, summarize};
use crate::runtime::{self, RunOptions};

/// How to play a kick.
#[derive(Debug, Clone, Default)]
pub struct KickConfig {
    /// The controller's settings; its `method` chooses RMC or IK only.
    pub controller: ControllerOptions,
    /// Keep a log of every cycle.
    pub log: bool,
    /// How the log's chunks are compressed.
    pub compression: Compression,
    /// Stream every message of the log to this live viewer as well.
    pub live: Option<SharedMirror>,
    /// Render the run; `None`: no rendering at all.
    pub record: Option<super::record::RecordOptions>,
    /// Shove the robot's waist during the play.
    pub shove: Option<super::plant::Shove>,
}

impl KickConfig {
    /// A kick by `method`, with `wbc play`'s controller (the RMC's options as for a push; the
    /// hand-speed limit has no hand to limit).
    pub fn new(method: crate::control::Method) -> Self {
        Self {
            controller: ControllerOptions {
                method,
                speed_limit: false,
                ..ControllerOptions::default()
            },
            log: false,
            compression: Compression::Zstd,
            live: None,
            shove: None,
            record: None,
        }
    }
}

/// Plays `kick` on the floor scene. `progress` is called after every cycle with (simulated
/// time, duration) [s].
pub fn play_kick(
    kick: &KickFile,
    cfg: &KickConfig,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Played, PlayError> {
    let plan = &kick.metadata;
    check_model(plan)?;
    let key = plan
        .task_kind
        .steps_initial_key(&plan.task_source, &plan.task_name)
        .map_err(|e| PlayError::Incompatible(format!("the plan's task: {e}")))?;
    let mut setup = super::scene::prepare_floor()?;
    if let Some(r) = &cfg.record {
        super::render::prepare_model(&mut setup.model, &r.picture)?;
    }
    let robot = RobotModel::hrp4();
    let mut plant = MujocoPlant::new(setup, &robot, &key, plan.dt_s)?;
    plant.set_shove(cfg.shove);
    let k = robot
        .keyframe(&key)
        .ok_or_else(|| PlayError::Incompatible(format!("no key frame '{key}'")))?;
    let start = RobotState::from_qpos(&robot, &k.qpos)
        .ok_or_else(|| PlayError::Incompatible("key frame size".into()))?;
    let mut references = KickReferences::new(kick, held_hands(&robot, &start))?;
    let mut controller = Controller::for_kick(robot.clone(), start, cfg.controller)?;
    // A walk's footsteps for capture-point stepping.
    if plan.task_kind == wbc_compiler::format::PlanKind::Walk {
        controller.set_landings(references.landings(), references.com_height());
    }
    let ctx = PlayContext {
        task: plan.task_name.clone(),
        scene: Scene::Floor.name().to_string(),
        object_mass_kg: None,
        friction: None,
        speed_limit: false,
        conventional: false,
        dt_s: plan.dt_s,
        physics_dt_s: plant.physics_dt(),
        method: cfg.controller.method,
    };
    let log = if cfg.log || cfg.live.is_some() {
        let played = PlayMetadata {
            plan: plan.clone(),
            play: PlaySettings {
                scene: ctx.scene.clone(),
                speed_limit: false,
                object_mass_kg: PlayedMass::Kg(0.0),
                friction: 0.0,
                physics_dt_s: ctx.physics_dt_s,
            },
        };
        let output = super::play::log_output(cfg.log, cfg.compression, &cfg.live);
        PlayLogger::new(
            &played,
            output,
            &robot,
            crate::plant::Plant::scenery(&plant),
        )
        .map(Some)?
    } else {
        None
    };
    let duration = plan.duration_s;
    // The wall clock from before the first frame is rendered: all rendering is then
    // subtracted from the time it measures.
    let wall = Instant::now();
    if let Some(r) = &cfg.record {
        let phases: Vec<(String, f64, f64)> = plan
            .phases
            .iter()
            .map(|p| (p.name.clone(), p.start, p.end))
            .collect();
        let mut r = r.clone();
        // A walk leaves the fixed frame: the camera follows it.
        r.picture.follow = plan.task_kind == wbc_compiler::format::PlanKind::Walk;
        plant.record(&r, super::render::default_times(&phases, duration))?;
    }
    let kick_end_s = plan
        .phases
        .iter()
        .find(|p| p.name == "kick")
        .map_or(duration, |p| p.end);
    let min_support = MIN_SUPPORT_SHARE * robot.mass * wbc_model::G;
    let mut observer = KickObserver::new((kick_end_s, duration), min_support, log, progress);
    let run = runtime::run(
        &mut plant,
        &mut controller,
        &mut references,
        &mut observer,
        &RunOptions::default(),
    )?;
    let log = observer.take_log();
    finish(&mut plant, wall, (log, run.times), |wall_s| {
        let stats = &observer.stats;
        let walk = plan.task_kind == wbc_compiler::format::PlanKind::Walk;
        let steps = plan
            .phases
            .iter()
            .filter(|p| p.name.starts_with("step "))
            .count();
        PlaySummary {
            kick: (!walk).then(|| stats.outcome(kick_end_s)),
            walk: walk.then(|| {
                let mut w = stats.walk_outcome(steps);
                if let Some((largest, n)) = controller.landings_moved() {
                    w.walk_landings_moved = Some(n);
                    w.walk_landing_move_max_m = Some(largest);
                }
                w
            }),
            ..summarize(&ctx, &run, &stats.zmp(), &robot.joints, wall_s)
        }
    })
}

/// The hands held where the key frame puts them: no hand works in a kick.
fn held_hands(robot: &RobotModel, start: &RobotState) -> [HandRef; 2] {
    let mut kin = KinematicsData::new(robot);
    forward_kinematics(robot, start, &mut kin);
    ["r_hand", "l_hand"].map(|n| {
        let (pos, rot) = robot.site_id(n).map_or(
            (nalgebra::Vector3::zeros(), nalgebra::Matrix3::identity()),
            |s| site_pose(robot, &kin, s),
        );
        let q = UnitQuaternion::from_matrix(&rot);
        HandRef {
            pos: [pos.x, pos.y, pos.z],
            quat: [q.w, q.i, q.j, q.k],
            vel: [0.0; 3],
            acc: [0.0; 3],
            active: false,
            contact: false,
        }
    })
}
