//! What would compile when a task is refused (`wbc compile --suggest`, issue 32): the task's
//! nearest variants along the limits that usually bind — the timing left to the compiler, a
//! shorter distance, a lighter object, the hands lower or higher — each compiled as `wbc
//! compile` compiles it (the dry run and the plays), the first that compiles on each ladder
//! given as a TOML snippet to paste into the task; and a planted push walking instead. A walk
//! ([`suggest_walk`]): its step timing left to the compiler, shorter steps, slower steps.

use toml_edit::{DocumentMut, value};
use wbc_compiler::compile::{CompileOptions, TaskSource};
use wbc_compiler::task::{TaskKind, TaskSpec};
use wbc_compiler::timing::Duration;
use wbc_compiler::walk::WalkSpec;
use wbc_model::number::Short;

use super::trial::Trial;

/// A variant of the task that compiles.
#[derive(Debug, Clone, PartialEq)]
pub struct Suggestion {
    /// What changed, in words ("the distance 0.075 m instead of 0.1 m").
    pub what: String,
    /// The lines to put in the task (TOML).
    pub snippet: String,
}

/// One value to try: (table, key, value).
type Edit = (&'static str, &'static str, f64);

/// The ladders tried, each nearest first: the value of one field.
fn ladders(spec: &TaskSpec) -> Vec<(&'static str, Vec<Edit>)> {
    let d = spec.phases.distance_m;
    let m = spec.object.mass_kg;
    let z = spec.hands.height_m;
    let scaled = |table, key, v: f64, ks: &[f64]| ks.iter().map(|k| (table, key, v * k)).collect();
    vec![
        (
            "the largest distance",
            scaled("phases", "distance_m", d, &[0.9, 0.75, 0.5, 0.25]),
        ),
        (
            "the largest mass",
            scaled("object", "mass_kg", m, &[0.9, 0.75, 0.5, 0.25]),
        ),
        (
            "the hands' height",
            [-0.05, 0.05, -0.1, 0.1, -0.2, 0.2]
                .iter()
                .map(|dz| ("hands", "height_m", z + dz))
                .filter(|e| (0.3..=2.0).contains(&e.2))
                .collect(),
        ),
    ]
}

/// The refused `task`'s variants that compile, one per ladder at most, and the timing left to
/// the compiler when the task gives it.
pub fn suggest(
    task: &TaskSource,
    spec: &TaskSpec,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Vec<Suggestion> {
    let compile = compiler(task, opts, trial);
    let mut out = Vec::new();
    if !spec.free.any() {
        out.extend(timing_left_out(&task.text, "the timing", &compile));
    }
    out.extend(walking(task, spec, &compile));
    out.extend(first_that_compiles(&task.text, ladders(spec), &compile));
    out
}

/// The refused walk `task`'s variants that compile: its step timing left to the compiler
/// (when the task gives it), then the nearest of shorter steps and of slower steps (the
/// double support kept), each compiled and played as `wbc compile` does.
pub fn suggest_walk(
    task: &TaskSource,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Vec<Suggestion> {
    let Ok(spec) = WalkSpec::from_toml(&task.text, &task.origin) else {
        return Vec::new();
    };
    let compile = compiler(task, opts, trial);
    let mut out = Vec::new();
    if !spec.free.any() {
        out.extend(timing_left_out(&task.text, "the step timing", &compile));
    }
    let w = &spec.walk;
    let mut ladders: Vec<(&str, Vec<Edit>)> = Vec::new();
    if let Some(l) = w.step_length_m {
        let shorter = [0.9, 0.8, 0.7, 0.5].map(|k| ("walk", "step_length_m", l * k));
        ladders.push(("the longest steps", shorter.into()));
    }
    if !spec.free.any() {
        let slower = [1.15, 1.3, 1.5].map(|k| ("walk", "step_s", w.step_s * k));
        ladders.push(("the quickest steps", slower.into()));
    }
    out.extend(first_that_compiles(&task.text, ladders, &compile));
    out
}

/// A variant's text compiled as `task` is, strictly (refused when infeasible) and played by
/// `trial`.
fn compiler<'a>(
    task: &'a TaskSource,
    opts: &CompileOptions,
    trial: &'a dyn Trial,
) -> impl Fn(String) -> Option<super::Outcome> + 'a {
    let strict = super::strict(opts);
    move |text| {
        let source = TaskSource {
            text,
            ..task.clone()
        };
        super::compile(&source, &strict, Some(trial)).ok()
    }
}

/// The task `text` with its timing (`what`) left out, when that compiles: the timing the
/// compiler chooses.
fn timing_left_out(
    text: &str,
    what: &str,
    compile: &dyn Fn(String) -> Option<super::Outcome>,
) -> Option<Suggestion> {
    let chosen = compile(without_timing(text)?)?.chosen?;
    Some(Suggestion {
        what: format!("{what} left to wbc compile, which chooses"),
        snippet: snippet(&chosen.durations),
    })
}

