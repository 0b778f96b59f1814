//! The plan-to-play contract: a plan is accepted only if the player's own controller can
//! follow it. [`dry_run`] plays the plan through the same [`Controller`] (hand law, force
//! lead, RMC with the closed-form IK) and the same loop ([`crate::runtime::run`]) as `wbc
//! play`, against an ideal [`KinematicPlant`] (perfect servos, the planned force at the
//! hands), and records, per limb, how far and when its targets were out of reach.
//! [`ControllerVerifier`] turns that into the verdict of `wbc compile` and `wbc check`.
//!
//! What the dry run cannot see is dynamics: how much of the planned force the hands really
//! deliver, the servos' lag, the feet's compliance. The planner's force-range check
//! (`wbc_compiler::options::FORCE_FRACTION_RANGE`) and the GZMP of `wbc check` cover those.

pub mod effort;
pub mod plant;

use wbc_compiler::compile::{CompileError, CompileOptions, Compiled, TaskSource, compile_with};
use wbc_compiler::format::view3d;
use wbc_compiler::task::{ActiveHands, TaskSpec};
use wbc_compiler::trajectory::{Sample, Trajectory};
use wbc_compiler::verify::{Infeasible, Verified, Verifier};
use wbc_model::ik::Side;
use wbc_model::ik::leg::LegGeometry;
use wbc_model::{RobotModel, RobotState};

use crate::control::{Controller, ControllerOptions};
use crate::plant::{Plant, Sensors};
use crate::rmc::LIMBS;
use crate::runtime::fall::Fall;
use crate::runtime::{self, Cycle, Observer, References, RunError, RunOptions};
pub use plant::KinematicPlant;

pub use crate::runtime::guard::{ARM_REACH_TOLERANCE_M, ARM_SHORT_LIMIT_M, LEG_REACH_TOLERANCE_M};

/// The knee's place in [`LegGeometry::joints`] (hip yaw, roll, pitch, knee, ankle pitch, roll).
const KNEE: usize = 3;

/// While a plan walks, each knee stays at least this bent in the dry run [rad]. Near straight
/// the leg is near its singularity: joint motion no longer moves the foot along the leg, and
/// the trailing foot of a walking push drags as it lifts. push_walk_20kg's knees bend to
/// 0.21 rad at least, and it stands with a 9.9 mm ZMP margin; with the hands at 0.92–0.96 m
/// they reach their straight limit (0.01 rad), and the plays ride the sole's edge (0.92–0.94
/// m) or fall (0.96 m). push_walk_10kg: 0.57 rad.
pub const KNEE_BENT_MIN_RAD: f64 = 0.1;

/// One limb's trouble in the dry run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimbTrouble {
    /// Periods with its target out of reach.
    pub out_of_reach_cycles: u64,
    /// The farthest beyond reach before the breakaway [m], and when [s].
    pub before_breakaway: Option<(f64, f64)>,
    /// The farthest beyond reach from the breakaway on [m], and when [s].
    pub after_breakaway: Option<(f64, f64)>,
    /// The first time it was beyond reach by more than its tolerance [s].
    pub first_beyond_tolerance_s: Option<f64>,
    /// Periods with a joint clamped inside the RMC.
    pub clamped_cycles: u64,
    /// A leg of a plan that walks: its knee's smallest flexion [rad], and when [s].
    pub knee_min: Option<(f64, f64)>,
}

/// A joint's largest static torque in the dry run.
#[derive(Debug, Clone, PartialEq)]
pub struct JointEffort {
    /// The joint.
    pub name: String,
    /// Its largest static torque over its effort limit [1].
    pub ratio: f64,
    /// When [s].
    pub at_s: f64,
    /// Its effort limit [N m].
    pub limit_nm: f64,
}

