//! `wbc probe` against the real MuJoCo (headless), end to end through the binary: boxes of
//! masses and friction drawn by a seeded generator are probed, the learned task is compiled
//! with `wbc compile` and played with `wbc play` against the same box; boxes that cannot be
//! moved end with a report and no file; bad input is refused.

mod common;

use std::path::PathBuf;

use common::{repo, wbc};
use serde_json::Value;

/// The template the probe runs with: hands at 1.00 m, so it may push up to 65 N.
const TEMPLATE: &str = "tasks/push_box_20kg.toml";

fn scratch(name: &str) -> PathBuf {
    common::scratch("probe", name)
}

/// xorshift64*: a seeded generator, so that the objects are random but the same every run.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// Boxes with M in [5, 25] kg and μ in [0.2, 0.5], drawn with seed `seed`, keeping those the
/// robot can move: μ M g up to 52 N, 80 % of what the probe may push with at 1.00 m (65 N).
/// Heavier ones are the "cannot move" case, tested on its own.
fn boxes(seed: u64, n: usize) -> Vec<(f64, f64)> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let m = rng.uniform(5.0, 25.0);
        let mu = rng.uniform(0.2, 0.5);
        if mu * m * 9.80665 <= 52.0 {
            out.push(((m * 10.0).round() / 10.0, (mu * 100.0).round() / 100.0));
        }
    }
    out
}

fn json(out: &std::process::Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b
}

