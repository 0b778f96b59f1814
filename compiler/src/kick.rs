//! The kicking motion of the thesis's RMC experiment (§6.1, Table 4): 0–1 s the CoM moves
//! onto the stance foot, 1–2 s the swing foot rises, 2–3 s it moves behind, 3–4 s it kicks.
//! References for the CoM and both feet, for the RMC benches and the player.
//!
//! The shift onto the stance foot is planned by preview control of the cart-table ZMP
//! (Eqs. 59–62, without a hand force), as the pushes' CoM is: the ZMP moves onto the stance
//! sole's centre by minimum jerk over `shift_s`, the CoM's ZMP at most 2.3 mm past it. A
//! minimum-jerk CoM instead (`shift = "min_jerk"`) runs its ZMP 3.1 cm past the sole's centre
//! as it stops, and in MuJoCo the stance foot then rolls on its outer edge
//! (docs/results/kick-play.md).

use nalgebra::{Vector2, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::feet::{KickSample, KickTrajectory};
use crate::preview::{CartTable, PreviewGains};
use crate::robot::RobotDescription;
use crate::task::G;
use crate::task_file::{TaskError, check};
pub use crate::trajectory::FootRef;
use crate::trajectory::{ComRef, Phase};

use crate::feet::Foot;

/// A kick task (`kind = "kick"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KickSpec {
    /// Task name.
    pub name: String,
    /// `kick`.
    pub kind: String,
    /// Control period [s], in (0, 0.05].
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// The robot's MJCF file, relative to the task file.
    #[serde(default = "default_model")]
    pub model: std::path::PathBuf,
    /// The key frame the robot starts from.
    #[serde(default = "default_key")]
    pub initial_key: String,
    /// The motion.
    pub kick: KickMotion,
}

/// How the CoM moves onto the stance foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shift {
    /// The cart-table ZMP moves onto the stance sole's centre by minimum jerk over `shift_s`,
    /// the CoM follows by preview control (it arrives a few tenths of a second later).
    #[default]
    Preview,
    /// The CoM itself moves there by minimum jerk over `shift_s`; its ZMP overshoots the
    /// sole's centre as it stops.
    MinJerk,
}

/// The phases of the kick (Table 4), distances from the swing foot's initial position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KickMotion {
    /// The foot that stands.
    pub stance_foot: Foot,
    /// CoM onto the stance foot [s], in [0.1, 10].
    pub shift_s: f64,
    /// How: `preview` (default) or `min_jerk`.
    #[serde(default)]
    pub shift: Shift,
    /// Swing foot raised vertically by this much [m], in (0, 0.3].
    pub raise_m: f64,
    /// Duration [s], in [0.1, 10].
    pub raise_s: f64,
    /// Then moved behind by this much [m], in [0, 0.4].
    pub back_m: f64,
    /// Duration [s], in [0.1, 10].
    pub back_s: f64,
    /// Then kicked forward to this far ahead of its initial position [m], in [0, 0.5].
    pub kick_m: f64,
    /// Duration [s], in [0.1, 10].
    pub kick_s: f64,
    /// Hold at the end [s], in [0, 10].
    #[serde(default)]
    pub hold_s: f64,
}

fn default_dt() -> f64 {
    0.005
}
fn default_model() -> std::path::PathBuf {
    "../models/hrp4.xml".into()
}
fn default_key() -> String {
    "half_sitting".into()
}

