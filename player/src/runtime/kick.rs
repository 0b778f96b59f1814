//! `wbc play` of a kick (thesis §6.1.1, Figs. 11–12): the plan's CoM and feet streamed through
//! the loop, the hands held where they start; what the ZMP did after the kick, in its summary.

use nalgebra::{Matrix3, Vector3};
use wbc_compiler::balance::ConvexPolygon;
use wbc_compiler::format::KickFile;
use wbc_compiler::format::summary::{KickOutcome, WalkOutcome};
use wbc_compiler::trajectory::{ForceRef, HandRef, ObjectRef, Sample, ZmpRef};

use super::balance::zmp_reading;
use super::fall::Fall;
use super::play::{CycleLog, PlayLogger, PlayStats, ZMP_EDGE_M};
use super::steps::StepStats;
use super::{Cycle, Observer, References, RunError};
use crate::control::Controller;
use crate::control::capture::Landing;
use crate::plant::{ObjectTruth, Plant, Sensors};

/// A compiled kick, one sample per period: its CoM, cart-table ZMP and feet, with the hands
/// held at `hands` (no hand works).
pub struct KickReferences {
    samples: Vec<Sample>,
    k: usize,
}

impl KickReferences {
    /// The samples of `kick`; its channels must hold one message per period each, at the
    /// same times.
    pub fn new(kick: &KickFile, hands: [HandRef; 2]) -> Result<Self, RunError> {
        let n = kick.com.len();
        if [kick.zmp.len(), kick.feet[0].len(), kick.feet[1].len()] != [n; 3] {
            return Err(RunError::Reference(format!(
                "the kick's channels differ in length: /com {n}, /zmp {}, /foot/right {}, \
                 /foot/left {} messages",
                kick.zmp.len(),
                kick.feet[0].len(),
                kick.feet[1].len()
            )));
        }
        let mut samples = Vec::with_capacity(n);
        for k in 0..n {
            let t = kick.com[k].0;
            let times = [kick.zmp[k].0, kick.feet[0][k].0, kick.feet[1][k].0];
            if times.iter().any(|s| (s - t).abs() > 1e-9) {
                return Err(RunError::Reference(format!(
                    "the kick's sample {k} is not at one time: /com at {t:.4} s, the others at \
                     {times:?} s"
                )));
            }
            let zmp = kick.zmp[k].1.planned;
            samples.push(Sample {
                t,
                com: kick.com[k].1,
                zmp: ZmpRef {
                    planned: zmp,
                    reference: zmp,
                    // Not computed for a kick (its polygon changes with the swing foot).
                    support_margin: 0.0,
                },
                force: ForceRef::default(),
                hands,
                object: ObjectRef::default(),
                feet: Some([kick.feet[0][k].1, kick.feet[1][k].1]),
            });
        }
        Ok(Self { samples, k: 0 })
    }
}

impl KickReferences {
    /// The plan's CoM height over the soles at its start, z_c [m].
    pub fn com_height(&self) -> f64 {
        self.samples.first().map_or(0.0, |s| {
            let soles = s.feet.map_or(0.0, |f| 0.5 * (f[0].pos[2] + f[1].pos[2]));
            s.com.pos[2] - soles
        })
    }

    /// The plan's footsteps: each foot's swings, from the sample it leaves the floor to the
    /// sample it stands again, in time order (for capture-point stepping).
    pub fn landings(&self) -> Vec<Landing> {
        let omega = (wbc_model::G / self.com_height().max(0.1)).sqrt();
        let mut out = Vec::new();
        for foot in 0..2 {
            let mut lift = None;
            for s in &self.samples {
                let Some(feet) = &s.feet else { continue };
                match (feet[foot].support, lift) {
                    (false, None) => lift = Some(s.t),
                    (true, Some(lift_s)) => {
                        let p = feet[foot].pos;
                        let (c, v) = (s.com.pos, s.com.vel);
                        out.push(Landing {
                            foot,
                            lift_s,
                            land_s: s.t,
                            to: [p[0], p[1]],
                            yaw: crate::control::heading::heading(
                                &crate::control::foot_pose(&feet[foot]).rot,
                            ),
                            dcm: [c[0] + v[0] / omega, c[1] + v[1] / omega],
                        });
                        lift = None;
                    }
                    _ => {}
                }
            }
        }
        out.sort_by(|a, b| a.lift_s.total_cmp(&b.lift_s));
        out
    }
}

