//! `wbc sweep` against the real MuJoCo: a small map, the same table serial, parallel and in
//! shards; bad specs refused before anything is written.

mod common;

use std::path::{Path, PathBuf};

use common::{repo, scratch_dir, stderr, wbc};
use serde_json::Value;

/// A sweep of push_box_10kg against its own box and a fixed one, written beside `dir`.
fn small_spec(dir: &Path) -> PathBuf {
    let spec = dir.join("small.toml");
    std::fs::write(
        &spec,
        format!(
            "name = \"small\"\ntasks = [{:?}]\n[axes]\nmass_ratio = [1.0, \"inf\"]\n\
             [[mark]]\nlabel = \"as planned\"\naxes = {{ mass_ratio = [1.0] }}\n",
            repo("tasks/push_box_10kg.toml")
        ),
    )
    .unwrap();
    spec
}

fn sweep(args: &[&str]) -> Value {
    let mut all = vec!["sweep"];
    all.extend(args);
    all.push("--json");
    let o = wbc(&all);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn one_table_serial_parallel_and_sharded() {
    let d = scratch_dir("sweep", "small");
    let spec = small_spec(&d);
    let s = spec.to_str().unwrap();
    let (serial, parallel, parts) = (d.join("serial"), d.join("parallel"), d.join("parts"));
    let summary = sweep(&[s, "-o", serial.to_str().unwrap(), "--jobs", "1"]);
    assert_eq!(summary["cells"], 2);
    sweep(&[s, "-o", parallel.to_str().unwrap(), "--jobs", "2"]);
    for k in ["1/2", "2/2"] {
        let part = sweep(&[s, "-o", parts.to_str().unwrap(), "--shard", k]);
        assert_eq!(part["ran"], 1);
    }
    let merged = d.join("merged");
    let o = wbc(&[
        "sweep",
        "merge",
        merged.to_str().unwrap(),
        parts.join("shard-2-of-2.json").to_str().unwrap(),
        parts.join("shard-1-of-2.json").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "results.json",
        "results.csv",
        "outcome.svg",
        "zmp_margin.svg",
    ] {
        let want = read(&serial.join(f));
        assert_eq!(
            read(&parallel.join(f)),
            want,
            "{f}: --jobs 2 against --jobs 1"
        );
        assert_eq!(
            read(&merged.join(f)),
            want,
            "{f}: merged shards against one run"
        );
    }
    // The rows: push_box_10kg plays against its own box without falling and moves it; the
    // fixed box does not move.
    let r: Value = serde_json::from_str(&read(&serial.join("results.json"))).unwrap();
    let rows = r["rows"].as_array().unwrap();
    assert_eq!(rows[0]["object_mass_kg"], 10.0);
    assert_eq!(rows[0]["fell"], false);
    assert_eq!(rows[0]["accepted"], true);
    assert!(
        rows[0]["distance_ratio"].as_f64().unwrap() > 0.9,
        "{}",
        rows[0]
    );
    assert!(rows[1]["object_mass_kg"].is_null(), "fixed: {}", rows[1]);
    assert!(rows[1]["object_displacement_m"].as_f64().unwrap() < 0.005);
    assert_eq!(r["map"]["marks"][0][1], serde_json::json!([0]));
    let csv = read(&serial.join("results.csv"));
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.starts_with("index,task,plan,"));
    assert!(serial.join("plans/plan-0000.mcap").exists());
    // A merge with a shard missing, or given twice, is refused.
    let one = parts.join("shard-1-of-2.json");
    let o = wbc(&[
        "sweep",
        "merge",
        d.join("m2").to_str().unwrap(),
        one.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("shard 2/2 is missing"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 33: a plan's cells are played on the plan its plays would accept while those plays
/// run. A plan the plays refuse (22 kg: the guard aborts) is compiled with
/// `--allow-infeasible` and its cells are played on that; a plan the contract refuses before
/// any play (30 kg: the lean) has no plan to guess. Serial and parallel give one table, and no
/// provisional plan is left behind.
#[test]
fn refused_plans_give_the_same_table_on_one_and_two_threads() {
    let d = scratch_dir("sweep", "refused");
    let heavy = read(Path::new(&repo("tasks/push_heavy_30kg.toml")));
    let light = d.join("push_heavy_22kg.toml");
    std::fs::write(
        &light,
        heavy
            .replace("mass_kg = 30.0", "mass_kg = 22.0")
            .replace("push_heavy_30kg", "push_heavy_22kg"),
    )
    .unwrap();
    assert!(read(&light).contains("mass_kg = 22.0"));
    let spec = d.join("refused.toml");
    std::fs::write(
        &spec,
        format!(
            "name = \"refused\"\ntasks = [{:?}, {:?}]\n[axes]\nmass_ratio = [1.0]\n",
            light,
            repo("tasks/push_heavy_30kg.toml")
        ),
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    let (serial, parallel) = (d.join("serial"), d.join("parallel"));
    sweep(&[s, "-o", serial.to_str().unwrap(), "--jobs", "1"]);
    sweep(&[s, "-o", parallel.to_str().unwrap(), "--jobs", "2"]);
    let want = read(&serial.join("results.json"));
    assert_eq!(read(&parallel.join("results.json")), want);
    let r: Value = serde_json::from_str(&want).unwrap();
    let rows = r["rows"].as_array().unwrap();
    assert_eq!(rows[0]["accepted"], false, "{}", rows[0]);
    assert!(
        rows[0]["refusal"].as_str().unwrap().contains("aborts"),
        "{}",
        rows[0]
    );
    assert!(rows[0]["error"].is_null(), "{}", rows[0]);
    assert!(rows[0]["aborted_at_s"].as_f64().is_some(), "{}", rows[0]);
    assert_eq!(rows[1]["accepted"], false, "{}", rows[1]);
    assert!(
        rows[1]["refusal"].as_str().unwrap().contains("lean"),
        "{}",
        rows[1]
    );
    for out in [&serial, &parallel] {
        let mut plans: Vec<String> = std::fs::read_dir(out.join("plans"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        plans.sort();
        assert_eq!(
            plans,
            ["plan-0000.mcap", "plan-0001.mcap"],
            "{}",
            out.display()
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_sweeps_are_refused_and_write_nothing() {
    let d = scratch_dir("sweep", "bad");
    let task = repo("tasks/push_box_10kg.toml");
    for (body, expect) in [
        (
            format!("name = \"x\"\ntasks = [{task:?}]\n[axes]\nmass = [1.0]\n"),
            "unknown field `mass`",
        ),
        (
            format!("name = \"x\"\ntasks = [{task:?}]\n[axes]\nmass_ratio = []\n"),
            "axes.mass_ratio = []",
        ),
        (
            format!(
                "name = \"x\"\ntasks = [{task:?}]\n[axes]\nfriction = {{ from = 0.1, to = 0.5, steps = 0 }}\n"
            ),
            "axes.friction = steps = 0",
        ),
        (
            format!("name = \"x\"\ntasks = [{task:?}]\n[axes]\nmass_ratio = [-1]\n"),
            "(0, 100]",
        ),
        (
            "name = \"x\"\ntasks = [\"nowhere.toml\"]\n".to_string(),
            "cannot read",
        ),
        ("name = \"x\"\n".to_string(), "at least one task file"),
        (
            format!("name = \"x\"\ntasks = [{task:?}]\n[map]\nx = \"colour\"\n"),
            "map.x",
        ),
    ] {
        let spec = d.join("bad.toml");
        std::fs::write(&spec, &body).unwrap();
        let out = d.join("out");
        let o = wbc(&["sweep", spec.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{body}");
        assert!(
            stderr(&o).contains(expect),
            "{body}: wanted '{expect}' in {}",
            stderr(&o)
        );
        assert!(!out.exists(), "{body}: the output folder was made");
    }
    let spec = small_spec(&d);
    let out = d.join("out");
    let o = wbc(&[
        "sweep",
        spec.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--shard",
        "3/2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--shard 3/2"), "{}", stderr(&o));
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// `wbc bench sweep` times one sweep on one thread and on every core and checks that the
/// tables agree (the speed-up itself is the machine's; only its presence is checked).
#[test]
fn bench_sweep_reports_the_speed_up_and_identical_tables() {
    let o = wbc(&["bench", "sweep", "--runs", "1", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["identical"], true, "{v}");
    assert_eq!(v["plays"], 16);
    for k in ["serial_s_median", "parallel_s_median", "speedup"] {
        assert!(v[k].as_f64().is_some_and(|x| x > 0.0), "{k}: {v}");
    }
}
