//! `wbc play` against MuJoCo: the scene set up for the plan (its object placed where the task
//! plans the contact, with the chosen mass and friction), HRP-4 as a [`MujocoPlant`], then the
//! play loop ([`crate::runtime`]) with the plan streamed from its file.

use std::time::Instant;

use wbc_compiler::format::log::{PlayMetadata, PlaySettings, PlayedMass};
use wbc_compiler::format::plan::PlanMetadata;
use wbc_compiler::format::{Compression, Output, SharedMirror, sha256_hex};
use wbc_compiler::stream::ReferenceStream;
use wbc_compiler::task::TaskKind;
use wbc_model::assets;
use wbc_model::number::Short;
use wbc_model::{RobotModel, RobotState};

use super::SimError;
pub use super::error::PlayError;
use super::plant::MujocoPlant;
use super::scene::MAX_OBJECT_MASS_KG;
pub use super::scene::{ObjectMass, Scene};
use crate::control::{Controller, ControllerOptions};
use crate::runtime::conventional::FixedCom;
use crate::runtime::guard::GuardOptions;
use crate::runtime::observer_thread::observe_on_thread;
use crate::runtime::play::{PlayContext, PlayLogger, PlayObserver, StreamReferences, summarize};
pub use crate::runtime::play::{PlaySummary, ZMP_EDGE_M};
use crate::runtime::{self, RunOptions};

pub use wbc_compiler::format::summary::SUMMARY_METADATA;

/// What to play.
#[derive(Debug, Clone, Default)]
pub struct PlayConfig {
    /// The scene; `None`: from the task (push → push_box, pull → fridge).
    pub scene: Option<Scene>,
    /// The box's mass; `None`: the task's.
    pub object_mass: Option<ObjectMass>,
    /// Box–floor friction coefficient; `None`: the task's.
    pub friction: Option<f64>,
    /// The controller's settings (speed limit on or off…).
    pub controller: ControllerOptions,
    /// Keep a log of every cycle.
    pub log: bool,
    /// How the log's chunks are compressed.
    pub compression: Compression,
    /// Stream every message of the log to this live viewer as well (with or without a log).
    pub live: Option<SharedMirror>,
    /// Render the run (video frames, storyboard); `None`: no rendering at all.
    pub record: Option<super::record::RecordOptions>,
    /// Follow the plan to its end even when the robot cannot (no guard, no recovery): to
    /// watch what an infeasible plan does, as the thesis's experiments do.
    pub play_to_end: bool,
    /// The thesis's conventional method (§6.2.2): the CoM does not lean for the force, it is
    /// held over the ZMP reference ([`crate::runtime::conventional`]).
    pub conventional: bool,
    /// The fridge door's actual latch force [N]; `None`: the thesis's 1.5 kgf.
    pub latch_force_n: Option<f64>,
    /// Shove the robot's waist during the play.
    pub shove: Option<super::plant::Shove>,
}

/// A played plan: its summary and, when asked for, the log's bytes (an MCAP file).
pub struct Played {
    /// The summary.
    pub summary: PlaySummary,
    /// What the recording produced, when recording.
    pub record: Option<super::record::RecordReport>,
    /// The log.
    pub log: Option<Vec<u8>>,
    /// Where the loop's wall-clock time went.
    pub times: crate::runtime::LoopTimes,
}