/// Per ladder, the first of its edits of `text` that compiles.
fn first_that_compiles(
    text: &str,
    ladders: Vec<(&str, Vec<Edit>)>,
    compile: &dyn Fn(String) -> Option<super::Outcome>,
) -> Vec<Suggestion> {
    let mut out = Vec::new();
    for (name, ladder) in ladders {
        for (table, key, v) in ladder {
            let v = (v * 1000.0).round() / 1000.0;
            let Some(edited) = with(text, table, key, v) else {
                continue;
            };
            if compile(edited).is_some() {
                out.push(Suggestion {
                    what: format!("{name} tried: {table}.{key} = {}", Short(v)),
                    snippet: format!("[{table}]\n{key} = {v:?}"),
                });
                break;
            }
        }
    }
    out
}

/// The step lengths a planted push is tried walking with, nearest a human's first [m].
const WALK_STEPS_M: [f64; 2] = [0.15, 0.10];

/// A planted push walking instead (a `[walk]`, its timing left to the compiler), when one
/// of [`WALK_STEPS_M`] compiles.
fn walking(
    task: &TaskSource,
    spec: &TaskSpec,
    compile: &dyn Fn(String) -> Option<super::Outcome>,
) -> Option<Suggestion> {
    if spec.walk.is_some() || spec.arc.is_some() || spec.kind != TaskKind::Push {
        return None;
    }
    let untimed = without_timing(&task.text)?;
    WALK_STEPS_M.into_iter().find_map(|l| {
        let mut doc: DocumentMut = untimed.parse().ok()?;
        let mut walk = toml_edit::Table::new();
        walk.insert("step_length_m", value(l));
        doc.insert("walk", toml_edit::Item::Table(walk));
        compile(doc.to_string())?;
        let given = timed_fields(&task.text);
        let leave_out = if given.is_empty() {
            String::new()
        } else {
            format!(" (leave out {})", given.join(", "))
        };
        Some(Suggestion {
            what: format!(
                "walking instead of standing tried: steps of {l} m, the timing left to wbc compile{leave_out}"
            ),
            snippet: format!("[walk]\nstep_length_m = {l:?}"),
        })
    })
}

/// The durations the task file `text` gives.
fn timed_fields(text: &str) -> Vec<&'static str> {
    let Ok(doc) = text.parse::<DocumentMut>() else {
        return Vec::new();
    };
    Duration::ALL
        .into_iter()
        .map(Duration::field)
        .filter(|f| {
            f.split_once('.')
                .is_some_and(|(t, k)| doc.get(t).and_then(|t| t.get(k)).is_some())
        })
        .collect()
}

/// Durations as TOML lines, table by table.
fn snippet(durations: &[(Duration, f64)]) -> String {
    let mut lines = Vec::new();
    let mut table = "";
    for (d, v) in durations {
        let (t, key) = d.field().split_once('.').unwrap_or(("", d.field()));
        if t != table {
            lines.push(format!("[{t}]"));
            table = t;
        }
        lines.push(format!("{key} = {v:?}"));
    }
    lines.join("\n")
}

/// `text` with `table.key = v`.
fn with(text: &str, table: &str, key: &str, v: f64) -> Option<String> {
    let mut doc: DocumentMut = text.parse().ok()?;
    doc.get_mut(table)?.as_table_mut()?.insert(key, value(v));
    Some(doc.to_string())
}

/// `text` without any of the durations the compiler can choose.
fn without_timing(text: &str) -> Option<String> {
    let mut doc: DocumentMut = text.parse().ok()?;
    for d in Duration::ALL {
        let (table, key) = d.field().split_once('.')?;
        if let Some(t) = doc.get_mut(table).and_then(|t| t.as_table_mut()) {
            t.remove(key);
        }
    }
    Some(doc.to_string())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::fastest::trial::{TrialPlay, WalkPlay};

    /// Plays that always stand, finishing the task (the dry run still judges).
    struct Stands;

    impl Trial for Stands {
        fn play(&self, _: &Path, mass_ratio: f64) -> Result<TrialPlay, String> {
            Ok(TrialPlay {
                mass_ratio,
                fell: false,
                aborted_at_s: None,
                distance_ratio: Some(1.0),
                zmp_margin_min_m: 0.03,
                done_at_s: Some(1.0),
            })
        }
        fn play_walk(&self, _: &Path) -> Result<WalkPlay, String> {
            Ok(WalkPlay {
                at_speed_limit: None,
                landing_error_max_m: 0.0,
                fell: None,
                zmp_margin_min_m: 0.03,
                distance_m: 1.0,
            })
        }
    }

    #[test]
    fn a_planted_push_too_far_for_the_arms_is_suggested_walking() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tasks");
        let text = std::fs::read_to_string(dir.join("push_box_10kg.toml"))
            .unwrap()
            .replace("distance_m = 0.10", "distance_m = 0.5");
        let task = TaskSource {
            text,
            origin: "far".into(),
            dir,
        };
        let spec = TaskSpec::from_toml(&task.text, "far").unwrap();
        let opts = CompileOptions::default();
        let compile = |text: String| {
            let source = TaskSource {
                text,
                ..task.clone()
            };
            crate::fastest::compile(&source, &opts, Some(&Stands)).ok()
        };
        assert!(
            compile(task.text.clone()).is_none(),
            "0.5 m standing is refused"
        );
        let s = walking(&task, &spec, &compile).expect("walking compiles");
        assert_eq!(s.snippet, "[walk]\nstep_length_m = 0.15");
        assert!(
            s.what
                .contains("leave out phases.approach_s, object.t_max_s, phases.move_s"),
            "{}",
            s.what
        );
    }
}
