//! `wbc probe`: learn an unknown object's properties with a slow, force-feedback push, so that
//! the fast pre-planned motion can follow (thesis §6.4.1, future work).
//!
//! Pure Rust: the probe sees only what the robot measures (the wrist force/torque sensors, the
//! hands' positions by leg odometry from the joint encoders and the IMU, the ZMP from the foot
//! sensors, the GZMP margin) and produces, each cycle, the hands' and the CoM's references for
//! the controller.
//!
//! - [`estimate`]: F = μ M g + M ẍ (Eq. 63) fitted over the sliding samples.
//! - [`Prober`]: the phases, in order —
//!   1. settle;
//!   2. touch: a guarded move until the hands feel the object;
//!   3. load: the force raised at a limited rate by an admittance, the CoM leaning to balance
//!      the *measured* force, until the hands' encoders show the object moving (or the safe
//!      force is reached: it cannot be moved);
//!   4. slide: the hands push the sliding object at a steady speed, then with accelerations
//!      that swing smoothly between +a₀ and −a₀ (the distinct regimes that separate M from μ M g);
//!   5. stop;
//!   6. unload: the load phase backwards, the lean following the falling force;
//!   7. return: the hands back to where they first touched, then the CoM over the feet.

pub mod estimate;
pub mod references;
pub mod report;
pub mod run;
pub mod task;

pub use report::ProbeReport;
pub use run::probe;
pub use task::{ProbeError, ProbeTask};

use estimate::{Estimate, G, LowPass, SlideSample};

/// How far the force the probe controls (over [`FORCE_TAU_S`]) may pass the safe force, as a
/// fraction of it [1]: the lean still catching up with the load when the probe decides
/// carries the body a millimetre further onto a fixed box (measured: 7 % with the hands at
/// 1.23 m, 11 % at 1.00 m).
pub const SAFE_FORCE_TOLERANCE: f64 = 0.15;

/// The time constant of the force the prober controls: the wrist sensors' cycle means
/// low-passed [s].
pub const FORCE_TAU_S: f64 = 0.05;

/// The probe's limits and regimes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeConfig {
    /// Robot mass [kg].
    pub robot_mass_kg: f64,
    /// Hand height above the floor [m].
    pub z_hand_m: f64,
    /// The largest hand force the robot may balance by leaning [N] (from its legs' reach).
    pub max_force_n: f64,
    /// Rate at which the pushing force is raised [N/s].
    pub force_rate_n_per_s: f64,
    /// Admittance gain: hand command speed per newton of force error [m/(N s)].
    pub admittance_m_per_ns: f64,
    /// Speed of the guarded move towards the object until the hands feel it [m/s].
    pub approach_speed_mps: f64,
    /// Force that tells the hands touch the object [N].
    pub contact_force_n: f64,
    /// How far the hands' encoders must see them advance into the loaded object before it is
    /// taken to slide [m] (more than the contact's give).
    pub moving_m: f64,
    /// The lowest hand speed while sliding [m/s]: the object must not stop (a resting object's
    /// friction is not μ M g).
    pub slide_speed_mps: f64,
    /// Bounds of the acceleration's amplitude a₀ [m/s²]; the value in between is chosen from
    /// the measured breakaway force (see [`ProbeConfig::acceleration`]).
    pub acceleration_mps2: (f64, f64),
    /// The smallest friction coefficient the probe assumes when it sizes the accelerations
    /// (a heavier object than F/(μ_min g) could exceed the safe force).
    pub friction_min: f64,
    /// Time at the steady speed before the accelerations [s].
    pub steady_s: f64,
    /// Period P of the acceleration's sinusoid [s].
    pub period_s: f64,
    /// Periods pushed.
    pub periods: usize,
    /// Length of the fit's chunks [s].
    pub chunk_s: f64,
    /// Smallest ZMP margin inside the support polygon at which the force may still grow [m].
    pub zmp_guard_m: f64,
    /// Smallest distance of a working arm's joint to its range's end at which the force may
    /// still grow [rad]: leaning onto hands whose elbows are folded to their limit, the
    /// force rises with the lean alone and the arms' IK clamps.
    pub arm_guard_rad: f64,
    /// Mass below the wrist force sensors, all working hands together [kg].
    pub hand_mass_kg: f64,
    /// How far the hands may travel from the contact while probing [m] (their reach).
    pub max_travel_m: f64,
    /// The largest acceleration of the hands outside the slide's profile [m/s²].
    pub hand_acceleration_mps2: f64,
    /// Active damping while sliding: the hands' command backs off by this times their speed
    /// beyond the profile's [s] (with the arms' stiffness K, a damping of K times it).
    pub damping_s: f64,
}

