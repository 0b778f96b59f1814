//! `wbc play`: stream a compiled plan through RMC with analytical IK against MuJoCo HRP-4.

use std::io::IsTerminal;
use std::path::PathBuf;

use std::sync::{Arc, Mutex};

use anyhow::{Result, bail};
use wbc_compiler::format;
use wbc_compiler::stream::{ReferenceStream, StreamError};
use wbc_player::control::{ControllerOptions, HandVelocity, Method};
use wbc_player::sim::kick::{KickConfig, play_kick};
use wbc_player::sim::plant::{SHOVE_MAX_N, SHOVE_S, Shove};
use wbc_player::sim::play::{ObjectMass, PlayConfig, PlaySummary, Played, play};

use super::args::{self, SceneArg};
use super::live::Live;
use super::{Outcome, emit, emit_json};

/// `--hand-velocity`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum HandVelocityArg {
    /// The command's own velocity, open loop.
    Commanded,
    /// The hands' measured velocity (leg odometry).
    Measured,
}

/// `--method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The thesis's RMC with closed-form IK: the momentum solve moves the base and the free
    /// joints (arms, chest and neck in a kick).
    Rmc,
    /// Inverse kinematics only (thesis Fig. 11b): the base follows the CoM reference, the
    /// limbs by IK, nothing answers the momentum.
    IkOnly,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Rmc => Method::Rmc,
            MethodArg::IkOnly => Method::IkOnly,
        }
    }
}

/// `wbc play` arguments.
#[derive(clap::Args)]
pub struct PlayArgs {
    /// A plan written by `wbc compile`: a push or a pull (on its scene), or a kick (on the
    /// floor).
    pub file: PathBuf,
    /// How the whole body follows the references: `rmc` (the thesis's method) or `ik-only`
    /// (the thesis's comparison for the kick, Figs. 11–12).
    #[arg(long, value_enum, default_value_t = MethodArg::Rmc)]
    pub method: MethodArg,
    /// Scene [default: push_box for a push, fridge for a pull].
    #[arg(long, value_enum)]
    pub scene: Option<SceneArg>,
    /// The box's actual mass [kg], in (0, 1000], or `inf` for a box fixed to the floor
    /// [default: the task's].
    #[arg(long, allow_negative_numbers = true, value_parser = args::object_mass)]
    pub object_mass: Option<ObjectMass>,
    /// The box's actual friction coefficient on the floor, in [0, 2] [default: the task's].
    #[arg(long, allow_negative_numbers = true, value_parser = args::real("--friction", |m| (0.0..=2.0).contains(&m), "[0, 2]"))]
    pub friction: Option<f64>,
    /// Turn the hand-speed limit of Eq. (70) off.
    #[arg(long)]
    pub no_speed_limit: bool,
    /// Do not lead the hands by the planned force over their servo stiffness (pure position
    /// control of the hands).
    #[arg(long)]
    pub no_force_lead: bool,
    /// The velocity the hands' acceleration control integrates from: `commanded` (its own,
    /// open loop) or `measured` (the hands' by leg odometry, thesis §5.1).
    #[arg(long, value_enum, default_value_t = HandVelocityArg::Commanded)]
    pub hand_velocity: HandVelocityArg,
    /// Integral gain of the force lead's correction from the wrist sensors [m/(N s)]
    /// (0: the lead from the servo stiffness alone; default 0.005, 0.01 for plans that walk).
    #[arg(long)]
    pub force_gain: Option<f64>,
    /// Follow the plan to its end even when the robot cannot: no abort when a leg or an arm
    /// cannot follow it or the ZMP rides the sole's edge (to watch what an infeasible plan
    /// does; a fall is then likely).
    #[arg(long)]
    pub play_to_end: bool,
    /// The thesis's conventional method (§6.2.2, Figs. 21–22): the hands and feet follow the
    /// plan, the CoM does not lean for the force (held over the feet)
    #[arg(long)]
    pub conventional: bool,
    /// The fridge door's actual latch force [N], in [0, 500] [default: the thesis's 1.5 kgf,
    /// 14.7 N]; the plan keeps its own prior (`object.force_n`)
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub latch_force: Option<f64>,
    /// Walks: play the plan open loop, without the balance feedback (the stabilizer on the
    /// measured CoM and ZMP, and the swing feet's correction by leg odometry).
    #[arg(long)]
    pub no_stabilizer: bool,
    /// Walks: walk the footsteps as planned, without capture-point stepping (the next
    /// footstep moved when the measured DCM leaves its plan).
    #[arg(long)]
    pub no_step_adjust: bool,
    /// Plans that walk: shove the waist with a horizontal force FX,FY [N] (each within ±500)
    /// for 0.1 s from T [s], e.g. `--shove 60,0@3.2`: a disturbance for the balance feedback
    /// and the capture-point stepping.
    #[arg(long, value_name = "FX,FY@T", value_parser = parse_shove, allow_hyphen_values = true)]
    pub shove: Option<Shove>,
    /// Write every cycle to this MCAP file (atomically, at the end): wbc's channels, and
    /// the robot in 3D for Foxglove (`/tf`, `/scene/robot`, `/scene/markers`).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Write the log's chunks uncompressed (default: zstd).
    #[arg(long, requires = "log")]
    pub uncompressed: bool,
    /// Serve the play live over the Foxglove WebSocket protocol, on ADDR [default:
    /// 127.0.0.1:8765]: every channel of the log, the robot in 3D included. Waits for the
    /// Foxglove app to connect (Open connection → Foxglove WebSocket → ws://ADDR), then
    /// plays at real time.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, require_equals = true, default_missing_value = super::live::DEFAULT_ADDR)]
    pub live: Option<String>,
    /// With --live: as fast as the play runs, not at real time.
    #[arg(long, requires = "live")]
    pub live_fast: bool,
    /// Print the summary as JSON (and no progress bar).
    #[arg(long)]
    pub json: bool,
    /// Record the run: a folder of PNG frames (a name without an extension), a .gif, or a
    /// video through ffmpeg (.mp4, .mkv, .mov, .webm, .avi). Rendering is offscreen (EGL); a
    /// play without --record or --storyboard renders nothing.
    #[arg(long, value_name = "OUT")]
    pub record: Option<PathBuf>,
    #[command(flatten)]
    pub pictures: super::render::RecordArgs,
    /// Open MuJoCo's interactive viewer (needs a display; not available on headless machines).
    #[arg(long)]
    pub viewer: bool,
}

