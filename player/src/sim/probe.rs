//! `wbc probe` against MuJoCo: HRP-4 pushes a box of unknown mass and friction slowly with
//! force feedback ([`crate::probe`]), then writes a task file with what it learned.
//!
//! The scene's box gets the hidden mass and friction; the probe sees only the robot's own
//! sensors: the wrist force/torque sensors (read at the physics rate and averaged over each
//! control cycle), the joint encoders, the IMU's gyro (the base's attitude, [`super::imu`]) and
//! the foot force sensors (the ZMP). The hands' and the CoM's positions come from leg odometry:
//! the encoders' kinematics placed so that the soles are where they were put.
//!
//! The probe's model differs from `wbc play`'s in its hands and friction solver, each for a
//! measured reason (see [`probing_model`]).

use std::collections::VecDeque;
use std::time::Instant;

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use nalgebra::Vector3;
use serde::Serialize;
use wbc_compiler::balance::{Contact, ConvexPolygon, GzmpInput};
use wbc_compiler::compile::{CompileError, CompileOptions, MotionPlan, Robot, compile_spec};
use wbc_compiler::task::TaskSpec;
use wbc_compiler::trajectory::Sample;

use super::SimError;
use super::measure::{
    WristSensors, floor_contacts, floor_height, foot_wrench, gzmp_with_hands, support_polygon,
    zmp_from_sensors,
};
use super::play::PlayError;
use super::robot::SimRobot;
use super::scene::{ObjectMass, Scene, need};
use super::stand::FALLEN_WAIST_HEIGHT_M;
use crate::play::{Controller, ControllerOptions};
use crate::probe::estimate::Estimate;
use crate::probe::{Measurement, ProbeConfig, ProbeOutcome, ProbePhase, Prober};
use wbc_model::{RobotModel, RobotState};

/// How far beyond the template's contact point the object's face is placed [m]: the hands find
/// it by feel (the guarded move), not by the plan.
pub const FACE_BEYOND_CONTACT_M: f64 = 0.01;

/// Longest probe [s] (simulated).
pub const MAX_PROBE_S: f64 = 60.0;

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