/// Plays the plan in `stream` against the scene of `cfg`. `progress` is called after every
/// cycle with (simulated time, duration) [s].
pub fn play(
    stream: &mut ReferenceStream,
    cfg: &PlayConfig,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Played, PlayError> {
    let plan = stream.plan().clone();
    let spec = plan
        .spec()
        .map_err(|e| PlayError::Incompatible(e.to_string()))?
        .clone();
    check_model(&plan)?;
    check_config(cfg)?;
    let scene = cfg.scene.unwrap_or_else(|| Scene::for_task(&spec));
    // The scene, its object placed where the task plans the contact.
    let mut setup = super::scene::prepare(&spec, scene, cfg.object_mass, cfg.friction)?;
    match (setup.object.as_mut(), cfg.latch_force_n) {
        (Some(super::objects::SceneObject::Door(d)), Some(f)) => d.latch_n = f,
        (_, Some(_)) => {
            return Err(PlayError::Incompatible(
                "--latch-force is for the fridge scene".into(),
            ));
        }
        _ => {}
    }
    let from_left = setup.camera_from_left(&spec);
    let (object_mass, friction) = (setup.object_mass, setup.friction);
    if let Some(r) = &cfg.record {
        super::render::prepare_model(&mut setup.model, &r.picture)?;
    }
    let robot_model = RobotModel::hrp4();
    let mut plant = MujocoPlant::new(setup, &robot_model, &spec.initial_key, stream.dt())?;
    plant.set_shove(cfg.shove);
    let key = robot_model
        .keyframe(&spec.initial_key)
        .ok_or_else(|| PlayError::Incompatible(format!("no key frame '{}'", spec.initial_key)))?;
    let start = RobotState::from_qpos(&robot_model, &key.qpos)
        .ok_or_else(|| PlayError::Incompatible("key frame size".into()))?;
    let mut controller = Controller::new(
        robot_model.clone(),
        &spec,
        start,
        plan.hand_goal_x_m,
        cfg.controller,
    )?;
    let ctx = PlayContext {
        task: spec.name.clone(),
        scene: scene.name().to_string(),
        object_mass_kg: object_mass.filter(|_| scene.weighs_object()),
        friction,
        speed_limit: cfg.controller.speed_limit,
        conventional: cfg.conventional,
        dt_s: stream.dt(),
        physics_dt_s: plant.physics_dt(),
        method: cfg.controller.method,
    };
    let log = if cfg.log || cfg.live.is_some() {
        let played = PlayMetadata {
            plan,
            play: PlaySettings {
                scene: scene.name().to_string(),
                speed_limit: cfg.controller.speed_limit,
                object_mass_kg: match cfg.object_mass {
                    Some(ObjectMass::Fixed) => PlayedMass::Fixed,
                    _ => PlayedMass::Kg(object_mass.unwrap_or(spec.object.mass_kg)),
                },
                friction: friction.unwrap_or(spec.object.friction),
                physics_dt_s: ctx.physics_dt_s,
            },
        };
        Some(PlayLogger::new(
            &played,
            log_output(cfg.log, cfg.compression, &cfg.live),
            &robot_model,
            crate::plant::Plant::scenery(&plant),
        )?)
    } else {
        None
    };
    // The wall clock from before the first frame is rendered: all rendering is then
    // subtracted from the time it measures.
    let wall = Instant::now();
    // The recorder first: a missing EGL device or a bad output fails before anything runs.
    if let Some(r) = &cfg.record {
        let phases: Vec<(String, f64, f64)> = stream
            .phases()
            .iter()
            .map(|p| (p.name.clone(), p.start, p.end))
            .collect();
        let times = super::render::default_times(&phases, stream.duration());
        let mut r = r.clone();
        r.picture.from_left = from_left;
        r.picture.follow = stream.plan().walks();
        plant.record(&r, times)?;
    }
    let mut observer = PlayObserver::new(&spec, stream.dt(), robot_model.mass, log);
    let opts = RunOptions {
        stop_on_fall: false,
        grasp_on_contact: spec.kind == TaskKind::Pull,
        guard: (!cfg.play_to_end).then(GuardOptions::default),
        sign: spec.kind.sign(),
    };
    let duration_s = stream.duration();
    // The statistics and the log on a thread of their own, unless this play is one of a
    // pool's parallel jobs (a sweep, a compile's verdict): its cores are taken.
    let threaded = rayon::current_thread_index().is_none();
    // The samples decoded on a second thread: the loop never waits on the file.
    let run = stream.read_ahead(|ahead| {
        let mut stream_refs = StreamReferences(ahead);
        let mut fixed;
        let refs: &mut dyn runtime::References = if cfg.conventional {
            fixed = FixedCom::new(&mut stream_refs, spec.phases.approach_s);
            &mut fixed
        } else {
            &mut stream_refs
        };
        let mut go = |inner: &mut dyn runtime::Observer| {
            let mut observer = runtime::WithProgress {
                inner,
                progress,
                duration_s,
            };
            runtime::run(&mut plant, &mut controller, refs, &mut observer, &opts)
        };
        if threaded {
            std::thread::scope(|s| observe_on_thread(s, &mut observer, go))
        } else {
            go(&mut observer)
        }
    })??;
    let log = observer.take_log();
    finish(&mut plant, wall, (log, run.times), |wall_s| {
        summarize(&ctx, &run, &observer.stats, &robot_model.joints, wall_s)
    })
}

/// Where a play's log goes: a file in memory when logging, the live viewer when there is one.
pub(super) fn log_output(
    log: bool,
    compression: Compression,
    live: &Option<SharedMirror>,
) -> Output {
    Output {
        file: log.then_some(compression),
        mirror: live
            .clone()
            .map(|m| Box::new(m) as Box<dyn wbc_compiler::format::Mirror>),
    }
}

/// The end of a play: the recording written, the summary made from the wall-clock time the
/// play took less its rendering [s], and put into the log as its last metadata record
/// (`wbc inspect` shows it).
pub(super) fn finish(
    plant: &mut MujocoPlant,
    wall: Instant,
    (log, times): (Option<PlayLogger>, crate::runtime::LoopTimes),
    summary: impl FnOnce(f64) -> PlaySummary,
) -> Result<Played, PlayError> {
    let record = plant.finish_recording()?;
    let elapsed = wall.elapsed().as_secs_f64() - record.as_ref().map_or(0.0, |r| r.wall_s);
    let summary = summary(elapsed);
    let log = log.map(|l| l.finish(&summary)).transpose()?;
    Ok(Played {
        summary,
        log,
        record,
        times,
    })
}

/// The plan must be for the robot this build simulates.
pub(super) fn check_model(plan: &PlanMetadata) -> Result<(), PlayError> {
    let hrp4_sha = sha256_hex(assets::HRP4.text.as_bytes());
    if plan.model_sha256 == hrp4_sha {
        return Ok(());
    }
    let file_sha = &plan.model_sha256;
    Err(PlayError::Incompatible(format!(
        "the reference was compiled for robot model '{}' (sha256 {}), not the bundled HRP-4 \
         (sha256 {hrp4_sha}); recompile it with this wbc",
        plan.model_name,
        if file_sha.is_empty() {
            "none"
        } else {
            &file_sha[..file_sha.len().min(12)]
        },
    )))
}

/// The object's mass and friction within their ranges.
/// The largest latch force `--latch-force` takes [N].
const MAX_LATCH_FORCE_N: f64 = 500.0;

fn check_config(cfg: &PlayConfig) -> Result<(), SimError> {
    if let Some(ObjectMass::Kg(m)) = cfg.object_mass
        && !(m > 0.0 && m <= MAX_OBJECT_MASS_KG)
    {
        return Err(SimError::OutOfRange {
            field: "--object-mass",
            value: format!("{} kg", Short(m)),
            allowed: "(0, 1000] kg, or inf",
        });
    }
    if let Some(mu) = cfg.friction
        && !(0.0..=2.0).contains(&mu)
    {
        return Err(SimError::OutOfRange {
            field: "--friction",
            value: Short(mu).to_string(),
            allowed: "[0, 2]",
        });
    }
    if let Some(f) = cfg.latch_force_n
        && !(0.0..=MAX_LATCH_FORCE_N).contains(&f)
    {
        return Err(SimError::OutOfRange {
            field: "--latch-force",
            value: format!("{} N", Short(f)),
            allowed: "[0, 500] N",
        });
    }
    Ok(())
}
