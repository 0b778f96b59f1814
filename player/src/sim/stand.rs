//! HRP-4 holding a key-frame posture on the floor under its position servos (`wbc sim stand`).

use std::time::Instant;

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use nalgebra::{Vector2, Vector3};
use serde::Serialize;
use wbc_compiler::balance::ConvexPolygon;

use super::SimError;
use super::measure::{
    floor_contacts, floor_height, support_force, support_polygon, zmp_from_sensors,
};
use super::robot::SimRobot;
use crate::runtime::balance::MIN_SUPPORT_SHARE;
use crate::runtime::fall::fallen;

/// Longest simulation `stand` accepts [s].
pub const MAX_SECONDS: f64 = 3600.0;

/// What to simulate.
#[derive(Debug, Clone)]
pub struct StandConfig {
    /// Simulated duration [s], in (0, 3600].
    pub seconds: f64,
    /// Key frame to start from and hold.
    pub key: String,
}

impl Default for StandConfig {
    fn default() -> Self {
        Self {
            seconds: 10.0,
            key: "half_sitting".to_string(),
        }
    }
}

/// What happened. Lengths in metres, times in seconds, forces in newtons.
#[derive(Debug, Clone, Serialize)]
pub struct StandReport {
    /// Key frame held.
    pub key: String,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Physics time step [s].
    pub timestep_s: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Whether the robot fell: a body other than the feet touched the floor, or the waist
    /// came lower than 0.5 m above it.
    pub fell: bool,
    /// Why, when it fell.
    pub fall_reason: Option<String>,
    /// When it fell [s].
    pub fall_time_s: Option<f64>,
    /// Largest distance of the waist from where it started [m].
    pub waist_drift_m: f64,
    /// Largest distance of the whole-body CoM from where it started [m].
    pub com_drift_m: f64,
    /// Smallest distance of the ZMP (from the foot force/torque sensors) inside the support
    /// polygon of the feet in contact; negative when it left the polygon [m]. `None` when the
    /// feet were never loaded, or were loaded with no sole flat on the floor.
    pub zmp_margin_min_m: Option<f64>,
    /// ZMP at the end [m] (x, y on the floor).
    pub zmp_final_m: [f64; 2],
    /// CoM at the end [m].
    pub com_final_m: [f64; 3],
    /// Total vertical force on both feet at the end, from the sensors [N].
    pub support_force_n: f64,
    /// The robot's weight m g [N].
    pub weight_n: f64,
    /// Time during which the feet carried less than 10 % of the weight; the ZMP is not
    /// evaluated then [s].
    pub unsupported_s: f64,
    /// Simulated time over wall-clock time.
    pub realtime_factor: f64,
}

impl StandReport {
    /// Whether the run meets `wbc sim stand`'s pass criteria: not fallen, waist drift below
    /// 0.01 m, ZMP margin above 0.02 m.
    pub fn passed(&self) -> bool {
        !self.fell && self.waist_drift_m < 0.01 && self.zmp_margin_min_m.is_some_and(|m| m > 0.02)
    }
}

/// Resets to key frame `cfg.key`, holds its `ctrl` and simulates `cfg.seconds`. Stops early when
/// the robot falls.
pub fn stand(model: &MjModel, cfg: &StandConfig) -> Result<StandReport, SimError> {
    if !(cfg.seconds > 0.0 && cfg.seconds <= MAX_SECONDS) {
        return Err(SimError::OutOfRange {
            field: "--seconds",
            value: format!("{} s", wbc_model::number::Short(cfg.seconds)),
            allowed: "(0, 3600] s",
        });
    }
    let robot = SimRobot::resolve(model)?;
    let key = model
        .name_to_id(MjtObjBase::mjOBJ_KEY, &cfg.key)
        .ok_or_else(|| SimError::Missing {
            kind: "key frame",
            name: cfg.key.clone(),
            why: "the posture to stand in",
        })?;
    let mut data = model.make_data();
    data.reset_keyframe(key).map_err(|e| SimError::Load {
        path: format!("key frame '{}'", cfg.key),
        message: e.to_string(),
    })?;
    data.forward();

    let timestep = model.ffi().opt.timestep;
    let steps = (cfg.seconds / timestep).round() as u64;
    let mass = model.body_subtreemass()[0];
    let weight = mass * -model.ffi().opt.gravity[2];
    let floor_z = floor_height(&data, &robot);
    let waist0 = Vector3::from(data.xpos()[robot.waist_body]);
    let com0 = Vector3::from(data.subtree_com()[0]);

    let mut polygon = ConvexPolygon::default();
    let mut waist_drift: f64 = 0.0;
    let mut com_drift: f64 = 0.0;
    let mut margin_min = f64::INFINITY;
    let mut unsupported_steps = 0u64;
    let mut zmp_last = Vector2::zeros();
    let mut fall: Option<(String, f64)> = None;
    let mut taken = 0u64;

    let wall = Instant::now();
    while taken < steps {
        data.step();
        taken += 1;
        // After mj_step, positions and sensors describe the state at the start of the step:
        // they are consistent with each other, which is all the measures below need.
        let waist = Vector3::from(data.xpos()[robot.waist_body]);
        let com = Vector3::from(data.subtree_com()[0]);
        if !(waist.iter().chain(com.iter()).all(|x| x.is_finite())) {
            return Err(SimError::Diverged {
                time_s: data.time(),
            });
        }
        waist_drift = waist_drift.max((waist - waist0).norm());
        com_drift = com_drift.max((com - com0).norm());

        let contacts = floor_contacts(&data, &robot);
        let other = contacts
            .other_body
            .map(|b| model.id_to_name(MjtObjBase::mjOBJ_BODY, b).unwrap_or("?"));
        if let Some(reason) = fallen(other, waist.z - floor_z) {
            fall = Some((reason, data.time()));
            break;
        }

        let supported = support_force(&data, &robot) >= MIN_SUPPORT_SHARE * weight;
        let margin = match (supported, zmp_from_sensors(&data, &robot)) {
            (true, Ok(zmp)) => {
                zmp_last = zmp;
                match support_polygon(&data, &robot, contacts.feet, &mut polygon) {
                    Ok(()) => polygon.signed_distance(&zmp),
                    Err(_) => f64::NEG_INFINITY, // loaded but no sole flat on the floor
                }
            }
            _ => {
                unsupported_steps += 1;
                continue;
            }
        };
        margin_min = margin_min.min(margin);
    }
    let elapsed = wall.elapsed().as_secs_f64();
    let duration = taken as f64 * timestep;

    Ok(StandReport {
        key: cfg.key.clone(),
        duration_s: duration,
        timestep_s: timestep,
        steps: taken,
        fell: fall.is_some(),
        fall_time_s: fall.as_ref().map(|f| f.1),
        fall_reason: fall.map(|f| f.0),
        waist_drift_m: waist_drift,
        com_drift_m: com_drift,
        zmp_margin_min_m: margin_min.is_finite().then_some(margin_min),
        zmp_final_m: [zmp_last.x, zmp_last.y],
        com_final_m: data.subtree_com()[0],
        support_force_n: support_force(&data, &robot),
        weight_n: weight,
        unsupported_s: unsupported_steps as f64 * timestep,
        realtime_factor: duration / elapsed.max(1e-9),
    })
}
