//! The kicking experiment (thesis §6.1, Tables 4–6, Fig. 13), kinematically: the kick task run
//! by the closed-form RMC and by the Jacobian RMC at several settings, timed per cycle, with the
//! swing foot's and the CoM's errors per 1-s interval; its rows for `wbc bench rmc` and their
//! markdown beside the thesis's tables.

use std::time::Instant;

use wbc_model::ik::Pose;
use wbc_model::kinematics::{KinematicsData, forward_kinematics};
use wbc_model::{RobotModel, RobotState};

use super::stats::Timing;
use crate::control::foot_pose;

/// Which RMC runs the kick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RmcMethod {
    /// Closed-form IK, [`crate::rmc::analytic`].
    Analytic(crate::rmc::analytic::Options),
    /// Jacobians, [`crate::rmc::jacobian`].
    Jacobian(crate::rmc::jacobian::Options),
}

/// The kicking experiment's outcome for one method (thesis Tables 5–6, Fig. 13).
#[derive(Debug, Clone, serde::Serialize)]
pub struct KickResult {
    /// Cycle time: median, mean, 99th percentile.
    pub cycle: Timing,
    /// Max |error| of the swing foot position per 1-s interval (0–1, 1–2, 2–3, 3–4 s), x, y, z [m].
    pub swing_foot_max_err_m: [[f64; 3]; 4],
    /// Max |error| of the CoM position per interval, x, y [m].
    pub com_max_err_m: [[f64; 2]; 4],
    /// Cycles that failed (non-finite, held still).
    pub failures: usize,
    /// Whether the run left the references by more than 5 cm (the solve went unstable).
    pub diverged: bool,
}

/// The CoM feedback of the kick experiment, P_ref = m (ξ_com^ref + K (c_ref − c)) (Eq. 67 with a
/// feedforward term).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KickFeedback {
    /// K [1/s]. The thesis gives none for Eq. (67); `wbc play`'s controller uses 20.
    pub gain_per_s: f64,
    /// c_ref is the sample the cycle ends at (and ξ_com^ref the reference's step over the
    /// cycle), instead of the one it starts from.
    pub against_next: bool,
    /// The feet's reference twists over the cycle (ξ_IK^ref of Algorithm 1) go to the
    /// Jacobian RMC as feedforward; without, its iterations close each cycle's step by the
    /// gain alone.
    pub limb_feedforward: bool,
}

impl KickFeedback {
    /// `wbc play`'s controller: K = 20 1/s against the cycle's first sample.
    pub const PLAYER: Self = Self {
        gain_per_s: 20.0,
        against_next: false,
        limb_feedforward: true,
    };
}

