//! `wbc probe` on any [`Plant`]: the template's approach planned for no force, then the
//! probe's phases through the play loop, then the report and, when something was learned, the
//! task file for the fast motion.

use std::time::Instant;

use wbc_compiler::compile::{CompileError, CompileOptions, Robot, compile_spec};
use wbc_compiler::trajectory::Sample;
use wbc_model::RobotState;

use super::references::{MAX_PROBE_S, ProbeReferences};
use super::report::{ProbeReport, learned_task};
use super::task::{ProbeError, ProbeTask};
use super::{ProbeConfig, ProbeOutcome, Prober};
use crate::control::{Controller, ControllerOptions};
use crate::plant::{Plant, Sensors};
use crate::runtime::{self, Cycle, Observer, RunError, RunOptions, fall::Fall};

/// Sees nothing: the probe's references do their own bookkeeping.
struct Quiet;

impl Observer for Quiet {
    fn cycle(&mut self, _: &dyn Sensors, _: &Cycle, _: Option<&Fall>) -> Result<(), RunError> {
        Ok(())
    }
}

/// The template's approach, planned for a negligible force so that the CoM does not lean in
/// anticipation of a force the probe has yet to measure (a preview controller would): its
/// samples up to the contact, and the CoM lean range the legs allow.
fn approach(task: &ProbeTask, robot: &Robot) -> Result<(Vec<Sample>, (f64, f64)), ProbeError> {
    let spec = &task.template;
    let mut approach = spec.clone();
    approach.object.force_n = Some(0.01);
    let c = compile_spec(
        &approach,
        &task.template_source,
        "the template task",
        robot,
        &CompileOptions::default(),
        None,
    )
    .map_err(|e| ProbeError::Task(e.to_string()))?;
    let m = c.motion().expect("a push task compiles to a motion");
    let n_approach = (spec.phases.approach_s / spec.dt_s).round() as usize;
    if m.traj.samples.len() <= n_approach {
        return Err(ProbeError::Task(
            "the template plan ends before the contact".into(),
        ));
    }
    Ok((m.traj.samples[..=n_approach].to_vec(), m.com_x_range))
}

/// Runs the probe on `plant` (reset to the template's key frame, the object in place).
/// `progress` gets (simulated time, phase name) after every cycle.
pub fn probe(
    plant: &mut dyn Plant,
    task: &ProbeTask,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<ProbeReport, ProbeError> {
    let spec = &task.template;
    let robot = Robot::hrp4();
    let (samples, lean) = approach(task, &robot)?;
    let contact = *samples.last().expect("at least the contact");
    let key = robot
        .model
        .keyframe(&spec.initial_key)
        .ok_or_else(|| ProbeError::Task(format!("no key frame '{}'", spec.initial_key)))?;
    let start = RobotState::from_qpos(&robot.model, &key.qpos)
        .ok_or_else(|| ProbeError::Task("key frame size".into()))?;
    // The probe computes the hands' positions itself: no acceleration control, no Eq. (70)
    // limit (its speeds are lower), no force lead (it closes the loop on the measured force).
    let mut controller = Controller::new(
        robot.model.clone(),
        spec,
        start,
        None,
        ControllerOptions {
            speed_limit: false,
            hand_acceleration_control: false,
            force_lead: false,
            ..ControllerOptions::default()
        },
    )?;
    let active: Vec<usize> = (0..2).filter(|&i| contact.hands[i].active).collect();
    let mass = robot.model.mass;
    let mut cfg = ProbeConfig::new(mass, spec.hands.height_m, lean.1 - contact.zmp.reference[0]);
    cfg.hand_mass_kg = active.iter().map(|&i| plant.hand_masses()[i]).sum();
    let mut refs = ProbeReferences::new(
        Prober::new(cfg),
        (&samples, spec.dt_s),
        active,
        (mass, robot.model.nq()),
        progress,
    );
    let wall = Instant::now();
    // The probe guards its balance itself, phase by phase.
    let opts = RunOptions {
        stop_on_fall: true,
        grasp_on_contact: false,
        guard: None,
        sign: 1.0,
    };
    let run = runtime::run(plant, &mut controller, &mut refs, &mut Quiet, &opts)?;
    let elapsed = wall.elapsed().as_secs_f64();
    let displacement = plant
        .truth()
        .and_then(|t| t.object)
        .map_or(0.0, |o| o.displacement);
    let mut report = ProbeReport::new(&refs.prober, &refs.stats, run.fall.as_ref(), displacement);
    report.realtime_factor = refs.stats.t / elapsed.max(1e-9);
    if let Some(ProbeOutcome::Learned {
        breakaway_force_n,
        estimate,
        ..
    }) = refs.prober.outcome()
        && run.fall.is_none()
    {
        let (text, learned) =
            learned_task(task, &estimate, breakaway_force_n, &refs.prober, &report)?;
        // The fast motion, planned as `wbc compile` would.
        let fast = compile_spec(
            &learned,
            &text,
            "the learned task",
            &robot,
            &CompileOptions::default(),
            Some(&crate::contract::ControllerVerifier::default()),
        );
        match fast.as_ref().map(|c| c.motion().map(|m| &m.traj)) {
            Ok(Some(p)) => report.fast_motion(&learned, p),
            Ok(None) => {}
            Err(CompileError::Plan { error, .. }) => {
                report.fast_motion_error = Some(error.to_string())
            }
            Err(err) => report.fast_motion_error = Some(err.to_string()),
        }
        report.task_toml = Some(text);
    }
    if refs.prober.outcome().is_none() && run.fall.is_none() {
        report.message =
            format!("the probe did not finish within {MAX_PROBE_S} s; no task written");
    }
    Ok(report)
}
