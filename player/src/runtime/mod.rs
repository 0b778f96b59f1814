//! The play loop: one loop over a [`Plant`] for everything that drives the robot — a compiled
//! plan streamed from its file (`wbc play`, [`play`]) or the probe's state machine
//! (`wbc probe`, [`crate::probe::run`]). Pure Rust: what would run on the robot.
//!
//! Each control period: the encoders are read; the [`References`] give the next sample (the
//! probe's from what the robot measures); the [`Controller`] computes the joint targets; they
//! are clamped to the joint ranges ([`clamp`]) and sent; the plant steps; the fall test
//! ([`fall`]) and the [`Observer`] (statistics, the log) see the result.
//!
//! - [`balance`]: the ZMP from the foot sensors, the GZMP with the hands as contacts.
//! - [`fall`]: when the robot has fallen.
//! - [`fidelity`]: how faithfully a play delivers its plan's force, ZMP and distance.
//! - [`clamp`]: joint targets within range.
//! - [`conventional`]: the thesis's conventional method, the CoM held over the feet.
//! - [`guard`]: when the plan must be abandoned; [`recovery`]: standing up again after it.
//! - [`play`]: `wbc play`'s references, statistics and log.
//! - [`kick`]: the same for a kick (thesis §6.1.1).
//! - [`observer_thread`]: an observer on a thread of its own, fed [`readings`] copied from
//!   the plant.

pub mod balance;
pub mod clamp;
pub mod conventional;
pub mod fall;
pub mod fidelity;
pub mod guard;
pub mod kick;
pub mod observer_thread;
pub mod play;
pub mod readings;
pub mod recovery;
pub mod steps;

use std::time::Instant;

use wbc_compiler::balance::ConvexPolygon;
use wbc_compiler::stream::StreamError;
use wbc_compiler::trajectory::Sample;

use crate::control::{ControlError, Controller, CycleReport};
use crate::plant::{Command, Plant, PlantError, Sensors};
use fall::{Fall, fallen_in};

/// Why a run stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The reference file.
    #[error(transparent)]
    Stream(#[from] StreamError),
    /// The controller.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The plant.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// Writing the log.
    #[error("log: {0}")]
    Log(String),
    /// References that cannot be played as they are.
    #[error("the references: {0}")]
    Reference(String),
    /// References with no sample at all.
    #[error("the reference has no samples")]
    Empty,
}

/// Where the references come from.
pub trait References {
    /// The sample at t = 0 (the state the robot starts in); `None`: no samples at all.
    fn first(&mut self) -> Result<Option<Sample>, RunError>;
    /// The sample for the next period, from what the robot measures now (`plant`'s sensors,
    /// the `controller`'s odometry); `None`: the run is over.
    fn next(
        &mut self,
        plant: &dyn Plant,
        controller: &mut Controller,
    ) -> Result<Option<Sample>, RunError>;
    /// After the plant has stepped: the period's outcome, for references that learn from it.
    fn after_cycle(&mut self, _plant: &dyn Plant, _cycle: &Cycle) {}
}

/// One control period, as the observers see it once the plant has stepped.
#[derive(Debug, Clone, Copy)]
pub struct Cycle<'a> {
    /// The references at the period's start.
    pub now: &'a Sample,
    /// The references at its end (the time the plant is at now).
    pub next: &'a Sample,
    /// What the controller commanded and measured.
    pub report: &'a CycleReport,
    /// The encoders at the period's start [rad].
    pub encoders: &'a [f64],
    /// The joint targets sent [rad].
    pub targets: &'a [f64],
    /// The controller's compute time [µs].
    pub controller_us: f64,
}

/// Sees every period once the plant has stepped (statistics, logs, progress).
pub trait Observer {
    /// One period; `fall` is the first fall, if the robot has fallen by now.
    fn cycle(
        &mut self,
        plant: &dyn Sensors,
        cycle: &Cycle,
        fall: Option<&Fall>,
    ) -> Result<(), RunError>;
}

/// An observer, then a progress report (time, duration) [s] after each period it has seen:
/// the report stays on the loop's thread when the observer does not
/// ([`observer_thread::observe_on_thread`]).
pub struct WithProgress<'a> {
    /// The observer.
    pub inner: &'a mut dyn Observer,
    /// Called with (the period's end time, `duration_s`) [s].
    pub progress: &'a mut dyn FnMut(f64, f64),
    /// The run's duration [s].
    pub duration_s: f64,
}

impl Observer for WithProgress<'_> {
    fn cycle(
        &mut self,
        plant: &dyn Sensors,
        cycle: &Cycle,
        fall: Option<&Fall>,
    ) -> Result<(), RunError> {
        self.inner.cycle(plant, cycle, fall)?;
        (self.progress)(cycle.next.t, self.duration_s);
        Ok(())
    }
}

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// End the run at the first fall (the probe) instead of playing on (`wbc play`, which
    /// reports what happened to the end).
    pub stop_on_fall: bool,
    /// The hands grasp what they touch while the references say they are in contact (a pull:
    /// the hook on the handle).
    pub grasp_on_contact: bool,
    /// Abandon the references for a [`recovery::Recovery`] when the [`guard`] says the robot
    /// cannot follow them; `None`: follow them to the end whatever happens.
    pub guard: Option<guard::GuardOptions>,
    /// The task's direction along x (+1 push, −1 pull), for the recovery.
    pub sign: f64,
}