/// What the dry run found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DryRun {
    /// Periods run.
    pub cycles: u64,
    /// Per limb, in [`LIMBS`]' order.
    pub limbs: [LimbTrouble; 4],
    /// Per joint (model order): the largest static torque, gravity plus the planned hand
    /// force ([`effort`]).
    pub effort: Vec<JointEffort>,
    /// Which arms work on the object (right, left): an idle arm that cannot hold its pose is
    /// a warning, not a reason to refuse.
    pub idle_arms: [bool; 2],
    /// The share of the task's distance the hands cover under the hand-speed limiter of
    /// Eq. (70) (its goal x_hand^ref less their last shortfall, over the distance) [1];
    /// `None` with the limiter off or for a door.
    pub limited_travel: Option<f64>,
    /// The commanded configuration every [`view3d::VIEW_PERIOD_S`] (time [s], base pose and
    /// joint targets).
    pub postures: Vec<(f64, RobotState)>,
}

/// Below this share of the task's distance covered under the limiter (ideal hands, matched
/// object), the plan is accepted with a warning: the object travels less than planned. The
/// dry run's hands carry the planned force's deflection to the end; in MuJoCo the force is
/// lower on the final approach and the object goes 3–5 points further (push_box_10kg: 73 %
/// against 76 % played with t = 1 s, 92 % against 97 % with the default t).
pub const LIMITED_TRAVEL_MIN: f64 = 0.9;

impl DryRun {
    /// The contract's verdict: `Err` where a limb cannot follow the plan; `Ok` with warnings
    /// for hands that fall short once the object slides (it then travels less than planned).
    pub fn verdict(&self) -> Result<Verified, Infeasible> {
        for (l, t) in self.limbs.iter().enumerate() {
            let leg = l < 2;
            let worst = [t.before_breakaway, t.after_breakaway]
                .into_iter()
                .flatten()
                .fold(None, |w: Option<(f64, f64)>, x| {
                    Some(w.map_or(x, |w| if x.0 > w.0 { x } else { w }))
                });
            if !leg && self.idle_arms[l - 2] {
                continue;
            }
            match (leg, worst, t.before_breakaway) {
                (true, Some((d, at)), _) if d > LEG_REACH_TOLERANCE_M => {
                    return Err(Infeasible {
                        t_s: t.first_beyond_tolerance_s.unwrap_or(at),
                        limb: LIMBS[l],
                        what: format!(
                            "its target is up to {:.0} mm out of reach (at {at:.3} s; {:.0} mm tolerated): \
                             the base runs ahead of the feet",
                            d * 1e3,
                            LEG_REACH_TOLERANCE_M * 1e3
                        ),
                    });
                }
                (false, _, Some((d, at))) if d > ARM_REACH_TOLERANCE_M => {
                    return Err(Infeasible {
                        t_s: t.first_beyond_tolerance_s.unwrap_or(at),
                        limb: LIMBS[l],
                        what: format!(
                            "the hand falls up to {:.0} mm short of the object before it gives way (at {at:.3} s; \
                             {:.0} mm tolerated): it cannot build up the force the lean balances",
                            d * 1e3,
                            ARM_REACH_TOLERANCE_M * 1e3
                        ),
                    });
                }
                (false, Some((d, at)), _) if d > ARM_SHORT_LIMIT_M => {
                    return Err(Infeasible {
                        t_s: t.first_beyond_tolerance_s.unwrap_or(at),
                        limb: LIMBS[l],
                        what: format!(
                            "the hand falls up to {:.0} mm short of its planned position (at {at:.3} s; \
                             {:.0} mm tolerated once the object slides)",
                            d * 1e3,
                            ARM_SHORT_LIMIT_M * 1e3
                        ),
                    });
                }
                (true, ..) => {
                    if let Some((q, at)) = t.knee_min.filter(|(q, _)| *q < KNEE_BENT_MIN_RAD) {
                        return Err(Infeasible {
                            t_s: at,
                            limb: LIMBS[l],
                            what: format!(
                                "its knee straightens to {q:.2} rad while walking ({KNEE_BENT_MIN_RAD} rad \
                                 at least): a stretched leg loses its foot's motion along itself, and \
                                 the trailing foot drags as it lifts"
                            ),
                        });
                    }
                }
                _ => {}
            }
        }
        if let Some(e) = self
            .effort
            .iter()
            .filter(|e| e.ratio > 1.0)
            .max_by(|a, b| a.ratio.total_cmp(&b.ratio))
        {
            return Err(Infeasible {
                t_s: e.at_s,
                limb: "a joint's torque",
                what: format!(
                    "{} needs {:.1} N m (static: gravity and the planned hand force), beyond its {:.1} N m effort limit",
                    e.name,
                    e.ratio * e.limit_nm,
                    e.limit_nm
                ),
            });
        }
        let idle = self.limbs[2..]
            .iter()
            .zip(&LIMBS[2..])
            .zip(self.idle_arms)
            .filter(|(_, idle)| *idle)
            .filter_map(|((t, name), _)| {
                let (d, at) = [t.before_breakaway, t.after_breakaway]
                    .into_iter()
                    .flatten()
                    .max_by(|a, b| a.0.total_cmp(&b.0))?;
                (d > ARM_REACH_TOLERANCE_M).then(|| {
                    format!(
                        "{name} (idle): its hand cannot hold its pose, up to {:.0} mm out of reach at {at:.3} s",
                        d * 1e3
                    )
                })
            });
        let warnings = self.limbs[2..]
            .iter()
            .zip(&LIMBS[2..])
            .zip(self.idle_arms)
            .filter(|(_, idle)| !*idle)
            .map(|(limb, _)| limb)
            .filter_map(|(t, name)| {
                let (d, at) = t.after_breakaway?;
                (d > ARM_REACH_TOLERANCE_M).then(|| {
                    format!(
                        "{name}: the hand falls up to {:.0} mm short of its planned position at {at:.3} s, \
                         after the object gave way: the object travels less than planned",
                        d * 1e3
                    )
                })
            })
            .chain(self.limited_travel.filter(|r| *r < LIMITED_TRAVEL_MIN).map(|r| {
                format!(
                    "the hand-speed limiter (Eq. 70) lets the hands cover about {:.0} % of the distance: \
                     its cap (x_ref − x) / t makes their last approach exponential with time constant t, \
                     too slow for the move's time; give the move more time, a shorter limiter.horizon_s, \
                     or play with --no-speed-limit",
                    r * 100.0
                )
            }))
            .chain(idle)
            .collect();
        Ok(Verified {
            warnings,
            postures: self.postures.clone(),
        })
    }
}

