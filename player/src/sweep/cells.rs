//! A sweep's cells: every plan (task × plan axes) against every combination of the play axes,
//! in one fixed order, so that a cell's index names the same run on every machine and shard.

use std::path::PathBuf;

use wbc_compiler::task::TaskSpec;
use wbc_model::workloads::Rng;

use super::SweepError;
use super::spec::{Axis, SweepSpec, Tasks};

/// One plan of the sweep: a task, perhaps with its planned mass or hand height changed.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanVariant {
    /// Its index (the plan file is `plans/plan-{index}.mcap`).
    pub index: usize,
    /// The task's name.
    pub task: String,
    /// The task file's text, as compiled.
    pub text: String,
    /// The folder its `model` path is relative to.
    pub dir: PathBuf,
    /// The task, parsed.
    pub spec: TaskSpec,
}

/// What the robot meets in one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actual {
    /// The box's mass [kg]; `None`: fixed to the floor.
    pub mass_kg: Option<f64>,
    /// Its friction coefficient on the floor.
    pub friction: f64,
    /// Eq. (70)'s hand-speed limit.
    pub speed_limit: bool,
}

/// One run: a plan played against what the robot meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Its index in the sweep.
    pub index: usize,
    /// The plan's index.
    pub plan: usize,
    /// What it meets.
    pub actual: Actual,
}

/// The ranges of the plan-to-play contract (docs/results/contract.md): a push task drawn from
/// `rng`, named `random_{i}`. `tests/contract.rs` and `sweeps/random_push.toml` draw from it.
pub fn random_push_task(rng: &mut Rng, i: usize) -> String {
    format!(
        "name = \"random_{i}\"\nkind = \"push\"\n\
         [com]\nheight_m = {zc:.4}\n\
         [hands]\nheight_m = {zh:.4}\ncontact_x_m = {cx:.4}\n\
         [object]\nmass_kg = {m:.3}\nfriction = {mu:.4}\nt_max_s = {tmax:.3}\n\
         [phases]\napproach_s = 2.0\nmove_s = {mv:.3}\ndistance_m = {d:.4}\nrelease_s = 0.4\nhold_s = 1.0\n",
        m = rng.range(3.0, 30.0),
        mu = rng.range(0.15, 0.6),
        zh = rng.range(0.95, 1.30),
        cx = rng.range(0.36, 0.44),
        d = rng.range(0.05, 0.15),
        mv = rng.range(1.0, 2.5),
        tmax = rng.range(1.5, 3.0),
        zc = rng.range(0.72, 0.78),
    )
}

/// `text` with `table.key` set to `value` (a task's planned mass or hand height).
fn with_value(text: &str, table: &str, key: &str, value: f64) -> Result<String, SweepError> {
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| SweepError::Task(e.to_string()))?;
    let t = doc
        .get_mut(table)
        .and_then(|t| t.as_table_like_mut())
        .ok_or_else(|| SweepError::Task(format!("the task has no [{table}] table")))?;
    t.insert(key, toml_edit::value(value));
    Ok(doc.to_string())
}

/// The sweep's plans and cells, in order: tasks, then plan axes (planned mass, hand height);
/// for each plan, the play axes in the spec's fixed order, the last varying fastest.
pub fn enumerate(spec: &SweepSpec) -> Result<(Vec<PlanVariant>, Vec<Cell>), SweepError> {
    let tasks: Vec<(String, String, PathBuf)> = match &spec.tasks {
        Tasks::Files(f) => f.clone(),
        Tasks::Random(r, dir) => {
            let mut rng = Rng(r.seed);
            (0..r.count)
                .map(|i| {
                    (
                        format!("random_{i}"),
                        random_push_task(&mut rng, i),
                        dir.clone(),
                    )
                })
                .collect()
        }
    };
    let plan_axes: Vec<&Axis> = spec.axes.iter().filter(|a| a.changes_the_plan()).collect();
    let play_axes: Vec<&Axis> = spec.axes.iter().filter(|a| !a.changes_the_plan()).collect();
    let mut plans = Vec::new();
    for (name, text, dir) in &tasks {
        for combo in product(&plan_axes) {
            let mut text = text.clone();
            for (axis, k) in plan_axes.iter().zip(&combo) {
                text = match axis {
                    Axis::PlannedMass(v) => with_value(&text, "object", "mass_kg", v[*k])?,
                    Axis::HandHeight(v) => with_value(&text, "hands", "height_m", v[*k])?,
                    _ => text,
                };
            }
            let spec =
                TaskSpec::from_toml(&text, name).map_err(|e| SweepError::Task(e.to_string()))?;
            plans.push(PlanVariant {
                index: plans.len(),
                task: name.clone(),
                text,
                dir: dir.clone(),
                spec,
            });
        }
    }
    let mut cells = Vec::new();
    for plan in &plans {
        for combo in product(&play_axes) {
            let o = &plan.spec.object;
            let mut actual = Actual {
                mass_kg: Some(o.mass_kg),
                friction: o.friction,
                speed_limit: true,
            };
            for (axis, k) in play_axes.iter().zip(&combo) {
                match axis {
                    Axis::ObjectMass(v) => actual.mass_kg = v[*k],
                    Axis::MassRatio(v) => actual.mass_kg = v[*k].map(|r| r * o.mass_kg),
                    Axis::Friction(v) => actual.friction = v[*k],
                    Axis::FrictionRatio(v) => actual.friction = v[*k] * o.friction,
                    Axis::SpeedLimit(v) => actual.speed_limit = v[*k],
                    Axis::PlannedMass(_) | Axis::HandHeight(_) => {}
                }
            }
            if let Some(m) = actual.mass_kg
                && m > crate::sim::scene::MAX_OBJECT_MASS_KG
            {
                return Err(SweepError::spec(
                    "axes.mass_ratio",
                    &format!("{m:.1} kg for {}", plan.task),
                    "an actual mass within (0, 1000] kg",
                ));
            }
            if !(0.0..=2.0).contains(&actual.friction) {
                return Err(SweepError::spec(
                    "axes.friction_ratio",
                    &format!("μ = {:.3} for {}", actual.friction, plan.task),
                    "an actual friction within [0, 2]",
                ));
            }
            cells.push(Cell {
                index: cells.len(),
                plan: plan.index,
                actual,
            });
        }
    }
    Ok((plans, cells))
}

/// Every combination of one value per axis (indices), the last axis fastest; one empty
/// combination for no axes.
fn product(axes: &[&Axis]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new()];
    for a in axes {
        out = out
            .into_iter()
            .flat_map(|c| {
                (0..a.len()).map(move |k| {
                    let mut c = c.clone();
                    c.push(k);
                    c
                })
            })
            .collect();
    }
    out
}

/// Shard `k` of `n` (1-based): the cells whose index is k − 1 modulo n, so every shard gets
/// the same mix of plans.
pub fn shard(cells: &[Cell], (k, n): (usize, usize)) -> Vec<Cell> {
    cells
        .iter()
        .filter(|c| c.index % n == k - 1)
        .copied()
        .collect()
}