/// The plan abandoned: why, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct Abort {
    /// What the guard saw.
    pub reason: String,
    /// Trajectory time [s].
    pub time_s: f64,
}

/// What the loop itself counted.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunStats {
    /// Control periods run.
    pub cycles: u64,
    /// The first fall.
    pub fall: Option<Fall>,
    /// When and why the references were abandoned.
    pub abort: Option<Abort>,
    /// Joint targets clamped to a joint's range before sending.
    pub joint_limit_clamps: u64,
    /// Per joint (model order): whether it was clamped before sending.
    pub clamped_joints: Vec<bool>,
    /// Joint clamps inside the RMC, summed over the periods.
    pub rmc_clamped: u64,
    /// Per joint (model order): periods before a fall in which its command moved by its
    /// velocity limit ([`at_speed_limit`]).
    pub at_speed_limit: Vec<u64>,
    /// Periods with a limb target out of reach.
    pub unreachable_cycles: u64,
    /// The controller's compute time of each period [µs].
    pub controller_us: Vec<f64>,
    /// The hands' compliance along x used for the force lead (right, left) [m/N].
    pub hand_compliance: [f64; 2],
    /// Where the loop's wall-clock time went.
    pub times: LoopTimes,
}

/// Where a run's wall-clock time went [s], for `wbc bench play`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopTimes {
    /// Reading the sensors and the references, before the controller.
    pub sense_s: f64,
    /// The controller's cycles.
    pub control_s: f64,
    /// Clamping and sending the targets, the fall test and the guard.
    pub command_s: f64,
    /// The plant's steps (the physics).
    pub physics_s: f64,
    /// The observers (statistics, the log, progress).
    pub observe_s: f64,
}

/// Runs `controller` on `plant` with `references` until they end (or the robot falls, with
/// `opts.stop_on_fall`).
pub fn run(
    plant: &mut dyn Plant,
    controller: &mut Controller,
    references: &mut dyn References,
    observer: &mut dyn Observer,
    opts: &RunOptions,
) -> Result<RunStats, RunError> {
    let nq = controller.model().nq();
    let dt = plant.period();
    let mut stats = RunStats {
        clamped_joints: vec![false; nq],
        at_speed_limit: vec![0; nq],
        ..RunStats::default()
    };
    let mut q_before = vec![0.0; nq];
    let (mut encoders, mut targets) = (vec![0.0; nq], vec![0.0; nq]);
    let Some(mut now) = references.first()? else {
        return Err(RunError::Empty);
    };
    let mut lead_set = false;
    let mut guard = opts.guard.map(|g| guard::Guard::new(g, dt));
    let mut recovery: Option<recovery::Recovery> = None;
    let mass = controller.model().mass;
    let min_support = balance::MIN_SUPPORT_SHARE * mass * wbc_model::G;
    let mut polygon = ConvexPolygon::default();
    let mut clock = Instant::now();
    // The time since the last lap, added to `slot`.
    let mut lap = |slot: &mut f64| {
        let now = Instant::now();
        *slot += (now - clock).as_secs_f64();
        clock = now;
    };
    loop {
        plant.encoders(&mut encoders);
        // The IMU's attitude for the leg odometry (Eq. 70's x_hand, the probe's measurements).
        controller.set_base_rotation_estimate(Some(plant.base_attitude()));
        let next = match recovery.as_mut() {
            Some(r) => r.next(plant, controller)?,
            None => references.next(plant, controller)?,
        };
        let Some(next) = next else {
            break;
        };
        let f = plant.wrist_forces_mean();
        controller.set_wrist_forces([f[0].x, f[1].x]);
        controller.set_zmp_measurement(balance::measured_zmp(plant, min_support));
        lap(&mut stats.times.sense_s);
        q_before.copy_from_slice(&controller.state().q);
        let t0 = Instant::now();
        let report = controller.step(&now, &next, &encoders, dt)?;
        let controller_us = t0.elapsed().as_secs_f64() * 1e6;
        lap(&mut stats.times.control_s);
        stats.controller_us.push(controller_us);
        stats.joint_limit_clamps += clamp::clamp_targets(
            &controller.model().joints,
            &controller.state().q,
            &encoders,
            &mut targets,
            &mut stats.clamped_joints,
        );
        stats.rmc_clamped += report.rmc.clamped as u64;
        if stats.fall.is_none() {
            at_speed_limit(
                &controller.model().joints,
                (&q_before, &controller.state().q),
                dt,
                &mut stats.at_speed_limit,
            );
        }
        stats.unreachable_cycles += u64::from(report.rmc.unreachable > 0);
        let grasp = next.hands.map(|h| opts.grasp_on_contact && h.contact);
        plant.send(&Command { q: &targets, grasp });
        // At the first contact: the hands' servo compliance, for the force lead.
        if !lead_set && next.hands.iter().any(|h| h.contact) {
            lead_set = true;
            stats.hand_compliance = plant.hand_compliance_x();
            controller.set_hand_compliance(stats.hand_compliance);
        }
        lap(&mut stats.times.command_s);
        plant.step()?;
        lap(&mut stats.times.physics_s);
        stats.cycles += 1;
        if stats.fall.is_none()
            && let Some(truth) = plant.truth()
            && let Some(reason) = fallen_in(&truth, plant.floor_height())
        {
            stats.fall = Some(Fall {
                reason,
                time_s: next.t,
            });
        }
        // The guard watches the manipulation: before the contact and once the hands have let
        // go, the plan itself is what brings the robot back over its feet.
        let manipulating = next.hands.iter().any(|h| h.active && h.contact);
        if recovery.is_none()
            && manipulating
            && let Some(g) = guard.as_mut()
        {
            let margin = balance::zmp_reading(plant, &mut polygon, min_support).margin;
            if let Some(reason) = g.check(&report.rmc, margin) {
                stats.abort = Some(Abort {
                    reason,
                    time_s: next.t,
                });
                recovery = Some(recovery::Recovery::new(
                    &next,
                    &report,
                    opts.sign,
                    min_support,
                ));
            }
        }
        let cycle = Cycle {
            now: &now,
            next: &next,
            report: &report,
            encoders: &encoders,
            targets: &targets,
            controller_us,
        };
        if recovery.is_none() {
            references.after_cycle(plant, &cycle);
        }
        lap(&mut stats.times.command_s);
        observer.cycle(plant, &cycle, stats.fall.as_ref())?;
        lap(&mut stats.times.observe_s);
        if opts.stop_on_fall && stats.fall.is_some() {
            break;
        }
        now = next;
    }
    if stats.fall.is_none() {
        stats.fall = falling_at_end(plant, &mut polygon, min_support, now.t);
    }
    Ok(stats)
}

