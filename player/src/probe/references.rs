//! The probe as the play loop's [`References`]: the template's approach, then each cycle the
//! [`Prober`]'s command from what the robot measures — the wrist sensors' force averaged over
//! the last cycle, the hands and the CoM by leg odometry (encoders, the IMU's attitude), the
//! ZMP from the foot sensors, and the generalized ZMP with the pressing hands as contacts.

use nalgebra::Vector3;
use wbc_compiler::balance::ConvexPolygon;
use wbc_compiler::trajectory::Sample;
use wbc_model::G;

use super::estimate::LowPass;
use super::{Measurement, ProbePhase, Prober};
use crate::control::Controller;
use crate::plant::Plant;
use crate::runtime::balance::{GzmpTracker, MIN_SUPPORT_SHARE, zmp_reading};
use crate::runtime::{Cycle, References, RunError};
use wbc_model::ik::{Side, arm::ArmGeometry};

/// Longest probe [s] (simulated).
pub const MAX_PROBE_S: f64 = 60.0;

/// What the probe saw, beside the prober's own state. Forces in newtons, lengths in metres,
/// times in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProbeStats {
    /// Smallest ZMP margin inside the support polygon.
    pub zmp_margin_min: Option<f64>,
    /// Smallest margin of the generalized ZMP inside its region.
    pub gzmp_margin_min: Option<f64>,
    /// Largest force of the working hands (cycle means).
    pub max_force: f64,
    /// Largest force of the working hands low-passed over the prober's 50 ms, the force it
    /// controls (the cycle means spike with the contact's chatter).
    pub max_force_50ms: f64,
    /// When the hands first touched (the load began).
    pub touched_at: Option<f64>,
    /// When they let go (the return began).
    pub released_at: Option<f64>,
    /// Time at the end.
    pub t: f64,
}

/// The probe's references.
pub struct ProbeReferences<'a> {
    /// The state machine.
    pub prober: Prober,
    /// What it saw.
    pub stats: ProbeStats,
    approach: &'a [Sample],
    contact: Sample,
    zmp_x: f64,
    active: Vec<usize>,
    k: usize,
    encoders: Vec<f64>,
    polygon: ConvexPolygon,
    gzmp: GzmpTracker,
    last_limits: (usize, usize),
    force_50ms: LowPass,
    /// The working arms' joints (from the model, on the first measurement).
    arm_joints: Option<Vec<usize>>,
    min_support_n: f64,
    mass: f64,
    progress: &'a mut dyn FnMut(f64, &str),
}