pub fn run(args: PlayArgs) -> Result<Outcome> {
    if let Some(g) = args.force_gain
        && !(g.is_finite() && (0.0..=0.05).contains(&g))
    {
        anyhow::bail!("--force-gain = {g} is out of range: give a gain in [0, 0.05] m/(N s)");
    }
    if args.viewer {
        bail!(
            "--viewer needs a display and MuJoCo's viewer, which this build does not include; \
             play headless and look at the log with `wbc plot` or Foxglove"
        );
    }
    if let Some(log) = &args.log
        && let Some(parent) = log.parent()
        && !parent.as_os_str().is_empty()
        && !parent.is_dir()
    {
        bail!(
            "--log {}: the folder {} does not exist",
            log.display(),
            parent.display()
        );
    }
    for (flag, out) in [("--log", &args.log), ("--record", &args.record)] {
        if let Some(out) = out {
            super::args::not_the_input(flag, out, &args.file)?;
        }
    }
    if let Some(out) = &args.record {
        super::args::video_output("--record", out)?;
    }
    let mut stream = match ReferenceStream::open(&args.file) {
        Ok(s) => s,
        Err(StreamError::Kick { kind, .. }) => return run_kick(&args, kind),
        Err(e) => return Err(e.into()),
    };
    let walks = stream.plan().walks();
    if args.no_step_adjust {
        bail!(
            "--no-step-adjust is for walks (kind = \"walk\"); {} is a push or pull plan (its \
             footsteps, if it walks, follow the object and are not adjusted)",
            args.file.display()
        );
    }
    if args.shove.is_some() && !walks {
        bail!(
            "--shove is for plans that walk (kind = \"walk\", or a push or pull with a [walk]); \
             {} is a push or pull plan whose feet stay planted",
            args.file.display()
        );
    }
    if args.no_stabilizer && !walks {
        bail!(
            "--no-stabilizer is for walks; {} is a push or pull plan whose feet stay planted",
            args.file.display()
        );
    }
    let mut cfg = PlayConfig {
        scene: args.scene.map(Into::into),
        object_mass: args.object_mass,
        friction: args.friction,
        controller: ControllerOptions {
            speed_limit: !args.no_speed_limit,
            force_lead: !args.no_force_lead,
            hand_velocity: match args.hand_velocity {
                HandVelocityArg::Commanded => HandVelocity::Commanded,
                HandVelocityArg::Measured => HandVelocity::Measured,
            },
            force_gain: args
                .force_gain
                .unwrap_or(ControllerOptions::default().force_gain),
            method: args.method.into(),
            ..ControllerOptions::default()
        },
        log: args.log.is_some(),
        compression: args::compression(args.uncompressed),
        live: None,
        play_to_end: args.play_to_end,
        conventional: args.conventional,
        latch_force_n: args.latch_force,
        shove: args.shove,
        record: if args.record.is_some() || args.pictures.storyboard.is_some() {
            Some(args.pictures.options(args.record.clone()))
        } else {
            None
        },
    };
    if walks && !args.no_stabilizer {
        cfg.controller = cfg.controller.walking();
        if let Some(g) = args.force_gain {
            cfg.controller.force_gain = g;
        }
    }
    let live = start_live(&args)?;
    let cfg = PlayConfig {
        live: live.as_ref().map(Live::shared),
        ..cfg
    };
    let bar = progress_bar(stream.duration(), args.json);
    let played = play(&mut stream, &cfg, &mut |t, total| bar.show(t, total))?;
    stop_live(live);
    report(&args, &played, text)
}