/// A fall in progress when the run ends: the feet carry almost nothing, or the CoM is well
/// outside the support polygon.
fn falling_at_end(
    plant: &dyn Plant,
    polygon: &mut ConvexPolygon,
    min_support: f64,
    t: f64,
) -> Option<Fall> {
    let z = balance::zmp_reading(plant, polygon, min_support);
    let reason = if z.support_n < min_support {
        Some(format!(
            "falling at the end: the feet carry {:.0} N, under {:.0} N",
            z.support_n, min_support
        ))
    } else if let (Some(truth), Some(m)) = (plant.truth(), z.margin)
        && m.is_finite()
    {
        let d = polygon.signed_distance(&truth.com.xy());
        (d < -FALLING_COM_OUTSIDE_M).then(|| {
            format!(
                "falling at the end: the CoM is {:.3} m outside the support polygon",
                -d
            )
        })
    } else {
        None
    };
    reason.map(|reason| Fall { reason, time_s: t })
}

/// A CoM this far outside the support polygon at the end of a run is falling [m].
pub const FALLING_COM_OUTSIDE_M: f64 = 0.02;

/// Share of a joint's velocity limit over one period at which its command counts as running
/// at the limit (the IK's continuity clamp leaves it exactly there) [1].
const AT_SPEED_LIMIT_SHARE: f64 = 0.999;

/// Counts into `counts` (model order) the joints whose command moved from `q0` to `q1`
/// [rad] in `dt` [s] by their velocity limit.
pub fn at_speed_limit(
    joints: &[wbc_model::Joint],
    (q0, q1): (&[f64], &[f64]),
    dt: f64,
    counts: &mut [u64],
) {
    for (((j, a), b), n) in joints.iter().zip(q0).zip(q1).zip(counts.iter_mut()) {
        let step = j.velocity_limit * dt;
        if step.is_finite() && step > 0.0 && (b - a).abs() >= AT_SPEED_LIMIT_SHARE * step {
            *n += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(velocity_limit: f64) -> wbc_model::Joint {
        wbc_model::Joint {
            name: "J".into(),
            link: 0,
            axis: nalgebra::Vector3::x(),
            lower: -1.0,
            upper: 1.0,
            velocity_limit,
            effort_limit: f64::INFINITY,
            servo_kp: 0.0,
        }
    }

    #[test]
    fn a_command_that_moves_by_its_joints_limit_counts_as_at_it() {
        // 2 rad/s over 5 ms: 0.01 rad a period. A joint without a limit never counts.
        let joints = [joint(2.0), joint(2.0), joint(f64::INFINITY)];
        let mut n = [0; 3];
        at_speed_limit(&joints, (&[0.0; 3], &[-0.01, 0.009, 5.0]), 0.005, &mut n);
        assert_eq!(n, [1, 0, 0]);
    }
}