/// What the probe found. Forces in newtons, masses in kilograms, times in seconds.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeReport {
    /// `learned`, `cannot_move`, `nothing_there`, `no_fit` or `fell`.
    pub outcome: &'static str,
    /// One line on what happened.
    pub message: String,
    /// Estimated mass M [kg].
    pub mass_kg: Option<f64>,
    /// Its standard error [kg].
    pub mass_sigma_kg: Option<f64>,
    /// Estimated friction coefficient μ.
    pub friction: Option<f64>,
    /// Its standard error.
    pub friction_sigma: Option<f64>,
    /// F_max = μ M g, the force that keeps the object sliding, from the fit [N].
    pub force_n: Option<f64>,
    /// Its standard error [N].
    pub force_sigma_n: Option<f64>,
    /// The force at which the object started to slide, measured on the way up [N].
    pub breakaway_force_n: Option<f64>,
    /// The largest force the hands applied (wrist sensors, cycle means) [N].
    pub max_force_n: f64,
    /// The largest force the probe would apply [N] (80 % of the legs' lean).
    pub safe_force_n: f64,
    /// Amplitude of the sliding regimes' acceleration [m/s²].
    pub acceleration_amplitude_mps2: Option<f64>,
    /// Why the slide ended before its last period, if it did (the hands' travel, their reach,
    /// the balance guard, the force limit).
    pub slide_ended_early: Option<&'static str>,
    /// Sliding samples and chunks in the fit.
    pub fit_samples: usize,
    /// Chunks in the fit (the jackknife's).
    pub fit_chunks: usize,
    /// Whether the robot fell (it must not).
    pub fell: bool,
    /// Smallest ZMP margin inside the support polygon (foot sensors) [m].
    pub zmp_margin_min_m: Option<f64>,
    /// Smallest margin of the generalized ZMP inside its region, feet and pressing hands as
    /// contacts, from the robot's estimates [m].
    pub gzmp_margin_min_m: Option<f64>,
    /// How far the probe moved the object (from the simulation, for the report) [m].
    pub object_displacement_m: f64,
    /// The whole probe, from the first approach step to standing again [s] (simulated).
    pub duration_s: f64,
    /// Its pushing part: from the first touch to letting go [s].
    pub push_s: f64,
    /// The learned fast motion, planned: its whole duration [s].
    pub fast_motion_s: Option<f64>,
    /// Its pushing part: the force ramp, the move and the release [s].
    pub fast_push_s: Option<f64>,
    /// How many times faster the fast motion is than the probe, whole and pushing parts.
    pub speedup: Option<f64>,
    /// The same for the pushing parts.
    pub push_speedup: Option<f64>,
    /// Why the learned task does not plan, if it does not.
    pub fast_motion_error: Option<String>,
    /// Simulated over wall-clock time.
    pub realtime_factor: f64,
    /// The learned task file's text (when learned).
    #[serde(skip)]
    pub task_toml: Option<String>,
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
    let robot_model = RobotModel::hrp4();
    let robot = Robot::hrp4();
    // The approach: the template's, for a negligible force, so that the CoM does not lean in
    // anticipation of a force the probe has yet to measure (a preview controller would).
    let mut approach = spec.clone();
    approach.object.force_n = Some(0.01);
    let approach = compile_spec(
        &approach,
        &setup.template_source,
        "the template task",
        &robot,
        &CompileOptions::default(),
    )
    .map_err(|e| PlayError::Incompatible(e.to_string()))?;
    let Some(MotionPlan {
        traj: plan_a,
        com_x_range: lean,
        ..
    }) = approach.motion().cloned()
    else {
        unreachable!("a push task compiles to a motion")
    };
    let dt = spec.dt_s;
    let n_approach = (spec.phases.approach_s / dt).round() as usize;
    let contact = plan_a.samples.get(n_approach).copied().ok_or_else(|| {
        PlayError::Incompatible("the template plan ends before the contact".into())
    })?;
    let zmp_x = contact.zmp.reference[0];

    // The scene with the hidden object.
    let mut loaded = super::load::load_bundled(setup.scene.asset())?;
    probing_model(&mut loaded);
    let mut sc =
        super::scene::prepare_loaded(loaded, spec, setup.scene, setup.object_mass, setup.friction)?;
    if let Some(o) = sc.object.as_mut() {
        o.start.x += FACE_BEYOND_CONTACT_M;
        sc.model.body_pos_mut()[o.body][0] += FACE_BEYOND_CONTACT_M;
    }
    let model = &sc.model;
    let physics_dt = model.ffi().opt.timestep;
    let substeps = (dt / physics_dt).round().max(1.0) as usize;
    let sim_robot = SimRobot::resolve(model)?;
    let mut qpos_adr = Vec::new();
    let mut act_of = Vec::new();
    for j in &robot_model.joints {
        let id = need(model, MjtObjBase::mjOBJ_JOINT, "joint", &j.name)?;
        qpos_adr.push(model.jnt_qposadr()[id] as usize);
        act_of.push(model.name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &j.name));
    }
    let mut data = model.make_data();
    super::scene::reset(model, &mut data, spec, sc.object.as_ref())?;
    let floor_z = floor_height(&data, &sim_robot);
    let mut attitude = super::imu::Attitude::new(model, &data, sim_robot.waist_body)?;
    let key = robot_model
        .keyframe(&spec.initial_key)
        .ok_or_else(|| PlayError::Incompatible("no key frame".into()))?;
    let start = RobotState::from_qpos(&robot_model, &key.qpos)
        .ok_or_else(|| PlayError::Incompatible("key frame size".into()))?;
    // The probe computes the hands' positions itself: no acceleration control, no Eq. (70)
    // limit (its speeds are lower), no force lead (it closes the loop on the measured force).
    let mut controller = Controller::new(
        robot_model.clone(),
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
    let wrist = WristSensors::resolve(model);
    let gravity = Vector3::from(model.ffi().opt.gravity).norm();
    let weight = model.body_subtreemass()[sim_robot.waist_body] * gravity;

    let active: Vec<usize> = (0..2).filter(|&i| contact.hands[i].active).collect();
    let mut cfg = ProbeConfig::new(robot_model.mass, spec.hands.height_m, lean.1 - zmp_x);
    cfg.hand_mass_kg = active.iter().map(|&i| wrist.hand_mass_kg(i)).sum();
    let mut prober = Prober::new(cfg);
    let mut encoders = vec![0.0; robot_model.nq()];
    let mut polygon = ConvexPolygon::default();
    let mut gzmp_contacts: Vec<Contact> = Vec::with_capacity(12);
    // The CoM's second difference over 2 × 25 ms, for the GZMP.
    let lag = (0.025 / dt).round().max(1.0) as usize;
    let mut com_hist: VecDeque<Vector3<f64>> = VecDeque::with_capacity(2 * lag + 2);
    let mut zmp_min: Option<f64> = None;
    let mut gzmp_min: Option<f64> = None;
    let mut fall: Option<String> = None;
    let mut max_force: f64 = 0.0;
    let mut touched_at: Option<f64> = None;
    let mut last_limits = (0usize, 0usize);
    let mut released_at: Option<f64> = None;
    let wall = Instant::now();
    let mut now = plan_a.samples[0];
    let mut k = 0usize;
    let mut t = 0.0;
    // The force averaged over the last cycle, which ended at t.
    let mut force_x = 0.0;
    while t < MAX_PROBE_S && prober.phase() != ProbePhase::Done {
        // What the robot measures at t: encoders, the attitude, the foot and wrist sensors.
        for (e, &a) in encoders.iter_mut().zip(&qpos_adr) {
            *e = data.qpos()[a];
        }
        controller.set_base_rotation_estimate(Some(attitude.base_rot()));
        let odo = controller.measure(&encoders);
        let contacts = floor_contacts(&data, &sim_robot);
        let support: f64 = sim_robot
            .feet
            .iter()
            .map(|f| foot_wrench(&data, f).force.z)
            .sum();
        let mut zmp_margin = None;
        let mut gzmp_margin = None;
        com_hist.push_back(odo.com_from_feet);
        if com_hist.len() > 2 * lag + 1 {
            com_hist.pop_front();
        }
        if support >= 0.1 * weight
            && let Ok(z) = zmp_from_sensors(&data, &sim_robot)
            && support_polygon(&data, &sim_robot, contacts.feet, &mut polygon).is_ok()
        {
            let m = polygon.signed_distance(&z);
            zmp_margin = Some(m);
            zmp_min = Some(zmp_min.map_or(m, |w: f64| w.min(m)));
            // The GZMP with the hands as contacts while they press on the object.
            if com_hist.len() == 2 * lag + 1 && force_x > 1.0 {
                let tl = lag as f64 * dt;
                let acc = (com_hist[2 * lag] - 2.0 * com_hist[lag] + com_hist[0]) / (tl * tl);
                let input = GzmpInput {
                    mass: robot_model.mass,
                    p_g: odo.com_from_feet,
                    p_g_ddot: acc,
                    l_dot_g: Vector3::zeros(),
                    gravity,
                };
                let hands = active
                    .iter()
                    .map(|&i| (odo.hands_from_feet[i], Vector3::new(-1.0, 0.0, 0.0)));
                if let Some(a) =
                    gzmp_with_hands(&mut gzmp_contacts, &polygon, floor_z, hands, &input)
                    && a.margin.is_finite()
                {
                    gzmp_margin = Some(a.margin);
                    gzmp_min = Some(gzmp_min.map_or(a.margin, |w: f64| w.min(a.margin)));
                }
            }
        }
        // Falls end the probe at once.
        let waist = Vector3::from(data.xpos()[sim_robot.waist_body]);
        if !waist.iter().all(|x| x.is_finite()) {
            return Err(SimError::Diverged { time_s: t }.into());
        }
        if let Some(body) = contacts.other_body {
            let name = model
                .id_to_name(MjtObjBase::mjOBJ_BODY, body)
                .unwrap_or("?");
            fall = Some(format!("body '{name}' touched the floor at {t:.2} s"));
            break;
        } else if waist.z - floor_z < FALLEN_WAIST_HEIGHT_M {
            fall = Some(format!(
                "the waist came below {FALLEN_WAIST_HEIGHT_M} m at {t:.2} s"
            ));
            break;
        }

        // The next references: the plan's approach, then the probe's.
        let next = if k < n_approach {
            plan_a.samples[k + 1]
        } else {
            let hand_x = active
                .iter()
                .map(|&i| odo.hands_from_feet[i].x)
                .sum::<f64>()
                / active.len().max(1) as f64;
            let m = Measurement {
                t,
                hand_x,
                force_x,
                zmp_margin,
                gzmp_margin,
                joints_at_limit: last_limits.0,
                out_of_reach: last_limits.1,
            };
            let cmd = prober.step(&m, dt);
            let mut s: Sample = contact;
            s.t = t + dt;
            s.com.pos[0] = zmp_x + cmd.com_dx;
            s.com.vel = [cmd.com_vx, 0.0, 0.0];
            s.com.acc = [0.0; 3];
            for &i in &active {
                s.hands[i].pos[0] = contact.hands[i].pos[0] + cmd.hand_dx;
                s.hands[i].vel = [0.0; 3];
                s.hands[i].acc = [0.0; 3];
            }
            s.force.planned = 0.0;
            s.force.reference = 0.0;
            s
        };
        let rep = controller.step(&now, &next, &encoders, dt)?;
        last_limits = (rep.rmc.clamped, rep.rmc.unreachable);
        for (j, jt) in robot_model.joints.iter().enumerate() {
            if let Some(a) = act_of[j] {
                let q = controller.state().q[j];
                data.ctrl_mut()[a] = if q.is_finite() {
                    q.clamp(jt.lower, jt.upper)
                } else {
                    encoders[j]
                };
            }
        }
        // The wrist sensors at the physics rate, averaged over the cycle (a 1 kHz F/T sensor
        // read by a 200 Hz controller): the contact's chatter averages out.
        force_x = 0.0;
        for _ in 0..substeps {
            data.step();
            attitude.update(&data, physics_dt);
            let f = wrist.forces(&data);
            force_x += active.iter().map(|&i| f[i].x).sum::<f64>() / substeps as f64;
        }
        t = next.t;
        max_force = max_force.max(force_x);
        match prober.phase() {
            ProbePhase::Load if touched_at.is_none() => touched_at = Some(t),
            ProbePhase::Return if released_at.is_none() => released_at = Some(t),
            _ => {}
        }
        progress(
            t,
            if k < n_approach {
                "approach"
            } else {
                prober.phase().name()
            },
        );
        now = next;
        k += 1;
    }
    let elapsed = wall.elapsed().as_secs_f64();
    let displacement = sc
        .object
        .as_ref()
        .map_or(0.0, |o| data.xpos()[o.body][0] - o.start.x);
    let push_s = match (touched_at, released_at) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    let mut report = ProbeReport {
        outcome: "no_fit",
        message: String::new(),
        mass_kg: None,
        mass_sigma_kg: None,
        friction: None,
        friction_sigma: None,
        force_n: None,
        force_sigma_n: None,
        breakaway_force_n: None,
        max_force_n: max_force,
        safe_force_n: cfg.max_force_n,
        acceleration_amplitude_mps2: (prober.acceleration() > 0.0).then_some(prober.acceleration()),
        slide_ended_early: prober.stop_reason(),
        fit_samples: 0,
        fit_chunks: 0,
        fell: fall.is_some(),
        zmp_margin_min_m: zmp_min,
        gzmp_margin_min_m: gzmp_min,
        object_displacement_m: displacement,
        duration_s: t,
        push_s,
        fast_motion_s: None,
        fast_push_s: None,
        speedup: None,
        push_speedup: None,
        fast_motion_error: None,
        realtime_factor: t / elapsed.max(1e-9),
        task_toml: None,
    };
    if let Some(f) = fall {
        report.outcome = "fell";
        report.message = format!("the robot fell: {f}; no task written");
        return Ok(report);
    }
    match prober.outcome() {
        Some(ProbeOutcome::Learned {
            breakaway_force_n,
            estimate: e,
            ..
        }) => {
            report.outcome = "learned";
            report.mass_kg = Some(e.mass_kg);
            report.mass_sigma_kg = Some(e.mass_sigma_kg);
            report.friction = Some(e.friction);
            report.friction_sigma = Some(e.friction_sigma);
            report.force_n = Some(e.friction_force_n);
            report.force_sigma_n = Some(e.friction_force_sigma_n);
            report.breakaway_force_n = Some(breakaway_force_n);
            report.fit_samples = e.samples;
            report.fit_chunks = e.chunks;
            report.message = format!(
                "M = {:.2} ± {:.2} kg, μ = {:.3} ± {:.3}, F_max = {:.2} ± {:.2} N (it broke \
                 away at {breakaway_force_n:.1} N)",
                e.mass_kg,
                e.mass_sigma_kg,
                e.friction,
                e.friction_sigma,
                e.friction_force_n,
                e.friction_force_sigma_n
            );
            let (text, learned) = learned_task(setup, &e, breakaway_force_n, &prober, &report)?;
            // The fast motion, planned as `wbc compile` would.
            let fast = compile_spec(
                &learned,
                &text,
                "the learned task",
                &robot,
                &CompileOptions::default(),
            );
            match fast.as_ref().map(|c| c.motion().map(|m| &m.traj)) {
                Ok(Some(p)) => {
                    let ph = &learned.phases;
                    let fast = p.samples.last().map_or(0.0, |s| s.t);
                    let fast_push = learned.object.t_max_s + ph.move_s + ph.release_s;
                    report.fast_motion_s = Some(fast);
                    report.fast_push_s = Some(fast_push);
                    report.speedup = (fast > 0.0).then(|| report.duration_s / fast);
                    report.push_speedup = (fast_push > 0.0).then(|| push_s / fast_push);
                }
                Ok(None) => {}
                Err(CompileError::Plan { source, .. }) => {
                    report.fast_motion_error = Some(source.to_string())
                }
                Err(err) => report.fast_motion_error = Some(err.to_string()),
            }
            report.task_toml = Some(text);
        }
        Some(ProbeOutcome::CannotMove { max_force_n }) => {
            report.outcome = "cannot_move";
            report.message = format!(
                "the object did not move up to {max_force_n:.1} N, the largest force the robot \
                 can balance here (safe limit {:.1} N): it is fixed or too heavy; no task written",
                cfg.max_force_n
            );
        }
        Some(ProbeOutcome::NothingThere) => {
            report.outcome = "nothing_there";
            report.message =
                "the hands felt nothing within 8 cm of the planned contact; no task written".into();
        }
        Some(ProbeOutcome::NoFit {
            breakaway_force_n,
            reason,
        }) => {
            report.breakaway_force_n = Some(breakaway_force_n);
            report.message = format!(
                "the object slid at {breakaway_force_n:.1} N, but its mass and friction could not \
                 be separated: {reason}; no task written"
            );
        }
        None => {
            report.message =
                format!("the probe did not finish within {MAX_PROBE_S} s; no task written");
        }
    }
    Ok(report)
}