/// Runs the kick task (thesis §6.1, Table 4) kinematically with `method`: legs as IK joints,
/// arms, chest and neck free; P_ref = m (ξ_com^ref + K (c_ref − c)) in x, y and
/// P_z = m K (z_B,ref − z_B) (Eqs. 67–68 with a feedforward term, `feedback`), L_ref = 0.
pub fn kick_experiment(method: RmcMethod, feedback: KickFeedback) -> KickResult {
    let task = wbc_compiler::TaskSource::from_text(
        wbc_compiler::bundled::KICK,
        "kick.toml",
        std::path::Path::new("."),
    );
    let compiled = wbc_compiler::compile(&task, &wbc_compiler::CompileOptions::default())
        .expect("the bundled kick task compiles");
    let wbc_compiler::compile::Plan::Kick { spec, traj } = compiled.plan else {
        unreachable!("kick.toml is a kick task")
    };
    let model = RobotModel::hrp4();
    let rmc = crate::rmc::RmcModel::new(&model, false).expect("HRP-4 limbs");
    let key = model.keyframe(&spec.initial_key).expect("key frame");
    let mut state = RobotState::from_qpos(&model, &key.qpos).expect("qpos");
    let mut aw = crate::rmc::analytic::Workspace::new(&model, &rmc);
    let mut jw = crate::rmc::jacobian::Workspace::new(&model, &rmc);
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &state, &mut kin);
    let hands = ["r_hand", "l_hand"].map(|n| {
        let (pos, rot) =
            wbc_model::kinematics::site_pose(&model, &kin, model.site_id(n).expect("hand"));
        Pose { pos, rot }
    });
    let z_base_ref = state.base_pos.z;
    let (dt, k_fb, look) = (traj.dt, feedback.gain_per_s, feedback.against_next);
    let swing = match spec.kick.stance_foot {
        wbc_compiler::feet::Foot::Right => 1,
        wbc_compiler::feet::Foot::Left => 0,
    };
    let sole_site = model
        .site_id(if swing == 0 { "r_sole" } else { "l_sole" })
        .expect("sole");
    let mut times = Vec::with_capacity(traj.samples.len());
    let mut foot_err = [[0.0f64; 3]; 4];
    let mut com_err = [[0.0f64; 2]; 4];
    let mut failures = 0;
    // Tables 5–6 cover the four 1-s intervals up to the kick's end (not the hold after it).
    let end = traj
        .phases
        .iter()
        .find(|p| p.name == "kick")
        .map_or(f64::INFINITY, |p| p.end);
    for k in 0..traj.samples.len() - 1 {
        let (now, next) = (&traj.samples[k], &traj.samples[k + 1]);
        if next.t > end + 1e-9 {
            break;
        }
        let com = kin.com();
        let (c_now, c_next) = (
            nalgebra::Vector3::from(now.com.pos),
            nalgebra::Vector3::from(next.com.pos),
        );
        // The feedback against the sample the cycle ends at, with the reference's own step
        // as feedforward; or against the sample it starts from, with its velocity.
        let (c_ref, v_ref) = if look {
            (c_next, (c_next - c_now) / dt)
        } else {
            (c_now, nalgebra::Vector3::from(now.com.vel))
        };
        let p = (v_ref + (c_ref - com) * k_fb) * model.mass;
        let targets = crate::rmc::Targets {
            com_velocity: v_ref,
            momentum: crate::rmc::MomentumTarget {
                p: nalgebra::Vector3::new(
                    p.x,
                    p.y,
                    model.mass * k_fb * (z_base_ref - state.base_pos.z),
                ),
                l: nalgebra::Vector3::zeros(),
            },
            feet: next.feet.map(|f| foot_pose(&f)),
            hands,
            limb_velocity: feedback.limb_feedforward.then(|| {
                let foot = |i: usize| {
                    crate::rmc::twist_between(
                        &foot_pose(&now.feet[i]),
                        &foot_pose(&next.feet[i]),
                        dt,
                    )
                };
                [
                    foot(0),
                    foot(1),
                    nalgebra::Vector6::zeros(),
                    nalgebra::Vector6::zeros(),
                ]
            }),
        };
        let t0 = Instant::now();
        let ok = match method {
            RmcMethod::Analytic(o) => {
                crate::rmc::analytic::step(&model, &rmc, &mut aw, &mut state, &targets, dt, &o)
                    .is_ok()
            }
            RmcMethod::Jacobian(o) => {
                crate::rmc::jacobian::step(&model, &rmc, &mut jw, &mut state, &targets, dt, &o)
                    .is_ok()
            }
        };
        times.push(t0.elapsed().as_nanos() as f64);
        failures += usize::from(!ok);
        forward_kinematics(&model, &state, &mut kin);
        let interval = ((next.t - 1e-9).max(0.0) as usize).min(3);
        let (foot, _) = wbc_model::kinematics::site_pose(&model, &kin, sole_site);
        for i in 0..3 {
            foot_err[interval][i] =
                foot_err[interval][i].max((foot[i] - next.feet[swing].pos[i]).abs());
        }
        let com = kin.com();
        for i in 0..2 {
            com_err[interval][i] = com_err[interval][i].max((com[i] - next.com.pos[i]).abs());
        }
    }
    times.sort_unstable_by(f64::total_cmp);
    let n = times.len().max(1);
    KickResult {
        cycle: Timing {
            median_ns: times[n / 2],
            mean_ns: times.iter().sum::<f64>() / n as f64,
            p99_ns: times[(n * 99 / 100).min(n - 1)],
        },
        diverged: foot_err
            .iter()
            .flatten()
            .chain(com_err.iter().flatten())
            .any(|e| e.is_nan() || *e >= 0.05),
        swing_foot_max_err_m: foot_err,
        com_max_err_m: com_err,
        failures,
    }
}