impl KickSpec {
    /// Parses and validates TOML text (`path` for messages).
    pub fn from_toml(text: &str, path: &str) -> Result<Self, TaskError> {
        let spec: KickSpec = crate::task_file::parse_toml(text, path)?;
        let k = &spec.kick;
        check(
            "dt_s",
            spec.dt_s,
            spec.dt_s > 0.0 && spec.dt_s <= 0.05,
            "(0, 0.05] s",
        )?;
        for (f, v) in [
            ("kick.shift_s", k.shift_s),
            ("kick.raise_s", k.raise_s),
            ("kick.back_s", k.back_s),
            ("kick.kick_s", k.kick_s),
        ] {
            check(f, v, (0.1..=10.0).contains(&v), "[0.1, 10] s")?;
        }
        check(
            "kick.raise_m",
            k.raise_m,
            k.raise_m > 0.0 && k.raise_m <= 0.3,
            "(0, 0.3] m",
        )?;
        check(
            "kick.back_m",
            k.back_m,
            (0.0..=0.4).contains(&k.back_m),
            "[0, 0.4] m",
        )?;
        check(
            "kick.kick_m",
            k.kick_m,
            (0.0..=0.5).contains(&k.kick_m),
            "[0, 0.5] m",
        )?;
        check(
            "kick.hold_s",
            k.hold_s,
            (0.0..=10.0).contains(&k.hold_s),
            "[0, 10] s",
        )?;
        if spec.kind != "kick" {
            return Err(TaskError::Range {
                field: "kind",
                value: spec.kind.clone(),
                allowed: "kick",
            });
        }
        Ok(spec)
    }
}

/// The cart-table ZMP of the CoM reference (`/zmp` of a kick file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct KickZmp {
    /// (x, y) [m].
    pub planned: [f64; 2],
    /// The ZMP reference the CoM was planned for (x, y) [m] (a walk's; a kick's is not
    /// written).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<[f64; 2]>,
}

fn blend(t: f64, d: f64) -> (f64, f64, f64) {
    let tau = (t / d).clamp(0.0, 1.0);
    if t <= 0.0 || t >= d {
        return (tau, 0.0, 0.0);
    }
    let (t2, t3) = (tau * tau, tau * tau * tau);
    (
        10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2,
        (30.0 * t2 - 60.0 * t3 + 30.0 * t3 * tau) / d,
        (60.0 * tau - 180.0 * t2 + 120.0 * t3) / (d * d),
    )
}

/// The preview servo's weight on the change of jerk for the shift [s⁶/m²] (its output weight
/// Q is 1). The plan starts at rest with its ZMP reference already moving, and the pushes'
/// R = 1e-6 answers with a 0.5 m ZMP spike in the first 10 ms; 1e-2 swings the ZMP 6 cm
/// towards the swing foot over 60 ms instead, and in MuJoCo kept the stance foot flat with the
/// largest ZMP margin (2.4 cm; 1e-4: 1.8 cm, 1e-1: 1.5 cm, 1: the foot rolled).
pub const SHIFT_PREVIEW_R: f64 = 1e-2;

/// The preview horizon of the shift [s].
const SHIFT_PREVIEW_HORIZON_S: f64 = 1.6;

/// The CoM's horizontal position, velocity and acceleration over the shift from `from` to
/// `to` (x, y) [m], one per sample of `dt` [s], `steps` samples: its ZMP moves by minimum jerk
/// over `shift_s` [s], the CoM at height `z` [m] follows by preview control.
fn preview_shift(
    (from, to): (Vector2<f64>, Vector2<f64>),
    z: f64,
    (dt, shift_s): (f64, f64),
    steps: usize,
) -> Result<[Vec<Vector3<f64>>; 2], PlanError> {
    let model = CartTable::new(dt, z, G);
    let n = (SHIFT_PREVIEW_HORIZON_S / dt).round() as usize;
    let gains = PreviewGains::new(&model, 1.0, SHIFT_PREVIEW_R, n, dt)?;
    let mut out = [Vec::new(), Vec::new()];
    for (axis, states) in out.iter_mut().enumerate() {
        let (a, b) = (from[axis], to[axis]);
        let zmp_ref: Vec<f64> = (0..steps + n + 1)
            .map(|k| a + (b - a) * blend(k as f64 * dt, shift_s).0)
            .collect();
        crate::preview::run(
            &model,
            &gains,
            Vector3::new(a, 0.0, 0.0),
            &zmp_ref,
            steps,
            states,
        );
    }
    Ok(out)
}

