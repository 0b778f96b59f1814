//! A sweep spec (`wbc sweep SPEC.toml`): the plans (bundled or random push tasks) and the axes
//! along which what the robot meets differs from what was planned.
//!
//! ```toml
//! name = "mass_mismatch"
//! tasks = ["../tasks/push_box_20kg.toml", "../tasks/push_box_10kg.toml"]
//!
//! [axes]
//! mass_ratio = [0.5, 1.0, 1.5, "inf"]   # the box's actual mass over the planned; inf: fixed
//! speed_limit = [true, false]
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;
use wbc_compiler::task_file::parse_toml;

use super::SweepError;
use crate::sim::scene::MAX_OBJECT_MASS_KG;

/// One value of an axis: a number, `"inf"` (a box fixed to the floor), or a flag.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Value {
    /// A number.
    Number(f64),
    /// A flag.
    Flag(bool),
    /// A word: only `"inf"`.
    Word(Word),
}

/// The one word an axis takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Word {
    /// Infinite mass: the box fixed to the floor.
    #[serde(rename = "inf")]
    Inf,
}

/// An axis's values: a list, or `{ from, to, steps }` (evenly spaced, both ends included).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Values {
    /// These values, in this order.
    List(Vec<Value>),
    /// `steps` values from `from` to `to`.
    Range {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// How many, ≥ 1 (1: `from` alone).
        steps: usize,
    },
}

/// The axes of a sweep. Each is optional; a sweep with none plays every plan once as planned.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxesSpec {
    /// The box's actual mass [kg], in (0, 1000], or `"inf"` (fixed to the floor).
    pub object_mass_kg: Option<Values>,
    /// The box's actual mass over the planned one, > 0, or `"inf"`.
    pub mass_ratio: Option<Values>,
    /// The box's actual friction coefficient on the floor, in [0, 2].
    pub friction: Option<Values>,
    /// The actual friction coefficient over the planned one, > 0.
    pub friction_ratio: Option<Values>,
    /// Eq. (70)'s hand-speed limit on or off.
    pub speed_limit: Option<Values>,
    /// The mass the plan is made for (`object.mass_kg`, the prior knowledge) [kg].
    pub planned_mass_kg: Option<Values>,
    /// The hands' height in the plan (`hands.height_m`) [m].
    pub hand_height_m: Option<Values>,
}

/// Seeded random push tasks, drawn inside the plan-to-play contract's ranges
/// (docs/results/contract.md).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSpec {
    /// The generator's seed.
    pub seed: u64,
    /// How many tasks, in [1, 10000].
    pub count: usize,
}

/// Which axis the heat maps put along x (the others make their rows).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// An axis name [default: the first axis given].
    pub x: Option<String>,
}

/// Cells to mark on the heat maps (the thesis's own runs): every cell whose task and axis
/// values match those given.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkSpec {
    /// What the mark stands for, in the map's legend.
    pub label: String,
    /// The task's name.
    pub task: Option<String>,
    /// Axis values the cell must have (any of the listed, per axis).
    #[serde(default)]
    pub axes: AxesSpec,
}

/// A sweep spec as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The sweep's name.
    pub name: String,
    /// Task files, relative to the spec file.
    #[serde(default)]
    pub tasks: Vec<PathBuf>,
    /// Random push tasks instead of (or besides) files.
    pub random: Option<RandomSpec>,
    /// What varies.
    #[serde(default)]
    pub axes: AxesSpec,
    /// The heat maps' layout.
    #[serde(default)]
    pub map: MapSpec,
    /// Cells to mark.
    #[serde(default)]
    pub mark: Vec<MarkSpec>,
}

/// An axis, resolved: its name and values.
#[derive(Debug, Clone, PartialEq)]
pub enum Axis {
    /// `object_mass_kg` (`None`: fixed).
    ObjectMass(Vec<Option<f64>>),
    /// `mass_ratio` (`None`: fixed).
    MassRatio(Vec<Option<f64>>),
    /// `friction`.
    Friction(Vec<f64>),
    /// `friction_ratio`.
    FrictionRatio(Vec<f64>),
    /// `speed_limit`.
    SpeedLimit(Vec<bool>),
    /// `planned_mass_kg`.
    PlannedMass(Vec<f64>),
    /// `hand_height_m`.
    HandHeight(Vec<f64>),
}