impl ProbeConfig {
    /// HRP-4's defaults for a robot of `robot_mass_kg` pushing at `z_hand_m`, with `lean_m`
    /// the CoM lean its legs allow: the force is capped where it would need 80 % of that lean.
    pub fn new(robot_mass_kg: f64, z_hand_m: f64, lean_m: f64) -> Self {
        Self {
            robot_mass_kg,
            z_hand_m,
            max_force_n: 0.8 * robot_mass_kg * G * lean_m / z_hand_m,
            force_rate_n_per_s: 8.0,
            admittance_m_per_ns: 4e-4,
            approach_speed_mps: 0.01,
            contact_force_n: 5.0,
            moving_m: 0.002,
            slide_speed_mps: 0.025,
            acceleration_mps2: (0.1, 0.25),
            friction_min: 0.1,
            steady_s: 0.3,
            period_s: 0.4,
            periods: 4,
            chunk_s: 0.4,
            zmp_guard_m: 0.02,
            arm_guard_rad: 0.05,
            hand_mass_kg: 0.0,
            max_travel_m: 0.055,
            damping_s: 0.03,
            hand_acceleration_mps2: 0.5,
        }
    }

    /// The acceleration's amplitude [m/s²] for an object that broke away at `f_break` [N]: the
    /// force it adds, M a, is kept under half the headroom to the safe force for the heaviest
    /// object that force allows, M ≤ F/(μ_min g).
    pub fn acceleration(&self, f_break: f64) -> f64 {
        let m_max = f_break.max(1.0) / (self.friction_min * G);
        let headroom = (self.max_force_n - f_break).max(0.0);
        (0.5 * headroom / m_max).clamp(self.acceleration_mps2.0, self.acceleration_mps2.1)
    }
}

/// Where the probe is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProbePhase {
    /// The hands rest at the contact points.
    Settle,
    /// A guarded move until the hands feel the object.
    Touch,
    /// The force rises until the object slides.
    Load,
    /// The hands push the sliding object.
    Slide,
    /// The hands slow down.
    Stop,
    /// The force is lowered at the loading rate, the CoM leaning back with it.
    Unload,
    /// The hands back off, the CoM returns over the feet.
    Return,
    /// Finished.
    Done,
}

impl ProbePhase {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            ProbePhase::Settle => "settle",
            ProbePhase::Touch => "touch",
            ProbePhase::Load => "load",
            ProbePhase::Slide => "slide",
            ProbePhase::Stop => "stop",
            ProbePhase::Unload => "unload",
            ProbePhase::Return => "return",
            ProbePhase::Done => "done",
        }
    }
}

/// One cycle's measurements [m, N].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time [s].
    pub t: f64,
    /// The hands' x (encoder kinematics), averaged over the hands [m].
    pub hand_x: f64,
    /// Both hands' force on the object along +x (wrist sensors), averaged over the cycle [N].
    pub force_x: f64,
    /// ZMP margin inside the support polygon (foot sensors) [m], when measured.
    pub zmp_margin: Option<f64>,
    /// Margin of the generalized ZMP inside its region (feet and pressing hands) [m], when
    /// the hands press.
    pub gzmp_margin: Option<f64>,
    /// Joints the controller holds at a limit.
    pub joints_at_limit: usize,
    /// Limbs whose targets are out of reach.
    pub out_of_reach: usize,
    /// How close the working arms' joint targets come to their ranges' ends [rad]
    /// (infinite when not known).
    pub arm_limit_margin_rad: f64,
}

/// The references for the next cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeCommand {
    /// The hands' shift along x from their contact points [m].
    pub hand_dx: f64,
    /// The CoM's x offset from the ZMP reference [m].
    pub com_dx: f64,
    /// Rate of `com_dx` [m/s].
    pub com_vx: f64,
    /// The phase.
    pub phase: ProbePhase,
}