/// Why the dry run could not run.
#[derive(Debug, thiserror::Error)]
pub enum DryRunError {
    /// The model or the task cannot be set up.
    #[error("{0}")]
    Setup(String),
    /// The loop stopped (the controller had no finite solution…).
    #[error(transparent)]
    Run(#[from] RunError),
}

struct Samples<'a> {
    samples: &'a [Sample],
    k: usize,
}

impl References for Samples<'_> {
    fn first(&mut self) -> Result<Option<Sample>, RunError> {
        self.k = 1;
        Ok(self.samples.first().copied())
    }

    fn next(&mut self, _: &dyn Plant, _: &mut Controller) -> Result<Option<Sample>, RunError> {
        let s = self.samples.get(self.k).copied();
        self.k += 1;
        Ok(s)
    }
}

struct Watch {
    breakaway_s: f64,
    distance_m: f64,
    dt: f64,
    /// The legs' knee joints (right, left), model ids.
    knees: [Option<usize>; 2],
    out: DryRun,
}

fn worse(w: &mut Option<(f64, f64)>, d: f64, t: f64) {
    if w.is_none_or(|(x, _)| d > x) {
        *w = Some((d, t));
    }
}

impl Observer for Watch {
    fn cycle(&mut self, _: &dyn Sensors, c: &Cycle, _: Option<&Fall>) -> Result<(), RunError> {
        let t = c.now.t;
        let r = &c.report.rmc;
        for (l, trouble) in self.out.limbs.iter_mut().enumerate() {
            let d = r.out_of_reach_m[l];
            if d > 0.0 {
                trouble.out_of_reach_cycles += 1;
                if t < self.breakaway_s {
                    worse(&mut trouble.before_breakaway, d, t);
                } else {
                    worse(&mut trouble.after_breakaway, d, t);
                }
                let tol = if l < 2 {
                    LEG_REACH_TOLERANCE_M
                } else {
                    ARM_REACH_TOLERANCE_M
                };
                if d > tol {
                    trouble.first_beyond_tolerance_s.get_or_insert(t);
                }
            }
            trouble.clamped_cycles += u64::from(r.limb_clamped[l]);
        }
        if c.next.feet.is_some() {
            for (leg, knee) in self.knees.iter().enumerate() {
                if let Some(q) = knee.and_then(|j| c.targets.get(j)) {
                    let w = &mut self.out.limbs[leg].knee_min;
                    if w.is_none_or(|(m, _)| *q < m) {
                        *w = Some((*q, t));
                    }
                }
            }
        }
        if let Some(short) = c.report.goal_shortfall_m {
            self.out.limited_travel = Some(1.0 - short.max(0.0) / self.distance_m);
        }
        if view3d::is_view_frame(c.next.t, self.dt) {
            self.out.postures.push((
                c.next.t,
                RobotState {
                    base_pos: c.report.base_pos,
                    base_rot: c.report.base_rot,
                    q: c.targets.to_vec(),
                },
            ));
        }
        self.out.cycles += 1;
        Ok(())
    }
}