impl Axis {
    /// The axis's name in the spec.
    pub fn name(&self) -> &'static str {
        match self {
            Self::ObjectMass(_) => "object_mass_kg",
            Self::MassRatio(_) => "mass_ratio",
            Self::Friction(_) => "friction",
            Self::FrictionRatio(_) => "friction_ratio",
            Self::SpeedLimit(_) => "speed_limit",
            Self::PlannedMass(_) => "planned_mass_kg",
            Self::HandHeight(_) => "hand_height_m",
        }
    }

    /// How many values.
    pub fn len(&self) -> usize {
        match self {
            Self::ObjectMass(v) | Self::MassRatio(v) => v.len(),
            Self::Friction(v) | Self::FrictionRatio(v) | Self::PlannedMass(v) => v.len(),
            Self::HandHeight(v) => v.len(),
            Self::SpeedLimit(v) => v.len(),
        }
    }

    /// Whether it has no value (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether it changes the plan (and so needs a plan of its own per value).
    pub fn changes_the_plan(&self) -> bool {
        matches!(self, Self::PlannedMass(_) | Self::HandHeight(_))
    }
}

/// Where the plans come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Tasks {
    /// Task files: (name, TOML text, the folder its model path is relative to).
    Files(Vec<(String, String, PathBuf)>),
    /// Seeded random push tasks, their `model` path relative to the spec's folder (as a task
    /// file's is to its own).
    Random(RandomSpec, PathBuf),
}

/// A validated sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Its name.
    pub name: String,
    /// The spec file's text, for the results' provenance.
    pub text: String,
    /// The plans' tasks.
    pub tasks: Tasks,
    /// The axes, plan axes first, in a fixed order.
    pub axes: Vec<Axis>,
    /// The heat maps' x axis (an axis name, or `task`).
    pub map_x: String,
    /// Marks.
    pub marks: Vec<MarkSpec>,
}

/// Most cells a sweep may have.
pub const MAX_CELLS: usize = 100_000;

impl SweepSpec {
    /// Reads and validates the spec at `path` (its task files read too).
    pub fn read(path: &Path) -> Result<Self, SweepError> {
        let text =
            wbc_model::input::read_to_string(path, wbc_model::input::SWEEP_SPEC).map_err(|e| {
                SweepError::Read {
                    path: path.display().to_string(),
                    message: e.to_string(),
                }
            })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_text(&text, &path.display().to_string(), dir)
    }

    /// Parses and validates `text` (named `origin` in messages; task paths relative to `dir`).
    pub fn from_text(text: &str, origin: &str, dir: &Path) -> Result<Self, SweepError> {
        let file: SweepFile = parse_toml(text, origin)?;
        if file.name.trim().is_empty() {
            return Err(SweepError::spec("name", "\"\"", "a non-empty name"));
        }
        let tasks = match (&file.random, file.tasks.is_empty()) {
            (Some(_), false) => {
                return Err(SweepError::spec(
                    "tasks",
                    &format!("{} files", file.tasks.len()),
                    "either task files or [random], not both",
                ));
            }
            (None, true) => {
                return Err(SweepError::spec(
                    "tasks",
                    "[]",
                    "at least one task file, or a [random] table",
                ));
            }
            (Some(r), true) => {
                if !(1..=10_000).contains(&r.count) {
                    return Err(SweepError::spec(
                        "random.count",
                        &r.count.to_string(),
                        "[1, 10000]",
                    ));
                }
                Tasks::Random(r.clone(), dir.to_path_buf())
            }
            (None, false) => Tasks::Files(read_tasks(&file.tasks, dir)?),
        };
        let axes = resolve_axes(&file.axes, "axes")?;
        let n_tasks = match &tasks {
            Tasks::Files(f) => f.len(),
            Tasks::Random(r, _) => r.count,
        };
        let cells = axes.iter().map(Axis::len).product::<usize>() * n_tasks;
        if cells > MAX_CELLS {
            return Err(SweepError::spec(
                "axes",
                &format!("{cells} cells"),
                "at most 100000 cells",
            ));
        }
        let map_x = match &file.map.x {
            Some(x) if x == "task" || axes.iter().any(|a| a.name() == x) => x.clone(),
            Some(x) => {
                return Err(SweepError::spec(
                    "map.x",
                    &format!("{x:?}"),
                    "\"task\" or one of the sweep's axes",
                ));
            }
            None => axes
                .iter()
                .find(|a| a.len() > 1)
                .map_or("task", |a| a.name())
                .to_string(),
        };
        for (i, m) in file.mark.iter().enumerate() {
            resolve_axes(&m.axes, &format!("mark[{i}].axes"))?;
        }
        Ok(Self {
            name: file.name,
            text: text.to_string(),
            tasks,
            axes,
            map_x,
            marks: file.mark,
        })
    }
}

