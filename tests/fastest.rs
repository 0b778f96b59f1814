//! The fastest plan that plays (issue 32), through the real `wbc compile` and `wbc play`
//! against headless MuJoCo: a task that leaves its timing out gets a timing chosen, printed,
//! recorded and written, that plays fast and stands across the mass tolerance; a refused
//! task's `--suggest` names variants that compile.

mod common;

use common::{compile_bundled, compile_refused, repo, scratch_dir, stderr, task_variant, wbc};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn play(plan: &std::path::Path, extra: &[&str]) -> Value {
    let mut args = vec!["play", plan.to_str().unwrap(), "--json"];
    args.extend(extra);
    let o = wbc(&args);
    serde_json::from_slice(&o.stdout).unwrap_or_else(|_| panic!("play: {}", stderr(&o)))
}

#[test]
fn push_box_10kg_without_its_timing_is_at_rest_within_2_s_and_stands_at_6_and_15_kg() {
    let d = scratch_dir("fastest", "push");
    let plan = d.join("fast.mcap");
    let written = d.join("fast.toml");
    let task = repo("tasks/push_box_10kg_fastest.toml");
    let o = wbc(&[
        "compile",
        &task,
        "-o",
        plan.to_str().unwrap(),
        "--write-task",
        written.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let chosen = v["timing_chosen"]
        .as_array()
        .expect("the timing is reported");
    let fields: Vec<&str> = chosen
        .iter()
        .map(|c| c["field"].as_str().unwrap())
        .collect();
    assert_eq!(
        fields,
        [
            "phases.approach_s",
            "object.t_max_s",
            "phases.move_s",
            "phases.release_s",
            "phases.hold_s"
        ],
        "{v}"
    );
    assert_eq!(v["plays"].as_array().unwrap().len(), 3, "{v}");

    // The completed task: every chosen value marked, and it compiles as it is, to the same
    // bytes every time.
    let text = std::fs::read_to_string(&written).unwrap();
    assert_eq!(text.matches("# chosen by wbc compile").count(), 5, "{text}");
    let again = d.join("again.toml");
    std::fs::write(
        &again,
        text.replace(
            "model = \"../models/hrp4.xml\"",
            &format!("model = {:?}", repo("models/hrp4.xml")),
        ),
    )
    .unwrap();
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    for (src, out) in [(&again, &a), (&again, &b)] {
        let o = wbc(&[
            "compile",
            src.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());

    // Same task, same bytes.
    let plan2 = d.join("fast2.mcap");
    compile_bundled("push_box_10kg_fastest", &plan2, &[]);
    assert_eq!(
        std::fs::read(&plan).unwrap(),
        std::fs::read(&plan2).unwrap()
    );

    let matched = play(&plan, &[]);
    assert_eq!(matched["fell"], false, "{matched}");
    let rest = matched["object_settled_at_s"].as_f64().expect("at rest");
    assert!(
        rest <= 2.0,
        "the box at rest at {rest} s (the thesis's timing: 5.73 s)"
    );
    let ratio = matched["distance_ratio"].as_f64().unwrap();
    assert!(ratio >= 0.95, "moved {ratio} of the distance");
    for kg in ["6", "15"] {
        let s = play(&plan, &["--object-mass", kg]);
        assert_eq!(s["fell"], false, "{kg} kg: {s}");
    }
}

#[test]
fn the_fridge_door_without_its_timing_opens_to_30_degrees_within_5_s() {
    let d = scratch_dir("fastest", "door");
    let plan = d.join("door.mcap");
    compile_bundled("pull_fridge_door_fastest", &plan, &[]);
    let s = play(&plan, &[]);
    assert_eq!(s["fell"], false, "{s}");
    let t = s["door_open_30deg_at_s"].as_f64().expect("the door opens");
    assert!(t <= 5.0, "30° at {t} s (the thesis: 12 s)");
}

#[test]
fn a_refused_task_suggests_what_compiles() {
    let d = scratch_dir("fastest", "suggest");
    let out = d.join("heavy.mcap");
    let err = compile_refused(&repo("tasks/push_heavy_30kg.toml"), &out, &["--suggest"]);
    assert!(err.contains("infeasible lean"), "{err}");
    assert!(
        err.contains("would compile with the largest mass tried: object.mass_kg = ")
            && err.contains("[object]\nmass_kg = "),
        "{err}"
    );
}

/// Writes the walk `name` into `d`: `[distance_m, step_length_m, step_s, double_support_s]`
/// [m, m, s, s], as `scripts/contract-truth.py` draws them.
fn walk_task(d: &Path, name: &str, [distance, length, step, ds]: [f64; 4]) -> PathBuf {
    let task = d.join(format!("{name}.toml"));
    std::fs::write(
        &task,
        format!(
            "name = \"{name}\"\nkind = \"walk\"\nmodel = {:?}\n[walk]\ndistance_m = {distance}\n\
             step_length_m = {length}\nstep_s = {step}\ndouble_support_s = {ds}\n",
            repo("models/hrp4.xml")
        ),
    )
    .unwrap();
    task
}

/// A gait of long quick steps (seed 8484's rand_3 of `scripts/contract-truth.py`: 0.268 m
/// steps of 0.925 s) falls in MuJoCo and is refused; `--suggest` finds what stands: the step
/// timing left to the compiler, shorter steps, slower steps.
#[test]
fn a_refused_walk_suggests_its_timing_shorter_steps_and_slower_steps() {
    let d = scratch_dir("fastest", "suggest_walk");
    let task = walk_task(&d, "long_steps", [1.457, 0.268, 0.925, 0.264]);
    let out = d.join("long_steps.mcap");
    let err = compile_refused(task.to_str().unwrap(), &out, &["--suggest"]);
    assert!(err.contains("the gait falls in MuJoCo"), "{err}");
    assert!(
        err.contains("_KNEE_P ran at its velocity limit (2.62 rad/s) in "),
        "the refusal names the joint at its speed limit: {err}"
    );
    for what in [
        "would compile with the step timing left to wbc compile, which chooses:\n[walk]\nstep_s = ",
        "would compile with the longest steps tried: walk.step_length_m = ",
        "would compile with the quickest steps tried: walk.step_s = ",
    ] {
        assert!(err.contains(what), "no '{what}' in: {err}");
    }
}

/// A gait that stands but strays from its plan (seed 1010's rand_7: 0.242 m steps of
/// 0.695 s land up to 0.36 m off their footsteps, the ZMP on the soles' edges) compiles with a
/// warning, recorded in the file, and `wbc check` repeats it.
#[test]
fn a_walk_that_strays_from_its_plan_compiles_with_a_warning() {
    let d = scratch_dir("fastest", "stray_walk");
    let task = walk_task(&d, "stray", [1.998, 0.242, 0.695, 0.215]);
    let out = d.join("stray.mcap");
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("wbc: warning: the gait stands in MuJoCo but strays from its plan"),
        "{err}"
    );
    let file = wbc_compiler::format::KickFile::read(&out).expect("a walk file");
    assert!(
        file.metadata
            .warnings
            .iter()
            .any(|w| w.contains("strays from its plan")),
        "{:?}",
        file.metadata.warnings
    );
    let c = wbc(&["check", out.to_str().unwrap()]);
    assert!(c.status.success(), "{}", stderr(&c));
    let text = String::from_utf8_lossy(&c.stdout);
    assert!(
        text.contains("warning       the gait stands in MuJoCo but strays"),
        "{text}"
    );
}

/// `wbc compile` refuses what `wbc check` refuses, and its timing search never chooses it: a
/// low, heavy push (seed 8282's rand_1 of `scripts/contract-truth.py`: 15.2 kg, μ 0.54, hands
/// at 1.0 m) whose shortest approach keeps the planned ZMP 5 mm inside the feet, but whose
/// GZMP leaves its region by 0.7 mm at 0.01 s, gets a longer approach; timed with that
/// approach, it is refused.
#[test]
fn compile_refuses_what_wbc_check_refuses_and_the_timing_chosen_passes_it() {
    let d = scratch_dir("fastest", "gzmp");
    let task = d.join("low_heavy.toml");
    std::fs::write(
        &task,
        format!(
            "name = \"low_heavy\"\nkind = \"push\"\nmodel = {:?}\n[com]\nheight_m = 0.7225\n\
             [hands]\nheight_m = 0.9972\ncontact_x_m = 0.3802\n[object]\nmass_kg = 15.212\n\
             friction = 0.5420\n[phases]\ndistance_m = 0.0703\n",
            repo("models/hrp4.xml")
        ),
    )
    .unwrap();
    let out = d.join("low_heavy.mcap");
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = wbc(&["check", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&c.stdout);
    assert!(c.status.success(), "{text}");
    assert!(text.contains("verdict       balanced throughout"), "{text}");
    // Timed with the 1.0 s approach the search used to choose, `wbc compile` refuses it as
    // `wbc check` does.
    let timed = d.join("low_heavy_timed.toml");
    let text = std::fs::read_to_string(&task)
        .unwrap()
        .replace("[object]\n", "[object]\nt_max_s = 0.3\n")
        + "approach_s = 1.0\nmove_s = 0.3\nrelease_s = 0.15\nhold_s = 1.0\n";
    std::fs::write(&timed, text).unwrap();
    let out = d.join("low_heavy_timed.mcap");
    let err = compile_refused(timed.to_str().unwrap(), &out, &[]);
    assert!(
        err.contains("the plan's generalized ZMP leaves its region at 0.010 s"),
        "{err}"
    );
}

#[test]
fn push_walk_10kg_without_its_timing_moves_the_box_1_15_m_within_8_s_and_stands_at_6_and_15_kg() {
    let d = scratch_dir("fastest", "walk");
    let plan = d.join("walk.mcap");
    let o = wbc(&[
        "compile",
        &repo("tasks/push_walk_10kg_fastest.toml"),
        "-o",
        plan.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let fields: Vec<&str> = v["timing_chosen"]
        .as_array()
        .expect("the timing is reported")
        .iter()
        .map(|c| c["field"].as_str().unwrap())
        .collect();
    assert!(
        fields.contains(&"walk.step_s") && fields.contains(&"phases.move_s"),
        "{v}"
    );
    assert_eq!(v["plays"].as_array().unwrap().len(), 3, "{v}");

    let matched = play(&plan, &[]);
    assert_eq!(matched["fell"], false, "{matched}");
    let rest = matched["object_settled_at_s"].as_f64().expect("at rest");
    assert!(
        rest <= 8.0,
        "the box at rest at {rest} s (push_walk_10kg's hand timing: 12.5 s)"
    );
    let moved = matched["distance_ratio"].as_f64().unwrap() * 1.2;
    assert!(moved >= 1.15, "the box moved {moved} m");
    for kg in ["6", "15"] {
        let s = play(&plan, &["--object-mass", kg]);
        assert_eq!(s["fell"], false, "{kg} kg: {s}");
    }
}

#[test]
fn walk_1m_without_its_step_timing_gets_a_faster_gait_that_stands() {
    let d = scratch_dir("fastest", "gait_free");
    let (fast, hand) = (d.join("fast.mcap"), d.join("hand.mcap"));
    let o = wbc(&[
        "compile",
        &repo("tasks/walk_1m_fastest.toml"),
        "-o",
        fast.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let step = v["timing_chosen"][0]["value_s"].as_f64().expect("a step");
    assert_eq!(v["timing_chosen"][0]["field"], "walk.step_s", "{v}");
    assert!(step < 0.8, "a step of {step} s (walk_1m's: 0.8 s)");
    assert_eq!(v["walk_play"]["fell"], false, "{v}");
    compile_bundled("walk_1m", &hand, &[]);
    let (f, h) = (play(&fast, &[]), play(&hand, &[]));
    assert_eq!(f["fell"], false, "{f}");
    let (tf, th) = (
        f["duration_s"].as_f64().unwrap(),
        h["duration_s"].as_f64().unwrap(),
    );
    assert!(tf < th, "the chosen gait takes {tf} s, walk_1m {th} s");
}

#[test]
fn walks_are_played_a_gait_that_falls_is_refused_naming_its_step_and_check_agrees() {
    let d = scratch_dir("fastest", "gait");
    let plan = d.join("walk_1m.mcap");
    let o = wbc(&[
        "compile",
        &repo("tasks/walk_1m.toml"),
        "-o",
        plan.to_str().unwrap(),
    ]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.contains("played        on the floor: stands"), "{out}");
    let o = wbc(&["check", plan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    // Steps of 0.30 m in 0.6 s: the gait falls.
    let task = d.join("long.toml");
    task_variant(
        "walk_1m",
        &[
            ("step_length_m = 0.15", "step_length_m = 0.30"),
            ("step_s = 0.8", "step_s = 0.6"),
            ("double_support_s = 0.2", "double_support_s = 0.15"),
        ],
        &task,
    );
    let long = d.join("long.mcap");
    let err = compile_refused(task.to_str().unwrap(), &long, &[]);
    assert!(
        err.contains("the gait falls in MuJoCo at") && err.contains("in step"),
        "{err}"
    );
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        long.to_str().unwrap(),
        "--allow-infeasible",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wbc(&["check", long.to_str().unwrap()]);
    let report = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(o.status.code(), Some(1), "{report}");
    assert!(report.contains("REFUSED: it falls"), "{report}");
}