/// `--live`: the server started, a client waited for.
fn start_live(args: &PlayArgs) -> Result<Option<Arc<Mutex<Live>>>> {
    let Some(addr) = &args.live else {
        return Ok(None);
    };
    let live = Live::start(addr, !args.live_fast)?;
    eprintln!(
        "wbc: live on ws://{addr}: waiting for the Foxglove app (Open connection → Foxglove \
         WebSocket → ws://{addr})"
    );
    Ok(Some(Arc::new(Mutex::new(live))))
}

/// Lets the live server's last messages go out.
fn stop_live(live: Option<Arc<Mutex<Live>>>) {
    if let Some(l) = live
        && let Ok(mut l) = l.lock()
    {
        l.stop();
    }
}

/// A kick (thesis §6.1.1) or a walk (`kind`): on the floor scene, by `--method`; the push and
/// pull options do not apply.
fn run_kick(args: &PlayArgs, kind: &str) -> Result<Outcome> {
    let not_for_kicks = [
        ("--scene", args.scene.is_some_and(|s| s != SceneArg::Floor)),
        ("--object-mass", args.object_mass.is_some()),
        ("--friction", args.friction.is_some()),
        ("--no-speed-limit", args.no_speed_limit),
        ("--no-force-lead", args.no_force_lead),
        (
            "--hand-velocity",
            args.hand_velocity != HandVelocityArg::Commanded,
        ),
        ("--force-gain", args.force_gain.is_some()),
        ("--conventional", args.conventional),
        ("--latch-force", args.latch_force.is_some()),
    ];
    if let Some((flag, _)) = not_for_kicks.iter().find(|(_, given)| *given) {
        bail!(
            "{flag} is for push and pull plans; {} is a {kind}, played on the floor scene (choose the method with --method rmc or --method ik-only)",
            args.file.display()
        );
    }
    let kick = format::KickFile::read(&args.file)?;
    let walk = kick.metadata.task_kind == format::PlanKind::Walk;
    for (flag, given) in [
        ("--shove", args.shove.is_some()),
        ("--no-step-adjust", args.no_step_adjust),
    ] {
        if given && !walk {
            bail!("{flag} is for walks; {} is a kick", args.file.display());
        }
    }
    if args.no_stabilizer && !walk {
        bail!(
            "--no-stabilizer is for walks; {} is a kick, played open loop as the thesis did",
            args.file.display()
        );
    }
    let mut cfg = KickConfig::new(args.method.into());
    if walk && !args.no_stabilizer {
        cfg.controller = cfg.controller.walking();
    }
    if args.no_step_adjust {
        cfg.controller.step_adjust = None;
    }
    cfg.shove = args.shove;
    cfg.log = args.log.is_some();
    cfg.compression = args::compression(args.uncompressed);
    if args.record.is_some() || args.pictures.storyboard.is_some() {
        cfg.record = Some(args.pictures.options(args.record.clone()));
    }
    let live = start_live(args)?;
    cfg.live = live.as_ref().map(Live::shared);
    let bar = progress_bar(kick.metadata.duration_s, args.json);
    let played = play_kick(&kick, &cfg, &mut |t, total| bar.show(t, total))?;
    stop_live(live);
    report(args, &played, kick_text)
}