impl References for KickReferences {
    fn first(&mut self) -> Result<Option<Sample>, RunError> {
        self.k = 0;
        Ok(self.samples.first().copied())
    }

    fn next(&mut self, _: &dyn Plant, _: &mut Controller) -> Result<Option<Sample>, RunError> {
        self.k += 1;
        Ok(self.samples.get(self.k).copied())
    }
}

/// Smallest and largest value seen.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Range {
    lo: f64,
    hi: f64,
}

impl Range {
    const EMPTY: Self = Self {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    fn push(&mut self, v: f64) {
        self.lo = self.lo.min(v);
        self.hi = self.hi.max(v);
    }

    fn width(&self) -> f64 {
        if self.hi >= self.lo {
            self.hi - self.lo
        } else {
            0.0
        }
    }
}

/// What a kick's play observed. Lengths in metres, angles in radians.
#[derive(Debug, Clone, PartialEq)]
pub struct KickStats {
    zmp_after: [Range; 2],
    zmp_single: [Range; 2],
    zmp_off_plan: [f64; 2],
    swing_foot_err: f64,
    com_err: f64,
    yaw: f64,
    tilt: f64,
    zmp_margin_min: Option<(f64, f64)>,
    zmp_at_edge_cycles: u64,
    steps: StepStats,
}

impl KickStats {
    /// The summary's kick fields, for a kick that ends at `kick_end_s` [s].
    pub fn outcome(&self, kick_end_s: f64) -> KickOutcome {
        KickOutcome {
            kick_end_s,
            kick_zmp_deflection_after_m: self.zmp_after.map(|r| r.width()),
            kick_zmp_deflection_single_support_m: self.zmp_single.map(|r| r.width()),
            kick_zmp_off_plan_max_m: self.zmp_off_plan,
            kick_swing_foot_error_max_m: self.swing_foot_err,
            kick_com_error_max_m: self.com_err,
            kick_waist_yaw_max_deg: self.yaw.to_degrees(),
            kick_waist_tilt_max_deg: self.tilt.to_degrees(),
        }
    }

    /// The summary's walk fields, for a plan of `steps` footsteps.
    pub fn walk_outcome(&self, steps: usize) -> WalkOutcome {
        self.steps.outcome(steps)
    }

    /// The ZMP's statistics in the form of a push's: its smallest margin inside the support
    /// polygon and when, the periods it spent at the edge.
    pub fn zmp(&self) -> PlayStats {
        PlayStats {
            zmp_margin_min: self.zmp_margin_min,
            zmp_at_edge_cycles: self.zmp_at_edge_cycles,
            ..PlayStats::default()
        }
    }
}

/// The statistics of a kick's play and its log, cycle by cycle.
pub struct KickObserver<'a> {
    /// What it saw.
    pub stats: KickStats,
    log: Option<PlayLogger>,
    kick_end_s: f64,
    min_support_n: f64,
    polygon: ConvexPolygon,
    /// The base's attitude at the start (the yaw's zero).
    base_rot0: Option<Matrix3<f64>>,
    duration: f64,
    progress: &'a mut dyn FnMut(f64, f64),
}

