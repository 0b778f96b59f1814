//! A sweep's results: one [`Row`] per cell, as `results.json` and `results.csv`; a shard's
//! part, and the merge of parts into the table one unsharded run writes.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::SweepError;
use crate::sim::play::PlaySummary;

/// One cell's inputs and outcome. Lengths in metres, forces in newtons, times in seconds.
/// Nothing here depends on the machine or the run (no wall-clock times), so a sweep's table is
/// the same serial, parallel or sharded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The cell's index in the sweep.
    pub index: usize,
    /// The task.
    pub task: String,
    /// The plan file, in the output folder.
    pub plan: String,
    /// The mass the plan was made for [kg].
    pub planned_mass_kg: f64,
    /// The friction the plan was made for.
    pub planned_friction: f64,
    /// The plan's hand height [m].
    pub hand_height_m: f64,
    /// The box's actual mass [kg] (`null`: fixed to the floor).
    pub object_mass_kg: Option<f64>,
    /// Its actual friction coefficient.
    pub friction: f64,
    /// Whether Eq. (70)'s limit was on.
    pub speed_limit: bool,
    /// Whether `wbc compile` accepted the plan (a refused plan is compiled with
    /// `--allow-infeasible` and played anyway).
    pub accepted: bool,
    /// Why it was refused.
    pub refusal: Option<String>,
    /// Why the cell could not be played at all.
    pub error: Option<String>,
    /// The robot fell.
    pub fell: Option<bool>,
    /// Why.
    pub fall_reason: Option<String>,
    /// The guard abandoned the plan at [s].
    pub aborted_at_s: Option<f64>,
    /// Why.
    pub abort_reason: Option<String>,
    /// Smallest ZMP margin inside the support polygon [m].
    pub zmp_margin_min_m: Option<f64>,
    /// Time the ZMP spent at the polygon's edge [s].
    pub zmp_at_edge_s: Option<f64>,
    /// How far the box moved [m].
    pub object_displacement_m: Option<f64>,
    /// That over the task's distance.
    pub distance_ratio: Option<f64>,
    /// When the task was done: the object at rest, or the door at 30° [s] (time-to-done).
    #[serde(default)]
    pub done_at_s: Option<f64>,
    /// Largest force of the working hands [N].
    pub hand_force_peak_n: Option<f64>,
    /// Delivered over planned force.
    pub force_ratio: Option<f64>,
    /// RMS force error against the plan [N].
    pub force_tracking_rms_n: Option<f64>,
    /// The force's chatter [N].
    pub force_chatter_n: Option<f64>,
    /// Largest distance of the ZMP from the plan's [m].
    pub zmp_deviation_max_m: Option<f64>,
    /// Cycles with a limb out of reach.
    pub unreachable_cycles: Option<u64>,
}

/// A cell's value along one axis, for the maps and the marks.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisValue {
    /// A number.
    Number(f64),
    /// Infinite (a fixed box).
    Inf,
    /// A flag.
    Flag(bool),
    /// A name (the task).
    Text(String),
}

impl AxisValue {
    /// As the maps label it.
    pub fn label(&self) -> String {
        match self {
            Self::Number(x) => {
                let s = format!("{x:.3}");
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            }
            Self::Inf => "inf".into(),
            Self::Flag(true) => "on".into(),
            Self::Flag(false) => "off".into(),
            Self::Text(t) => t.clone(),
        }
    }

    /// Whether it is the spec's `v`.
    pub fn matches(&self, v: &super::spec::Value) -> bool {
        use super::spec::{Value, Word};
        match (self, v) {
            (Self::Number(a), Value::Number(b)) => (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            (Self::Inf, Value::Word(Word::Inf)) => true,
            (Self::Flag(a), Value::Flag(b)) => a == b,
            _ => false,
        }
    }
}

impl Row {
    /// The row's value along axis `name` (an axis of the spec, or `task`).
    pub fn axis_value(&self, name: &str) -> AxisValue {
        let mass = |f: fn(f64) -> f64| {
            self.object_mass_kg
                .map_or(AxisValue::Inf, |m| AxisValue::Number(f(m)))
        };
        match name {
            "object_mass_kg" => mass(|m| m),
            "mass_ratio" => self.object_mass_kg.map_or(AxisValue::Inf, |m| {
                AxisValue::Number(m / self.planned_mass_kg)
            }),
            "friction" => AxisValue::Number(self.friction),
            "friction_ratio" => AxisValue::Number(self.friction / self.planned_friction),
            "speed_limit" => AxisValue::Flag(self.speed_limit),
            "planned_mass_kg" => AxisValue::Number(self.planned_mass_kg),
            "hand_height_m" => AxisValue::Number(self.hand_height_m),
            _ => AxisValue::Text(self.task.clone()),
        }
    }

    /// The outcome in one word: `ok`, `aborted` (the robot let go and stood), `fell`, or
    /// `error` (not played).
    pub fn outcome(&self) -> &'static str {
        match (self.error.is_some(), self.fell, self.aborted_at_s.is_some()) {
            (true, _, _) => "error",
            (_, Some(true), _) => "fell",
            (_, _, true) => "aborted",
            _ => "ok",
        }
    }