/// The progress bar on a terminal (none with `--json`).
struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    fn show(&self, t: f64, total: f64) {
        if let Some(b) = &self.0 {
            b.set_position((t * 1000.0).round() as u64);
            b.set_message(format!("{t:.2} / {total:.2} s"));
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

fn progress_bar(duration_s: f64, json: bool) -> Progress {
    Progress((!json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new((duration_s * 1000.0).round() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} playing [{bar:40}] {msg} ({elapsed} wall)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        b
    }))
}

/// Writes the log, prints the summary (as `text` puts it, or JSON) and the recording's
/// outputs; the exit status.
fn report(
    args: &PlayArgs,
    played: &Played,
    text: fn(&PlaySummary, Option<&PathBuf>) -> String,
) -> Result<Outcome> {
    if let (Some(path), Some(bytes)) = (&args.log, &played.log) {
        format::write_atomic(path, bytes)?;
    }
    let s = &played.summary;
    if args.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            #[serde(flatten)]
            summary: &'a PlaySummary,
            #[serde(skip_serializing_if = "Option::is_none")]
            record: Option<&'a wbc_player::sim::record::RecordReport>,
        }
        emit_json(&Out {
            summary: s,
            record: played.record.as_ref(),
        })?;
    } else {
        let mut o = text(s, args.log.as_ref());
        if let Some(r) = &played.record {
            if let Some(v) = &r.video {
                w!(o, "video               {v} ({} frames)", r.frames);
            }
            if let Some(b) = &r.storyboard {
                w!(o, "storyboard          {b}");
            }
            w!(
                o,
                "rendering           {:.2} s wall-clock (not in the realtime factor)",
                r.wall_s
            );
        }
        emit(&o)?;
    }
    Ok(if s.fell || s.aborted_at_s.is_some() {
        Outcome::CheckFailed
    } else {
        Outcome::Success
    })
}

/// The summary of a kick: what Fig. 12 compares, then the loop's own numbers.
fn kick_text(s: &PlaySummary, log: Option<&PathBuf>) -> String {
    let mut o = String::new();
    w!(o, "task                {} on scene {}", s.task, s.scene);
    w!(
        o,
        "method              {}",
        match s.method.as_deref() {
            Some("ik-only") => "IK only (base with the CoM reference, no momentum solve)",
            _ => "RMC (thesis Eqs. 10–13, L = 0: arms, chest and neck free)",
        }
    );
    match (&s.fall_reason, s.fall_time_s) {
        (Some(r), Some(t)) => w!(o, "fell                yes, at {t:.3} s: {r}"),
        _ => w!(o, "fell                no"),
    }
    if let Some(k) = &s.kick {
        let [x, y] = k.kick_zmp_deflection_after_m;
        w!(
            o,
            "ZMP after the kick  {x:.4} m in x, {y:.4} m in y (range from {:.2} s to the end; thesis Fig. 12 RMC 0.08 / 0.04 m, IK only 0.15 / 0.07 m)",
            k.kick_end_s
        );
        let [x, y] = k.kick_zmp_deflection_single_support_m;
        w!(
            o,
            "ZMP on one foot     {x:.4} m in x, {y:.4} m in y (range)"
        );
        let [x, y] = k.kick_zmp_off_plan_max_m;
        w!(
            o,
            "ZMP vs plan         {x:.4} m in x, {y:.4} m in y at most, on one foot"
        );
        w!(
            o,
            "swing foot          {:.4} m from its reference at most",
            k.kick_swing_foot_error_max_m
        );
        w!(
            o,
            "CoM                 {:.4} m from its reference at most (horizontal)",
            k.kick_com_error_max_m
        );
        w!(
            o,
            "waist               yaw {:.2} deg, tilt {:.2} deg at most (IMU)",
            k.kick_waist_yaw_max_deg,
            k.kick_waist_tilt_max_deg
        );
    }
    if let Some(w) = &s.walk {
        walk_text(&mut o, w);
    }
    zmp_text(&mut o, s, "the stance foot rolling on its edge");
    loop_text(&mut o, s, log);
    o
}