/// One method's kick.
#[derive(Debug, serde::Serialize)]
pub struct KickRow {
    /// What runs it.
    pub method: String,
    /// The CoM feedback's gain K [1/s].
    pub com_gain_per_s: f64,
    /// Whether it feeds back against the sample the cycle ends at.
    pub com_against_next: bool,
    /// The Jacobian RMC at the thesis's K_p = 0.1: its iteration limit.
    #[serde(skip)]
    pub thesis_jacobian_iterations: Option<usize>,
    pub result: KickResult,
}

/// The Jacobian RMC at the thesis's K_p = 0.1 with at most `n` iterations, the base's
/// rotation weighted 0.1.
fn jacobian_thesis(n: usize) -> RmcMethod {
    RmcMethod::Jacobian(crate::rmc::jacobian::Options {
        max_iterations: n,
        gain: 0.1,
        base_rotation_weight: 0.1,
        ..Default::default()
    })
}

/// The kick by every method of `wbc bench rmc`, in its order: the closed form (the thesis's,
/// with other CoM feedback, with limb Jacobians) and the Jacobian RMC (10/50/100 iterations at
/// K_p = 0.1, K_p = 1, without ξ_IK^ref, with K = 200 1/s).
pub fn kick_rows() -> Vec<KickRow> {
    use crate::rmc::{analytic, jacobian};
    let mut methods: Vec<(String, Option<usize>, RmcMethod)> = vec![
        (
            "analytic (thesis)".into(),
            None,
            RmcMethod::Analytic(analytic::Options::default()),
        ),
        (
            "analytic, limb Jacobians, 2 corrections".into(),
            None,
            RmcMethod::Analytic(analytic::Options {
                momentum: analytic::MomentumSolve::LimbJacobians,
                refinements: 2,
                ..Default::default()
            }),
        ),
        (
            "analytic, limb Jacobians, 2 corrections, w_ω 0.1".into(),
            None,
            RmcMethod::Analytic(analytic::Options {
                momentum: analytic::MomentumSolve::LimbJacobians,
                refinements: 2,
                base_rotation_weight: 0.1,
                ..Default::default()
            }),
        ),
    ];
    for n in [10, 50, 100] {
        methods.push((
            format!("Jacobian, K_p = 0.1, max {n} iterations, w_ω 0.1"),
            Some(n),
            jacobian_thesis(n),
        ));
    }
    methods.push((
        "Jacobian, K_p = 1, max 10 iterations, w_ω 0.1".into(),
        None,
        RmcMethod::Jacobian(jacobian::Options {
            max_iterations: 10,
            gain: 1.0,
            base_rotation_weight: 0.1,
            ..Default::default()
        }),
    ));
    let player = KickFeedback::PLAYER;
    let mut runs: Vec<_> = methods
        .into_iter()
        .map(|(name, iterations, m)| (name, iterations, m, player))
        .collect();
    // Table 6's accuracy: the thesis gives no K for Eq. (67). A deadbeat K = 1 / dt corrects
    // the whole CoM error of the RMC's own configuration in one cycle.
    let analytic = RmcMethod::Analytic(analytic::Options::default());
    let deadbeat = KickFeedback {
        gain_per_s: 200.0,
        ..player
    };
    runs.insert(
        1,
        (
            "analytic (thesis), CoM fed back against the cycle's end sample".into(),
            None,
            analytic,
            KickFeedback {
                against_next: true,
                ..player
            },
        ),
    );
    runs.insert(
        2,
        (
            "analytic (thesis), K = 200 1/s (1 / dt)".into(),
            None,
            analytic,
            deadbeat,
        ),
    );
    runs.push((
        "Jacobian, K_p = 0.1, max 10 iterations, w_ω 0.1, without ξ_IK^ref".into(),
        None,
        jacobian_thesis(10),
        KickFeedback {
            limb_feedforward: false,
            ..player
        },
    ));
    runs.push((
        "Jacobian, K_p = 0.1, max 10 iterations, w_ω 0.1, K = 200 1/s".into(),
        None,
        jacobian_thesis(10),
        deadbeat,
    ));
    runs.into_iter()
        .map(
            |(method, thesis_jacobian_iterations, m, feedback)| KickRow {
                method,
                com_gain_per_s: feedback.gain_per_s,
                com_against_next: feedback.against_next,
                thesis_jacobian_iterations,
                result: kick_experiment(m, feedback),
            },
        )
        .collect()
}