    /// The play's outcome from its summary.
    pub fn set_play(&mut self, s: &PlaySummary) {
        self.fell = Some(s.fell);
        self.fall_reason = s.fall_reason.clone();
        self.aborted_at_s = s.aborted_at_s;
        self.abort_reason = s.abort_reason.clone();
        self.zmp_margin_min_m = s.zmp_margin_min_m;
        self.zmp_at_edge_s = Some(s.zmp_at_edge_s);
        self.object_displacement_m = Some(s.object_displacement_m);
        self.distance_ratio = s.distance_ratio;
        self.done_at_s = s.door_open_30deg_at_s.or(s.object_settled_at_s);
        self.hand_force_peak_n = Some(s.hand_force_peak_n);
        self.force_ratio = s.force_ratio;
        self.force_tracking_rms_n = s.force_tracking_rms_n;
        self.force_chatter_n = s.force_chatter_n;
        self.zmp_deviation_max_m = s.zmp_deviation_max_m;
        self.unreachable_cycles = Some(s.unreachable_cycles);
    }
}

/// A sweep's results, whole or one shard's part (`results.json`, `shard-K-of-N.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResults {
    /// The sweep's name.
    pub sweep: String,
    /// SHA-256 of the spec file's text: parts of one sweep share it.
    pub spec_sha256: String,
    /// Cells in the whole sweep.
    pub cells: usize,
    /// `[k, n]` for shard k of n; absent for a whole sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<[usize; 2]>,
    /// How the heat maps lay the rows out.
    pub map: MapLayout,
    /// The rows, by index.
    pub rows: Vec<Row>,
}

/// The heat maps' layout: which axis runs along x, the others making the map's rows, and the
/// marked cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapLayout {
    /// The axis along x (an axis name, or `task`).
    pub x: String,
    /// The sweep's axes, in order (`task` first).
    pub axes: Vec<String>,
    /// Marked cells: (label, cell indices).
    pub marks: Vec<(String, Vec<usize>)>,
}

impl SweepResults {
    /// The file a run writes into its output folder: `results.json`, or its shard's part.
    pub fn file_name(&self) -> String {
        match self.shard {
            Some([k, n]) => format!("shard-{k}-of-{n}.json"),
            None => "results.json".into(),
        }
    }

    /// Reads a results file or a shard's part.
    pub fn read(path: &Path) -> Result<Self, SweepError> {
        let text = wbc_model::input::read_to_string(path, wbc_model::input::DATA).map_err(|e| {
            SweepError::Read {
                path: path.display().to_string(),
                message: e.to_string(),
            }
        })?;
        serde_json::from_str(&text)
            .map_err(|e| SweepError::Merge(format!("{}: {e}", path.display())))
    }

    /// The JSON text.
    pub fn to_json(&self) -> Result<String, SweepError> {
        serde_json::to_string_pretty(self).map_err(|e| SweepError::Write(e.to_string()))
    }

    /// The rows as CSV (one header line, one line per row; empty fields for absent values).
    pub fn to_csv(&self) -> Result<String, SweepError> {
        let mut w = csv::Writer::from_writer(Vec::new());
        for r in &self.rows {
            w.serialize(r)
                .map_err(|e| SweepError::Write(e.to_string()))?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| SweepError::Write(e.to_string()))?;
        String::from_utf8(bytes).map_err(|e| SweepError::Write(e.to_string()))
    }

    /// Joins shards' parts into the whole sweep's results: they must be of one sweep, every
    /// shard of its N present once, and every cell covered once.
    pub fn merge(parts: Vec<SweepResults>) -> Result<SweepResults, SweepError> {
        let Some(first) = parts.first() else {
            return Err(SweepError::Merge("no parts to merge".into()));
        };
        let (sweep, sha, cells) = (first.sweep.clone(), first.spec_sha256.clone(), first.cells);
        let map = MapLayout {
            marks: first
                .map
                .marks
                .iter()
                .map(|(l, _)| (l.clone(), Vec::new()))
                .collect(),
            ..first.map.clone()
        };
        let n = match first.shard {
            Some([_, n]) => n,
            None => {
                return Err(SweepError::Merge(
                    "a whole sweep's results, not a shard's part".into(),
                ));
            }
        };
        let mut seen = vec![false; n];
        for p in &parts {
            if p.spec_sha256 != sha || p.cells != cells {
                return Err(SweepError::Merge(format!(
                    "the parts are of different sweeps ({} with {} cells, {} with {} cells)",
                    sweep, cells, p.sweep, p.cells
                )));
            }
            let Some([k, pn]) = p.shard.filter(|[k, pn]| *pn == n && (1..=n).contains(k)) else {
                return Err(SweepError::Merge(format!(
                    "shard {:?} is not one of {n} shards",
                    p.shard
                )));
            };
            debug_assert_eq!(pn, n);
            if std::mem::replace(&mut seen[k - 1], true) {
                return Err(SweepError::Merge(format!("shard {k}/{n} given twice")));
            }
        }
        if let Some(k) = seen.iter().position(|s| !s) {
            return Err(SweepError::Merge(format!("shard {}/{n} is missing", k + 1)));
        }
        // Each part marks its own cells.
        let mut map = map;
        for p in &parts {
            if p.map.x != map.x || p.map.axes != map.axes || p.map.marks.len() != map.marks.len() {
                return Err(SweepError::Merge("the parts' maps differ".into()));
            }
            for (m, (_, cells)) in map.marks.iter_mut().zip(&p.map.marks) {
                m.1.extend(cells);
            }
        }
        for m in &mut map.marks {
            m.1.sort_unstable();
            m.1.dedup();
        }
        let mut rows: Vec<Row> = parts.into_iter().flat_map(|p| p.rows).collect();
        rows.sort_by_key(|r| r.index);
        if rows.len() != cells || rows.iter().enumerate().any(|(i, r)| r.index != i) {
            return Err(SweepError::Merge(format!(
                "the parts hold {} rows for {cells} cells",
                rows.len()
            )));
        }
        Ok(SweepResults {
            sweep,
            spec_sha256: sha,
            cells,
            shard: None,
            map,
            rows,
        })
    }
}