/// A walk's lines: footsteps, landings, the ZMP through each step.
fn walk_text(o: &mut String, w: &wbc_compiler::format::WalkOutcome) {
    let mm = |v: &[f64]| {
        v.iter()
            .map(|e| format!("{:.1}", e * 1000.0))
            .collect::<Vec<_>>()
            .join(" ")
    };
    w!(
        o,
        "footsteps           {} landed of {}; the soles moved {:.3} m along x",
        w.walk_landing_error_m.len(),
        w.walk_steps,
        w.walk_distance_m
    );
    w!(
        o,
        "landing error       {} at most; per step (mm): {}",
        w.walk_landing_error_max_m
            .map_or("—".to_string(), |e| format!("{e:.4} m")),
        mm(&w.walk_landing_error_m)
    );
    if let (Some(n), Some(m)) = (w.walk_landings_moved, w.walk_landing_move_max_m) {
        w!(
            o,
            "capture stepping    {n} landings moved from their plan, the most by {m:.4} m"
        );
    }
    let margins: Vec<f64> = w
        .walk_step_zmp_margin_min_m
        .iter()
        .map(|m| m.unwrap_or(f64::NAN))
        .collect();
    w!(
        o,
        "ZMP margin by step  (mm, the least from each lift-off to the next): {}",
        mm(&margins)
    );
    w!(
        o,
        "CoM                 {:.4} m from its reference at most (horizontal)",
        w.walk_com_error_max_m
    );
    w!(
        o,
        "waist               yaw {:.2} deg at most (IMU)",
        w.walk_waist_yaw_max_deg
    );
    if let (Some([x, y]), Some(yaw)) = (w.base_xy_final_m, w.base_yaw_final_rad) {
        w!(
            o,
            "base at the end     ({x:.3}, {y:.3}) m, heading {yaw:.3} rad ({:.1} deg)",
            yaw.to_degrees()
        );
    }
}

/// The ZMP's smallest margin and its time at the edge (`edge`: what that means here).
fn zmp_text(o: &mut String, s: &PlaySummary, edge: &str) {
    w!(
        o,
        "ZMP margin min      {}",
        zmp_margin(s.zmp_margin_min_m, s.zmp_margin_min_at_s)
    );
    w!(
        o,
        "ZMP at the edge     {:.2} s (within 2 mm: {edge})",
        s.zmp_at_edge_s
    );
}

/// The ZMP's smallest margin and when, or why there is none. A time without a finite margin
/// is when the feet first carried the weight with no sole flat on the floor: no support
/// polygon, a margin of −∞ (`null` in JSON and in the log).
fn zmp_margin(margin: Option<f64>, at: Option<f64>) -> String {
    match (margin.filter(|m| m.is_finite()), at) {
        (Some(m), Some(t)) => format!("{m:.4} m at {t:.2} s"),
        (Some(m), None) => format!("{m:.4} m"),
        (None, Some(t)) => format!(
            "— (from {t:.2} s the feet carried the weight with no sole flat on the floor: no \
             support polygon)"
        ),
        (None, None) => format!(
            "— (the feet never carried {:.0} % of the robot's weight)",
            wbc_player::runtime::balance::MIN_SUPPORT_SHARE * 100.0
        ),
    }
}

/// `v` with `digits` decimals and its unit; `—` when there is none (or it is not finite).
fn opt(v: Option<f64>, unit: &str, digits: usize) -> String {
    v.filter(|x| x.is_finite())
        .map_or("—".into(), |x| format!("{x:.digits$} {unit}"))
}