/// Plans the kick: the CoM moves above the stance sole's outline centre at its initial height
/// (by [`Shift`]); the swing foot goes up, back, then forward, each leg of the path minimum
/// jerk; the stance foot stays.
pub fn plan(spec: &KickSpec, robot: &RobotDescription) -> Result<KickTrajectory, PlanError> {
    let k = &spec.kick;
    let dt = spec.dt_s;
    let (stance, swing) = match k.stance_foot {
        Foot::Right => (0, 1),
        Foot::Left => (1, 0),
    };
    let feet0: [Vector3<f64>; 2] = [0, 1].map(|i| {
        let f = robot.initial_feet[i];
        Vector3::new(f.x, f.y, robot.initial_sole_height[i])
    });
    let target: Vector2<f64> = robot.initial_feet[stance] + robot.soles[stance].centre;
    let com0 = robot.initial_com;
    let t1 = k.shift_s;
    let t2 = t1 + k.raise_s;
    let t3 = t2 + k.back_s;
    let t4 = t3 + k.kick_s;
    let end = t4 + k.hold_s;
    let w0 = feet0[swing];
    let waypoints = [
        (t1, k.raise_s, w0, w0 + Vector3::new(0.0, 0.0, k.raise_m)),
        (
            t2,
            k.back_s,
            w0 + Vector3::new(0.0, 0.0, k.raise_m),
            w0 + Vector3::new(-k.back_m, 0.0, k.raise_m),
        ),
        (
            t3,
            k.kick_s,
            w0 + Vector3::new(-k.back_m, 0.0, k.raise_m),
            w0 + Vector3::new(k.kick_m, 0.0, k.raise_m),
        ),
    ];
    let steps = (end / dt).round() as usize + 1;
    let previewed = match k.shift {
        Shift::Preview => Some(preview_shift((com0.xy(), target), com0.z, (dt, t1), steps)?),
        Shift::MinJerk => None,
    };
    let mut samples = Vec::with_capacity(steps);
    for n in 0..steps {
        let t = n as f64 * dt;
        let (b, db, ddb) = blend(t, t1);
        let d = Vector3::new(target.x - com0.x, target.y - com0.y, 0.0);
        let (mut c, mut v, mut a) = (com0 + d * b, d * db, d * ddb);
        if let Some(states) = &previewed {
            for (axis, s) in states.iter().enumerate() {
                let x = s[n];
                (c[axis], v[axis], a[axis]) = (x[0], x[1], x[2]);
            }
        }
        let mut feet = [0, 1].map(|i| FootRef {
            pos: [feet0[i].x, feet0[i].y, feet0[i].z],
            quat: [1.0, 0.0, 0.0, 0.0],
            vel: [0.0; 3],
            acc: [0.0; 3],
            support: true,
        });
        if t > t1 {
            let seg = waypoints
                .iter()
                .rev()
                .find(|w| t >= w.0)
                .unwrap_or(&waypoints[0]);
            let (s, ds, dds) = blend(t - seg.0, seg.1);
            let (p, dv, da) = (
                seg.2 + (seg.3 - seg.2) * s,
                (seg.3 - seg.2) * ds,
                (seg.3 - seg.2) * dds,
            );
            feet[swing] = FootRef {
                pos: [p.x, p.y, p.z],
                quat: [1.0, 0.0, 0.0, 0.0],
                vel: [dv.x, dv.y, dv.z],
                acc: [da.x, da.y, da.z],
                support: false,
            };
        }
        samples.push(KickSample {
            t,
            com: ComRef {
                pos: [c.x, c.y, c.z],
                vel: [v.x, v.y, v.z],
                acc: [a.x, a.y, a.z],
            },
            zmp: [c.x - c.z / G * a.x, c.y - c.z / G * a.y],
            zmp_ref: None,
            feet,
        });
    }
    let phase = |name: &str, start: f64, end: f64| Phase {
        name: name.to_string(),
        start,
        end,
    };
    let mut phases = vec![
        phase("shift", 0.0, t1),
        phase("raise", t1, t2),
        phase("back", t2, t3),
        phase("kick", t3, t4),
    ];
    if end > t4 {
        phases.push(phase("hold", t4, end));
    }
    Ok(KickTrajectory {
        dt,
        samples,
        phases,
    })
}