impl<'a> ProbeReferences<'a> {
    /// `approach`: the template's plan up to and including the contact sample (planned for a
    /// negligible force, sampled every `dt` [s]); `active`: the working hands; the robot of
    /// `mass` [kg] with `nq` joints. `progress` gets (time [s], phase) after every cycle.
    pub fn new(
        prober: Prober,
        (approach, dt): (&'a [Sample], f64),
        active: Vec<usize>,
        (mass, nq): (f64, usize),
        progress: &'a mut dyn FnMut(f64, &str),
    ) -> Self {
        let contact = *approach.last().expect("an approach of at least one sample");
        Self {
            prober,
            stats: ProbeStats::default(),
            force_50ms: LowPass::new(super::FORCE_TAU_S),
            arm_joints: None,
            approach,
            contact,
            zmp_x: contact.zmp.reference[0],
            active,
            k: 0,
            encoders: vec![0.0; nq],
            polygon: ConvexPolygon::default(),
            gzmp: GzmpTracker::new(dt),
            last_limits: (0, 0),
            min_support_n: MIN_SUPPORT_SHARE * mass * G,
            mass,
            progress,
        }
    }

    /// The hands' x by leg odometry, averaged over the working hands [m].
    fn hand_x(&self, hands: &[Vector3<f64>; 2]) -> f64 {
        self.active.iter().map(|&i| hands[i].x).sum::<f64>() / self.active.len().max(1) as f64
    }

    /// What the robot measures now, at time `t`.
    fn measure(&mut self, plant: &dyn Plant, controller: &mut Controller) -> Measurement {
        plant.encoders(&mut self.encoders);
        // (`runtime::run` has given the controller the IMU's attitude for this cycle.)
        let odo = controller.measure(&self.encoders);
        let f = plant.wrist_forces_mean();
        let force_x = self.active.iter().map(|&i| f[i].x).sum::<f64>();
        self.gzmp.push(odo.com_from_feet);
        let zmp = zmp_reading(plant, &mut self.polygon, self.min_support_n);
        let zmp_margin = zmp.margin.filter(|m| *m != f64::NEG_INFINITY);
        let mut gzmp_margin = None;
        if let Some(m) = zmp_margin {
            let s = &mut self.stats;
            s.zmp_margin_min = Some(s.zmp_margin_min.map_or(m, |w| w.min(m)));
            // The GZMP with the hands as contacts while they press on the object.
            if force_x > 1.0 {
                let hands = self
                    .active
                    .iter()
                    .map(|&i| (odo.hands_from_feet[i], Vector3::new(-1.0, 0.0, 0.0)));
                let (mass, com) = (self.mass, odo.com_from_feet);
                if let Some(a) =
                    self.gzmp
                        .analyze(&self.polygon, plant.floor_height(), hands, mass, com, G)
                    && a.margin.is_finite()
                {
                    gzmp_margin = Some(a.margin);
                    let s = &mut self.stats;
                    s.gzmp_margin_min =
                        Some(s.gzmp_margin_min.map_or(a.margin, |w| w.min(a.margin)));
                }
            }
        }
        Measurement {
            t: self.stats.t,
            hand_x: self.hand_x(&odo.hands_from_feet),
            force_x,
            zmp_margin,
            gzmp_margin,
            joints_at_limit: self.last_limits.0,
            out_of_reach: self.last_limits.1,
            arm_limit_margin_rad: self.arm_limit_margin(controller),
        }
    }

    /// The prober's command as a sample: the contact sample with the hands shifted and the
    /// CoM leaning.
    fn command(&mut self, m: &Measurement, dt: f64) -> Sample {
        let cmd = self.prober.step(m, dt);
        let mut s: Sample = self.contact;
        s.t = self.stats.t + dt;
        s.com.pos[0] = self.zmp_x + cmd.com_dx;
        s.com.vel = [cmd.com_vx, 0.0, 0.0];
        s.com.acc = [0.0; 3];
        for &i in &self.active {
            s.hands[i].pos[0] = self.contact.hands[i].pos[0] + cmd.hand_dx;
            s.hands[i].vel = [0.0; 3];
            s.hands[i].acc = [0.0; 3];
        }
        s.force.planned = 0.0;
        s.force.reference = 0.0;
        s
    }

    /// How close the working arms' joint targets are to their ranges' ends [rad].
    fn arm_limit_margin(&mut self, controller: &Controller) -> f64 {
        let model = controller.model();
        if self.arm_joints.is_none() {
            let sides = [Side::Right, Side::Left];
            self.arm_joints = Some(
                self.active
                    .iter()
                    .filter_map(|&i| ArmGeometry::from_model(model, sides[i]).ok())
                    .flat_map(|g| g.joints)
                    .collect(),
            );
        }
        let q = &controller.state().q;
        self.arm_joints
            .iter()
            .flatten()
            .map(|&j| {
                let jt = &model.joints[j];
                (q[j] - jt.lower).min(jt.upper - q[j])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The phase's name: the approach, then the prober's phases.
    fn phase_name(&self) -> &'static str {
        if self.k < self.approach.len() - 1 {
            "approach"
        } else {
            self.prober.phase().name()
        }
    }
}

impl References for ProbeReferences<'_> {
    fn first(&mut self) -> Result<Option<Sample>, RunError> {
        Ok(self.approach.first().copied())
    }

    fn next(
        &mut self,
        plant: &dyn Plant,
        controller: &mut Controller,
    ) -> Result<Option<Sample>, RunError> {
        if self.stats.t >= MAX_PROBE_S || self.prober.phase() == ProbePhase::Done {
            return Ok(None);
        }
        let m = self.measure(plant, controller);
        let n_approach = self.approach.len() - 1;
        Ok(Some(if self.k < n_approach {
            self.approach[self.k + 1]
        } else {
            self.command(&m, plant.period())
        }))
    }

    fn after_cycle(&mut self, plant: &dyn Plant, c: &Cycle) {
        self.last_limits = (c.report.rmc.clamped, c.report.rmc.unreachable);
        self.stats.t = c.next.t;
        // The force of the cycle just run, averaged over it.
        let f = plant.wrist_forces_mean();
        let force_x = self.active.iter().map(|&i| f[i].x).sum::<f64>();
        self.stats.max_force = self.stats.max_force.max(force_x);
        let filtered = self.force_50ms.update(force_x, plant.period());
        self.stats.max_force_50ms = self.stats.max_force_50ms.max(filtered);
        let t = self.stats.t;
        match self.prober.phase() {
            ProbePhase::Load if self.stats.touched_at.is_none() => self.stats.touched_at = Some(t),
            ProbePhase::Return if self.stats.released_at.is_none() => {
                self.stats.released_at = Some(t)
            }
            _ => {}
        }
        let phase = self.phase_name();
        (self.progress)(t, phase);
        self.k += 1;
    }
}
