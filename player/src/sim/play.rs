//! `wbc play`: a compiled plan streamed through the controller ([`crate::play`]) against HRP-4
//! in MuJoCo, with the object of the chosen scene; every cycle logged.
//!
//! Each control period (the plan's dt): the encoders are read, the controller computes the
//! joint targets, they are clamped to the joint ranges (and counted) and sent to the position
//! servos, and the physics steps at its own time step until the next period. The controller
//! never sees the simulation's state other than the encoders.

use std::time::Instant;

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use nalgebra::Vector3;
use serde::Serialize;
use wbc_compiler::balance::{Contact, ConvexPolygon, GzmpInput};
use wbc_compiler::mcap_io::JsonMcap;
use wbc_compiler::stream::{ReferenceStream, StreamError};
use wbc_compiler::task::TaskSpec;

use super::SimError;
use super::measure::{
    WristSensors, floor_contacts, floor_height, gzmp_with_hands, support_force, support_polygon,
    zmp_from_sensors,
};
use super::robot::SimRobot;
use super::scene::{LATCH_DECAY_M, LATCH_FORCE_N, MAX_OBJECT_MASS_KG, SceneSetup, need};
pub use super::scene::{ObjectMass, Scene};
use super::stand::FALLEN_WAIST_HEIGHT_M;
use crate::play::{ControlError, Controller, ControllerOptions};
use wbc_model::assets;
use wbc_model::{RobotModel, RobotState};

/// Name of the log's last metadata record: the play's summary, field by field (JSON values).
pub const SUMMARY_METADATA: &str = "wbc.play.summary";

/// Within this distance of the support polygon's edge the ZMP is "at the edge" [m].
pub const ZMP_EDGE_M: f64 = 0.002;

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
    /// Render the run (video frames, storyboard); `None`: no rendering at all.
    pub record: Option<super::record::RecordOptions>,
}

/// What happened. Lengths in metres, forces in newtons, times in seconds.
#[derive(Debug, Clone, Serialize)]
pub struct PlaySummary {
    /// The task played.
    pub task: String,
    /// The scene.
    pub scene: &'static str,
    /// The box's mass [kg] (`null`: fixed to the floor; absent in scenes with no box).
    pub object_mass_kg: Option<f64>,
    /// Box–floor friction coefficient.
    pub friction: Option<f64>,
    /// Whether the hand-speed limit of Eq. (70) was on.
    pub speed_limit: bool,
    /// A body other than the feet touched the floor, or the waist came below 0.5 m.
    pub fell: bool,
    /// Why, when it fell.
    pub fall_reason: Option<String>,
    /// When [s].
    pub fall_time_s: Option<f64>,
    /// How far the object moved [m]: the box along x, or the door's handle.
    pub object_displacement_m: f64,
    /// Smallest distance of the measured ZMP (foot force sensors) inside the support polygon
    /// of the feet on the floor [m]; negative: it left it.
    pub zmp_margin_min_m: Option<f64>,
    /// When [s].
    pub zmp_margin_min_at_s: Option<f64>,
    /// Smallest signed margin of the generalized ZMP (Harada et al. 2006) inside its region,
    /// with the soles and the hands touching the object as contacts [m] (L̇_G taken as 0).
    /// Computed when the play is logged (`--log`), `null` otherwise.
    pub gzmp_margin_min_m: Option<f64>,
    /// Time the ZMP spent within 2 mm of the support polygon's edge, where a foot starts to
    /// roll about its toe or heel [s].
    pub zmp_at_edge_s: f64,
    /// Largest force of the active hands together on the object along the task direction
    /// (push: +x, pull: −x), from the wrist force sensors [N].
    pub hand_force_peak_n: f64,
    /// Largest force through the measuring box's sensor (force_sensor scene) [N].
    pub sensor_force_peak_n: Option<f64>,
    /// First time the sensor force reached the task's breakaway force [s].
    pub sensor_force_reached_at_s: Option<f64>,
    /// The door's largest opening angle (fridge) [deg].
    pub door_angle_deg: Option<f64>,
    /// When the door passed 30° [s].
    pub door_open_30deg_at_s: Option<f64>,
    /// Largest commanded hand acceleration along x [m/s²] while on the object.
    pub hand_cmd_acc_peak_mps2: f64,
    /// Largest measured hand acceleration along x (encoder kinematics, 25 ms average) [m/s²].
    pub hand_acc_peak_mps2: f64,
    /// The hands' compliance along x used for the force lead (right, left) [mm/N].
    pub hand_compliance_mm_per_n: [f64; 2],
    /// Cycles in which Eq. (70) limited a hand.
    pub speed_limited_cycles: u64,
    /// Joint targets clamped to a joint's range before sending (the controller's own clamps
    /// at position and velocity limits are in `rmc_clamped`).
    pub joint_limit_clamps: u64,
    /// The joints that were clamped before sending.
    pub clamped_joints: Vec<String>,
    /// Joint clamps inside the RMC (position or velocity limit), summed over cycles.
    pub rmc_clamped: u64,
    /// Cycles with a limb target out of reach.
    pub unreachable_cycles: u64,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Control cycles run.
    pub cycles: u64,
    /// Control period [s].
    pub dt_s: f64,
    /// Physics time step [s].
    pub physics_dt_s: f64,
    /// Simulated over wall-clock time.
    pub realtime_factor: f64,
    /// Controller compute time per cycle: median, 99th percentile, largest [µs].
    pub controller_us_p50: f64,
    /// 99th percentile [µs].
    pub controller_us_p99: f64,
    /// Largest [µs].
    pub controller_us_max: f64,
}

