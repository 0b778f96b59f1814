//! `wbc compile` and its file, through the binary: determinism, `wbc diff` as a CI gate,
//! `wbc check`, `wbc plot`, and bad input. (The plan's physics: `compiler/tests/plan.rs`.)

use std::path::{Path, PathBuf};

use wbc_compiler::format::plan::PLAN_FORMAT_VERSION;
use wbc_compiler::format::{KickFile, PlanFile, sha256_hex};
use wbc_compiler::task::TaskSpec;

mod common;

use common::{repo_path as repo, stderr, wbc};

/// A scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("compile", name)
}

#[test]
fn same_task_compiles_to_the_same_bytes_and_diff_agrees() {
    let d = scratch("determinism");
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    for out in [&a, &b] {
        let o = wbc(&[
            "compile",
            repo("tasks/push_box_10kg.toml").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        "not byte-identical"
    );
    let o = wbc(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );

    // The same task with the box 1 % heavier is a different plan.
    let task = d.join("heavier.toml");
    common::task_variant(
        "push_box_10kg",
        &[("mass_kg = 10.0", "mass_kg = 10.1")],
        &task,
    );
    let c = d.join("c.mcap");
    let o = wbc(&["compile", task.to_str().unwrap(), "-o", c.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wbc(&["diff", a.to_str().unwrap(), c.to_str().unwrap(), "--json"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let force = report["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == "/force")
        .unwrap();
    assert!(force["max_abs_error"].as_f64().unwrap() > 0.1, "{force}");
    assert!(
        force["first_exceeded_s"].as_f64().unwrap() >= 2.0,
        "{force}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// A task whose default model path is not beside it falls back to the bundled HRP-4 with a
/// warning stored in the plan; the plan is the same bytes whichever folder compiled it.
#[test]
fn the_bundled_model_fallback_does_not_depend_on_the_working_folder() {
    let d = scratch("cwd");
    std::fs::create_dir_all(d.join("a/b")).unwrap();
    // As bundled: `model = "../models/hrp4.xml"`, which is not there beside a/b/.
    std::fs::copy(repo("tasks/push_box_10kg.toml"), d.join("a/b/t.toml")).unwrap();
    let (one, two) = (d.join("one.mcap"), d.join("two.mcap"));
    for (cwd, task, out) in [
        (d.clone(), "a/b/t.toml", &one),
        (d.join("a"), "b/t.toml", &two),
    ] {
        let o = common::wbc_in(&cwd, &["compile", task, "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("used the bundled HRP-4 model"),
            "{}",
            stderr(&o)
        );
    }
    assert_eq!(
        std::fs::read(&one).unwrap(),
        std::fs::read(&two).unwrap(),
        "compiled from two folders, not byte-identical"
    );
    let plan = PlanFile::read(&one).unwrap();
    assert_eq!(
        plan.metadata.warnings,
        ["model: ../models/hrp4.xml not found beside the task; used the bundled HRP-4 model"]
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_file_carries_the_task_and_is_readable() {
    let d = scratch("inspect");
    let out = d.join("t.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/pull_fridge_door.toml").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wbc(&["inspect", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["duration_s"].as_f64().unwrap() - 12.0).abs() < 1e-6);
    assert_eq!(v["metadata"]["task_name"], "pull_fridge_door");
    let topics: Vec<&str> = v["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["topic"].as_str().unwrap())
        .collect();
    for t in [
        "/com",
        "/zmp",
        "/force",
        "/hand/right",
        "/hand/left",
        "/object",
        "/phase",
    ] {
        assert!(topics.contains(&t), "{t} missing: {topics:?}");
    }
    let plan = PlanFile::read(&out).unwrap();
    let meta = &plan.metadata;
    let source = std::fs::read_to_string(repo("tasks/pull_fridge_door.toml")).unwrap();
    assert_eq!(meta.task_source, source);
    assert_eq!(meta.task_sha256, sha256_hex(source.as_bytes()));
    // The task itself, as compiled, so that `wbc play` reads no TOML.
    assert_eq!(
        meta.task_spec.as_ref(),
        Some(&TaskSpec::from_toml(&source, "t").unwrap())
    );
    assert_eq!(meta.format_version, PLAN_FORMAT_VERSION);
    // Pulling: the force is negative, the CoM leans back.
    let f = plan
        .force
        .iter()
        .map(|(_, f)| f.reference)
        .fold(0.0, f64::min);
    assert!((f + 14.71).abs() < 0.01, "peak pull {f} N");
    let _ = std::fs::remove_dir_all(&d);
}

/// A task file with one line changed, in a scratch folder (model path made absolute).
fn variant(d: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let p = d.join(format!("{name}.toml"));
    common::task_variant("push_box_10kg", &[(from, to)], &p);
    p
}

#[test]
fn bad_task_files_are_refused_with_the_field_and_range() {
    let d = scratch("bad");
    let cases: &[(&str, &str, &str, &[&str])] = &[
        ("syntax", "[object]\n", "[object\n", &["heavier", ":"]),
        (
            "unknown",
            "friction = 0.3",
            "friction = 0.3\ncolour = \"red\"",
            &["unknown field", "colour"],
        ),
        ("missing", "mass_kg = 10.0\n", "\n", &["mass_kg"]),
        (
            "mass0",
            "mass_kg = 10.0",
            "mass_kg = 0.0",
            &["object.mass_kg", "(0, 10000] kg"],
        ),
        (
            "massneg",
            "mass_kg = 10.0",
            "mass_kg = -3.0",
            &["object.mass_kg"],
        ),
        (
            "mu",
            "friction = 0.3",
            "friction = 2.5",
            &["object.friction", "[0, 2]"],
        ),
        (
            "muneg",
            "friction = 0.3",
            "friction = -0.1",
            &["object.friction"],
        ),
        (
            "tmax",
            "t_max_s = 2.0",
            "t_max_s = 0.0",
            &["object.t_max_s", "(0, 30] s"],
        ),
        (
            "dt",
            "dt_s = 0.005",
            "dt_s = 0.1",
            &["dt_s", "[1e-5, 0.05] s"],
        ),
        (
            "tolerance",
            "friction = 0.3",
            "friction = 0.3\nmass_tolerance = [0.05, 1.5]",
            &["object.mass_tolerance[0] = 0.05", "[0.1, 1]"],
        ),
        ("dt0", "dt_s = 0.005", "dt_s = 0.0", &["dt_s"]),
        (
            // Issue 35: accepted, then a 411-character error with a 300-digit number.
            "dt_tiny",
            "dt_s = 0.005",
            "dt_s = 1e-300",
            &["dt_s = 1e-300 is outside", "[1e-5, 0.05] s"],
        ),
        (
            "move_huge",
            "move_s = 1.6",
            "move_s = 1e308",
            &["phases.move_s = 1e308 is outside"],
        ),
        (
            "nan",
            "mass_kg = 10.0",
            "mass_kg = nan",
            &["object.mass_kg", "NaN"],
        ),
        (
            "inf",
            "height_m = 1.23",
            "height_m = inf",
            &["hands.height_m"],
        ),
        (
            "hands",
            "height_m = 1.23",
            "height_m = -0.2",
            &["hands.height_m", "[0.3, 2] m"],
        ),
        (
            // Issue 21: at 0 m the planned force was NaN in the file.
            "hands_at_the_floor",
            "height_m = 1.23",
            "height_m = 0.0",
            &["hands.height_m", "[0.3, 2] m", "lever arm"],
        ),
        (
            "lean",
            "friction = 0.3",
            "friction = 1.2",
            &["infeasible lean", "lower the hands"],
        ),
    ];
    for (name, from, to, needles) in cases {
        let task = variant(&d, name, from, to);
        let out = d.join(format!("{name}.mcap"));
        let o = wbc(&[
            "compile",
            task.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        for n in needles.iter().filter(|n| **n != "heavier") {
            assert!(
                err.contains(n),
                "{name}: stderr should mention {n:?}: {err}"
            );
        }
        if matches!(*name, "dt_tiny" | "move_huge") {
            assert!(err.len() < 200, "{name}: {} bytes: {err}", err.len());
        }
        assert!(!out.exists(), "{name}: an output file was left");
        let leftovers: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{name}: temporary files left");
    }
    // Syntax errors give the line and column.
    let task = variant(&d, "syntax2", "[object]\n", "[object\n");
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        d.join("x.mcap").to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert!(
        err.contains(&format!("{}:", task.display())) && err.matches(':').count() >= 3,
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn truncated_or_corrupt_files_are_refused_by_inspect_and_diff() {
    let d = scratch("corrupt");
    let good = d.join("good.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/push_box_10kg.toml").to_str().unwrap(),
        "-o",
        good.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&good).unwrap();
    let truncated = d.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let corrupt = d.join("corrupt.mcap");
    let mut c = bytes.clone();
    for b in c.iter_mut().skip(100).take(200) {
        *b ^= 0x5a;
    }
    std::fs::write(&corrupt, &c).unwrap();
    let text = d.join("text.mcap");
    std::fs::write(&text, "not an mcap file").unwrap();
    for bad in [&truncated, &corrupt, &text, &d.join("missing.mcap")] {
        let b = bad.to_str().unwrap();
        for args in [
            vec!["inspect", b],
            vec!["diff", good.to_str().unwrap(), b],
            vec!["diff", b, good.to_str().unwrap()],
        ] {
            let o = wbc(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
            assert!(
                err.contains(b) && !err.contains("panicked"),
                "{args:?}: {err}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn lq_warns_where_qp_keeps_the_zmp_inside_and_qp_refuses_the_impossible() {
    // The force arrives 0.2 s after the start: the LQ plan has no time to lean and its ZMP
    // leaves the feet; the QP keeps the ZMP inside (by braking the CoM hard instead).
    let d = scratch("fast");
    let t1 = variant(&d, "fast1", "approach_s = 2.0", "approach_s = 0.1");
    let text = std::fs::read_to_string(&t1)
        .unwrap()
        .replace("t_max_s = 2.0", "t_max_s = 0.1");
    std::fs::write(&t1, text).unwrap();
    // The LQ plan's own ZMP leaves the feet, so it is refused…
    let out = d.join("lq.mcap");
    let o = wbc(&["compile", t1.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the planned ZMP leaves the support polygon by")
            && stderr(&o).contains("--solver qp"),
        "{}",
        stderr(&o)
    );
    // … and compiles with --allow-infeasible, for the balance this test is about.
    let o = wbc(&[
        "compile",
        t1.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--allow-infeasible",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning") && stderr(&o).contains("leaves the polygon"),
        "{}",
        stderr(&o)
    );
    let out = d.join("qp.mcap");
    let o = wbc(&[
        "compile",
        t1.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--solver",
        "qp",
        "--allow-infeasible",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let worst = PlanFile::read(&out)
        .unwrap()
        .zmp
        .iter()
        .map(|(_, z)| z.support_margin)
        .fold(f64::INFINITY, f64::min);
    assert!(worst >= 0.02 - 1e-6, "QP margin {worst} m");
    // A force that needs more lean than the legs give has no QP plan either.
    let t2 = variant(&d, "heavy", "friction = 0.3", "friction = 1.2");
    let out = d.join("heavy.mcap");
    let o = wbc(&[
        "compile",
        t2.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--solver",
        "qp",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no CoM trajectory keeps the planned ZMP inside"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn plot_draws_the_three_panels_and_refuses_bad_files() {
    let d = scratch("plot");
    let mcap = d.join("p.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/push_box_10kg.toml").to_str().unwrap(),
        "-o",
        mcap.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = d.join("p.svg");
    let o = wbc(&["plot", mcap.to_str().unwrap(), "-o", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    for needle in [
        "push_box_10kg: CoM and ZMP along x",
        "hand force on the object",
        "hands along x",
        "F [N]",
        "t [s]",
    ] {
        assert!(text.contains(needle), "{needle} missing from the SVG");
    }
    assert!(
        text.matches("<polyline").count() >= 7,
        "expected the seven curves"
    );
    // The floor view: feet, CoM, GZMP and its region.
    let floor = d.join("floor.svg");
    let o = wbc(&[
        "plot",
        mcap.to_str().unwrap(),
        "--floor",
        "-o",
        floor.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&floor).unwrap();
    for needle in [
        "support polygon of the feet",
        "GZMP region",
        "CoM ground track",
        "x [m]",
        "y [m]",
    ] {
        assert!(text.contains(needle), "{needle} missing from the floor SVG");
    }
    let bad = d.join("bad.mcap");
    std::fs::write(&bad, b"\x89MCAP0\r\ngarbage").unwrap();
    let out = d.join("bad.svg");
    let o = wbc(&["plot", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn kick_moves_the_com_onto_the_stance_foot_and_swings_the_other() {
    let d = scratch("kick");
    let out = d.join("kick.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/kick.toml").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let kick = KickFile::read(&out).unwrap();
    let com = &kick.com;
    let [right, left] = &kick.feet;
    assert_eq!(com.len(), 1101);
    // The stance (right) foot never moves; the CoM ends above it by 1 s.
    let r0 = &right[0].1;
    for (_, r) in right {
        assert_eq!(r.pos, r0.pos);
        assert!(r.support);
    }
    let at = |t: f64| com.iter().position(|(s, _)| *s >= t - 1e-9).unwrap();
    // The ZMP reaches the centre of the right sole's box (0.01 m outward of the sole frame) by
    // 1 s and runs at most 3 mm past it (a minimum-jerk CoM's runs 31 mm past); the CoM
    // follows within 1 mm by 1.5 s.
    let centre = r0.pos[1] - 0.01;
    let zmp = &kick.zmp;
    assert!((zmp[at(1.0)].1.planned[1] - centre).abs() < 3e-3);
    let past = zmp
        .iter()
        .map(|(_, z)| centre - z.planned[1])
        .fold(0.0, f64::max);
    assert!(past < 3e-3, "the ZMP runs {past} m past the sole's centre");
    for (_, c) in &com[at(1.5)..] {
        assert!((c.pos[1] - centre).abs() < 1e-3, "CoM y {} m", c.pos[1]);
    }
    // It never leaves the support polygon of the two feet while the CoM shifts.
    assert!(
        zmp[..at(1.0)]
            .iter()
            .all(|(_, z)| z.planned[1].abs() < 0.12)
    );
    // The left foot: raised by 2 s, behind by 3 s, kicked forward by 4 s.
    let (l0, l2, l3, l4) = (
        &left[0].1,
        &left[at(2.0)].1,
        &left[at(3.0)].1,
        &left[at(4.0)].1,
    );
    assert!((l2.pos[2] - l0.pos[2] - 0.08).abs() < 1e-9);
    assert!((l3.pos[0] - l0.pos[0] + 0.12).abs() < 1e-9);
    assert!((l4.pos[0] - l0.pos[0] - 0.20).abs() < 1e-9);
    assert!(!l2.support);
    // Bad kick fields are refused like any other.
    let text = std::fs::read_to_string(repo("tasks/kick.toml"))
        .unwrap()
        .replace("raise_m = 0.08", "raise_m = 0.8");
    let bad = d.join("bad.toml");
    std::fs::write(&bad, text).unwrap();
    let o = wbc(&[
        "compile",
        bad.to_str().unwrap(),
        "-o",
        d.join("b.mcap").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("kick.raise_m") && stderr(&o).contains("(0, 0.3] m"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn check_passes_the_bundled_push_and_flags_the_heavy_one() {
    let d = scratch("check");
    let ok = d.join("ok.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/push_box_20kg.toml").to_str().unwrap(),
        "-o",
        ok.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wbc(&["check", ok.to_str().unwrap(), "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["balanced"], true);
    // The 20 kg push leans the CoM past the toes: the feet alone would not hold it, the hands do.
    assert!(v["feet_only_margin_min_m"].as_f64().unwrap() < 0.0, "{v}");
    assert!(v["margin_min_m"].as_f64().unwrap() > 0.0, "{v}");
    // The margin is the one from the first contact on, and every limb follows the plan.
    let contact = v["first_contact_s"].as_f64().unwrap();
    assert!(
        (contact - 3.0).abs() < 1e-9,
        "push_box_20kg's approach is 3 s: {v}"
    );
    assert!(v["margin_min_at_s"].as_f64().unwrap() >= contact, "{v}");
    assert_eq!(v["feasible"], true, "{v}");

    // The 30 kg push keeps its GZMP inside the region, but its legs cannot follow the lean it
    // needs: the verdict compile gives, exit 1.
    let h30 = d.join("heavy30.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/push_heavy_30kg.toml").to_str().unwrap(),
        "-o",
        h30.to_str().unwrap(),
        "--allow-infeasible",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wbc(&["check", h30.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(o.status.code(), Some(1), "{v}");
    assert_eq!(v["balanced"], true, "{v}");
    assert_eq!(v["feasible"], false, "{v}");
    assert!(
        v["infeasible"].as_str().unwrap().contains("out of reach"),
        "{v}"
    );

    let heavy = d.join("heavy.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/push_heavy_50kg.toml").to_str().unwrap(),
        "-o",
        heavy.to_str().unwrap(),
        "--allow-infeasible",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wbc(&["check", heavy.to_str().unwrap(), "--json"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["balanced"], false);
    let t = v["first_unbalanced_s"].as_f64().unwrap();
    assert!(t > 2.0 && t < 6.0, "leaves the region at {t} s");

    let kick = d.join("kick.mcap");
    let o = wbc(&[
        "compile",
        repo("tasks/kick.toml").to_str().unwrap(),
        "-o",
        kick.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wbc(&["check", kick.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("push or pull"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_latch_that_lets_go_of_more_than_the_feet_allow_is_refused() {
    // 5 kgf at the fridge's handle: the CoM leans 0.136 m for it, and when the latch gives way
    // the force is gone at once; the ZMP would jump past the heels (0.110 m).
    let d = scratch("latch");
    let task = d.join("latch.toml");
    common::task_variant(
        "pull_fridge_door",
        &[("force_n = 14.71", "force_n = 49.03")],
        &task,
    );
    let out = d.join("latch.mcap");
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the object gives way")
            && stderr(&o).contains("0.136 m backward")
            && stderr(&o).contains("0.110 m away"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--allow-infeasible",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}