fn read_tasks(paths: &[PathBuf], dir: &Path) -> Result<Vec<(String, String, PathBuf)>, SweepError> {
    let mut out: Vec<(String, String, PathBuf)> = Vec::with_capacity(paths.len());
    for p in paths {
        let path = dir.join(p);
        let text =
            wbc_model::input::read_to_string(&path, wbc_model::input::TASK).map_err(|e| {
                SweepError::Read {
                    path: path.display().to_string(),
                    message: e.to_string(),
                }
            })?;
        let spec = wbc_compiler::task::TaskSpec::from_toml(&text, &path.display().to_string())
            .map_err(|e| SweepError::Task(e.to_string()))?;
        if out.iter().any(|(n, _, _)| *n == spec.name) {
            return Err(SweepError::spec(
                "tasks",
                &format!("{:?} twice", spec.name),
                "tasks with distinct names",
            ));
        }
        let task_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        out.push((spec.name, text, task_dir));
    }
    Ok(out)
}

/// `values` of axis `field` as numbers (`"inf"` as `None` where `inf_ok`), each passing `ok`.
fn numbers(
    field: &str,
    values: &Values,
    inf_ok: bool,
    ok: impl Fn(f64) -> bool,
    allowed: &str,
) -> Result<Vec<Option<f64>>, SweepError> {
    if matches!(values, Values::Range { steps: 0, .. }) {
        return Err(SweepError::spec(field, "steps = 0", "steps ≥ 1"));
    }
    let list = expand(values);
    if list.is_empty() {
        return Err(SweepError::spec(field, "[]", "at least one value"));
    }
    list.iter()
        .map(|v| match v {
            Value::Number(x) if x.is_finite() && ok(*x) => Ok(Some(*x)),
            Value::Word(Word::Inf) if inf_ok => Ok(None),
            other => Err(SweepError::spec(field, &show(other), allowed)),
        })
        .collect()
}

fn show(v: &Value) -> String {
    match v {
        Value::Number(x) => wbc_model::number::short(*x),
        Value::Flag(b) => format!("{b}"),
        Value::Word(Word::Inf) => "\"inf\"".into(),
    }
}

fn finite(
    field: &str,
    v: &Values,
    ok: impl Fn(f64) -> bool,
    allowed: &str,
) -> Result<Vec<f64>, SweepError> {
    Ok(numbers(field, v, false, ok, allowed)?
        .into_iter()
        .flatten()
        .collect())
}