/// A played plan: its summary and, when asked for, the log's bytes (an MCAP file).
pub struct Played {
    /// The summary.
    pub summary: PlaySummary,
    /// What the recording produced, when recording.
    pub record: Option<super::record::RecordReport>,
    /// The log.
    pub log: Option<Vec<u8>>,
}

/// Why `play` stopped.
#[derive(Debug, thiserror::Error)]
pub enum PlayError {
    /// The scene or an argument.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Rendering or writing the recording.
    #[error(transparent)]
    Render(#[from] super::render::RenderError),
    /// The reference file.
    #[error(transparent)]
    Stream(#[from] StreamError),
    /// The controller.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// A reference that this robot or scene cannot play.
    #[error("{0}")]
    Incompatible(String),
    /// Writing the log.
    #[error("log: {0}")]
    Log(String),
}

const LOG_CHANNELS: &[(&str, &str, &str)] = &[
    (
        "/play/joints",
        "wbc.PlayJoints",
        r#"{"type":"object","title":"joint targets sent and angles measured, in model order [rad]","properties":{"target":{"type":"array","items":{"type":"number"}},"measured":{"type":"array","items":{"type":"number"}}}}"#,
    ),
    (
        "/play/com",
        "wbc.PlayCom",
        r#"{"type":"object","title":"CoM [m]","properties":{"reference":{"type":"array","items":{"type":"number"}},"controller":{"type":"array","items":{"type":"number"},"description":"of the commanded configuration"},"actual":{"type":"array","items":{"type":"number"},"description":"in the simulation"}}}"#,
    ),
    (
        "/play/zmp",
        "wbc.PlayZmp",
        r#"{"type":"object","title":"ZMP from the foot force sensors","properties":{"measured":{"type":"array","items":{"type":"number"},"description":"(x, y) [m]"},"margin":{"type":"number","description":"signed distance inside the support polygon [m]"},"support_n":{"type":"number","description":"vertical force on the feet [N]"}}}"#,
    ),
    (
        "/play/hands",
        "wbc.PlayHands",
        r#"{"type":"object","title":"hands (right, left)","properties":{"command":{"type":"array","description":"commanded positions [m]"},"actual":{"type":"array","description":"positions in the simulation [m]"},"force":{"type":"array","description":"force on the object from the wrist sensors [N]"},"cmd_vel_x":{"type":"array","description":"[m/s]"},"cmd_acc_x":{"type":"array","description":"[m/s^2]"},"acc_x":{"type":"array","description":"measured (encoders) [m/s^2]"},"limited":{"type":"array","description":"Eq. (70) active"}}}"#,
    ),
    (
        "/play/object",
        "wbc.PlayObject",
        r#"{"type":"object","title":"the object","properties":{"pos":{"type":"array","items":{"type":"number"},"description":"[m]"},"displacement":{"type":"number","description":"[m]"},"door_angle_deg":{"type":"number","description":"[deg]"},"sensor_force_n":{"type":"number","description":"force into the box through its sensor [N]"}}}"#,
    ),
    (
        "/play/gzmp",
        "wbc.PlayGzmp",
        r#"{"type":"object","title":"generalized ZMP (Harada et al. 2006) of the simulated motion, feet and touching hands as contacts","properties":{"gzmp":{"type":"array","items":{"type":"number"},"description":"(x, y) on the floor [m]"},"margin":{"type":"number","description":"signed distance inside the GZMP region [m]"},"balanced":{"type":"boolean"},"hands":{"type":"integer","description":"hand contacts counted"}}}"#,
    ),
    (
        "/play/state",
        "wbc.PlayState",
        r#"{"type":"object","title":"the simulation's generalized positions (MuJoCo qpos: robot base, joints, the object's joints), for wbc render","properties":{"qpos":{"type":"array","items":{"type":"number"}}}}"#,
    ),
    (
        "/play/timing",
        "wbc.PlayTiming",
        r#"{"type":"object","title":"controller compute time","properties":{"controller_us":{"type":"number","description":"[us]"},"rmc_clamped":{"type":"integer"},"unreachable":{"type":"integer"}}}"#,
    ),
];

#[derive(Serialize)]
struct LogJoints<'a> {
    target: &'a [f64],
    measured: &'a [f64],
}
#[derive(Serialize)]
struct LogCom {
    reference: [f64; 3],
    controller: [f64; 3],
    actual: [f64; 3],
}
#[derive(Serialize)]
struct LogZmp {
    measured: Option<[f64; 2]>,
    margin: Option<f64>,
    support_n: f64,
}
#[derive(Serialize)]
struct LogHands {
    command: [[f64; 3]; 2],
    actual: [[f64; 3]; 2],
    force: [[f64; 3]; 2],
    cmd_vel_x: [f64; 2],
    cmd_acc_x: [f64; 2],
    acc_x: [f64; 2],
    limited: [bool; 2],
}
#[derive(Serialize)]
struct LogObject {
    pos: [f64; 3],
    displacement: f64,
    door_angle_deg: Option<f64>,
    sensor_force_n: Option<f64>,
}
#[derive(Serialize)]
struct LogGzmp {
    gzmp: Option<[f64; 2]>,
    margin: Option<f64>,
    balanced: Option<bool>,
    hands: usize,
}
#[derive(Serialize)]
struct LogState<'a> {
    qpos: &'a [f64],
}
#[derive(Serialize)]
struct LogTiming {
    controller_us: f64,
    rmc_clamped: usize,
    unreachable: usize,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Plays the plan in `stream` against the scene of `cfg`. `progress` is called after every
/// cycle with (simulated time, duration) [s].
pub fn play(
    stream: &mut ReferenceStream,
    cfg: &PlayConfig,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Played, PlayError> {
    let meta = stream.metadata().clone();
    let source = meta.get("task_source").cloned().unwrap_or_default();
    let spec = TaskSpec::from_toml(&source, "the reference's task_source")
        .map_err(|e| PlayError::Incompatible(e.to_string()))?;
    let hrp4_sha = wbc_compiler::mcap_io::sha256_hex(assets::HRP4.text.as_bytes());
    let file_sha = meta.get("model_sha256").cloned().unwrap_or_default();
    if file_sha != hrp4_sha {
        return Err(PlayError::Incompatible(format!(
            "the reference was compiled for robot model '{}' (sha256 {}), not the bundled HRP-4 \
             (sha256 {hrp4_sha}); recompile it with this wbc",
            meta.get("model_name").map_or("?", String::as_str),
            if file_sha.is_empty() {
                "none"
            } else {
                &file_sha[..file_sha.len().min(12)]
            },
        )));
    }
    if let Some(ObjectMass::Kg(m)) = cfg.object_mass
        && !(m > 0.0 && m <= MAX_OBJECT_MASS_KG)
    {
        return Err(SimError::OutOfRange {
            field: "--object-mass",
            value: format!("{m} kg"),
            allowed: "(0, 1000] kg, or inf",
        }
        .into());
    }
    if let Some(mu) = cfg.friction
        && !(0.0..=2.0).contains(&mu)
    {
        return Err(SimError::OutOfRange {
            field: "--friction",
            value: format!("{mu}"),
            allowed: "[0, 2]",
        }
        .into());
    }
    let scene = cfg.scene.unwrap_or_else(|| Scene::for_task(&spec));
    // The scene, its object placed where the task plans the contact.
    let setup = super::scene::prepare(&spec, scene, cfg.object_mass, cfg.friction)?;
    let from_left = setup.camera_from_left(&spec);
    let SceneSetup {
        mut model,
        object,
        object_mass,
        friction,
        hinge_radius,
        door_opening,
        ..
    } = setup;
    let physics_dt = model.ffi().opt.timestep;
    let dt = stream.dt();
    let substeps = (dt / physics_dt).round();
    if !(substeps >= 1.0 && (substeps * physics_dt - dt).abs() < 1e-9 && dt <= 0.05) {
        return Err(PlayError::Incompatible(format!(
            "dt_s = {dt} s: the control period must be a multiple of the physics step {physics_dt} s, at most 0.05 s"
        )));
    }
    let substeps = substeps as usize;

    // The robot, as the controller knows it, and its joints in the simulation.
    let robot_model = RobotModel::hrp4();
    let sim_robot = SimRobot::resolve(&model)?;
    let mut qpos_adr = Vec::with_capacity(robot_model.nq());
    let mut act_of = Vec::with_capacity(robot_model.nq());
    for j in &robot_model.joints {
        let id = need(&model, MjtObjBase::mjOBJ_JOINT, "joint", &j.name)?;
        qpos_adr.push(model.jnt_qposadr()[id] as usize);
        act_of.push(model.name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &j.name));
    }
    let key = robot_model
        .keyframe(&spec.initial_key)
        .ok_or_else(|| PlayError::Incompatible(format!("no key frame '{}'", spec.initial_key)))?;
    let start = RobotState::from_qpos(&robot_model, &key.qpos)
        .ok_or_else(|| PlayError::Incompatible("key frame size".into()))?;
    if let Some(r) = &cfg.record {
        super::render::prepare_model(&mut model, &r.picture)?;
    }
    let mut data = model.make_data();
    super::scene::reset(&model, &mut data, &spec, object.as_ref())?;
    data.forward();
    let floor_z = floor_height(&data, &sim_robot);

    let mut controller = Controller::new(
        robot_model.clone(),
        &spec,
        start,
        meta.get("hand_goal_x_m").and_then(|v| v.parse().ok()),
        cfg.controller,
    )?;
    let hand_sites = ["r_hand", "l_hand"].map(|n| model.name_to_id(MjtObjBase::mjOBJ_SITE, n));
    let wrist = WristSensors::resolve(&model);
    let gravity = Vector3::from(model.ffi().opt.gravity);

    let mut log = if cfg.log {
        let mut m = meta.clone();
        m.insert("play_scene".into(), scene.name().into());
        m.insert(
            "play_speed_limit".into(),
            cfg.controller.speed_limit.to_string(),
        );
        m.insert(
            "play_object_mass_kg".into(),
            match cfg.object_mass {
                Some(ObjectMass::Fixed) => "inf".into(),
                _ => format!("{}", object_mass.unwrap_or(spec.object.mass_kg)),
            },
        );
        m.insert(
            "play_friction".into(),
            format!("{}", friction.unwrap_or(spec.object.friction)),
        );
        m.insert("play_physics_dt_s".into(), format!("{physics_dt}"));
        Some(JsonMcap::new(LOG_CHANNELS, "wbc.play", m).map_err(PlayError::Log)?)
    } else {
        None
    };

    let nq = robot_model.nq();
    let mut encoders = vec![0.0; nq];
    let mut target = vec![0.0; nq];
    let mut clamped_joint = vec![false; nq];
    let mut times_us: Vec<f64> = Vec::with_capacity(stream.expected_samples() as usize);
    let mut polygon = ConvexPolygon::default();
    let weight = model.body_subtreemass()[0] * gravity.norm();
    let sign = spec.kind.sign();
    let breakaway = spec.object.breakaway_force();

    let mut s = Summary::default();
    let mut hand_x_hist: [std::collections::VecDeque<f64>; 2] = Default::default();
    let mut hooked = false;
    // Second differences (measured hand and CoM accelerations) span 2 × 25 ms.
    let lag = (0.025 / dt).round().max(1.0) as usize;
    let mut com_hist: std::collections::VecDeque<Vector3<f64>> = Default::default();
    let mut gzmp_contacts: Vec<Contact> = Vec::with_capacity(12);
    let robot_mass = robot_model.mass;
    let mut lead_set = false;
    let duration = stream.duration();
    // The recorder first: a missing EGL device or a bad output fails before anything runs.
    let mut recorder = match &cfg.record {
        Some(r) => {
            let phases: Vec<(String, f64, f64)> = stream
                .phases()
                .iter()
                .map(|p| (p.name.clone(), p.start, p.end))
                .collect();
            let times = super::render::default_times(&phases, stream.duration());
            let mut r = r.clone();
            r.picture.from_left = from_left;
            let mut rec = super::record::Recorder::new(&model, &r, times)?;
            rec.capture(0.0, &mut data)?;
            Some(rec)
        }
        None => None,
    };
    let wall = Instant::now();
    let Some(mut now) = stream.next_sample()? else {
        return Err(PlayError::Incompatible(
            "the reference has no samples".into(),
        ));
    };
    while let Some(next) = stream.next_sample()? {
        for (e, &a) in encoders.iter_mut().zip(&qpos_adr) {
            *e = data.qpos()[a];
        }
        let t0 = Instant::now();
        let rep = controller.step(&now, &next, &encoders, dt)?;
        let us = t0.elapsed().as_secs_f64() * 1e6;
        times_us.push(us);
        // Never send a target past a joint's range.
        for (j, jt) in robot_model.joints.iter().enumerate() {
            let q = controller.state().q[j];
            let c = q.clamp(jt.lower, jt.upper);
            if c != q || !q.is_finite() {
                s.joint_limit_clamps += 1;
                clamped_joint[j] = true;
            }
            target[j] = if q.is_finite() { c } else { encoders[j] };
        }
        for (j, a) in act_of.iter().enumerate() {
            if let Some(a) = a {
                data.ctrl_mut()[*a] = target[j];
            }
        }
        s.rmc_clamped += rep.rmc.clamped as u64;
        s.unreachable += u64::from(rep.rmc.unreachable > 0);
        // At the first contact: the hands' servo compliance, for the force lead.
        if !lead_set && next.hands.iter().any(|h| h.contact) {
            lead_set = true;
            let c =
                hand_sites.map(|site| site.map_or(0.0, |site| compliance_x(&model, &data, site)));
            controller.set_hand_compliance(c);
            s.compliance = c;
        }
        // The hook engages when the hand reaches the handle.
        if scene == Scene::Fridge
            && !hooked
            && next.hands[0].contact
            && let Some(eq) = object.as_ref().and_then(|o| o.eq)
        {
            data.eq_active_mut()[eq] = true;
            hooked = true;
        }
        for _ in 0..substeps {
            if scene == Scene::Fridge
                && let Some(o) = &object
            {
                // The latch: a closing force at the handle that fades as the door opens.
                let gap = (door_opening * data.qpos()[o.qpos_adr]).max(0.0) * hinge_radius;
                data.qfrc_applied_mut()[o.dof_adr] =
                    -door_opening * LATCH_FORCE_N * (-gap / LATCH_DECAY_M).exp() * hinge_radius;
            }
            data.step();
        }
        let t = next.t;
        if let Some(r) = recorder.as_mut() {
            r.capture(t, &mut data)?;
        }

        // Measures.
        let waist = Vector3::from(data.xpos()[sim_robot.waist_body]);
        let com = Vector3::from(data.subtree_com()[sim_robot.waist_body]);
        if !waist.iter().chain(com.iter()).all(|x| x.is_finite()) {
            return Err(SimError::Diverged {
                time_s: data.time(),
            }
            .into());
        }
        let contacts = floor_contacts(&data, &sim_robot);
        if s.fall.is_none() {
            if let Some(body) = contacts.other_body {
                let name = model
                    .id_to_name(MjtObjBase::mjOBJ_BODY, body)
                    .unwrap_or("?");
                s.fall = Some((format!("body '{name}' touched the floor"), t));
            } else if waist.z - floor_z < FALLEN_WAIST_HEIGHT_M {
                s.fall = Some((
                    format!(
                        "waist {:.3} m above the floor, below {FALLEN_WAIST_HEIGHT_M} m",
                        waist.z - floor_z
                    ),
                    t,
                ));
            }
        }
        let support = support_force(&data, &sim_robot);
        let mut zmp_out = None;
        let mut margin_out = None;
        if support >= 0.1 * weight
            && let Ok(zmp) = zmp_from_sensors(&data, &sim_robot)
        {
            zmp_out = Some([zmp.x, zmp.y]);
            let m = match support_polygon(&data, &sim_robot, contacts.feet, &mut polygon) {
                Ok(()) => polygon.signed_distance(&zmp),
                Err(_) => f64::NEG_INFINITY,
            };
            margin_out = Some(m);
            if m < ZMP_EDGE_M {
                s.at_edge += 1;
            }
            if s.margin_min.is_none_or(|(w, _)| m < w) {
                s.margin_min = Some((m, t));
            }
        }
        // Hands: wrist sensors, less the weight of what hangs below them.
        let mut force = [[0.0; 3]; 2];
        let mut pushing = 0.0;
        for (i, f) in wrist.forces(&data).iter().enumerate() {
            force[i] = arr(f);
            if next.hands[i].active && next.hands[i].contact {
                pushing += sign * f.x;
            }
        }
        s.hand_force_peak = s.hand_force_peak.max(pushing);
        let mut acc_x = [0.0; 2];
        for i in 0..2 {
            // Measured acceleration: second difference of the encoder hand x over 25 ms.
            let h = &mut hand_x_hist[i];
            h.push_back(rep.hand_measured[i].x);
            if h.len() > 2 * lag + 1 {
                h.pop_front();
            }
            if h.len() == 2 * lag + 1 {
                let tl = lag as f64 * dt;
                acc_x[i] = (h[2 * lag] - 2.0 * h[lag] + h[0]) / (tl * tl);
            }
            if next.hands[i].active && next.hands[i].contact && now.hands[i].contact {
                s.cmd_acc_peak = s.cmd_acc_peak.max(rep.hand_axis[i].a.abs());
                s.acc_peak = s.acc_peak.max(acc_x[i].abs());
                s.limited += u64::from(rep.hand_axis[i].limited);
            }
        }
        // The generalized ZMP of the simulated motion (p̈_G by a second difference over 25 ms).
        com_hist.push_back(com);
        if com_hist.len() > 2 * lag + 1 {
            com_hist.pop_front();
        }
        let mut gzmp_log = LogGzmp {
            gzmp: None,
            margin: None,
            balanced: None,
            hands: 0,
        };
        // Only when logging: the analysis costs about a tenth of the cycle's simulation time.
        if log.is_some() && com_hist.len() == 2 * lag + 1 && margin_out.is_some() {
            let tl = lag as f64 * dt;
            let acc = (com_hist[2 * lag] - 2.0 * com_hist[lag] + com_hist[0]) / (tl * tl);
            // A hand counts while it presses on the object (1 N along the task direction).
            let mut hands = [(Vector3::zeros(), Vector3::zeros()); 2];
            let mut n_hands = 0;
            for i in 0..2 {
                if next.hands[i].active
                    && sign * force[i][0] > 1.0
                    && let Some(h) = hand_sites[i]
                {
                    hands[n_hands] = (
                        Vector3::from(data.site_xpos()[h]),
                        Vector3::new(-sign, 0.0, 0.0),
                    );
                    n_hands += 1;
                }
            }
            gzmp_log.hands = n_hands;
            let input = GzmpInput {
                mass: robot_mass,
                p_g: com,
                p_g_ddot: acc,
                l_dot_g: Vector3::zeros(),
                gravity: gravity.norm(),
            };
            if let Some(a) = gzmp_with_hands(
                &mut gzmp_contacts,
                &polygon,
                floor_z,
                hands[..n_hands].iter().copied(),
                &input,
            ) {
                gzmp_log.gzmp = Some([a.gzmp.x, a.gzmp.y]);
                gzmp_log.margin = Some(a.margin).filter(|m| m.is_finite());
                gzmp_log.balanced = Some(a.balanced);
                if s.gzmp_min.is_none_or(|m| a.margin < m) {
                    s.gzmp_min = Some(a.margin);
                }
            }
        }
        let mut obj_log = LogObject {
            pos: [0.0; 3],
            displacement: 0.0,
            door_angle_deg: None,
            sensor_force_n: None,
        };
        if let Some(o) = &object {
            let p = Vector3::from(data.xpos()[o.body]);
            obj_log.pos = arr(&p);
            if scene == Scene::Fridge {
                let angle = (door_opening * data.qpos()[o.qpos_adr]).to_degrees();
                obj_log.door_angle_deg = Some(angle);
                obj_log.displacement = (p - o.start).norm();
                s.door_angle = s.door_angle.max(angle);
                if angle >= 30.0 && s.door_30.is_none() {
                    s.door_30 = Some(t);
                }
            } else {
                obj_log.displacement = p.x - o.start.x;
            }
            s.displacement = obj_log.displacement;
            if let Some(adr) = o.sensor_adr {
                // The sensor reads what the box exerts on the plate: the opposite goes in.
                let f = -data.sensordata()[adr];
                obj_log.sensor_force_n = Some(f);
                s.sensor_peak = Some(s.sensor_peak.unwrap_or(0.0).max(f));
                if f >= breakaway && s.sensor_reached.is_none() {
                    s.sensor_reached = Some(t);
                }
            }
        }
        if let Some(l) = log.as_mut() {
            let e = PlayError::Log;
            let sim_hands = hand_sites.map(|h| h.map_or([0.0; 3], |h| data.site_xpos()[h]));
            l.put(
                0,
                t,
                &LogJoints {
                    target: &target,
                    measured: &encoders,
                },
            )
            .map_err(e)?;
            l.put(
                1,
                t,
                &LogCom {
                    reference: next.com.pos,
                    controller: arr(&rep.com),
                    actual: arr(&com),
                },
            )
            .map_err(e)?;
            l.put(
                2,
                t,
                &LogZmp {
                    measured: zmp_out,
                    margin: margin_out.filter(|m| m.is_finite()),
                    support_n: support,
                },
            )
            .map_err(e)?;
            l.put(
                3,
                t,
                &LogHands {
                    command: rep.hand_cmd.map(|p| arr(&p)),
                    actual: sim_hands,
                    force,
                    cmd_vel_x: rep.hand_axis.map(|a| a.v),
                    cmd_acc_x: rep.hand_axis.map(|a| a.a),
                    acc_x,
                    limited: rep.hand_axis.map(|a| a.limited),
                },
            )
            .map_err(e)?;
            l.put(4, t, &obj_log).map_err(e)?;
            l.put(5, t, &gzmp_log).map_err(e)?;
            l.put(6, t, &LogState { qpos: data.qpos() }).map_err(e)?;
            l.put(
                7,
                t,
                &LogTiming {
                    controller_us: us,
                    rmc_clamped: rep.rmc.clamped,
                    unreachable: rep.rmc.unreachable,
                },
            )
            .map_err(e)?;
        }
        s.cycles += 1;
        progress(t, duration);
        now = next;
    }
    let record = match recorder {
        Some(r) => Some(r.finish()?),
        None => None,
    };
    let elapsed = wall.elapsed().as_secs_f64() - record.as_ref().map_or(0.0, |r| r.wall_s);
    times_us.sort_unstable_by(f64::total_cmp);
    let pct = |p: f64| -> f64 {
        if times_us.is_empty() {
            0.0
        } else {
            times_us[((times_us.len() as f64 * p) as usize).min(times_us.len() - 1)]
        }
    };
    let sim_time = s.cycles as f64 * dt;
    let summary = PlaySummary {
        task: spec.name.clone(),
        scene: scene.name(),
        object_mass_kg: object_mass
            .filter(|_| matches!(scene, Scene::PushBox | Scene::ForceSensor)),
        friction,
        speed_limit: cfg.controller.speed_limit,
        fell: s.fall.is_some(),
        fall_time_s: s.fall.as_ref().map(|f| f.1),
        fall_reason: s.fall.map(|f| f.0),
        object_displacement_m: s.displacement,
        zmp_margin_min_m: s.margin_min.map(|m| m.0),
        zmp_margin_min_at_s: s.margin_min.map(|m| m.1),
        zmp_at_edge_s: s.at_edge as f64 * dt,
        gzmp_margin_min_m: s.gzmp_min.filter(|m| m.is_finite()),
        hand_force_peak_n: s.hand_force_peak,
        sensor_force_peak_n: s.sensor_peak,
        sensor_force_reached_at_s: s.sensor_reached,
        door_angle_deg: (scene == Scene::Fridge).then_some(s.door_angle),
        door_open_30deg_at_s: s.door_30,
        hand_cmd_acc_peak_mps2: s.cmd_acc_peak,
        hand_acc_peak_mps2: s.acc_peak,
        speed_limited_cycles: s.limited,
        hand_compliance_mm_per_n: s.compliance.map(|c| c * 1e3),
        joint_limit_clamps: s.joint_limit_clamps,
        clamped_joints: robot_model
            .joints
            .iter()
            .zip(&clamped_joint)
            .filter(|(_, c)| **c)
            .map(|(j, _)| j.name.clone())
            .collect(),
        rmc_clamped: s.rmc_clamped,
        unreachable_cycles: s.unreachable,
        duration_s: sim_time,
        cycles: s.cycles,
        dt_s: dt,
        physics_dt_s: physics_dt,
        realtime_factor: sim_time / elapsed.max(1e-9),
        controller_us_p50: pct(0.5),
        controller_us_p99: pct(0.99),
        controller_us_max: times_us.last().copied().unwrap_or(0.0),
    };
    let log = match log {
        Some(mut l) => {
            // The summary, as a last metadata record (`wbc inspect` shows it).
            let mut m = std::collections::BTreeMap::new();
            if let Ok(serde_json::Value::Object(fields)) = serde_json::to_value(&summary) {
                for (k, v) in fields {
                    m.insert(k, v.to_string());
                }
            }
            l.put_metadata(SUMMARY_METADATA, m)
                .map_err(PlayError::Log)?;
            Some(l.finish().map_err(PlayError::Log)?)
        }
        None => None,
    };
    Ok(Played {
        summary,
        log,
        record,
    })
}

#[derive(Default)]
struct Summary {
    fall: Option<(String, f64)>,
    margin_min: Option<(f64, f64)>,
    displacement: f64,
    hand_force_peak: f64,
    sensor_peak: Option<f64>,
    sensor_reached: Option<f64>,
    door_angle: f64,
    door_30: Option<f64>,
    cmd_acc_peak: f64,
    acc_peak: f64,
    limited: u64,
    joint_limit_clamps: u64,
    rmc_clamped: u64,
    unreachable: u64,
    cycles: u64,
    compliance: [f64; 2],
    at_edge: u64,
    gzmp_min: Option<f64>,
}

/// A hand's compliance along x [m/N]: Σ_j J_xj² / k_p,j over the actuated joints that move
/// it, k_p the position servo's gain — what the servos yield per newton at the hand.
fn compliance_x<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
    model: &MjModel,
    data: &mujoco_rs::prelude::MjData<M>,
    site: usize,
) -> f64 {
    let (jacp, _) = data.jac_site(true, false, site);
    let nv = model.ffi().nv as usize;
    let mut c = 0.0;
    for (a, trn) in model.actuator_trnid().iter().enumerate() {
        let dof = model.jnt_dofadr()[trn[0] as usize] as usize;
        let kp = model.actuator_gainprm()[a][0];
        let j = jacp[dof]; // row x of the 3 × nv Jacobian
        if kp > 0.0 && dof < nv {
            c += j * j / kp;
        }
    }
    c
}
