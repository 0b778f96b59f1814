//! Running a sweep's cells: every distinct plan compiled once (as `wbc compile` does: the
//! timing a task leaves out chosen, the player's contract and the plays), every cell played
//! headless, over `jobs` threads, each play with its own MuJoCo data (the model compiled once
//! per thread, [`crate::sim::load::load_bundled`]). The rows come back in cell order whatever
//! the number of threads.
//!
//! One queue, no phase boundary (issue 33: the compile's plays were a phase the cells waited
//! behind, with a thread idle through its last play): a plan whose timing is given does not
//! depend on its plays, so its cells are played on it ([`crate::fastest::provisional`]) while
//! the compile's own plays judge it. Should the compiled plan differ from that one (the plays
//! refused it and it was compiled with `--allow-infeasible`), its cells are played again.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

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
use rayon::prelude::*;
use wbc_compiler::format::sha256_hex;
use wbc_compiler::format::summary::PlaySummary;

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

/// Compiles `plan` into `dir/plan-{index}.mcap`: the plan, and the file's bytes when written.
fn compile_one(plan: &PlanVariant, dir: &Path) -> Result<PlanAndBytes, SweepError> {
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
            let plan = CompiledPlan {
                path,
                refusal,
                error: Some(e.to_string()),
            };
            return Ok((plan, None));
        }
    };
    wbc_compiler::format::write_atomic(&path, &bytes)
        .map_err(|e| SweepError::Write(e.to_string()))?;
    let plan = CompiledPlan {
        path,
        refusal,
        error: None,
    };
    Ok((plan, Some(bytes)))
}

/// A compiled plan and the bytes of its file.
type PlanAndBytes = (CompiledPlan, Option<Vec<u8>>);

/// A provisional plan's file and its bytes.
type Guess = (PathBuf, Vec<u8>);

/// Results from the threads, one slot each.
type Slots<T> = Vec<Mutex<Option<T>>>;