fn text(s: &PlaySummary, log: Option<&PathBuf>) -> String {
    let mut o = String::new();
    w!(o, "task                {} on scene {}", s.task, s.scene);
    match (s.scene.as_str(), s.object_mass_kg) {
        ("push_box" | "force_sensor", Some(m)) => w!(
            o,
            "object              {m} kg, friction {}",
            s.friction.map_or("—".into(), |f| format!("{f}"))
        ),
        ("push_box" | "force_sensor", None) => w!(o, "object              fixed to the floor"),
        _ => {}
    }
    w!(
        o,
        "speed limit         {}",
        if s.speed_limit { "on (Eq. 70)" } else { "off" }
    );
    if s.method.as_deref() == Some("ik-only") {
        w!(
            o,
            "method              IK only (the base with the CoM reference, no momentum solve)"
        );
    }
    if s.conventional {
        w!(
            o,
            "CoM                 held over the feet (the conventional method, thesis §6.2.2)"
        );
    }
    if let (Some(r), Some(t)) = (&s.abort_reason, s.aborted_at_s) {
        w!(
            o,
            "aborted             at {t:.3} s: {r}; the robot let go and stood up"
        );
    }
    match (&s.fall_reason, s.fall_time_s) {
        (Some(r), Some(t)) => w!(o, "fell                yes, at {t:.3} s: {r}"),
        _ => w!(o, "fell                no"),
    }
    match s.object_settled_at_s {
        Some(t) => w!(
            o,
            "object moved        {:.4} m, at rest from {t:.2} s",
            s.object_displacement_m
        ),
        None => w!(o, "object moved        {:.4} m", s.object_displacement_m),
    }
    if let Some(a) = s.door_angle_deg {
        w!(
            o,
            "door angle          {a:.1} deg (30 deg at {})",
            opt(s.door_open_30deg_at_s, "s", 2)
        );
    }
    if let Some(f) = s.sensor_force_peak_n {
        w!(
            o,
            "box sensor force    peak {f:.1} N (breakaway force reached at {})",
            opt(s.sensor_force_reached_at_s, "s", 2)
        );
    }
    if let Some(w) = &s.walk {
        walk_text(&mut o, w);
    }
    zmp_text(&mut o, s, "a foot rolling on its toe or heel");
    w!(o, "hand force peak     {:.1} N", s.hand_force_peak_n);
    if let (Some(ratio), Some(rms), Some(chatter)) =
        (s.force_ratio, s.force_tracking_rms_n, s.force_chatter_n)
    {
        w!(
            o,
            "force vs plan       {ratio:.2}× the planned force, RMS error {rms:.1} N, chatter {chatter:.2} N (std about a centred 50 ms mean)"
        );
    }
    if let (Some(rms), Some(max)) = (s.zmp_tracking_rms_m, s.zmp_deviation_max_m) {
        w!(
            o,
            "ZMP vs plan         {rms:.4} m RMS, {max:.4} m at most, during contact"
        );
    }
    if let Some(r) = s.distance_ratio {
        w!(o, "distance            {r:.2}× the task's distance");
    }
    w!(
        o,
        "hand acc peak       {:.2} m/s² commanded, {:.2} m/s² measured; limited {} cycles",
        s.hand_cmd_acc_peak_mps2,
        s.hand_acc_peak_mps2,
        s.speed_limited_cycles
    );
    loop_text(&mut o, s, log);
    o
}

/// What the loop itself measured: clamps, time, speed; and where the log went.
fn loop_text(o: &mut String, s: &PlaySummary, log: Option<&PathBuf>) {
    w!(
        o,
        "joint clamps        {} before sending{}; {} in the RMC; {} cycles out of reach",
        s.joint_limit_clamps,
        if s.clamped_joints.is_empty() {
            String::new()
        } else {
            format!(" ({})", s.clamped_joints.join(", "))
        },
        s.rmc_clamped,
        s.unreachable_cycles
    );
    if !s.joints_at_speed_limit.is_empty() {
        let worst: Vec<String> = s
            .joints_at_speed_limit
            .iter()
            .take(3)
            .map(|j| {
                format!(
                    "{} {} cycles ({:.2} rad/s)",
                    j.joint, j.cycles, j.limit_rad_s
                )
            })
            .collect();
        let more = s.joints_at_speed_limit.len().saturating_sub(3);
        w!(
            o,
            "at speed limits     {}{}",
            worst.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        );
    }
    w!(
        o,
        "simulated           {:.3} s, {} cycles of {} s, physics {} s",
        s.duration_s,
        s.cycles,
        s.dt_s,
        s.physics_dt_s
    );
    w!(o, "realtime factor     {:.1}×", s.realtime_factor);
    w!(
        o,
        "controller          p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs per cycle",
        s.controller_us_p50,
        s.controller_us_p99,
        s.controller_us_max
    );
    if let Some(l) = log {
        w!(o, "log                 {}", l.display());
    }
}

