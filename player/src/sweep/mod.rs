//! `wbc sweep`: how wrong the prior knowledge may be. A plan (or many) played against boxes
//! heavier, lighter, fixed, more or less slippery than planned, with the limiter on or off:
//! one table row per run, in parallel over the cores, and shardable over the machines of a
//! job array (`--shard K/N`, then [`SweepResults::merge`]).
//!
//! - [`spec`]: the sweep file and its validation.
//! - [`cells`]: the plans and cells, in a fixed order; the random push tasks.
//! - [`run`]: compiling each plan once, playing the cells in parallel.
//! - [`cpus`]: the default number of plays at once (the CPUs this process may use).
//! - [`results`]: the rows, `results.json` and `results.csv`, merging shards.

pub mod cells;
pub mod cpus;
pub mod results;
pub mod run;
pub mod spec;

use std::path::Path;

pub use cells::{Actual, Cell, PlanVariant, random_push_task};
pub use results::{Row, SweepResults};
pub use spec::SweepSpec;

/// Why a sweep could not run. Each names the file or field at fault.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file cannot be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What the OS said.
        message: String,
    },
    /// The spec file is not valid TOML or not the sweep format.
    #[error(transparent)]
    Syntax(#[from] wbc_compiler::task::TaskError),
    /// A field of the spec outside its allowed values.
    #[error("{field} = {value}: allowed: {allowed}")]
    Spec {
        /// Dotted field name.
        field: String,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A task file of the sweep.
    #[error("task: {0}")]
    Task(String),
    /// `--shard K/N` out of range.
    #[error("--shard {k}/{n}: allowed: 1 ≤ K ≤ N")]
    Shard {
        /// K.
        k: usize,
        /// N.
        n: usize,
    },
    /// Writing the results.
    #[error("writing the results: {0}")]
    Write(String),
    /// Merging shards' parts.
    #[error("merge: {0}")]
    Merge(String),
}

impl SweepError {
    pub(crate) fn spec(field: &str, value: &str, allowed: &str) -> Self {
        Self::Spec {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

/// How to run a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    /// Threads.
    pub jobs: usize,
    /// `(k, n)`: run only shard k of n (1-based).
    pub shard: Option<(usize, usize)>,
}

/// Runs `spec`'s cells (or one shard's) with their plans written into `out/plans/`; `done`
/// gets (cells finished, cells to run) after each play. The results are returned, not
/// written (see [`write_results`]).
pub fn run(
    spec: &SweepSpec,
    out: &Path,
    opts: SweepOptions,
    done: &(dyn Fn(usize, usize) + Sync),
) -> Result<SweepResults, SweepError> {
    if let Some((k, n)) = opts.shard
        && !(n >= 1 && (1..=n).contains(&k))
    {
        return Err(SweepError::Shard { k, n });
    }
    let (plans, all) = cells::enumerate(spec)?;
    let mine = match opts.shard {
        Some(s) => cells::shard(&all, s),
        None => all.clone(),
    };
    let dir = out.join("plans");
    std::fs::create_dir_all(&dir)
        .map_err(|e| SweepError::Write(format!("{}: {e}", dir.display())))?;
    let total = mine.len();
    let rows = run::compile_and_play(&plans, &mine, &dir, out, opts.jobs, &|n| done(n, total))?;
    Ok(SweepResults {
        sweep: spec.name.clone(),
        spec_sha256: wbc_compiler::format::sha256_hex(spec.text.as_bytes()),
        cells: all.len(),
        shard: opts.shard.map(|(k, n)| [k, n]),
        map: layout(spec, &rows),
        rows,
    })
}

/// The maps' layout of `spec`, its marks resolved to the cells among `rows` they match (a
/// shard's part marks its own cells; the merge joins them).
fn layout(spec: &SweepSpec, rows: &[Row]) -> results::MapLayout {
    let mut axes = vec!["task".to_string()];
    axes.extend(spec.axes.iter().map(|a| a.name().to_string()));
    let marks = spec
        .marks
        .iter()
        .map(|m| {
            let given = spec::given(&m.axes);
            let cells = rows
                .iter()
                .filter(|r| m.task.as_ref().is_none_or(|t| *t == r.task))
                .filter(|r| {
                    given
                        .iter()
                        .all(|(name, values)| values.iter().any(|v| r.axis_value(name).matches(v)))
                })
                .map(|r| r.index)
                .collect();
            (m.label.clone(), cells)
        })
        .collect();
    results::MapLayout {
        x: spec.map_x.clone(),
        axes,
        marks,
    }
}

/// Writes `results` into `out`: its JSON (`results.json` or the shard's part) and, for a whole
/// sweep, `results.csv`; each file atomically.
pub fn write_results(results: &SweepResults, out: &Path) -> Result<(), SweepError> {
    let w = |name: &str, text: &str| {
        wbc_compiler::format::write_atomic(&out.join(name), text.as_bytes())
            .map_err(|e| SweepError::Write(e.to_string()))
    };
    w(&results.file_name(), &results.to_json()?)?;
    if results.shard.is_none() {
        w("results.csv", &results.to_csv()?)?;
    }
    Ok(())
}