/// Compiles the plans `cells` need into `dir` and plays `cells`, over `jobs` threads; `done`
/// is called with the number of cells finished after each. The rows, in the cells' order.
///
/// Each plan is two jobs from the start: one writes its provisional plan and queues its cells
/// on it, the other compiles it (with its plays). Cells without a provisional plan, or whose
/// plan the compile changed, are played on the compiled plan once every job is done.
pub fn compile_and_play(
    plans: &[PlanVariant],
    cells: &[Cell],
    dir: &Path,
    out: &Path,
    jobs: usize,
    done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<Row>, SweepError> {
    let of_plan: Vec<Vec<usize>> = (0..plans.len())
        .map(|p| (0..cells.len()).filter(|&k| cells[k].plan == p).collect())
        .collect();
    let compiled: Slots<Result<(CompiledPlan, Option<String>), SweepError>> = slots(plans.len());
    let guessed: Slots<Result<(PathBuf, String), SweepError>> = slots(plans.len());
    let speculative: Slots<Result<PlaySummary, String>> = slots(cells.len());
    let finished = AtomicUsize::new(0);
    let tick = || done((finished.fetch_add(1, Ordering::Relaxed) + 1).min(cells.len()));
    let pool = pool(jobs)?;
    pool.install(|| {
        rayon::scope(|s| {
            for (p, mine) in of_plan.iter().enumerate().filter(|(_, m)| !m.is_empty()) {
                let (plan, compiled, guessed) = (&plans[p], &compiled[p], &guessed[p]);
                let (speculative, tick) = (&speculative, &tick);
                s.spawn(move |s| {
                    let Some(guess) = provisional(plan, dir) else {
                        return;
                    };
                    if let Ok((path, _)) = &guess {
                        for &k in mine {
                            let path = path.clone();
                            s.spawn(move |_| {
                                put(&speculative[k], play_on(&cells[k], &path));
                                tick();
                            });
                        }
                    }
                    put(
                        guessed,
                        guess.map(|(path, bytes)| (path, sha256_hex(&bytes))),
                    );
                });
                s.spawn(move |_| {
                    // (Only a digest of the bytes is kept: a sweep of many plans.)
                    let made = compile_one(plan, dir)
                        .map(|(plan, bytes)| (plan, bytes.map(|b| sha256_hex(&b))));
                    put(compiled, made);
                });
            }
        })
    });
    let guessed: Vec<Option<(PathBuf, String)>> = guessed
        .into_iter()
        .map(|g| take(g).transpose())
        .collect::<Result<_, _>>()?;
    for (path, _) in guessed.iter().flatten() {
        let _ = std::fs::remove_file(path);
    }
    let compiled: Vec<Option<(CompiledPlan, Option<String>)>> = compiled
        .into_iter()
        .map(|c| take(c).transpose())
        .collect::<Result<_, _>>()?;
    // A cell played on a provisional plan that is not the compiled one is played again.
    let stands = |c: &Cell| match (&guessed[c.plan], &compiled[c.plan]) {
        (Some((_, guess)), Some((_, Some(digest)))) => guess == digest,
        _ => false,
    };
    let mut rows: Vec<Option<Row>> = cells.iter().map(|_| None).collect();
    for ((row, played), c) in rows.iter_mut().zip(speculative).zip(cells) {
        if let (true, Some(played), Some((plan, _))) = (stands(c), take(played), &compiled[c.plan])
        {
            *row = Some(row_of(c, &plans[c.plan], plan, out, played));
        }
    }
    let again: Vec<usize> = (0..cells.len()).filter(|&k| rows[k].is_none()).collect();
    let replayed: Vec<(usize, Row)> = pool.install(|| {
        again
            .par_iter()
            .filter_map(|&k| {
                let c = &cells[k];
                let (plan, _) = compiled[c.plan].as_ref()?;
                let row = play_one(c, &plans[c.plan], plan, out);
                tick();
                Some((k, row))
            })
            .collect()
    });
    for (k, row) in replayed {
        rows[k] = Some(row);
    }
    rows.into_iter()
        .zip(cells)
        .map(|(row, c)| {
            row.ok_or_else(|| SweepError::Write(format!("cell {} was not played", c.index)))
        })
        .collect()
}

/// `n` empty slots for results from the threads.
fn slots<T>(n: usize) -> Slots<T> {
    (0..n).map(|_| Mutex::new(None)).collect()
}

fn put<T>(slot: &Mutex<Option<T>>, value: T) {
    if let Ok(mut s) = slot.lock() {
        *s = Some(value);
    }
}

fn take<T>(slot: Mutex<Option<T>>) -> Option<T> {
    slot.into_inner().ok().flatten()
}

/// The plan `plan` compiles to if its plays accept it, written to a file of its own in `dir`,
/// with its bytes; `None` when its plays choose it.
fn provisional(plan: &PlanVariant, dir: &Path) -> Option<Result<Guess, SweepError>> {
    let source = TaskSource::from_text(plan.text.clone(), plan.task.clone(), &plan.dir);
    let compiled = crate::fastest::provisional(&source, &CompileOptions::default())?;
    let bytes = compiled.to_bytes().ok()?;
    // Named for this process: the shards of a sweep share the plans' folder (a Slurm array on
    // one machine), and one shard removing its provisional plan must not pull it from under
    // another's plays.
    let path = dir.join(format!(
        "plan-{:04}.provisional.{}.mcap",
        plan.index,
        std::process::id()
    ));
    Some(
        wbc_compiler::format::write_atomic(&path, &bytes)
            .map(|()| (path, bytes))
            .map_err(|e| SweepError::Write(e.to_string())),
    )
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

/// Plays one cell on its compiled plan; a play that cannot run is the row's `error`.
fn play_one(cell: &Cell, plan: &PlanVariant, compiled: &CompiledPlan, out: &Path) -> Row {
    if compiled.error.is_some() {
        return inputs(cell, plan, compiled, out);
    }
    row_of(cell, plan, compiled, out, play_on(cell, &compiled.path))
}

/// The row of `cell`, played (or not) on `compiled`.
fn row_of(
    cell: &Cell,
    plan: &PlanVariant,
    compiled: &CompiledPlan,
    out: &Path,
    played: Result<PlaySummary, String>,
) -> Row {
    let mut row = inputs(cell, plan, compiled, out);
    if row.error.is_none() {
        match played {
            Ok(summary) => row.set_play(&summary),
            Err(e) => row.error = Some(e),
        }
    }
    row
}

/// Plays the plan file `path` against what `cell` meets.
fn play_on(cell: &Cell, path: &Path) -> Result<PlaySummary, String> {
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
    let mut s = ReferenceStream::open(path).map_err(|e| e.to_string())?;
    // A plan that walks plays with the walking feedback, as `wbc play` plays it.
    if s.plan().walks() {
        cfg.controller = cfg.controller.walking();
    }
    play(&mut s, &cfg, &mut |_, _| {})
        .map(|p| p.summary)
        .map_err(|e| e.to_string())
}