/// What limits Table 6's CoM accuracy and Table 5's baseline, from the rows above (issue 16).
const TABLE_6_READING: &str = "\
Table 6, the CoM error of the thesis's method. The thesis gives no gain for Eq. (67). With
`wbc play`'s K = 20 1/s the feedback corrects a tenth of the error per 5 ms cycle, and the
momentum the closed-form step 2 leaves out (the limbs' IK velocities taken as given, about
20 % of a CoM translation) stays as an error of order v / K: up to 2.6 mm while the foot kicks.
Feeding back against the sample the cycle ends at (with the reference's own step as
feedforward) instead of the one it starts from changes nothing after 2 s; it halves the error in
y while the CoM shifts onto the stance foot (0.99 → 0.41 mm at 0–1 s), where the reference
moves fastest, and leaves x, where the kick's error is, as it was: the one-sample lag is not
what limits it. The gain is:
with K = 1 / dt = 200 1/s (deadbeat on the RMC's own CoM, which is kinematic, not measured,
so nothing noisy is amplified) the errors fall tenfold, to within 2× of the thesis's in seven
of the eight intervals and 0.26 mm at worst (y at 1–2 s: 19.2 µm against its 4.0 µm, the CoM
still settling onto the stance foot after the shift's preview control).
`wbc play`'s controller keeps K = 20 (`ControllerOptions::com_gain`): against MuJoCo K = 200
moved push_box_10kg's ZMP from its plan's by 12.9 mm at most instead of 13.7 mm.

Table 5, the Jacobian RMC's baseline. Algorithm 1 feeds the limbs' reference velocities
ξ_IK^ref forward and closes the error with K_p; without ξ_IK^ref (the row so named) each cycle's
whole step goes through K_p = 0.1, ten iterations close 65 % of it, and the swing foot lags by
up to 1.6 mm while it kicks. With it the lag is the linearisation's alone: 10 iterations keep
the swing foot within 2.1 µm in x and 9.7 µm in z (the thesis: 0.8 and 1.7 µm at worst), 50
within 20 nm and 95 nm (the thesis: 0.8 and 0.3 µm).
The thesis's \"100 iterations oscillate\" does not appear: the minimum-norm solve here is
damped (λ 1e-9) and the base's rotation weighted (w_ω 0.1).
";

/// The thesis's Tables 5 and 6 (max errors per 1-s interval) and its Fig. 13 remark.
const THESIS_KICK: &str = "\
Thesis (HRP-4, 5 ms cycle, its own model and solver settings), max error per interval:

| | swing foot x [nm] 0–1/1–2/2–3/3–4 s | swing foot y [nm] | swing foot z [nm] | CoM x [µm] | CoM y [µm] |
|---|---|---|---|---|---|
| analytical IK | 628.6 / 377.0 / 370.1 / 452.8 | 756.6 / 701.2 / 616.6 / 807.3 | 130.1 / 147.2 / 129.6 / 161.0 | 7.9 / 88.6 / 94.4 / 231.1 | 142.7 / 4.0 / 6.2 / 57.2 |
| numerical, 10 iterations | 805.6 / 583.2 / 172.9 / 797.9 | 1989.0 / 1130.6 / 1325.8 / 1175.4 | 1673.9 / 429.4 / 137.1 / 252.3 | 107.7 / 160.2 / 381.9 / 859.4 | 5248.0 / 1149.9 / 235.1 / 359.3 |
| numerical, 50 iterations | 144.6 / 597.1 / 144.3 / 789.3 | 344.5 / 1160.6 / 1282.8 / 1174.2 | 292.1 / 37.3 / 63.3 / 322.1 | 22.9 / 67.8 / 99.1 / 149.3 | 915.9 / 98.9 / 61.2 / 63.8 |
| numerical, 100 iterations | 60.7 / 599.2 / 128.7 / 1127.0 | 139.1 / 1164.7 / 1105.7 / 1631.9 | 118.6 / 37.5 / 100.4 / 366.6 | 11.1 / 67.9 / 117.9 / 302.0 | 372.6 / 98.9 / 80.8 / 271.7 |

The thesis's proposed method averaged about 0.3 ms per cycle on a 1.6 GHz Pentium M (Fig. 13),
with the same accuracy as 50 iterations of the original at about 1/30 of its time.
";

/// `rows` as markdown (docs/results/kick.md), with their reading and the thesis's tables.
pub fn kick_markdown(rows: &[KickRow]) -> String {
    let mut o = String::new();
    w!(
        o,
        "# The kicking experiment (thesis §6.1, Tables 4–6, Fig. 13)"
    );
    w!(o);
    w!(
        o,
        "Regenerate: `wbc bench rmc --markdown docs/results/kick.md`. Kinematic: the RMC's own state"
    );
    w!(
        o,
        "(no physics), HRP-4 model of `models/hrp4.xml`, 5 ms cycle, task `tasks/kick.toml` (CoM onto"
    );
    w!(
        o,
        "the right foot 0–1 s, left foot up 0.08 m 1–2 s, back 0.12 m 2–3 s, forward to +0.20 m 3–4 s,"
    );
    w!(
        o,
        "then held, the hold not counted). Legs are IK joints; arms, chest and neck are free. P_ref = m (ξ_com^ref +"
    );
    w!(
        o,
        "K (c_ref − c)), P_z = m K (z_B,ref − z_B), K = 20 1/s unless the row says, L_ref = 0 (Eqs. 67–69),"
    );
    w!(
        o,
        "c_ref the sample the cycle starts from unless the row says. Errors: the swing sole and the CoM\nagainst the references of the sample the cycle ends at, max per 1-s interval."
    );
    w!(o);
    w!(
        o,
        "| method | cycle median [µs] | mean [µs] | swing foot x [nm] 0–1/1–2/2–3/3–4 s | swing foot y [nm] | swing foot z [nm] | CoM x [µm] | CoM y [µm] | failed cycles |"
    );
    w!(o, "|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        if r.result.diverged {
            w!(
                o,
                "| {} | {:.1} | {:.1} | diverged (> 5 cm off) | | | | | {} |",
                r.method,
                r.result.cycle.median_ns * 1e-3,
                r.result.cycle.mean_ns * 1e-3,
                r.result.failures
            );
            continue;
        }
        let f = |i: usize| {
            r.result
                .swing_foot_max_err_m
                .iter()
                .map(|e| format!("{:.1}", e[i] * 1e9))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let c = |i: usize| {
            r.result
                .com_max_err_m
                .iter()
                .map(|e| format!("{:.1}", e[i] * 1e6))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        w!(
            o,
            "| {} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} |",
            r.method,
            r.result.cycle.median_ns * 1e-3,
            r.result.cycle.mean_ns * 1e-3,
            f(0),
            f(1),
            f(2),
            c(0),
            c(1),
            r.result.failures
        );
    }
    w!(o);
    w!(
        o,
        "Reading: w_ω is the weight of the base's angular velocity in the minimum-norm momentum solve."
    );
    w!(
        o,
        "Unweighted (w_ω = 1), the solves that satisfy L = 0 exactly roll the waist while the CoM moves"
    );
    w!(
        o,
        "onto the stance foot, until a leg turns singular and the run diverges; w_ω = 0.1 lets the free"
    );
    w!(
        o,
        "arms and chest take the angular momentum instead. The thesis's analytic step 2 satisfies the"
    );
    w!(
        o,
        "momentum only approximately, so it does not roll the waist and needs no weight; its CoM error"
    );
    w!(
        o,
        "comes from that approximation (the CoM feedback catches it). The swing foot of the analytic"
    );
    w!(
        o,
        "methods is exact: closed-form IK puts it on its reference every cycle."
    );
    w!(o);
    w!(
        o,
        "The dynamic result, the kick played in MuJoCo by the RMC and by IK only (thesis Figs. 11–12,"
    );
    w!(
        o,
        "its ZMP deflection after the kick): [kick-play.md](kick-play.md), `wbc play --method`."
    );
    w!(o);
    o.push_str(TABLE_6_READING);
    w!(o);
    o.push_str(THESIS_KICK);
    o
}