impl<'a> KickObserver<'a> {
    /// For a kick that ends at `kick_end_s` [s] and lasts `duration` [s], played by a robot
    /// whose feet carry a ZMP above `min_support_n` [N]. `progress` gets (time, duration) [s].
    pub fn new(
        (kick_end_s, duration): (f64, f64),
        min_support_n: f64,
        log: Option<PlayLogger>,
        progress: &'a mut dyn FnMut(f64, f64),
    ) -> Self {
        Self {
            stats: KickStats {
                zmp_after: [Range::EMPTY; 2],
                zmp_single: [Range::EMPTY; 2],
                zmp_off_plan: [0.0; 2],
                swing_foot_err: 0.0,
                com_err: 0.0,
                yaw: 0.0,
                tilt: 0.0,
                zmp_margin_min: None,
                zmp_at_edge_cycles: 0,
                steps: StepStats::default(),
            },
            log,
            kick_end_s,
            min_support_n,
            polygon: ConvexPolygon::default(),
            base_rot0: None,
            duration,
            progress,
        }
    }

    /// The log, when logging.
    pub fn take_log(&mut self) -> Option<PlayLogger> {
        self.log.take()
    }
}

impl Observer for KickObserver<'_> {
    fn cycle(&mut self, plant: &dyn Sensors, c: &Cycle, _: Option<&Fall>) -> Result<(), RunError> {
        let t = c.next.t;
        let s = &mut self.stats;
        let zmp = zmp_reading(plant, &mut self.polygon, self.min_support_n);
        if let Some(m) = zmp.margin.filter(|m| m.is_finite()) {
            s.zmp_at_edge_cycles += u64::from(m < ZMP_EDGE_M);
            if s.zmp_margin_min.is_none_or(|(w, _)| m < w) {
                s.zmp_margin_min = Some((m, t));
            }
        }
        let one_foot = c.next.feet.is_some_and(|f| f.iter().any(|f| !f.support));
        if let Some(p) = zmp.zmp {
            for (i, p) in [p.x, p.y].into_iter().enumerate() {
                if t >= self.kick_end_s - 1e-9 {
                    s.zmp_after[i].push(p);
                }
                if one_foot {
                    s.zmp_single[i].push(p);
                    let off = (p - c.next.zmp.planned[i]).abs();
                    s.zmp_off_plan[i] = s.zmp_off_plan[i].max(off);
                }
            }
        }
        let imu = plant.base_attitude();
        let r0 = *self.base_rot0.get_or_insert(imu);
        let rel = imu * r0.transpose();
        s.yaw = s.yaw.max(rel[(1, 0)].atan2(rel[(0, 0)]).abs());
        s.tilt = s.tilt.max(imu[(2, 2)].clamp(-1.0, 1.0).acos());
        let truth = plant.truth();
        if let Some(plan) = &c.next.feet {
            s.steps
                .cycle(plan, truth.as_ref().map(|t| &t.feet), zmp.margin);
            s.steps.body(
                truth.as_ref().map(|t| t.com),
                Vector3::from(c.next.com.pos),
                imu,
            );
            s.steps.base(truth.as_ref().map(|t| &t.base));
        }
        let Some(truth) = truth else {
            (self.progress)(t, self.duration);
            return Ok(());
        };
        for (i, f) in c.next.feet.iter().flatten().enumerate() {
            if !f.support {
                let e = (truth.feet[i] - Vector3::from(f.pos)).norm();
                s.swing_foot_err = s.swing_foot_err.max(e);
            }
        }
        let com_ref = Vector3::from(c.next.com.pos);
        s.com_err = s.com_err.max((truth.com - com_ref).xy().norm());
        if let Some(l) = self.log.as_mut() {
            l.cycle(&CycleLog {
                plant,
                cycle: c,
                truth: &truth,
                zmp: &zmp,
                imu: &imu,
                force: &plant.wrist_forces(),
                acc_x: [0.0; 2],
                gzmp: None,
                gzmp_hands: 0,
                object: &ObjectTruth::default(),
                support: &self.polygon,
            })
            .map_err(|e| RunError::Log(e.to_string()))?;
        }
        (self.progress)(t, self.duration);
        Ok(())
    }
}