/// How the probe ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeOutcome {
    /// The object slid; its properties.
    Learned {
        /// The force at which it started to slide [N].
        breakaway_force_n: f64,
        /// When [s].
        breakaway_at_s: f64,
        /// The fit.
        estimate: Estimate,
    },
    /// The object did not move up to the largest safe force.
    CannotMove {
        /// The largest force applied [N].
        max_force_n: f64,
        /// The arms reached their joints' limits before the safe force (it was lower).
        arms_limited: bool,
    },
    /// The hands found nothing within reach.
    NothingThere,
    /// It slid, but the fit failed (too few samples, or the balance guard stopped the push).
    NoFit {
        /// The force at which it started to slide [N].
        breakaway_force_n: f64,
        /// Why.
        reason: &'static str,
    },
}

/// The probe's state machine.
#[derive(Debug, Clone)]
pub struct Prober {
    cfg: ProbeConfig,
    phase: ProbePhase,
    phase_start: f64,
    hand_dx: f64,
    hand_v: f64,
    com: LowPass,
    com_dx: f64,
    com_v: f64,
    force: LowPass,
    f_target: f64,
    f_peak: f64,
    touching: f64,
    contact_x: f64,
    breakaway: Option<(f64, f64)>,
    /// Slide: the acceleration's amplitude [m/s²].
    accel: f64,
    /// The sliding samples, and where each chunk of them starts.
    samples: Vec<SlideSample>,
    chunk_starts: Vec<usize>,
    stop_reason: Option<&'static str>,
    limits_at_slide: usize,
    /// When a working arm first came within `arm_guard_rad` of a joint limit while loading.
    arms_limited_at: Option<f64>,
    /// The hands' measured x when the probe began [m].
    x_start: f64,
    /// The arms' compliance along x at the breakaway [m/N].
    compliance: f64,
    /// The force the unloading started from [N].
    unload_from: f64,
    /// The hands' measured speed (filtered differences of the encoder kinematics) [m/s].
    speed: LowPass,
    last_x: Option<(f64, f64)>,
    damping_dx: f64,
    outcome: Option<ProbeOutcome>,
    started: bool,
}

/// One cycle's filtered measurements, shared by the phases.
struct Cycle {
    /// The hands' force, low-passed [N].
    f: f64,
    /// The hands' measured speed [m/s].
    v_meas: f64,
    /// Time in the phase [s].
    in_phase: f64,
    /// Whether the ZMP and the GZMP are clear of their regions' edges.
    zmp_ok: bool,
    /// The cycle [s].
    dt: f64,
}

