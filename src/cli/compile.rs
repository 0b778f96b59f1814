//! `wbc compile`: task spec → reference trajectories in one MCAP file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;
use wbc_compiler::{mcap_io, plan, task::TaskSpec};
use wbc_player::model::{self, mjcf};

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
}

fn min_margin(t: &wbc_compiler::trajectory::Trajectory) -> f64 {
    t.samples
        .iter()
        .map(|s| s.zmp.support_margin)
        .fold(f64::INFINITY, f64::min)
}

/// A compiled task and what it was made from.
pub struct Compiled {
    /// The spec.
    pub spec: TaskSpec,
    /// The spec's source text.
    pub source: String,
    /// The robot as the planner saw it.
    pub robot: wbc_compiler::robot::RobotDescription,
    /// The plan.
    pub traj: wbc_compiler::trajectory::Trajectory,
    /// The CoM x range the legs reach (min, max) [m].
    pub com_x_range: (f64, f64),
}

/// Reads the task and its robot and plans. With `allow_infeasible`, a lean beyond what the
/// legs reach is a warning in the trajectory instead of an error.
pub fn compile_task(path: &Path, allow_infeasible: bool, solver: plan::Solver) -> Result<Compiled> {
    let (spec, source) = TaskSpec::from_file(path)?;
    let model_path = path.parent().unwrap_or(Path::new(".")).join(&spec.model);
    // A task that names no model (the default path) compiles anywhere: when no models/ folder
    // is beside it, the bundled HRP-4 (the same file) is used.
    let mut bundled_note = None;
    let text = match std::fs::read_to_string(&model_path) {
        Ok(t) => t,
        Err(_) if spec.model == Path::new(wbc_compiler::task::DEFAULT_MODEL) => {
            bundled_note = Some(format!(
                "model: {} not found beside the task; used the bundled HRP-4 model",
                model_path.display()
            ));
            wbc_player::assets::HRP4.text.to_string()
        }
        Err(e) => {
            return Err(e).with_context(|| {
                format!(
                    "model = {:?}: cannot read {}",
                    spec.model,
                    model_path.display()
                )
            });
        }
    };
    let robot = mjcf::from_str(&text).with_context(|| format!("model {}", model_path.display()))?;
    let desc = model::describe(&robot, &text, &spec.initial_key)
        .with_context(|| format!("model {}", model_path.display()))?;
    let feet = plan::stance_feet(&spec, &desc);
    let range = model::lean_available(&robot, &spec.initial_key, feet, spec.com.height_m)
        .with_context(|| {
            format!(
                "{}: stance and com.height_m = {} m",
                path.display(),
                spec.com.height_m
            )
        })?;
    let opts = plan::PlanOptions {
        solver,
        com_x_range_m: Some(range),
    };
    let mut traj = match plan::plan(&spec, &desc, &opts) {
        Err(e @ plan::PlanError::InfeasibleLean { .. }) if allow_infeasible => {
            let mut t = plan::plan(
                &spec,
                &desc,
                &plan::PlanOptions {
                    solver,
                    com_x_range_m: None,
                },
            )?;
            t.warnings
                .push(format!("compiled with --allow-infeasible: {e}"));
            t
        }
        other => other.with_context(|| path.display().to_string())?,
    };
    traj.warnings.extend(bundled_note);
    Ok(Compiled {
        spec,
        source,
        robot: desc,
        traj,
        com_x_range: range,
    })
}

/// A kick task (thesis §6.1): CoM and feet references, no object.
fn run_kick(args: &CompileArgs, text: &str) -> Result<Outcome> {
    let path = &args.task;
    let spec = wbc_compiler::kick::KickSpec::from_toml(text, &path.display().to_string())?;
    let model_path = path.parent().unwrap_or(Path::new(".")).join(&spec.model);
    let model_text = std::fs::read_to_string(&model_path).with_context(|| {
        format!(
            "model = {:?}: cannot read {}",
            spec.model,
            model_path.display()
        )
    })?;
    let robot =
        mjcf::from_str(&model_text).with_context(|| format!("model {}", model_path.display()))?;
    let desc = model::describe(&robot, &model_text, &spec.initial_key)
        .with_context(|| format!("model {}", model_path.display()))?;
    let traj = wbc_compiler::kick::plan(&spec, &desc);
    let bytes =
        wbc_compiler::kick::to_bytes(&spec, text, &desc, &traj).map_err(anyhow::Error::msg)?;
    mcap_io::write_atomic(&args.output, &bytes)?;
    let duration = traj.samples.last().map_or(0.0, |s| s.t);
    if args.json {
        emit_json(&serde_json::json!({
            "task": spec.name,
            "output": args.output.display().to_string(),
            "samples": traj.samples.len(),
            "dt_s": traj.dt,
            "duration_s": duration,
            "bytes": bytes.len(),
        }))?;
    } else {
        let mut o = String::new();
        w!(
            o,
            "compiled '{}' → {} ({} bytes)",
            spec.name,
            args.output.display(),
            bytes.len()
        );
        w!(
            o,
            "samples       {} × {} s = {:.3} s",
            traj.samples.len(),
            traj.dt,
            duration
        );
        emit(&o)?;
    }
    Ok(Outcome::Success)
}

pub fn run(args: CompileArgs) -> Result<Outcome> {
    let text = std::fs::read_to_string(&args.task)
        .with_context(|| format!("cannot read {}", args.task.display()))?;
    if wbc_compiler::task::kind_of(&text, &args.task.display().to_string())? == "kick" {
        return run_kick(&args, &text);
    }
    let Compiled {
        spec,
        source,
        robot: desc,
        traj,
        com_x_range: range,
    } = compile_task(
        &args.task,
        args.allow_infeasible,
        match args.solver {
            SolverArg::Lq => plan::Solver::Lq,
            SolverArg::Qp => plan::Solver::Qp,
        },
    )?;
    let qp_vs_lq = match args.solver {
        SolverArg::Lq => None,
        SolverArg::Qp => {
            let lq = compile_task(&args.task, true, plan::Solver::Lq)?.traj;
            Some(QpVsLq {
                com_x_max_diff_m: lq
                    .samples
                    .iter()
                    .zip(&traj.samples)
                    .map(|(a, b)| (a.com.pos[0] - b.com.pos[0]).abs())
                    .fold(0.0, f64::max),
                zmp_margin_min_lq_m: min_margin(&lq),
                zmp_margin_min_qp_m: min_margin(&traj),
            })
        }
    };
    let bytes = mcap_io::to_bytes(&spec, &source, &desc, &traj).map_err(anyhow::Error::msg)?;
    mcap_io::write_atomic(&args.output, &bytes)?;
    for w in &traj.warnings {
        eprintln!("wbc: warning: {w}");
    }
    let summary = Summary {
        task: spec.name.clone(),
        output: args.output.display().to_string(),
        samples: traj.samples.len(),
        dt_s: traj.dt,
        duration_s: traj.samples.last().map_or(0.0, |s| s.t),
        bytes: bytes.len(),
        robot_mass_kg: desc.mass_kg,
        lean_max_m: traj.gains.lean_max_m,
        com_x_range_m: range,
        zmp_margin_min_m: min_margin(&traj),
        force_reference_peak_n: traj
            .samples
            .iter()
            .map(|s| s.force.reference.abs())
            .fold(0.0, f64::max),
        solver: traj.gains.solver.clone(),
        qp_vs_lq,
        warnings: traj.warnings.clone(),
    };
    if args.json {
        emit_json(&summary)?;
    } else {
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
        emit(&o)?;
    }
    Ok(Outcome::Success)
}