/// `--shove FX,FY@T`: a force [N] on the waist for 0.1 s from T [s].
fn parse_shove(text: &str) -> Result<Shove, String> {
    let bad = || format!("'{text}': expected FX,FY@T (newtons, seconds), e.g. 60,0@3.2");
    let (force, at) = text.split_once('@').ok_or_else(bad)?;
    let (fx, fy) = force.split_once(',').ok_or_else(bad)?;
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    let (fx, fy, at_s) = (num(fx)?, num(fy)?, num(at)?);
    for (name, f) in [("FX", fx), ("FY", fy)] {
        if !(f.is_finite() && f.abs() <= SHOVE_MAX_N) {
            return Err(format!(
                "'{text}': {name} = {f} N is outside [-{SHOVE_MAX_N}, {SHOVE_MAX_N}] N"
            ));
        }
    }
    if !(at_s.is_finite() && at_s >= 0.0) {
        return Err(format!("'{text}': T = {at_s} s must be a time >= 0 s"));
    }
    Ok(Shove {
        at_s,
        duration_s: SHOVE_S,
        force_n: [fx, fy],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A push's summary as `wbc play --json` prints it, with a ZMP margin of `margin` [m] at
    /// `at` [s].
    fn summary(margin: Option<f64>, at: Option<f64>) -> PlaySummary {
        let mut s: PlaySummary = serde_json::from_value(serde_json::json!({
            "task": "push_box_10kg", "scene": "push_box", "object_mass_kg": 10.0,
            "friction": 0.5, "speed_limit": true, "fell": false, "object_displacement_m": 0.1,
            "zmp_at_edge_s": 0.0, "hand_force_peak_n": 30.0, "hand_cmd_acc_peak_mps2": 1.0,
            "hand_acc_peak_mps2": 1.0, "hand_compliance_mm_per_n": [0.1, 0.1],
            "speed_limited_cycles": 0, "joint_limit_clamps": 0, "clamped_joints": [],
            "rmc_clamped": 0, "unreachable_cycles": 0, "duration_s": 7.0, "cycles": 1400,
            "dt_s": 0.005, "physics_dt_s": 0.001, "realtime_factor": 10.0,
            "controller_us_p50": 50.0, "controller_us_p99": 80.0, "controller_us_max": 90.0
        }))
        .unwrap();
        s.zmp_margin_min_m = margin;
        s.zmp_margin_min_at_s = at;
        s
    }

    fn margin_line(s: &PlaySummary) -> String {
        let o = text(s, None);
        o.lines()
            .find(|l| l.starts_with("ZMP margin min"))
            .unwrap()
            .to_string()
    }

    #[test]
    fn the_zmp_margin_line_gives_a_number_with_its_unit_or_the_reason_there_is_none() {
        assert_eq!(
            margin_line(&summary(Some(0.0786), Some(0.5))),
            "ZMP margin min      0.0786 m at 0.50 s"
        );
        // Loaded feet with no sole flat: a margin of −∞ (null in JSON).
        for margin in [Some(f64::NEG_INFINITY), None] {
            assert_eq!(
                margin_line(&summary(margin, Some(3.2))),
                "ZMP margin min      — (from 3.20 s the feet carried the weight with no sole \
                 flat on the floor: no support polygon)"
            );
        }
        assert_eq!(
            margin_line(&summary(None, None)),
            "ZMP margin min      — (the feet never carried 10 % of the robot's weight)"
        );
    }

    #[test]
    fn no_summary_line_prints_inf_or_nan() {
        let mut s = summary(Some(f64::NEG_INFINITY), Some(1.0));
        s.door_angle_deg = Some(10.0);
        s.door_open_30deg_at_s = Some(f64::NAN);
        s.sensor_force_peak_n = Some(20.0);
        s.sensor_force_reached_at_s = Some(f64::INFINITY);
        for o in [text(&s, None), kick_text(&s, None)] {
            let bad = o
                .split(|c: char| c.is_whitespace() || "(),".contains(c))
                .find(|w| ["inf", "-inf", "nan", "-nan"].contains(&w.to_lowercase().as_str()));
            assert_eq!(bad, None, "{o}");
        }
    }
}