impl Prober {
    /// A probe that starts with the hands at their planned contact points.
    pub fn new(cfg: ProbeConfig) -> Self {
        Self {
            cfg,
            phase: ProbePhase::Settle,
            phase_start: 0.0,
            hand_dx: 0.0,
            hand_v: 0.0,
            com: LowPass::new(0.5),
            com_dx: 0.0,
            com_v: 0.0,
            force: LowPass::new(FORCE_TAU_S),
            f_target: 0.0,
            f_peak: 0.0,
            touching: 0.0,
            contact_x: 0.0,
            breakaway: None,
            accel: 0.0,
            samples: Vec::with_capacity(4096),
            chunk_starts: Vec::new(),
            stop_reason: None,
            limits_at_slide: 0,
            arms_limited_at: None,
            x_start: 0.0,
            compliance: 1.5e-4,
            unload_from: 0.0,
            speed: LowPass::new(0.015),
            last_x: None,
            damping_dx: 0.0,
            outcome: None,
            started: false,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &ProbeConfig {
        &self.cfg
    }

    /// The phase.
    pub fn phase(&self) -> ProbePhase {
        self.phase
    }

    /// The outcome, once the probe has decided.
    pub fn outcome(&self) -> Option<ProbeOutcome> {
        self.outcome
    }

    /// Why the slide ended early, if it did.
    pub fn stop_reason(&self) -> Option<&'static str> {
        self.stop_reason
    }

    /// The acceleration's amplitude a₀ [m/s²] (0 before the object slid).
    pub fn acceleration(&self) -> f64 {
        self.accel
    }

    /// The hands' speed moved towards `v` [m/s], at no more than the hands' acceleration limit:
    /// a step in the hands' speed would jerk the arms, and their reaction tips the robot.
    fn ramp(&self, v: f64, dt: f64) -> f64 {
        let dv = self.cfg.hand_acceleration_mps2 * dt;
        self.hand_v + (v - self.hand_v).clamp(-dv, dv)
    }

    /// Unloading starts from the force `f` [N] the hands have now.
    fn start_unload(&mut self, f: f64, t: f64) {
        self.f_target = f.clamp(0.0, self.cfg.max_force_n);
        self.unload_from = self.f_target;
        self.enter(ProbePhase::Unload, t);
    }

    fn enter(&mut self, p: ProbePhase, t: f64) {
        self.phase = p;
        self.phase_start = t;
    }

    /// The hands' commanded acceleration in the slide at time `t` [m/s²]: to the steady speed,
    /// hold it, then a(τ) = a₀ sin(2π τ / P) for whole periods, so that the speed swings
    /// between the steady speed and 2 a₀ P / (2π) above it and never falls below it (the object
    /// keeps sliding). Smooth, so that it does not ring the arm's spring against the object's
    /// mass (a few hertz). `None` at the end.
    fn slide_acceleration(&mut self, t: f64) -> Option<f64> {
        let c = self.cfg;
        let in_slide = t - self.phase_start;
        let catch = 0.2;
        if in_slide < catch + c.steady_s {
            // Reach the steady speed (from whatever the breakaway left), then hold it.
            return Some(((c.slide_speed_mps - self.hand_v) / 0.1).clamp(-0.5, 0.5));
        }
        let tau = in_slide - catch - c.steady_s;
        if tau >= c.periods as f64 * c.period_s {
            return None;
        }
        Some(self.accel * (std::f64::consts::TAU * tau / c.period_s).sin())
    }

    /// One cycle of `dt` [s].
    pub fn step(&mut self, m: &Measurement, dt: f64) -> ProbeCommand {
        if !self.started {
            self.started = true;
            self.phase_start = m.t;
        }
        let f = self.force.update(m.force_x, dt);
        let v_meas = match self.last_x {
            Some((t0, x0)) if m.t > t0 => self.speed.update((m.hand_x - x0) / (m.t - t0), dt),
            _ => 0.0,
        };
        self.last_x = Some((m.t, m.hand_x));
        let c = Cycle {
            f,
            v_meas,
            in_phase: m.t - self.phase_start,
            zmp_ok: m.zmp_margin.is_none_or(|z| z > self.cfg.zmp_guard_m)
                && m.gzmp_margin.is_none_or(|z| z > self.cfg.zmp_guard_m),
            dt,
        };
        self.f_peak = self.f_peak.max(f);
        match self.phase {
            ProbePhase::Settle => self.settle(m, &c),
            ProbePhase::Touch => self.touch(m, &c),
            ProbePhase::Load => self.load(m, &c),
            ProbePhase::Slide => self.slide(m, &c),
            ProbePhase::Stop => self.stop(m, &c),
            ProbePhase::Unload => self.unload(m, &c),
            ProbePhase::Return => self.go_back(m, &c),
            ProbePhase::Done => {}
        }
        self.lean(m, f, dt);
        ProbeCommand {
            hand_dx: self.hand_dx + self.damping_dx,
            com_dx: self.com_dx,
            com_vx: self.com_v,
            phase: self.phase,
        }
    }

    /// The hands rest at the contact points.
    fn settle(&mut self, m: &Measurement, c: &Cycle) {
        self.x_start = m.hand_x;
        if c.in_phase >= 0.3 {
            self.f_peak = 0.0;
            self.enter(ProbePhase::Touch, m.t);
        }
    }

    /// A guarded move until the hands feel the object.
    fn touch(&mut self, m: &Measurement, c: &Cycle) {
        self.touching = if c.f > self.cfg.contact_force_n {
            self.touching + c.dt
        } else {
            0.0
        };
        if self.touching >= 0.05 {
            self.contact_x = m.hand_x;
            // The ramp starts low whatever the impact's spike.
            self.f_target = c.f.min(self.cfg.contact_force_n);
            self.hand_v = self.ramp(0.0, c.dt);
            self.enter(ProbePhase::Load, m.t);
        } else {
            self.hand_v = self.ramp(self.cfg.approach_speed_mps, c.dt);
            self.hand_dx += self.hand_v * c.dt;
            if self.hand_dx > 0.08 {
                self.outcome = Some(ProbeOutcome::NothingThere);
                self.enter(ProbePhase::Return, m.t);
            }
        }
    }

    /// The force rises until the object slides (or the safe force holds it).
    fn load(&mut self, m: &Measurement, c: &Cycle) {
        // Raise the target force at a limited rate, not past the safe force, and not
        // while the ZMP is near the support polygon's edge.
        let arms_ok = m.arm_limit_margin_rad > self.cfg.arm_guard_rad;
        if !arms_ok && self.arms_limited_at.is_none() {
            self.arms_limited_at = Some(m.t);
        }
        if c.zmp_ok && arms_ok && self.arms_limited_at.is_none() {
            self.f_target =
                (self.f_target + self.cfg.force_rate_n_per_s * c.dt).min(self.cfg.max_force_n);
        }
        self.hand_v = self.ramp(self.cfg.admittance_m_per_ns * (self.f_target - c.f), c.dt);
        self.hand_dx += self.hand_v * c.dt;
        // The object moves: the hands, pressing on it, advance past the contact's give
        // (from the farthest back they were while loading).
        self.contact_x = self.contact_x.min(m.hand_x);
        if m.hand_x - self.contact_x > self.cfg.moving_m && c.f > self.cfg.contact_force_n {
            self.breakaway = Some((self.f_peak, m.t));
            self.accel = self.cfg.acceleration(self.f_peak);
            // The arms' compliance: how far the command leads the hands per newton.
            let lead = self.hand_dx - (m.hand_x - self.x_start);
            self.compliance = (lead / c.f.max(self.cfg.contact_force_n)).clamp(2e-5, 1e-3);
            self.limits_at_slide = m.joints_at_limit;
            self.hand_v = self.hand_v.max(0.0);
            self.enter(ProbePhase::Slide, m.t);
        } else if self.arms_limited_at.is_some_and(|t0| m.t - t0 > 0.3) {
            // The arms at their limits without the object moving: as far as this posture
            // can push.
            self.outcome = Some(ProbeOutcome::CannotMove {
                max_force_n: self.f_peak,
                arms_limited: true,
            });
            self.start_unload(c.f, m.t);
        } else if self.f_target >= self.cfg.max_force_n && c.in_phase > 1.0 {
            // Held at the safe force for a second without moving.
            let held = self.f_target >= self.cfg.max_force_n && c.f > 0.9 * self.cfg.max_force_n;
            if held || c.in_phase > self.cfg.max_force_n / self.cfg.force_rate_n_per_s + 3.0 {
                self.outcome = Some(ProbeOutcome::CannotMove {
                    max_force_n: self.f_peak,
                    arms_limited: false,
                });
                self.start_unload(c.f, m.t);
            }
        }
    }

    /// The hands push the sliding object; the fit's samples are taken.
    fn slide(&mut self, m: &Measurement, c: &Cycle) {
        let travel = m.hand_x - self.contact_x;
        let acc = if !c.zmp_ok {
            self.stop_reason = Some("the ZMP came near the support polygon's edge");
            None
        } else if c.f > 1.25 * self.cfg.max_force_n {
            self.stop_reason = Some("the force passed the safe limit");
            None
        } else if travel > self.cfg.max_travel_m {
            self.stop_reason = Some("the hands reached the end of their travel");
            None
        } else if m.out_of_reach > 0 {
            self.stop_reason = Some("the arms reached the end of their reach");
            None
        } else {
            self.slide_acceleration(m.t)
        };
        // Samples once at the steady speed, while the hands press on the object and it
        // moves.
        let sampling = m.t - self.phase_start >= 0.2;
        let pressing = m.force_x > self.cfg.contact_force_n;
        let last = self.samples.last().copied();
        let moving = last.is_none_or(|p| m.hand_x > p.x);
        let continues = last.is_some_and(|p| (m.t - p.t - c.dt).abs() < 0.25 * c.dt)
            && !self.chunk_starts.is_empty();
        if sampling && pressing && moving {
            let chunk_len = m.t - self.chunk_start_t().unwrap_or(m.t);
            if !continues || chunk_len >= self.cfg.chunk_s {
                self.chunk_starts.push(self.samples.len());
            }
            self.samples.push(SlideSample {
                t: m.t,
                x: m.hand_x,
                f: m.force_x,
            });
        }
        match acc {
            Some(a) => {
                self.hand_v += a * c.dt;
                self.hand_dx += self.hand_v * c.dt;
                // Active damping of the object on the arms' spring: the command backs
                // off by k_d times the speed the hands have beyond the profile's.
                self.damping_dx = -self.cfg.damping_s * (c.v_meas - self.hand_v);
            }
            None => {
                self.damping_dx = 0.0;
                self.enter(ProbePhase::Stop, m.t)
            }
        }
    }

    /// The hands slow down; the fit concludes.
    fn stop(&mut self, m: &Measurement, c: &Cycle) {
        self.hand_v = (self.hand_v - self.cfg.hand_acceleration_mps2 * c.dt).max(0.0);
        self.hand_dx += self.hand_v * c.dt;
        if self.hand_v == 0.0 {
            self.outcome = Some(self.conclude());
            self.start_unload(c.f, m.t);
        }
    }

    /// The force falls at half the loading rate, the lean following it.
    fn unload(&mut self, m: &Measurement, c: &Cycle) {
        // The load phase backwards: the target force falls at half the loading rate;
        // the hands give way at the speed that lowers it so (through the arms'
        // compliance measured at the breakaway) plus the admittance on the error, so
        // that the lean can follow; letting go at once would leave the robot leaning
        // onto its toes.
        let rate = 0.5 * self.cfg.force_rate_n_per_s;
        self.f_target = (self.f_target - rate * c.dt).max(0.0);
        let v = -rate * self.compliance + self.cfg.admittance_m_per_ns * (self.f_target - c.f);
        self.hand_v = self.ramp(v, c.dt);
        self.hand_dx += self.hand_v * c.dt;
        // Done when the force is gone.
        self.touching = if c.f < self.cfg.contact_force_n && self.f_target == 0.0 {
            self.touching + c.dt
        } else {
            0.0
        };
        let limit = self.unload_from / rate + 3.0;
        // As the body leans back the hands, held on the object, may come out of reach:
        // then let go with the lean that is left (the CoM is well inside the feet). Only a
        // target out of reach: joints clamp for a few cycles when the hands turn round at
        // the unload's start, and letting go then, at the full force, sent the force to 1.6
        // times the safe limit as the body fell onto the hands.
        let out_of_reach = m.out_of_reach > 0;
        if self.touching >= 0.1 || c.in_phase > limit || out_of_reach {
            self.enter(ProbePhase::Return, m.t);
        }
    }

    /// The hands back off, the CoM returns over the feet.
    fn go_back(&mut self, m: &Measurement, c: &Cycle) {
        // Let go: the hands back off 2 cm at 0.1 m/s, still leaning (the CoM is well
        // inside the feet); then they go back to where they first touched while the
        // CoM returns over the feet.
        let speed = if c.in_phase < 0.2 { 0.1 } else { 0.05 };
        // Slowing down in time to stop where they first touched.
        let v_stop = (2.0 * self.cfg.hand_acceleration_mps2 * self.hand_dx.max(0.0)).sqrt();
        self.hand_v = self.ramp(-v_stop.min(speed), c.dt);
        self.hand_dx += self.hand_v * c.dt;
        if self.hand_dx <= 0.0 && self.com_dx.abs() < 1e-4 && self.com_v.abs() < 1e-3 {
            self.enter(ProbePhase::Done, m.t);
        }
    }

    /// Quasi-static balance of the measured force `f` [N], for a cycle of `dt` [s].
    fn lean(&mut self, m: &Measurement, f: f64, dt: f64) {
        // Quasi-static balance of the measured force: the CoM leans z_hand F / (m g) ahead of
        // the ZMP reference (Eq. 64 inverted). It follows a rising force slowly (filtered,
        // 0.05 m/s) and a falling one fast (0.15 m/s): a force that vanishes would otherwise
        // leave the robot leaning onto its toes. Back to 0 at the end.
        let slow = self.com.update(f.max(0.0), dt);
        // While unloading the force only falls, slowly: the lean follows it closely, and
        // never above the falling target (the measured force chatters above it; a lean
        // that followed it rose and pressed the body onto the hands).
        // A force above the target that the hands cannot relieve (an arm folded at its
        // limit cannot pull the hand back) is relieved by leaning back by its excess.
        let lean_force = if self.phase == ProbePhase::Unload {
            let f = f.max(0.0);
            f.min(self.f_target) - (f - self.f_target).max(0.0)
        } else {
            slow
        };
        let lean_target = match self.phase {
            ProbePhase::Return if m.t - self.phase_start < 0.2 => self.com_dx,
            ProbePhase::Return | ProbePhase::Done => 0.0,
            // Never beyond the lean that balances the safe force.
            _ => {
                self.cfg.z_hand_m * lean_force.min(self.cfg.max_force_n)
                    / (self.cfg.robot_mass_kg * G)
            }
        };
        // Unloading, or with the arms at their limits, the lean only goes back: one still
        // catching up with the load (it follows the force filtered over 0.5 s) would press
        // the body onto the hands.
        let prev = self.com_dx;
        let lean_target = if self.phase == ProbePhase::Unload || self.arms_limited_at.is_some() {
            lean_target.min(prev)
        } else {
            lean_target
        };
        // Smoothly: the lean's speed (≤ 5 cm/s) changes by at most 0.2 m/s² (a step in the
        // CoM's speed would swing the ZMP by z/g times the acceleration it takes).
        let v_des = ((lean_target - prev) / 0.3).clamp(-0.05, 0.05);
        let dv = 0.2 * dt;
        self.com_v += (v_des - self.com_v).clamp(-dv, dv);
        self.com_dx = prev + self.com_v * dt;
    }

    fn chunk_start_t(&self) -> Option<f64> {
        self.chunk_starts.last().map(|&i| self.samples[i].t)
    }

    /// The sliding samples so far.
    pub fn samples(&self) -> &[SlideSample] {
        &self.samples
    }

    fn conclude(&self) -> ProbeOutcome {
        let (fb, tb) = self.breakaway.unwrap_or((self.f_peak, 0.0));
        let mut chunks = Vec::with_capacity(self.chunk_starts.len());
        for (k, &s) in self.chunk_starts.iter().enumerate() {
            let e = self
                .chunk_starts
                .get(k + 1)
                .copied()
                .unwrap_or(self.samples.len());
            // Full-length chunks only, but the last may be short by a tenth.
            if self.samples[e - 1].t - self.samples[s].t >= 0.9 * self.cfg.chunk_s - 1e-9 {
                chunks.push(&self.samples[s..e]);
            }
        }
        match estimate::fit(&chunks, self.cfg.hand_mass_kg) {
            Some(estimate) if estimate.mass_kg > 0.0 && estimate.friction_force_n > 0.0 => {
                ProbeOutcome::Learned {
                    breakaway_force_n: fb,
                    breakaway_at_s: tb,
                    estimate,
                }
            }
            Some(_) => ProbeOutcome::NoFit {
                breakaway_force_n: fb,
                reason: "the fit gave a non-physical object (negative mass or friction)",
            },
            None => ProbeOutcome::NoFit {
                breakaway_force_n: fb,
                reason: self
                    .stop_reason
                    .unwrap_or("too few sliding samples to separate mass and friction"),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box on the floor behind a face `gap` ahead of the hands, pushed through the arms'
    /// spring and damper from the commanded hand position; sub-stepped at 1 ms.
    struct Plant {
        mass: f64,
        friction_force: f64,
        fixed: bool,
        gap: f64,
        x_box: f64,
        v_box: f64,
        force: f64,
    }

    impl Plant {
        const K: f64 = 8000.0;
        const B: f64 = 150.0;

        fn step(&mut self, cmd: f64, v_cmd: f64, dt: f64) {
            let n = 5;
            let h = dt / n as f64;
            let mut f_sum = 0.0;
            for _ in 0..n {
                let press = cmd - (self.gap + self.x_box);
                let f = if press > 0.0 {
                    (Self::K * press + Self::B * (v_cmd - self.v_box)).max(0.0)
                } else {
                    0.0
                };
                if !self.fixed && (self.v_box > 0.0 || f > self.friction_force) {
                    let a = (f - self.friction_force) / self.mass;
                    self.v_box = (self.v_box + a * h).max(0.0);
                    self.x_box += self.v_box * h;
                }
                f_sum += f;
            }
            self.force = f_sum / n as f64;
        }

        /// What the probe measures at `t` with the hands commanded to `cmd`: the hands on the
        /// box's face while they press, else where commanded; the ZMP margin `zmp` [m].
        fn measure(&self, t: f64, cmd: f64, zmp: f64) -> Measurement {
            Measurement {
                t,
                hand_x: if self.force > 0.0 {
                    self.gap + self.x_box
                } else {
                    cmd
                },
                force_x: self.force,
                zmp_margin: Some(zmp),
                gzmp_margin: None,
                joints_at_limit: 0,
                out_of_reach: 0,
                arm_limit_margin_rad: f64::INFINITY,
            }
        }
    }

    fn run(plant: &mut Plant) -> (Prober, f64) {
        let mut p = Prober::new(ProbeConfig::new(38.0, 1.0, 0.2));
        let dt = 0.005;
        let (mut cmd, mut v_cmd) = (0.0, 0.0);
        let mut t = 0.0;
        while p.phase() != ProbePhase::Done && t < 120.0 {
            plant.step(cmd, v_cmd, dt);
            t += dt;
            let c = p.step(&plant.measure(t, cmd, 0.1), dt);
            v_cmd = (c.hand_dx - cmd) / dt;
            cmd = c.hand_dx;
            assert!(c.com_dx.is_finite() && c.hand_dx.is_finite());
            // The lean never exceeds what balances the safe force.
            assert!(c.com_dx <= 1.0 * p.config().max_force_n / (38.0 * G) + 1e-9);
        }
        (p, t)
    }

    fn plant(mass: f64, mu: f64, fixed: bool, gap: f64) -> Plant {
        Plant {
            mass,
            friction_force: mu * mass * G,
            fixed,
            gap,
            x_box: 0.0,
            v_box: 0.0,
            force: 0.0,
        }
    }

    #[test]
    fn learns_mass_and_friction_of_a_sliding_box() {
        for (m, mu) in [(6.0, 0.4), (12.0, 0.3), (20.0, 0.25)] {
            let mut b = plant(m, mu, false, 0.01);
            let (p, t) = run(&mut b);
            assert_eq!(p.phase(), ProbePhase::Done, "finished by {t} s");
            let Some(ProbeOutcome::Learned {
                breakaway_force_n,
                estimate: e,
                ..
            }) = p.outcome()
            else {
                panic!("{m} kg, μ {mu}: {:?}", p.outcome());
            };
            assert!((e.mass_kg - m).abs() < 0.05 * m, "{m} kg: {e:?}");
            assert!((e.friction - mu).abs() < 0.05 * mu, "{mu}: {e:?}");
            let f = mu * m * G;
            assert!(
                (breakaway_force_n - f).abs() < 0.1 * f,
                "{breakaway_force_n}"
            );
            assert!(e.chunks >= 3 && e.mass_sigma_kg < 0.1 * m, "{e:?}");
            // It pushed the box, within the hands' travel.
            assert!(b.x_box > 0.02 && b.x_box < p.config().max_travel_m + 0.02);
        }
    }

    #[test]
    fn a_fixed_box_ends_at_the_safe_force() {
        let mut b = plant(10.0, 0.3, true, 0.01);
        let (p, _) = run(&mut b);
        let Some(ProbeOutcome::CannotMove { max_force_n, .. }) = p.outcome() else {
            panic!("{:?}", p.outcome());
        };
        let safe = p.config().max_force_n;
        assert!(
            max_force_n >= 0.95 * safe && max_force_n < 1.3 * safe,
            "{max_force_n}"
        );
        assert_eq!(b.x_box, 0.0);
        // And it let go: the hands are back where they started.
        assert_eq!(p.phase(), ProbePhase::Done);
    }

    #[test]
    fn nothing_within_reach_is_reported() {
        let mut b = plant(10.0, 0.3, false, 0.5);
        let (p, _) = run(&mut b);
        assert_eq!(p.outcome(), Some(ProbeOutcome::NothingThere));
    }

    #[test]
    fn the_balance_guard_holds_the_force() {
        // With the ZMP near the edge the force does not rise: the box never breaks away.
        let mut p = Prober::new(ProbeConfig::new(38.0, 1.0, 0.2));
        let mut b = plant(10.0, 0.3, false, 0.01);
        let (dt, mut cmd, mut v_cmd) = (0.005, 0.0, 0.0);
        for k in 0..4000 {
            b.step(cmd, v_cmd, dt);
            let c = p.step(&b.measure(k as f64 * dt, cmd, 0.01), dt);
            v_cmd = (c.hand_dx - cmd) / dt;
            cmd = c.hand_dx;
        }
        assert_eq!(b.x_box, 0.0);
        assert!(b.force < 10.0, "{}", b.force);
    }
}
