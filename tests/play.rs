//! `wbc play` against the real MuJoCo (headless): the thesis's experiments (§6.2, §6.3) as
//! tests, and bad input.
//!
//! Each experiment compiles a bundled task with the real `wbc compile`, plays it through the
//! controller against the scene, and checks what the thesis reports. Numbers in the messages
//! are the measured ones; `docs/results/experiments.md` lists them beside the thesis's.

mod common;

use std::path::{Path, PathBuf};

use common::{repo, stderr, wbc};

use wbc_compiler::format::{PlanFile, PlayLog, Writer, plan};
use wbc_compiler::stream::ReferenceStream;
use wbc_player::control::ControllerOptions;
use wbc_player::sim::play::{ObjectMass, PlayConfig, PlaySummary, Played, Scene, play};

fn scratch(name: &str) -> PathBuf {
    common::scratch("play", name)
}

/// Compiles `tasks/{task}.toml` into a scratch file.
fn compile(task: &str, extra: &[&str]) -> PathBuf {
    // One file per call: tests run in parallel and remove their files.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = scratch(&format!("{task}-{n}.mcap"));
    let mut args = vec![
        "compile".to_string(),
        repo(&format!("tasks/{task}.toml")),
        "-o".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = wbc(&refs);
    assert!(
        o.status.success(),
        "compile {task}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// A bundled task compiled with the thesis's limiter horizon t = 1 s (§6.3.2) instead of the
/// default (the move's time over 8).
fn compile_thesis_limiter(task: &str) -> PathBuf {
    let task_file = scratch(&format!("{task}_t1.toml"));
    common::task_variant(
        task,
        &[("[phases]", "[limiter]\nhorizon_s = 1.0\n\n[phases]")],
        &task_file,
    );
    let out = scratch(&format!("{task}_t1.mcap"));
    let o = wbc(&[
        "compile",
        task_file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_file(task_file);
    out
}

fn run(file: &Path, cfg: PlayConfig) -> Played {
    let mut stream = ReferenceStream::open(file).expect("stream opens");
    play(&mut stream, &cfg, &mut |_, _| {}).expect("plays")
}

fn cfg(mass: Option<ObjectMass>, speed_limit: bool, log: bool) -> PlayConfig {
    PlayConfig {
        object_mass: mass,
        controller: ControllerOptions {
            speed_limit,
            ..ControllerOptions::default()
        },
        log,
        ..PlayConfig::default()
    }
}

/// The log of a play.
fn log_of(p: &Played) -> PlayLog {
    PlayLog::from_bytes(p.log.as_ref().expect("logged"), "log").expect("the log reads")
}

fn show(s: &PlaySummary) -> String {
    serde_json::to_string(s).unwrap()
}

/// Thesis §6.2.1, Figs. 16–18: the 10 kg box pushed as planned.
#[test]
fn push_box_10kg_moves_the_box_and_keeps_the_zmp_inside() {
    let file = compile("push_box_10kg", &[]);
    let p = run(&file, cfg(None, true, true));
    let s = &p.summary;
    assert!(!s.fell, "{}", show(s));
    assert!(
        s.object_displacement_m > 0.05,
        "box moved {} m",
        s.object_displacement_m
    );
    let margin = s.zmp_margin_min_m.expect("ZMP measured");
    assert!(margin > 0.0, "ZMP left the support polygon: {margin} m");
    assert_eq!(s.joint_limit_clamps, 0);
    // The fidelity bars of issue 15 (today 0.98×, 0.77 N RMS, 0.16 N, 0.0137 m, 0.97, 5.73 s).
    let ratio = s.force_ratio.expect("force ratio");
    assert!((0.95..=1.05).contains(&ratio), "force ratio {ratio}");
    let f_max = 0.3 * 10.0 * 9.80665;
    assert!(
        s.force_tracking_rms_n.expect("force RMS") <= 0.1 * f_max,
        "{}",
        show(s)
    );
    assert!(s.force_chatter_n.expect("chatter") <= 0.5, "{}", show(s));
    assert!(
        s.zmp_deviation_max_m.expect("ZMP deviation") <= 0.015,
        "{}",
        show(s)
    );
    let d = s.distance_ratio.expect("distance ratio");
    assert!(
        d >= 0.95 && (d * 0.10 - s.object_displacement_m).abs() < 1e-9,
        "{d}"
    );
    assert!(
        s.object_settled_at_s.is_some_and(|t| t <= 6.0),
        "{}",
        show(s)
    );
    // Finished by 6 s: the box is at rest from then on.
    let log = log_of(&p);
    let x = &log.object;
    let at_6 = x.iter().find(|(t, _)| *t >= 6.0).unwrap().1.displacement;
    let last = x.last().unwrap().1.displacement;
    assert!(
        (last - at_6).abs() < 1e-3,
        "still moving after 6 s: {at_6} → {last} m"
    );
    // The generalized ZMP was logged every cycle, with the hands as contacts while they
    // pressed on the box, and stayed inside its region.
    assert!(
        log.gzmp.iter().any(|(_, g)| g.hands == 2),
        "the hands never counted"
    );
    let g = s.gzmp_margin_min_m.expect("GZMP computed");
    assert!(g > 0.0, "GZMP margin {g} m");
    // The angles MuJoCo's joints reached stay within their ranges (its limits are soft: a
    // milliradian of give), and follow the targets sent: the servos were never asked for
    // what they could not do.
    let model = wbc_model::RobotModel::hrp4();
    let mut worst_lag: f64 = 0.0;
    for (_, m) in &log.joints {
        for ((&q, &r), j) in m.measured.iter().zip(&m.target).zip(&model.joints) {
            assert!(
                q >= j.lower - 2e-3 && q <= j.upper + 2e-3,
                "{} reached {q} rad, range [{}, {}] rad",
                j.name,
                j.lower,
                j.upper
            );
            worst_lag = worst_lag.max((q - r).abs());
        }
    }
    assert!(
        worst_lag < 0.05,
        "a joint lagged its target by {worst_lag} rad"
    );
    let _ = std::fs::remove_file(file);
}

/// Thesis §6.2.2, Figs. 21–22: the latch gives way, the door opens past 30°.
#[test]
fn pull_fridge_door_opens_the_latch_and_the_door() {
    let file = compile("pull_fridge_door", &[]);
    let p = run(&file, cfg(None, true, true));
    let s = &p.summary;
    assert!(!s.fell, "{}", show(s));
    let angle = s.door_angle_deg.unwrap();
    assert!(angle >= 30.0, "door at {angle} deg");
    assert!(s.door_open_30deg_at_s.unwrap() <= 12.0);
    // The latch held while the force ramped up (4–7 s) and gave way near its end.
    let log = log_of(&p);
    let opened = log
        .object
        .iter()
        .find(|(_, o)| o.door_angle_deg.is_some_and(|a| a > 1.0))
        .unwrap()
        .0;
    assert!(
        (6.0..=8.0).contains(&opened),
        "the latch gave way at {opened} s"
    );
    let _ = std::fs::remove_file(file);
}

/// Thesis §6.2.2, Figs. 21–22, the comparison: the conventional method (`--conventional`: hands
/// and feet as planned, the CoM held over the feet) against the proposed one. In the thesis the
/// conventional motion did not open the door. Here it does, with the thesis's 1.5 kgf latch and
/// with twice that (planned for it): a hook on an ideal ball joint and position-servoed arms
/// pull whatever the balance. What the lean buys is balance: the proposed plan keeps the ZMP
/// near the feet's centre, the conventional one lets the pull take it towards the toes.
#[test]
fn the_fridge_against_the_conventional_method() {
    let task = scratch("fridge_3kgf.toml");
    common::task_variant(
        "pull_fridge_door",
        &[("force_n = 14.71", "force_n = 29.42")],
        &task,
    );
    let out = scratch("fridge_3kgf.mcap");
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let nominal = compile("pull_fridge_door", &[]);
    for (file, latch, gap) in [(&nominal, None, 0.005), (&out, Some(29.42), 0.03)] {
        let play = |conventional| {
            run(
                file,
                PlayConfig {
                    conventional,
                    latch_force_n: latch,
                    ..cfg(None, true, false)
                },
            )
            .summary
        };
        let (proposed, conventional) = (play(false), play(true));
        for s in [&proposed, &conventional] {
            assert!(!s.fell, "{}", show(s));
            assert!(
                s.door_open_30deg_at_s.is_some_and(|t| t <= 12.0),
                "{}",
                show(s)
            );
        }
        assert!(conventional.conventional && !proposed.conventional);
        let (p, c) = (
            proposed.zmp_margin_min_m.unwrap(),
            conventional.zmp_margin_min_m.unwrap(),
        );
        assert!(p - c > gap, "latch {latch:?}: ZMP margins {p} vs {c} m");
        assert!(
            conventional.zmp_deviation_max_m.unwrap() > proposed.zmp_deviation_max_m.unwrap(),
            "{} | {}",
            show(&proposed),
            show(&conventional)
        );
    }
    for f in [task, out, nominal] {
        let _ = std::fs::remove_file(f);
    }
}

/// Thesis §6.3.1, Figs. 23–24: the 20 kg plan against 10, 20, 30 kg and a fixed box, with the
/// speed limit: no fall, and the box the plan expects gives the largest ZMP margin.
#[test]
fn push_box_20kg_plan_against_other_boxes() {
    let file = compile("push_box_20kg", &[]);
    let masses = [
        ("10 kg", ObjectMass::Kg(10.0)),
        ("20 kg", ObjectMass::Kg(20.0)),
        ("30 kg", ObjectMass::Kg(30.0)),
        ("fixed", ObjectMass::Fixed),
    ];
    let mut margins = Vec::new();
    for (name, m) in masses {
        let s = run(&file, cfg(Some(m), true, false)).summary;
        assert!(!s.fell, "{name}: {}", show(&s));
        margins.push((name, s.zmp_margin_min_m.unwrap(), s.object_displacement_m));
    }
    let best = margins.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert_eq!(best.0, "20 kg", "margins: {margins:?}");
    // The fixed box does not move; the planned and the lighter box reach the distance (the
    // hands stop at their goal), the heavier one does not.
    assert!(margins[3].2.abs() < 1e-3, "{margins:?}");
    assert!(
        margins[0].2 > 0.95 * 0.05 && margins[1].2 > 0.95 * 0.05 && margins[2].2 < margins[1].2,
        "{margins:?}"
    );
    let _ = std::fs::remove_file(file);
}

/// Thesis §6.3.2, Figs. 25–26: the 10 kg plan against a 30 kg box, with the thesis's limiter
/// (t = 1 s) and without, played to the end with the open-loop force lead (no correction from
/// the wrist sensors). In the thesis the hands, integrating their measured velocity, speed up
/// and the robot falls without the limit. Our hands integrate their own command, so they never
/// run faster than the plan: against the heavy box, held back, their distance to the goal keeps
/// V_limit above the plan's speed, the limit never engages, and both plays stand the same (on a
/// toe for about 2 s: 3× the mass is outside the contract's 0.6–1.5×). (Until the limiter read
/// x_hand by leg odometry, the hand measured on the controller's own base ran ahead of where it
/// was and made the limit engage here.)
#[test]
fn a_heavier_box_does_not_run_the_hands_away() {
    let file = compile_thesis_limiter("push_box_10kg");
    let to_end = |speed_limit| {
        let mut c = cfg(Some(ObjectMass::Kg(30.0)), speed_limit, false);
        c.play_to_end = true;
        c.controller.force_gain = 0.0;
        c
    };
    let free = run(&file, to_end(false)).summary;
    let limited = run(&file, to_end(true)).summary;
    for (what, s) in [("without the limit", &free), ("with it", &limited)] {
        assert!(!s.fell, "{what}: {}", show(s));
        assert!(s.hand_acc_peak_mps2 < 2.0, "{what}: {}", show(s));
        assert!(s.object_displacement_m < 0.02, "{what}: {}", show(s));
    }
    assert_eq!(limited.speed_limited_cycles, 0, "{}", show(&limited));
    let _ = std::fs::remove_file(file);
}

/// Thesis §6.3.4, Fig. 29: the force through the measuring box reaches the 30 N that moves it.
#[test]
fn force_sensor_box_measures_the_breakaway_force() {
    let file = compile("push_force_sensor_10kg", &[]);
    let s = run(
        &file,
        PlayConfig {
            scene: Some(Scene::ForceSensor),
            ..cfg(None, true, false)
        },
    )
    .summary;
    assert!(!s.fell, "{}", show(&s));
    let peak = s.sensor_force_peak_n.unwrap();
    assert!(peak >= 30.0, "sensor peak {peak} N");
    assert!(s.sensor_force_reached_at_s.is_some());
    assert!(s.object_displacement_m > 0.02, "{}", show(&s));
    let _ = std::fs::remove_file(file);
}

/// Thesis §6.3.3: 30, 40 and 50 kg with 3, 4 and 5 times the force, no speed limit. The
/// lean is beyond the legs: `wbc compile` refuses the plans. Forced with --allow-infeasible,
/// they end like the thesis's robot (which stayed up without moving the box): the guard
/// abandons the plan when the legs run out of reach or the ZMP rides the sole's edge, the
/// robot lets go and stands up, the box has moved a few centimetres, and the summary says
/// why. Played to the end instead (`--play-to-end`), the legs' targets go out of reach, the
/// RMC clamps joints and the ZMP rides the sole's edge and leaves the polygon.
#[test]
fn heavy_boxes_are_refused_and_forced_end_standing() {
    for kg in [30, 40, 50] {
        let task = repo(&format!("tasks/push_heavy_{kg}kg.toml"));
        let refused = scratch(&format!("heavy-{kg}-refused.mcap"));
        let o = wbc(&["compile", &task, "-o", refused.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{kg} kg: {}", stderr(&o));
        assert!(!refused.exists(), "a refused plan leaves no file");
        let file = compile(&format!("push_heavy_{kg}kg"), &["--allow-infeasible"]);
        let s = run(&file, cfg(None, false, false)).summary;
        let what = format!("{kg} kg: {}", show(&s));
        assert!(!s.fell, "{what}");
        let t = s.aborted_at_s.expect("the guard abandons the plan");
        assert!(t > 2.0 && t < 4.0, "{what}");
        assert!(
            s.abort_reason
                .as_ref()
                .is_some_and(|r| r.contains("legs") || r.contains("edge")),
            "{what}"
        );
        assert!(s.object_displacement_m < 0.1, "{what}");
        let to_end = run(
            &file,
            PlayConfig {
                play_to_end: true,
                ..cfg(None, false, false)
            },
        )
        .summary;
        let what = format!("{kg} kg to the end: {}", show(&to_end));
        assert!(to_end.aborted_at_s.is_none(), "{what}");
        assert!(to_end.unreachable_cycles > 100, "{what}");
        assert!(to_end.rmc_clamped > 1000, "{what}");
        assert!(to_end.zmp_at_edge_s > 0.2, "{what}");
        assert!(to_end.zmp_margin_min_m.is_some_and(|m| m < 0.0), "{what}");
        let _ = std::fs::remove_file(file);
    }
}

/// Issue 21: push_box_10kg without the speed limit against its own 10 kg box was in the air
/// from 6.1 s (the hands left on the box in the hold while the CoM returned, the arms out of
/// reach), and with 2 s more hold it fell. The hands now withdraw with the CoM: every limb in
/// reach, the ZMP well inside, also with a 3 s hold.
#[test]
fn the_hold_phase_keeps_the_arms_in_reach() {
    let text = std::fs::read_to_string(repo("tasks/push_box_10kg.toml"))
        .unwrap()
        .replace("hold_s = 1.0", "hold_s = 3.0");
    let task = scratch("hold3.toml");
    std::fs::write(&task, text).unwrap();
    for (task, name) in [
        (repo("tasks/push_box_10kg.toml"), "hold1"),
        (task.display().to_string(), "hold3"),
    ] {
        let plan = scratch(&format!("{name}.mcap"));
        let o = wbc(&["compile", &task, "-o", plan.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = wbc(&["play", plan.to_str().unwrap(), "--no-speed-limit", "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(o.status.success(), "{name}: {v}");
        assert_eq!(v["fell"], false, "{name}: {v}");
        // A few cycles at the end of the push at most (without the limit the box goes a
        // little beyond the planned distance), none of the hold's hundreds.
        let unreachable = v["unreachable_cycles"].as_u64().unwrap();
        assert!(unreachable < 30, "{name}: {v}");
        assert!(
            v["zmp_margin_min_m"].as_f64().unwrap() > 0.03,
            "{name}: {v}"
        );
        let _ = std::fs::remove_file(plan);
    }
}

/// `wbc play` of a plan the robot cannot follow: exit 1, the abort's time and reason in the
/// summary and the text, the robot standing; `--play-to-end` plays it on without the guard.
#[test]
fn an_abandoned_plan_exits_1_and_says_why() {
    let file = compile("push_heavy_40kg", &["--allow-infeasible"]);
    let f = file.to_str().unwrap();
    let o = wbc(&["play", f, "--no-speed-limit", "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["fell"], false, "{v}");
    assert!(v["aborted_at_s"].as_f64().is_some_and(|t| t > 2.0), "{v}");
    assert!(
        v["abort_reason"].as_str().is_some_and(|r| r.contains("mm")),
        "{v}"
    );
    let o = wbc(&["play", f, "--no-speed-limit"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("aborted") && text.contains("stood up"),
        "{text}"
    );
    let o = wbc(&["play", f, "--no-speed-limit", "--play-to-end", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["aborted_at_s"].is_null(), "{v}");
    let _ = std::fs::remove_file(file);
}

// ---- bad input: exit 2, a message naming what is wrong, no log written, no panic ----

fn play_fails(args: &[&str], expect: &str) {
    let log = scratch(&format!("bad-{}.mcap", expect.len()));
    let _ = std::fs::remove_file(&log);
    let mut all: Vec<&str> = vec!["play"];
    all.extend(args);
    let log_s = log.display().to_string();
    all.extend(["--log", &log_s]);
    let o = wbc(&all);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.contains(expect),
        "{args:?}: wanted '{expect}' in: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!log.exists(), "a log was written despite the error");
}

#[test]
fn bad_arguments_are_refused() {
    let file = compile("push_box_10kg", &[]);
    let f = file.display().to_string();
    play_fails(
        &[&f, "--scene", "kitchen"],
        "--scene 'kitchen' is not one of",
    );
    play_fails(&[&f, "--object-mass", "-5"], "--object-mass = -5 kg");
    play_fails(&[&f, "--object-mass", "heavy"], "--object-mass = heavy");
    play_fails(&[&f, "--friction", "3"], "--friction = 3");
    play_fails(
        &[&f, "--force-gain", "nan"],
        "--force-gain = NaN is out of range",
    );
    play_fails(&[&f, "--force-gain", "1"], "[0, 0.05] m/(N s)");
    play_fails(&["/nonexistent/plan.mcap"], "/nonexistent/plan.mcap");
    let _ = std::fs::remove_file(file);
}

#[test]
fn corrupt_truncated_and_foreign_files_are_refused() {
    let file = compile("push_box_10kg", &[]);
    let bytes = std::fs::read(&file).unwrap();
    // Truncated.
    let cut = scratch("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    play_fails(&[&cut.display().to_string()], "truncated");
    // Not MCAP at all.
    let junk = scratch("junk.mcap");
    std::fs::write(&junk, vec![7u8; 4096]).unwrap();
    play_fails(&[&junk.display().to_string()], "not a readable MCAP file");
    // A 25-byte file whose one record states a 2⁴⁸-byte length (the reader once tried to
    // allocate it and aborted): exit 2, one line.
    let huge = scratch("huge-record.mcap");
    std::fs::write(
        &huge,
        b"\x89MCAP0\r\n\x01\xff\xff\xff\xff\xff\xff\x00\x00\x89MCAP0\r\n",
    )
    .unwrap();
    play_fails(&[&huge.display().to_string()], "length exceeds limit");
    // Another robot model: the same task against a modified copy of the model.
    let dir = scratch("foreign");
    std::fs::create_dir_all(&dir).unwrap();
    let model = std::fs::read_to_string(repo("models/hrp4.xml")).unwrap();
    std::fs::write(
        dir.join("robot.xml"),
        model.replace("<mujoco model=\"hrp4\"", "<mujoco model=\"hrp4_copy\""),
    )
    .unwrap();
    let task = std::fs::read_to_string(repo("tasks/push_box_10kg.toml"))
        .unwrap()
        .replace("model = \"../models/hrp4.xml\"", "model = \"robot.xml\"");
    assert!(task.contains("robot.xml"), "the task names its model");
    std::fs::write(dir.join("task.toml"), &task).unwrap();
    let foreign = dir.join("foreign.mcap");
    let o = wbc(&[
        "compile",
        &dir.join("task.toml").display().to_string(),
        "-o",
        &foreign.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    play_fails(
        &[&foreign.display().to_string()],
        "compiled for robot model",
    );
    // Another dt: 2.5 ms is no multiple of the 1 ms physics step.
    std::fs::write(
        dir.join("task25.toml"),
        task.replace("dt_s = 0.005", "dt_s = 0.0025").replace(
            "model = \"robot.xml\"",
            &format!("model = \"{}\"", repo("models/hrp4.xml")),
        ),
    )
    .unwrap();
    let odd = dir.join("odd.mcap");
    let o = wbc(&[
        "compile",
        &dir.join("task25.toml").display().to_string(),
        "-o",
        &odd.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    play_fails(
        &[&odd.display().to_string()],
        "multiple of the physics step",
    );
    for f in [&cut, &junk, &file] {
        let _ = std::fs::remove_file(f);
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// A sample missing from the middle of the file stops the play at that sample.
#[test]
fn a_missing_sample_is_an_error_not_a_zero() {
    let file = compile("push_box_10kg", &[]);
    let c = PlanFile::read(&file).unwrap();
    let mut w = Writer::plan(&c.metadata, wbc_compiler::format::Compression::Zstd, false).unwrap();
    // Every sample as compiled, the /com message at t = 1 s left out.
    let mut phases = c.phases.iter().peekable();
    for (k, (t, com)) in c.com.iter().enumerate() {
        while let Some((_, p)) = phases.next_if(|(tp, _)| tp <= t) {
            w.write(plan::PHASE, *t, p).unwrap();
        }
        if (t - 1.0).abs() > 1e-9 {
            w.write(plan::COM, *t, com).unwrap();
        }
        w.write(plan::ZMP, *t, &c.zmp[k].1).unwrap();
        w.write(plan::FORCE, *t, &c.force[k].1).unwrap();
        for (ch, hand) in plan::HANDS.into_iter().zip(&c.hands) {
            w.write(ch, *t, &hand[k].1).unwrap();
        }
        w.write(plan::OBJECT, *t, &c.object[k].1).unwrap();
    }
    let holed = scratch("holed.mcap");
    std::fs::write(&holed, w.finish().unwrap()).unwrap();
    let mut stream = ReferenceStream::open(&holed).unwrap();
    let err = play(&mut stream, &PlayConfig::default(), &mut |_, _| {})
        .err()
        .expect("the hole is found");
    let msg = err.to_string();
    assert!(msg.contains("t = 1.0000 s"), "{msg}");
    for f in [&holed, &file] {
        let _ = std::fs::remove_file(f);
    }
}

/// Two plays of the same plan log the same motion: `wbc diff` passes them (leaving out the
/// controller's wall-clock times), tells a heavier box apart, and `wbc plot` draws a log.
#[test]
fn play_logs_are_reproducible_and_comparable() {
    let file = compile("push_box_10kg", &[]);
    let f = file.display().to_string();
    let logs = ["a", "b", "heavy"].map(|n| scratch(&format!("log-{n}.mcap")));
    let l: Vec<String> = logs.iter().map(|p| p.display().to_string()).collect();
    for (log, extra) in l
        .iter()
        .zip([&[][..], &[][..], &["--object-mass", "14"][..]])
    {
        let mut args = vec!["play", &f, "--log", log, "--json"];
        args.extend(extra);
        let o = wbc(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON summary");
        assert_eq!(s["fell"], false);
    }
    let same = wbc(&["diff", &l[0], &l[1], "--ignore", "/play/timing"]);
    assert_eq!(
        same.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&same.stdout)
    );
    let other = wbc(&[
        "diff",
        &l[0],
        &l[2],
        "--ignore",
        "/play/timing",
        "--tol",
        "1e-4",
    ]);
    assert_eq!(
        other.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&other.stdout)
    );
    let o = wbc(&["inspect", &l[0]]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && text.contains("played (wbc play's summary"),
        "{text}"
    );
    assert!(text.contains("fell                       false"), "{text}");
    let svg = scratch("log.svg");
    let o = wbc(&["plot", &l[0], "-o", &svg.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("CoM x (simulated)"),
        "the log's curves are drawn"
    );
    for p in logs.iter().chain([&svg, &file]) {
        let _ = std::fs::remove_file(p);
    }
}

/// The GZMP's smallest margin is in every play's summary, logged or not, and the same in both.
#[test]
fn the_gzmp_margin_is_reported_without_a_log() {
    let file = compile("push_box_10kg", &[]);
    let f = file.display().to_string();
    let log = scratch("gzmp-log.mcap");
    let mut margins = Vec::new();
    for args in [
        vec!["play", &f, "--json"],
        vec!["play", &f, "--json", "--log", log.to_str().unwrap()],
    ] {
        let o = wbc(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON summary");
        let g = s["gzmp_margin_min_m"].as_f64();
        assert!(
            g.is_some_and(|g| g.is_finite() && g > 0.0),
            "{args:?}: gzmp_margin_min_m = {}",
            s["gzmp_margin_min_m"]
        );
        margins.push(g.unwrap());
    }
    assert_eq!(margins[0], margins[1], "logged and unlogged plays differ");
    for p in [&file, &log] {
        let _ = std::fs::remove_file(p);
    }
}

/// The statistics and the log on their own thread (a play from the main thread) are those of
/// the observers in line (a play inside a pool's job): the same log, channel by channel (the
/// controller's wall-clock times aside), and the same summary.
#[test]
fn the_observers_thread_sees_what_the_loop_sees() {
    let file = compile("push_box_10kg", &[]);
    let threaded = run(&file, cfg(None, true, true));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    let in_line = pool.install(|| {
        assert!(rayon::current_thread_index().is_some());
        run(&file, cfg(None, true, true))
    });
    let [mut a, mut b] = [&threaded, &in_line].map(log_of);
    assert!(!a.gzmp.is_empty() && !a.state.is_empty() && !a.scene.is_empty());
    assert_eq!(a.timing.len(), b.timing.len());
    (a.timing, b.timing) = (Vec::new(), Vec::new());
    (a.summary, b.summary) = (None, None);
    let (a, b) = (format!("{a:?}"), format!("{b:?}"));
    assert!(a == b, "the logs differ");
    let timeless = |s: &PlaySummary| {
        let mut s = s.clone();
        s.realtime_factor = 0.0;
        (
            s.controller_us_p50,
            s.controller_us_p99,
            s.controller_us_max,
        ) = (0.0, 0.0, 0.0);
        s
    };
    assert_eq!(
        timeless(&threaded.summary),
        timeless(&in_line.summary),
        "the summaries differ"
    );
    let _ = std::fs::remove_file(file);
}

/// A quiet start and release (issue 34): the robot starts where it comes to rest from its key
/// frame, so before the hands touch the box (push_box_10kg's approach, 0–2 s) the measured ZMP
/// stays within 5 mm of the plan's (it rang ±30 mm when the robot dropped from the key frame);
/// over the whole push its x is within 3 mm RMS of the plan's (`examples/read_log.py`'s
/// number: 6.5 mm before the quiet start, 3.5 mm before the quiet release).
#[test]
fn the_zmp_is_quiet_before_the_contact_and_through_the_release() {
    let file = compile("push_box_10kg", &[]);
    let p = run(&file, cfg(None, true, true));
    let log = log_of(&p);
    let before: Vec<f64> = log
        .zmp
        .iter()
        .filter(|(t, _)| *t < 2.0)
        .filter_map(|(_, z)| {
            let (m, p) = (z.measured?, z.planned?);
            Some((m[0] - p[0]).abs().max((m[1] - p[1]).abs()))
        })
        .collect();
    assert!(before.len() > 350, "{} readings", before.len());
    let worst = before.iter().copied().fold(0.0, f64::max);
    assert!(
        worst <= 0.005,
        "the ZMP is {worst} m off the plan before the contact"
    );
    let off_x: Vec<f64> = log
        .zmp
        .iter()
        .filter_map(|(_, z)| Some(z.measured?[0] - z.planned?[0]))
        .collect();
    assert!(off_x.len() > 1300, "{} readings", off_x.len());
    let rms = (off_x.iter().map(|e| e * e).sum::<f64>() / off_x.len() as f64).sqrt();
    assert!(rms <= 0.003, "the ZMP's x is {rms} m RMS off the plan's");
    let _ = std::fs::remove_file(file);
}
