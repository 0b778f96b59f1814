//! What the probe found ([`ProbeReport`]) and the task file it writes for the fast motion
//! ([`learned_task`]): the template with the measured object, its comments kept.

use serde::Serialize;
use toml_edit::{DocumentMut, Item, Table, value};
use wbc_compiler::task::TaskSpec;
use wbc_compiler::trajectory::Trajectory;

use super::estimate::Estimate;
use super::references::ProbeStats;
use super::task::{ProbeError, ProbeTask};
use super::{ProbeOutcome, Prober};
use crate::runtime::fall::Fall;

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
    /// The largest force the hands applied, low-passed over 50 ms like the force the probe
    /// controls [N]: within the safe force plus [`super::SAFE_FORCE_TOLERANCE`].
    pub max_force_50ms_n: f64,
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

impl ProbeReport {
    /// The report of a probe that ended with `prober`'s state, having seen `stats`, fallen
    /// with `fall`, moved the object by `displacement` [m]. The fast motion's fields and the
    /// learned file are filled by the caller.
    pub fn new(
        prober: &Prober,
        stats: &ProbeStats,
        fall: Option<&Fall>,
        displacement: f64,
    ) -> Self {
        let cfg = prober.config();
        let push_s = match (stats.touched_at, stats.released_at) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        };
        let mut report = Self {
            outcome: "no_fit",
            message: String::new(),
            mass_kg: None,
            mass_sigma_kg: None,
            friction: None,
            friction_sigma: None,
            force_n: None,
            force_sigma_n: None,
            breakaway_force_n: None,
            max_force_n: stats.max_force,
            max_force_50ms_n: stats.max_force_50ms,
            safe_force_n: cfg.max_force_n,
            acceleration_amplitude_mps2: (prober.acceleration() > 0.0)
                .then_some(prober.acceleration()),
            slide_ended_early: prober.stop_reason(),
            fit_samples: 0,
            fit_chunks: 0,
            fell: fall.is_some(),
            zmp_margin_min_m: stats.zmp_margin_min,
            gzmp_margin_min_m: stats.gzmp_margin_min,
            object_displacement_m: displacement,
            duration_s: stats.t,
            push_s,
            fast_motion_s: None,
            fast_push_s: None,
            speedup: None,
            push_speedup: None,
            fast_motion_error: None,
            realtime_factor: 0.0,
            task_toml: None,
        };
        if let Some(f) = fall {
            report.outcome = "fell";
            report.message = format!(
                "the robot fell: {} at {:.2} s; no task written",
                f.reason, f.time_s
            );
            return report;
        }
        match prober.outcome() {
            Some(ProbeOutcome::Learned {
                breakaway_force_n,
                estimate: e,
                ..
            }) => report.learned(&e, breakaway_force_n),
            Some(ProbeOutcome::CannotMove {
                max_force_n,
                arms_limited,
            }) => {
                report.outcome = "cannot_move";
                report.message = if arms_limited {
                    format!(
                        "the object did not move up to {max_force_n:.1} N, where the arms reached \
                         their joints' limits leaning onto it (the legs' safe limit is {:.1} N): it \
                         is fixed or too heavy for this posture; no task written",
                        cfg.max_force_n
                    )
                } else {
                    format!(
                        "the object did not move up to {max_force_n:.1} N, the largest force the \
                         robot can balance here (safe limit {:.1} N): it is fixed or too heavy; \
                         no task written",
                        cfg.max_force_n
                    )
                };
            }
            Some(ProbeOutcome::NothingThere) => {
                report.outcome = "nothing_there";
                report.message = "the hands felt nothing within 8 cm of the planned contact; no \
                                  task written"
                    .into();
            }
            Some(ProbeOutcome::NoFit {
                breakaway_force_n,
                reason,
            }) => {
                report.breakaway_force_n = Some(breakaway_force_n);
                report.message = format!(
                    "the object slid at {breakaway_force_n:.1} N, but its mass and friction \
                     could not be separated: {reason}; no task written"
                );
            }
            None => {}
        }
        report
    }

    fn learned(&mut self, e: &Estimate, breakaway_force_n: f64) {
        self.outcome = "learned";
        self.mass_kg = Some(e.mass_kg);
        self.mass_sigma_kg = Some(e.mass_sigma_kg);
        self.friction = Some(e.friction);
        self.friction_sigma = Some(e.friction_sigma);
        self.force_n = Some(e.friction_force_n);
        self.force_sigma_n = Some(e.friction_force_sigma_n);
        self.breakaway_force_n = Some(breakaway_force_n);
        self.fit_samples = e.samples;
        self.fit_chunks = e.chunks;
        self.message = format!(
            "M = {:.2} ± {:.2} kg, μ = {:.3} ± {:.3}, F_max = {:.2} ± {:.2} N (it broke away at \
             {breakaway_force_n:.1} N)",
            e.mass_kg,
            e.mass_sigma_kg,
            e.friction,
            e.friction_sigma,
            e.friction_force_n,
            e.friction_force_sigma_n
        );
    }

    /// The learned fast motion `traj` of task `learned`, beside the probe.
    pub fn fast_motion(&mut self, learned: &TaskSpec, traj: &Trajectory) {
        let ph = &learned.phases;
        let fast = traj.samples.last().map_or(0.0, |s| s.t);
        let fast_push = learned.object.t_max_s + ph.move_s + ph.release_s;
        self.fast_motion_s = Some(fast);
        self.fast_push_s = Some(fast_push);
        self.speedup = (fast > 0.0).then(|| self.duration_s / fast);
        self.push_speedup = (fast_push > 0.0).then(|| self.push_s / fast_push);
    }
}

/// The learned task: the template (its comments and layout kept) with the measured object,
/// and a comment block at the top saying how it was measured. Returns the text and the task
/// it parses to.
pub fn learned_task(
    task: &ProbeTask,
    e: &Estimate,
    f_break: f64,
    prober: &Prober,
    report: &ProbeReport,
) -> Result<(String, TaskSpec), ProbeError> {
    let mut doc: DocumentMut = task
        .template_source
        .parse()
        .map_err(|e| ProbeError::Task(format!("the template task: {e}")))?;
    doc["name"] = value(format!("learned_{}", task.template.name));
    // The robot is the bundled one (the probe ran it); a path would be relative to the template.
    doc.remove("model");
    if !doc.contains_table("object") {
        doc["object"] = Item::Table(Table::new());
    }
    let round = |x: f64, d: i32| (x * 10f64.powi(d)).round() / 10f64.powi(d);
    doc["object"]["mass_kg"] = value(round(e.mass_kg, 3));
    doc["object"]["friction"] = value(round(e.friction, 4));
    doc["object"]["force_n"] = value(round(e.friction_force_n, 2));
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
         # '{tpl}', whose text follows.\n\n",
        scene = task.scene,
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
        tpl = task.template.name,
    );
    let full = format!("{header}{doc}");
    // The file must be a valid task.
    let spec = TaskSpec::from_toml(&full, "the learned task")
        .map_err(|e| ProbeError::Task(format!("the learned task does not parse: {e}")))?;
    Ok((full, spec))
}