/// The axes of `spec` (under `table`, for messages), validated, in the fixed order.
fn resolve_axes(spec: &AxesSpec, table: &str) -> Result<Vec<Axis>, SweepError> {
    let f = |name: &str| format!("{table}.{name}");
    if spec.object_mass_kg.is_some() && spec.mass_ratio.is_some() {
        return Err(SweepError::spec(
            &f("mass_ratio"),
            "given with object_mass_kg",
            "one of object_mass_kg and mass_ratio",
        ));
    }
    if spec.friction.is_some() && spec.friction_ratio.is_some() {
        return Err(SweepError::spec(
            &f("friction_ratio"),
            "given with friction",
            "one of friction and friction_ratio",
        ));
    }
    let mut axes = Vec::new();
    if let Some(v) = &spec.planned_mass_kg {
        let ok = |m: f64| m > 0.0 && m <= 200.0;
        axes.push(Axis::PlannedMass(finite(
            &f("planned_mass_kg"),
            v,
            ok,
            "(0, 200] kg",
        )?));
    }
    if let Some(v) = &spec.hand_height_m {
        let ok = |h: f64| (0.5..=1.6).contains(&h);
        axes.push(Axis::HandHeight(finite(
            &f("hand_height_m"),
            v,
            ok,
            "[0.5, 1.6] m",
        )?));
    }
    if let Some(v) = &spec.object_mass_kg {
        let ok = |m: f64| m > 0.0 && m <= MAX_OBJECT_MASS_KG;
        let allowed = "(0, 1000] kg, or \"inf\"";
        axes.push(Axis::ObjectMass(numbers(
            &f("object_mass_kg"),
            v,
            true,
            ok,
            allowed,
        )?));
    }
    if let Some(v) = &spec.mass_ratio {
        let ok = |r: f64| r > 0.0 && r <= 100.0;
        let allowed = "(0, 100], or \"inf\"";
        axes.push(Axis::MassRatio(numbers(
            &f("mass_ratio"),
            v,
            true,
            ok,
            allowed,
        )?));
    }
    if let Some(v) = &spec.friction {
        let ok = |m: f64| (0.0..=2.0).contains(&m);
        axes.push(Axis::Friction(finite(&f("friction"), v, ok, "[0, 2]")?));
    }
    if let Some(v) = &spec.friction_ratio {
        let ok = |r: f64| r > 0.0 && r <= 10.0;
        axes.push(Axis::FrictionRatio(finite(
            &f("friction_ratio"),
            v,
            ok,
            "(0, 10]",
        )?));
    }
    if let Some(v) = &spec.speed_limit {
        let flags = match v {
            Values::List(l) if !l.is_empty() => l
                .iter()
                .map(|x| match x {
                    Value::Flag(b) => Ok(*b),
                    other => Err(SweepError::spec(
                        &f("speed_limit"),
                        &show(other),
                        "true or false",
                    )),
                })
                .collect::<Result<Vec<bool>, SweepError>>()?,
            Values::List(_) => {
                return Err(SweepError::spec(
                    &f("speed_limit"),
                    "[]",
                    "at least one value",
                ));
            }
            Values::Range { .. } => {
                return Err(SweepError::spec(
                    &f("speed_limit"),
                    "a range",
                    "a list of true, false",
                ));
            }
        };
        axes.push(Axis::SpeedLimit(flags));
    }
    Ok(axes)
}

/// The values of `v`, a range expanded: `steps` evenly spaced, both ends included.
fn expand(v: &Values) -> Vec<Value> {
    match v {
        Values::List(l) => l.clone(),
        Values::Range { from, to, steps } => (0..*steps)
            .map(|k| {
                let s = if *steps <= 1 {
                    0.0
                } else {
                    k as f64 / (*steps - 1) as f64
                };
                Value::Number(from + (to - from) * s)
            })
            .collect(),
    }
}

/// The axes `spec` gives, by name, with their listed values (ranges expanded).
pub fn given(spec: &AxesSpec) -> Vec<(&'static str, Vec<Value>)> {
    [
        ("object_mass_kg", &spec.object_mass_kg),
        ("mass_ratio", &spec.mass_ratio),
        ("friction", &spec.friction),
        ("friction_ratio", &spec.friction_ratio),
        ("speed_limit", &spec.speed_limit),
        ("planned_mass_kg", &spec.planned_mass_kg),
        ("hand_height_m", &spec.hand_height_m),
    ]
    .into_iter()
    .filter_map(|(n, v)| v.as_ref().map(|v| (n, expand(v))))
    .collect()
}