/// The plan of one dry run.
#[derive(Debug, Clone, Copy)]
pub struct DryRunPlan<'a> {
    /// The task it was compiled from.
    pub spec: &'a TaskSpec,
    /// Its samples.
    pub samples: &'a [Sample],
    /// Control period [s].
    pub dt: f64,
    /// The support polygon's vertices [m].
    pub support: &'a [[f64; 2]],
    /// x_hand^ref of Eq. (70) [m].
    pub hand_goal_x: Option<f64>,
    /// When the object gives way (the end of the preload) [s].
    pub breakaway_s: f64,
}

impl<'a> DryRunPlan<'a> {
    /// The samples of a plan of `spec` (period `dt` [s], support polygon `support` [m],
    /// x_hand^ref `hand_goal_x` [m]); the breakaway at the end of the task's preload.
    pub fn new(
        spec: &'a TaskSpec,
        samples: &'a [Sample],
        dt: f64,
        support: &'a [[f64; 2]],
        hand_goal_x: Option<f64>,
    ) -> Self {
        Self {
            spec,
            samples,
            dt,
            support,
            hand_goal_x,
            breakaway_s: spec.phases.approach_s + spec.object.t_max_s,
        }
    }

    /// A compiled trajectory of `spec`.
    pub fn of(spec: &'a TaskSpec, traj: &'a Trajectory) -> Self {
        Self::new(
            spec,
            &traj.samples,
            traj.dt,
            &traj.gains.support_polygon,
            wbc_compiler::format::plan::hand_goal_x(spec, traj),
        )
    }
}

/// Plays `plan` through the player's controller with `opts` against the ideal plant, from
/// the task's key frame of `model`.
pub fn dry_run(
    model: &RobotModel,
    plan: &DryRunPlan,
    opts: ControllerOptions,
) -> Result<DryRun, DryRunError> {
    let spec = plan.spec;
    let key = model
        .keyframe(&spec.initial_key)
        .ok_or_else(|| DryRunError::Setup(format!("no key frame '{}'", spec.initial_key)))?;
    let start = RobotState::from_qpos(model, &key.qpos)
        .ok_or_else(|| DryRunError::Setup("key frame size".into()))?;
    let active = match spec.hands.active {
        ActiveHands::Both => [true, true],
        ActiveHands::Right => [true, false],
        ActiveHands::Left => [false, true],
    };
    let force: Vec<f64> = plan
        .samples
        .iter()
        .skip(1)
        .map(|s| s.force.planned)
        .collect();
    let stance: Vec<[bool; 2]> = plan
        .samples
        .iter()
        .skip(1)
        .map(|s| s.feet.map_or([true, true], |f| f.map(|f| f.support)))
        .collect();
    let mut plant = KinematicPlant::new(
        model,
        start.clone(),
        plan.dt,
        (force, stance),
        active,
        plan.support,
    )
    .ok_or_else(|| DryRunError::Setup("the model lacks the hand or sole sites".into()))?;
    let mut controller = Controller::new(model.clone(), spec, start, plan.hand_goal_x, opts)
        .map_err(|e| DryRunError::Setup(e.to_string()))?;
    let knees = [Side::Right, Side::Left].map(|side| {
        LegGeometry::from_model(model, side)
            .ok()
            .map(|g| g.joints[KNEE])
    });
    let mut watch = Watch {
        breakaway_s: plan.breakaway_s,
        distance_m: spec.phases.distance_m,
        dt: plan.dt,
        knees,
        out: DryRun {
            idle_arms: active.map(|a| !a),
            ..DryRun::default()
        },
    };
    let mut samples = Samples {
        samples: plan.samples,
        k: 0,
    };
    runtime::run(
        &mut plant,
        &mut controller,
        &mut samples,
        &mut watch,
        &RunOptions::default(),
    )?;
    watch.out.effort = plant
        .effort()
        .iter()
        .zip(&model.joints)
        .map(|(&(ratio, at_s), j)| JointEffort {
            name: j.name.clone(),
            ratio,
            at_s,
            limit_nm: j.effort_limit,
        })
        .collect();
    Ok(watch.out)
}

