//! `wbc compile`: task spec → reference trajectories in one MCAP file.

use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;
use wbc_compiler::options::Solver;
use wbc_compiler::{CompileOptions, TaskSource, format};
use wbc_player::sim::trial::MujocoTrial;

use super::{Outcome, emit, emit_json};

/// `wbc compile` arguments.
#[derive(clap::Args)]
pub struct CompileArgs {
    /// The task spec (TOML), e.g. tasks/push_box_10kg.toml.
    pub task: PathBuf,
    /// The MCAP file to write (written atomically: nothing is left on failure).
    #[arg(short, long)]
    pub output: PathBuf,
    /// How the CoM is planned: `lq`, the thesis's preview control, or `qp`, the same cost over
    /// the whole horizon with the ZMP kept inside the support polygon (clarabel).
    #[arg(long, value_enum, default_value_t = SolverArg::Lq)]
    pub solver: SolverArg,
    /// Compile even when balancing the force needs more lean than the legs allow (a warning
    /// instead of an error), e.g. to play the thesis's heavy-box experiments.
    #[arg(long)]
    pub allow_infeasible: bool,
    /// Write the file's chunks uncompressed (default: zstd).
    #[arg(long)]
    pub uncompressed: bool,
    /// When the task is refused, also try its nearest variants (the timing left to the
    /// compiler, a shorter distance, a lighter object, the hands lower or higher; a walk: its
    /// step timing left to the compiler, shorter steps, slower steps; each compiled and played
    /// as this command does) and print those that compile as TOML snippets.
    #[arg(long)]
    pub suggest: bool,
    /// Also write the task with the durations `wbc compile` chose written in (each marked
    /// `# chosen by wbc compile`), to review, diff or reuse; written atomically.
    #[arg(long, value_name = "OUT.toml")]
    pub write_task: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `--solver`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum SolverArg {
    /// Preview control.
    Lq,
    /// Constrained QP.
    Qp,
}

/// How the QP plan differs from the LQ one.
#[derive(Serialize)]
struct QpVsLq {
    /// Largest |x_com(QP) − x_com(LQ)| [m].
    com_x_max_diff_m: f64,
    /// Smallest ZMP margin of each [m].
    zmp_margin_min_lq_m: f64,
    zmp_margin_min_qp_m: f64,
}

#[derive(Serialize)]
struct Summary {
    task: String,
    output: String,
    samples: usize,
    dt_s: f64,
    duration_s: f64,
    bytes: usize,
    robot_mass_kg: f64,
    lean_max_m: f64,
    com_x_range_m: (f64, f64),
    zmp_margin_min_m: f64,
    force_reference_peak_n: f64,
    solver: String,
    qp_vs_lq: Option<QpVsLq>,
    warnings: Vec<String>,
    /// The durations chosen, in the timeline's order, when the task left some out.
    timing_chosen: Option<Vec<ChosenDuration>>,
    /// The search: candidates compiled and played, and its wall-clock time [s].
    timing_search: Option<TimingSearch>,
    /// The plays in MuJoCo that accepted the plan.
    plays: Vec<PlayLine>,
}

/// One chosen duration.
#[derive(Serialize)]
struct ChosenDuration {
    field: &'static str,
    value_s: f64,
}

#[derive(Serialize)]
struct TimingSearch {
    candidates: usize,
    played: usize,
    scale: f64,
    search_s: f64,
}

/// One play of the verdict.
#[derive(Serialize)]
struct PlayLine {
    mass_ratio: f64,
    object_mass_kg: f64,
    fell: bool,
    aborted_at_s: Option<f64>,
    distance_ratio: Option<f64>,
    zmp_margin_min_m: f64,
    done_at_s: Option<f64>,
}

fn min_margin(t: &wbc_compiler::trajectory::Trajectory) -> f64 {
    t.samples
        .iter()
        .map(|s| s.zmp.support_margin)
        .fold(f64::INFINITY, f64::min)
}

pub fn run(args: CompileArgs) -> Result<Outcome> {
    super::args::not_the_input("-o", &args.output, &args.task)?;
    let task = TaskSource::read(&args.task)?;
    if let Some(out) = &args.write_task {
        super::args::not_the_input("--write-task", out, &args.task)?;
    }
    let opts = CompileOptions {
        solver: match args.solver {
            SolverArg::Lq => Solver::Lq,
            SolverArg::Qp => Solver::Qp,
        },
        allow_infeasible: args.allow_infeasible,
        played_tolerance: false,
    };
    let outcome = match wbc_player::fastest::compile(&task, &opts, Some(&MujocoTrial)) {
        Ok(o) => o,
        Err(e) => {
            if args.suggest {
                suggestions(&task, &opts);
            }
            return Err(e.into());
        }
    };
    let compiled = &outcome.compiled;
    let bytes = compiled.to_bytes_with(super::args::compression(args.uncompressed))?;
    if let Some(out) = &args.write_task {
        let text = outcome.completed_source.as_deref().unwrap_or(&task.text);
        format::write_atomic(out, text.as_bytes())?;
    }
    format::write_atomic(&args.output, &bytes)?;
    for w in &compiled.warnings {
        eprintln!("wbc: warning: {w}");
    }
    let (dt_s, samples, duration_s) = compiled.timing();
    let Some(m) = compiled.motion() else {
        return kick_summary(
            &args,
            compiled.name(),
            (samples, dt_s, duration_s),
            bytes.len(),
            (outcome.walk.as_ref(), outcome.chosen.as_ref()),
        );
    };
    let traj = &m.traj;
    let summary = Summary {
        task: compiled.name().to_string(),
        output: args.output.display().to_string(),
        samples,
        dt_s,
        duration_s,
        bytes: bytes.len(),
        robot_mass_kg: compiled.robot.mass_kg,
        lean_max_m: traj.gains.lean_max_m,
        com_x_range_m: m.com_x_range,
        zmp_margin_min_m: min_margin(traj),
        force_reference_peak_n: traj
            .samples
            .iter()
            .map(|s| s.force.reference.abs())
            .fold(0.0, f64::max),
        solver: traj.gains.solver.clone(),
        qp_vs_lq: m.lq.as_ref().map(|lq| QpVsLq {
            com_x_max_diff_m: lq
                .samples
                .iter()
                .zip(&traj.samples)
                .map(|(a, b)| (a.com.pos[0] - b.com.pos[0]).abs())
                .fold(0.0, f64::max),
            zmp_margin_min_lq_m: min_margin(lq),
            zmp_margin_min_qp_m: min_margin(traj),
        }),
        warnings: compiled.warnings.clone(),
        timing_chosen: outcome.chosen.as_ref().map(chosen_durations),
        timing_search: outcome.chosen.as_ref().map(timing_search),
        plays: play_lines(&outcome.plays, m.spec.object.mass_kg),
    };
    if args.json {
        return emit_json(&summary).map(|()| Outcome::Success);
    }
    emit(&text(&summary))?;
    Ok(Outcome::Success)
}

/// The search that chose the timing.
fn timing_search(c: &wbc_player::fastest::Chosen) -> TimingSearch {
    TimingSearch {
        candidates: c.candidates,
        played: c.played,
        scale: c.scale,
        search_s: c.search_s,
    }
}

/// The chosen durations, in the timeline's order.
fn chosen_durations(c: &wbc_player::fastest::Chosen) -> Vec<ChosenDuration> {
    c.durations
        .iter()
        .map(|(d, v)| ChosenDuration {
            field: d.field(),
            value_s: *v,
        })
        .collect()
}

/// The verdict's plays, against an object planned at `mass_kg` [kg].
fn play_lines(plays: &[wbc_player::fastest::trial::TrialPlay], mass_kg: f64) -> Vec<PlayLine> {
    plays
        .iter()
        .map(|p| PlayLine {
            mass_ratio: p.mass_ratio,
            object_mass_kg: mass_kg * p.mass_ratio,
            fell: p.fell,
            aborted_at_s: p.aborted_at_s,
            distance_ratio: p.distance_ratio,
            zmp_margin_min_m: p.zmp_margin_min_m,
            done_at_s: p.done_at_s,
        })
        .collect()
}

/// The summary as text.
fn text(summary: &Summary) -> String {
    let range = summary.com_x_range_m;
    let mut o = String::new();
    w!(
        o,
        "compiled '{}' → {} ({} bytes)",
        summary.task,
        summary.output,
        summary.bytes
    );
    w!(
        o,
        "samples       {} × {} s = {:.3} s",
        summary.samples,
        summary.dt_s,
        summary.duration_s
    );
    w!(
        o,
        "force peak    {:.2} N (reference)",
        summary.force_reference_peak_n
    );
    w!(
        o,
        "CoM lean      {:.4} m max from the ZMP reference (legs reach CoM x in [{:.3}, {:.3}] m)",
        summary.lean_max_m,
        range.0,
        range.1
    );
    w!(
        o,
        "ZMP margin    {:.4} m min (planned ZMP inside the support polygon)",
        summary.zmp_margin_min_m
    );
    if let Some(d) = &summary.qp_vs_lq {
        w!(
            o,
            "QP vs LQ      CoM x differs by {:.4} m at most; ZMP margin min {:.4} m (QP) vs {:.4} m (LQ)",
            d.com_x_max_diff_m,
            d.zmp_margin_min_qp_m,
            d.zmp_margin_min_lq_m
        );
    }
    timing_lines(&mut o, summary);
    o
}

/// `--suggest`: the refused task's variants that compile, on stderr (the refusal follows).
fn suggestions(task: &TaskSource, opts: &CompileOptions) {
    use wbc_player::fastest::suggest;
    let kind = wbc_compiler::task_file::kind_of(&task.text, &task.origin);
    let found = match kind.as_deref() {
        Ok("walk") => suggest::suggest_walk(task, opts, &MujocoTrial),
        Ok("kick") | Err(_) => return,
        Ok(_) => match wbc_compiler::task::TaskSpec::from_toml(&task.text, &task.origin) {
            Ok(spec) => suggest::suggest(task, &spec, opts, &MujocoTrial),
            Err(_) => return,
        },
    };
    if found.is_empty() {
        eprintln!("wbc: --suggest: none of the variants tried compiles");
    }
    for s in found {
        eprintln!("wbc: would compile with {}:\n{}\n", s.what, s.snippet);
    }
}

/// The chosen timing and its search, as text.
fn chosen_lines(o: &mut String, chosen: Option<&[ChosenDuration]>, search: Option<&TimingSearch>) {
    if let (Some(chosen), Some(search)) = (chosen, search) {
        let list: Vec<String> = chosen
            .iter()
            .map(|c| format!("{} = {} s", c.field, c.value_s))
            .collect();
        w!(o, "timing        chosen: {}", list.join(", "));
        w!(
            o,
            "search        {} candidates, {} played in MuJoCo, {:.2} s",
            search.candidates,
            search.played,
            search.search_s
        );
    }
}

/// The chosen timing and the plays, as text.
fn timing_lines(o: &mut String, summary: &Summary) {
    chosen_lines(
        o,
        summary.timing_chosen.as_deref(),
        summary.timing_search.as_ref(),
    );
    for p in &summary.plays {
        let done = p
            .done_at_s
            .map_or("not done".to_string(), |t| format!("done at {t:.2} s"));
        let aborted = p
            .aborted_at_s
            .map_or(String::new(), |t| format!(", guard aborts at {t:.2} s"));
        let moved = p
            .distance_ratio
            .map_or(String::new(), |d| format!(", moved {d:.2}× the distance"));
        w!(
            o,
            "played        {:.1} kg ({}× planned): stands{aborted}, ZMP margin {:.4} m min{moved}, {done}",
            p.object_mass_kg,
            p.mass_ratio,
            p.zmp_margin_min_m
        );
    }
}

/// The summary of a compiled kick or walk task (CoM and feet references, no object):
/// `(samples, dt [s], duration [s])`, and a walk's play on the floor.
fn kick_summary(
    args: &CompileArgs,
    name: &str,
    (samples, dt_s, duration_s): (usize, f64, f64),
    bytes: usize,
    (walk, chosen): (
        Option<&wbc_player::fastest::trial::WalkPlay>,
        Option<&wbc_player::fastest::Chosen>,
    ),
) -> Result<Outcome> {
    let timing_chosen = chosen.map(chosen_durations);
    let timing_search = chosen.map(timing_search);
    if args.json {
        emit_json(&serde_json::json!({
            "task": name,
            "output": args.output.display().to_string(),
            "samples": samples,
            "dt_s": dt_s,
            "duration_s": duration_s,
            "bytes": bytes,
            "walk_play": walk.map(|w| serde_json::json!({
                "fell": w.fell.is_some(),
                "zmp_margin_min_m": w.zmp_margin_min_m,
                "distance_m": w.distance_m,
            })),
            "timing_chosen": timing_chosen,
            "timing_search": timing_search,
        }))?;
    } else {
        let mut o = String::new();
        w!(
            o,
            "compiled '{name}' → {} ({bytes} bytes)",
            args.output.display()
        );
        w!(o, "samples       {samples} × {dt_s} s = {duration_s:.3} s");
        chosen_lines(&mut o, timing_chosen.as_deref(), timing_search.as_ref());
        if let Some(w) = walk {
            let stands = match &w.fell {
                Some((t, _)) => format!("falls at {t:.2} s"),
                None => "stands".into(),
            };
            w!(
                o,
                "played        on the floor: {stands}, ZMP margin {:.4} m min, walked {:.3} m",
                w.zmp_margin_min_m,
                w.distance_m
            );
        }
        emit(&o)?;
    }
    Ok(Outcome::Success)
}