/// Probes the box, checks the estimates, then compiles the learned task and plays it against
/// the same box.
fn probe_then_push(m: f64, mu: f64) {
    let name = format!("{m}kg_{mu}");
    let learned = scratch(&format!("{name}.toml"));
    let (ms, mus) = (m.to_string(), mu.to_string());
    let out = wbc(&[
        "probe",
        "--template",
        &repo(TEMPLATE),
        "--object-mass",
        &ms,
        "--friction",
        &mus,
        "-o",
        learned.to_str().unwrap(),
        "--json",
    ]);
    let r = json(&out);
    let what = format!("M = {m} kg, μ = {mu}: {r}");
    assert!(out.status.success(), "{what}");
    assert_eq!(r["outcome"], "learned", "{what}");
    assert_eq!(r["fell"], false, "{what}");
    assert!(num(&r, "zmp_margin_min_m") > 0.0, "{what}");
    let f_max = mu * m * 9.80665;
    assert!(rel(num(&r, "mass_kg"), m) < 0.10, "M: {what}");
    assert!(rel(num(&r, "friction"), mu) < 0.10, "μ: {what}");
    assert!(rel(num(&r, "force_n"), f_max) < 0.10, "F_max: {what}");
    assert!(
        rel(num(&r, "breakaway_force_n"), f_max) < 0.10,
        "breakaway: {what}"
    );
    // Uncertainties are reported, and they are not hiding the errors by being huge.
    for k in ["mass_sigma_kg", "friction_sigma", "force_sigma_n"] {
        let s = num(&r, k);
        assert!(s.is_finite() && s >= 0.0, "{k}: {what}");
    }
    assert!(num(&r, "mass_sigma_kg") < 0.2 * m, "{what}");
    // The summary says how long the probe took and how much faster the fast motion is.
    let (probe_s, fast_s) = (num(&r, "duration_s"), num(&r, "fast_motion_s"));
    assert!(probe_s > fast_s && fast_s > 0.0, "{what}");
    assert!(num(&r, "speedup") > 1.0, "{what}");
    assert!(num(&r, "push_speedup") > 1.0, "{what}");

    // The learned file is a task: it compiles, and its fast motion pushes the same box.
    let text = std::fs::read_to_string(&learned).expect("the learned task is written");
    assert!(text.starts_with("# Learned by `wbc probe`"), "{text}");
    assert!(text.contains("+-"), "uncertainties in the comment: {text}");
    let plan = scratch(&format!("{name}.mcap"));
    let c = wbc(&[
        "compile",
        learned.to_str().unwrap(),
        "-o",
        plan.to_str().unwrap(),
    ]);
    assert!(
        c.status.success(),
        "compile: {}",
        String::from_utf8_lossy(&c.stderr)
    );
    let p = wbc(&[
        "play",
        plan.to_str().unwrap(),
        "--object-mass",
        &ms,
        "--friction",
        &mus,
        "--json",
    ]);
    let s = json(&p);
    assert!(p.status.success(), "play: {s}");
    assert_eq!(s["fell"], false, "fast motion, {what}: {s}");
    // The fast motion takes as long to play as the probe said it would (to a cycle).
    let played_s = num(&s, "duration_s");
    assert!(
        (played_s - fast_s).abs() <= num(&s, "dt_s") + 1e-9,
        "played {played_s} s, the probe said {fast_s} s"
    );
    assert!(
        (num(&r, "speedup") - probe_s / played_s).abs() < 0.01,
        "speedup {} vs {probe_s} s / {played_s} s played",
        num(&r, "speedup")
    );
    assert!(
        num(&s, "distance_ratio") >= 0.9,
        "the fast motion moves the box its distance, {what}: {s}"
    );
    for f in [learned, plan] {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn probe_learns_random_boxes_a() {
    for (m, mu) in boxes(0x5EED_2026, 6).into_iter().take(3) {
        probe_then_push(m, mu);
    }
}

#[test]
fn probe_learns_random_boxes_b() {
    for (m, mu) in boxes(0x5EED_2026, 6).into_iter().skip(3) {
        probe_then_push(m, mu);
    }
}

/// The drawn boxes span the ranges (a seed that drew only light boxes would test little).
#[test]
fn the_drawn_boxes_span_the_ranges() {
    let b = boxes(0x5EED_2026, 6);
    let (ms, mus): (Vec<f64>, Vec<f64>) = b.iter().copied().unzip();
    let span = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(span(&ms) > 8.0, "{b:?}");
    assert!(span(&mus) > 0.12, "{b:?}");
}

fn cannot_move(mass: &str, friction: &str) {
    cannot_move_with(Some(TEMPLATE), mass, friction);
}

/// `template`: `None` for the probe's default (push_box_10kg, hands at 1.23 m).
fn cannot_move_with(template: Option<&str>, mass: &str, friction: &str) {
    let learned = scratch(&format!("cannot-{mass}-{}.toml", template.is_some()));
    let template = template.map(repo);
    let learned_s = learned.to_str().unwrap().to_string();
    let mut args = vec!["probe"];
    if let Some(t) = &template {
        args.extend(["--template", t.as_str()]);
    }
    args.extend([
        "--object-mass",
        mass,
        "--friction",
        friction,
        "-o",
        &learned_s,
        "--json",
    ]);
    let out = wbc(&args);
    let r = json(&out);
    assert_eq!(out.status.code(), Some(1), "{r}");
    assert_eq!(r["outcome"], "cannot_move", "{r}");
    assert_eq!(r["fell"], false, "{r}");
    assert!(num(&r, "zmp_margin_min_m") > 0.0, "{r}");
    // It pushed up to the safe force or as far as its arms allow, and no further than the
    // object's give.
    assert!(
        num(&r, "max_force_n") >= 0.95 * num(&r, "safe_force_n")
            || r["message"].as_str().unwrap().contains("arms reached"),
        "{r}"
    );
    assert!(num(&r, "object_displacement_m") < 0.005, "{r}");
    // … and not much further than the safe force (the force it controls, over 50 ms).
    assert!(
        num(&r, "max_force_50ms_n")
            <= (1.0 + wbc_player::probe::SAFE_FORCE_TOLERANCE) * num(&r, "safe_force_n"),
        "{r}"
    );
    assert!(
        r["message"].as_str().unwrap().contains("did not move"),
        "{r}"
    );
    assert!(
        !learned.exists(),
        "no task file for an object that did not move"
    );
}

#[test]
fn a_fixed_box_cannot_be_moved() {
    cannot_move("inf", "0.3");
}

/// With the default template too (it fell at 10.3 s after pressing with 300 N, issue 21).
#[test]
fn a_fixed_box_cannot_be_moved_with_the_default_template() {
    cannot_move_with(None, "inf", "0.3");
    cannot_move_with(None, "40", "0.4");
}

#[test]
fn a_too_heavy_box_cannot_be_moved() {
    // 40 kg at μ 0.4 needs 157 N.
    cannot_move("40", "0.4");
}

#[test]
fn text_report_has_units_and_names_the_file() {
    let learned = scratch("text.toml");
    let out = wbc(&[
        "probe",
        "--template",
        &repo(TEMPLATE),
        "--object-mass",
        "9",
        "--friction",
        "0.3",
        "-o",
        learned.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    for needle in [
        " kg",
        " N",
        " s simulated",
        "× faster",
        learned.to_str().unwrap(),
    ] {
        assert!(text.contains(needle), "{needle:?} in\n{text}");
    }
    let _ = std::fs::remove_file(learned);
}

#[test]
fn bad_input_is_refused_with_the_field_and_range() {
    let out_file = scratch("bad.toml");
    let o = out_file.to_str().unwrap();
    for (args, needle) in [
        (vec!["--object-mass", "-3"], "--object-mass"),
        (vec!["--object-mass", "abc"], "--object-mass"),
        (vec!["--friction", "3"], "--friction"),
        (vec!["--scene", "fridge"], "--scene"),
        (
            vec!["--template", "/nonexistent/task.toml"],
            "/nonexistent/task.toml",
        ),
    ] {
        let mut a = vec!["probe", "-o", o];
        a.extend(args.iter());
        let r = wbc(&a);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        assert!(!out_file.exists());
    }
    // A pull task is no template for a push.
    let r = wbc(&[
        "probe",
        "-o",
        o,
        "--template",
        &repo("tasks/pull_fridge_door.toml"),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("push"));
}

/// Issue 21: the README's first probe example, with the default template (hands at 1.23 m):
/// the learned fast motion used to fall at 4.5 s. Now it compiles (the contract accepts it)
/// and plays without falling against the same box.
#[test]
fn the_default_templates_learned_motion_plays() {
    let learned = scratch("default-12kg.toml");
    let plan = scratch("default-12kg.mcap");
    let out = wbc(&[
        "probe",
        "--object-mass",
        "12",
        "--friction",
        "0.35",
        "-o",
        learned.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", json(&out));
    let c = wbc(&[
        "compile",
        learned.to_str().unwrap(),
        "-o",
        plan.to_str().unwrap(),
    ]);
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let p = wbc(&[
        "play",
        plan.to_str().unwrap(),
        "--object-mass",
        "12",
        "--friction",
        "0.35",
        "--json",
    ]);
    let s = json(&p);
    assert!(p.status.success(), "{s}");
    assert_eq!(s["fell"], false, "{s}");
    assert!(s["aborted_at_s"].is_null(), "{s}");
    for f in [learned, plan] {
        let _ = std::fs::remove_file(f);
    }
}