/// The contract's [`Verifier`]: the dry run with `wbc play`'s default controller.
#[derive(Debug, Clone, Copy, Default)]
pub struct ControllerVerifier {
    /// The controller's settings.
    pub controller: ControllerOptions,
}

impl Verifier for ControllerVerifier {
    fn verify(
        &self,
        model: &RobotModel,
        spec: &TaskSpec,
        traj: &Trajectory,
    ) -> Result<Verified, Infeasible> {
        match dry_run(model, &DryRunPlan::of(spec, traj), self.controller) {
            Ok(d) => d.verdict(),
            Err(e) => Err(Infeasible {
                t_s: 0.0,
                limb: "the controller",
                what: e.to_string(),
            }),
        }
    }
}

/// Compiles a task as `wbc compile` does: planned, then verified by the player's controller.
pub fn compile(task: &TaskSource, opts: &CompileOptions) -> Result<Compiled, CompileError> {
    compile_with(task, opts, Some(&ControllerVerifier::default()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn effort(ratio: f64) -> JointEffort {
        JointEffort {
            name: "R_ELBOW_P".into(),
            ratio,
            at_s: 3.2,
            limit_nm: 46.99,
        }
    }

    #[test]
    fn the_verdict_names_the_limb_or_the_joint_and_the_amount() {
        let fine = DryRun {
            effort: vec![effort(0.5)],
            ..DryRun::default()
        };
        assert!(fine.verdict().unwrap().warnings.is_empty());
        let e = DryRun {
            effort: vec![effort(1.1)],
            ..DryRun::default()
        }
        .verdict()
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("R_ELBOW_P needs 51.7 N m") && e.contains("3.200 s"),
            "{e}"
        );
        let mut leg = DryRun::default();
        leg.limbs[0].after_breakaway = Some((0.02, 4.0));
        leg.limbs[0].first_beyond_tolerance_s = Some(3.9);
        let e = leg.verdict().unwrap_err().to_string();
        assert!(
            e.starts_with("right leg at 3.900 s") && e.contains("20 mm"),
            "{e}"
        );
        // A walking leg whose knee straightens is refused; bent enough, it passes.
        let mut knee = DryRun::default();
        knee.limbs[1].knee_min = Some((0.2, 6.1));
        assert!(knee.verdict().is_ok());
        knee.limbs[1].knee_min = Some((0.05, 6.1));
        let e = knee.verdict().unwrap_err().to_string();
        assert!(
            e.starts_with("left leg at 6.100 s") && e.contains("knee straightens to 0.05 rad"),
            "{e}"
        );
        // An idle arm out of reach (the fridge's left, the torso leaning away) only warns.
        let mut idle = DryRun {
            idle_arms: [false, true],
            ..DryRun::default()
        };
        idle.limbs[3].before_breakaway = Some((0.036, 6.58));
        let v = idle.verdict().unwrap();
        assert!(
            v.warnings[0].starts_with("left arm (idle)") && v.warnings[0].contains("36 mm"),
            "{:?}",
            v.warnings
        );
        let mut short = DryRun::default();
        short.limbs[2].after_breakaway = Some((0.05, 6.0));
        let v = short.verdict().unwrap();
        assert!(v.warnings[0].contains("50 mm short"), "{:?}", v.warnings);
        short.limbs[3].before_breakaway = Some((0.02, 2.5));
        let e = short.verdict().unwrap_err().to_string();
        assert!(
            e.contains("left arm") && e.contains("before it gives way"),
            "{e}"
        );
    }
}