/// The learned task: the template with the measured object, and a comment block saying how
/// it was measured. Returns the text and the task it parses to.
fn learned_task(
    setup: &ProbeSetup,
    e: &Estimate,
    f_break: f64,
    prober: &Prober,
    report: &ProbeReport,
) -> Result<(String, TaskSpec), PlayError> {
    let mut doc: toml::Table = setup
        .template_source
        .parse()
        .map_err(|e| PlayError::Incompatible(format!("the template task: {e}")))?;
    let name = format!("learned_{}", setup.template.name);
    doc.insert("name".into(), toml::Value::String(name));
    // The robot is the bundled one (the probe ran it); a path would be relative to the template.
    doc.remove("model");
    let object = doc
        .entry("object")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(o) = object {
        let round = |x: f64, d: i32| (x * 10f64.powi(d)).round() / 10f64.powi(d);
        o.insert("mass_kg".into(), toml::Value::Float(round(e.mass_kg, 3)));
        o.insert("friction".into(), toml::Value::Float(round(e.friction, 4)));
        o.insert(
            "force_n".into(),
            toml::Value::Float(round(e.friction_force_n, 2)),
        );
    }
    let body = toml::to_string(&doc).map_err(|e| PlayError::Incompatible(e.to_string()))?;
    let c = prober.config();
    let header = format!(
        "# Learned by `wbc probe` (scene {scene}) with the robot's own sensors: wrist force/torque\n\
         # sensors, joint encoders, IMU gyro, foot force sensors.\n\
         # 1. A guarded move found the object; the push force then rose at {rate} N/s (an\n\
         #    admittance), the CoM leaning z_hand F / (m g) to balance the measured force.\n\
         # 2. The object broke away at {f_break:.2} N (largest force {f_peak:.2} N, safe limit\n\
         #    {safe:.1} N).\n\
         # 3. The hands pushed it at {v:.3} m/s, then with an acceleration a0 sin(2 pi t / {p} s),\n\
         #    a0 = {a0:.2} m/s^2, for {n} periods. F = mu M g + M a (thesis Eq. 63), integrated\n\
         #    twice, was fitted over {samples} samples in {chunks} chunks; +- is one standard\n\
         #    error (leave-one-chunk-out jackknife):\n\
         #      M     = {m:.3} +- {sm:.3} kg\n\
         #      mu    = {mu:.4} +- {smu:.4}\n\
         #      F_max = mu M g = {f:.2} +- {sf:.2} N\n\
         # The probe took {dur:.1} s ({push:.1} s pushing). Geometry and timing are those of task\n\
         # '{tpl}'.\n",
        scene = setup.scene.name(),
        rate = c.force_rate_n_per_s,
        f_peak = report.max_force_n,
        safe = c.max_force_n,
        v = c.slide_speed_mps,
        p = c.period_s,
        a0 = prober.acceleration(),
        n = c.periods,
        samples = e.samples,
        chunks = e.chunks,
        m = e.mass_kg,
        sm = e.mass_sigma_kg,
        mu = e.friction,
        smu = e.friction_sigma,
        f = e.friction_force_n,
        sf = e.friction_force_sigma_n,
        dur = report.duration_s,
        push = report.push_s,
        tpl = setup.template.name,
    );
    let full = format!("{header}{body}");
    // The file must be a valid task.
    let spec = TaskSpec::from_toml(&full, "the learned task")
        .map_err(|e| PlayError::Incompatible(format!("the learned task does not parse: {e}")))?;
    Ok((full, spec))
}
