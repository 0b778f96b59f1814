//! Running a sweep's cells: every distinct plan compiled once (as `wbc compile` does: the
//! timing a task leaves out chosen, the player's contract and the plays), then every cell
//! played headless, in parallel over `jobs` threads, each play with its own MuJoCo model and
//! data. The rows come back in cell order whatever the number of threads.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use wbc_compiler::compile::CompileError;
use wbc_compiler::stream::ReferenceStream;
use wbc_compiler::{CompileOptions, TaskSource};

use super::SweepError;
use super::cells::{Cell, PlanVariant};
use super::results::Row;
use crate::control::ControllerOptions;
use crate::fastest::FastestError;
use crate::sim::play::{ObjectMass, PlayConfig, play};
use crate::sim::trial::MujocoTrial;

/// A compiled plan: where its file is, and whether the contract accepted it.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledPlan {
    /// The plan file.
    pub path: PathBuf,
    /// Why `wbc compile` refused it (it was then compiled with `--allow-infeasible`).
    pub refusal: Option<String>,
    /// Why it could not be compiled at all.
    pub error: Option<String>,
}

/// Compiles `plan` into `dir/plan-{index}.mcap`.
fn compile_one(plan: &PlanVariant, dir: &Path) -> Result<CompiledPlan, SweepError> {
    let path = dir.join(format!("plan-{:04}.mcap", plan.index));
    let source = TaskSource::from_text(plan.text.clone(), plan.task.clone(), &plan.dir);
    let mut refusal = None;
    // As `wbc compile` compiles it: the timing a task leaves out chosen, a planted push played
    // against its mass tolerance.
    let compile = |opts: &CompileOptions| {
        crate::fastest::compile(&source, opts, Some(&MujocoTrial)).map(|o| o.compiled)
    };
    let compiled = match compile(&CompileOptions::default()) {
        Ok(c) => Ok(c),
        Err(
            e @ (FastestError::Compile(CompileError::Infeasible { .. } | CompileError::Plan { .. })
            | FastestError::Played { .. }
            | FastestError::NoTiming { .. }),
        ) => {
            refusal = Some(e.to_string());
            compile(&CompileOptions {
                allow_infeasible: true,
                ..CompileOptions::default()
            })
        }
        Err(e) => Err(e),
    };
    let bytes = match compiled.and_then(|c| c.to_bytes().map_err(FastestError::from)) {
        Ok(b) => b,
        Err(e) => {
            return Ok(CompiledPlan {
                path,
                refusal,
                error: Some(e.to_string()),
            });
        }
    };
    wbc_compiler::format::write_atomic(&path, &bytes)
        .map_err(|e| SweepError::Write(e.to_string()))?;
    Ok(CompiledPlan {
        path,
        refusal,
        error: None,
    })
}

/// Compiles the plans the `cells` need into `dir`, over `jobs` threads; `None` for the plans no
/// cell needs.
pub fn compile_plans(
    plans: &[PlanVariant],
    cells: &[Cell],
    dir: &Path,
    jobs: usize,
) -> Result<Vec<Option<CompiledPlan>>, SweepError> {
    let mut needed = vec![false; plans.len()];
    for c in cells {
        needed[c.plan] = true;
    }
    pool(jobs)?.install(|| {
        plans
            .par_iter()
            .map(|p| needed[p.index].then(|| compile_one(p, dir)).transpose())
            .collect()
    })
}

fn pool(jobs: usize) -> Result<rayon::ThreadPool, SweepError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| SweepError::Write(format!("threads: {e}")))
}

/// The row of `cell` before it is played: its inputs.
fn inputs(cell: &Cell, plan: &PlanVariant, compiled: &CompiledPlan, out: &Path) -> Row {
    let s = &plan.spec;
    Row {
        index: cell.index,
        task: plan.task.clone(),
        plan: compiled
            .path
            .strip_prefix(out)
            .unwrap_or(&compiled.path)
            .display()
            .to_string(),
        planned_mass_kg: s.object.mass_kg,
        planned_friction: s.object.friction,
        hand_height_m: s.hands.height_m,
        object_mass_kg: cell.actual.mass_kg,
        friction: cell.actual.friction,
        speed_limit: cell.actual.speed_limit,
        accepted: compiled.refusal.is_none() && compiled.error.is_none(),
        refusal: compiled.refusal.clone(),
        error: compiled.error.clone(),
        fell: None,
        fall_reason: None,
        aborted_at_s: None,
        abort_reason: None,
        zmp_margin_min_m: None,
        zmp_at_edge_s: None,
        object_displacement_m: None,
        distance_ratio: None,
        done_at_s: None,
        hand_force_peak_n: None,
        force_ratio: None,
        force_tracking_rms_n: None,
        force_chatter_n: None,
        zmp_deviation_max_m: None,
        unreachable_cycles: None,
    }
}

/// Plays one cell; a play that cannot run is the row's `error`.
fn play_one(cell: &Cell, plan: &PlanVariant, compiled: &CompiledPlan, out: &Path) -> Row {
    let mut row = inputs(cell, plan, compiled, out);
    if row.error.is_some() {
        return row;
    }
    let mut cfg = PlayConfig {
        object_mass: Some(
            cell.actual
                .mass_kg
                .map_or(ObjectMass::Fixed, ObjectMass::Kg),
        ),
        friction: Some(cell.actual.friction),
        controller: ControllerOptions {
            speed_limit: cell.actual.speed_limit,
            ..ControllerOptions::default()
        },
        ..PlayConfig::default()
    };
    let played = ReferenceStream::open(&compiled.path)
        .map_err(|e| e.to_string())
        .and_then(|mut s| {
            // A plan that walks plays with the walking feedback, as `wbc play` plays it.
            if s.plan().walks() {
                cfg.controller = cfg.controller.walking();
            }
            play(&mut s, &cfg, &mut |_, _| {}).map_err(|e| e.to_string())
        });
    match played {
        Ok(p) => row.set_play(&p.summary),
        Err(e) => row.error = Some(e),
    }
    row
}

/// Plays `cells` over `jobs` threads; `done` is called with the number of cells finished
/// after each. The rows are in the cells' order.
pub fn play_cells(
    cells: &[Cell],
    plans: &[PlanVariant],
    compiled: &[Option<CompiledPlan>],
    out: &Path,
    jobs: usize,
    done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<Row>, SweepError> {
    let finished = AtomicUsize::new(0);
    pool(jobs)?.install(|| {
        cells
            .par_iter()
            .map(|c| {
                let compiled = compiled[c.plan].as_ref().ok_or_else(|| {
                    SweepError::Write(format!("plan {} was not compiled", c.plan))
                })?;
                let row = play_one(c, &plans[c.plan], compiled, out);
                done(finished.fetch_add(1, Ordering::Relaxed) + 1);
                Ok(row)
            })
            .collect()
    })
}
