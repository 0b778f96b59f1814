//! The thesis's kick played against the real MuJoCo (§6.1.1, Figs. 11–12): the RMC against IK
//! only, on the floor scene. `docs/results/kick-play.md` lists the numbers beside Fig. 12's.

mod common;

use std::path::PathBuf;

use common::{stderr, wbc};

use wbc_compiler::format::{KickFile, KickOutcome, PlayLog};
use wbc_player::control::Method;
use wbc_player::sim::kick::{KickConfig, play_kick};
use wbc_player::sim::play::PlaySummary;

fn scratch(name: &str) -> PathBuf {
    common::scratch("kick", name)
}

/// Compiles `tasks/kick.toml` with the real `wbc compile`, with the `edits` made to it, into
/// a file named after `name`.
fn compile(name: &str, edits: &[(&str, &str)]) -> PathBuf {
    common::compile_variant("kick", "kick", name, edits)
}

fn play(kick: &KickFile, method: Method, log: bool) -> (PlaySummary, Option<PlayLog>) {
    let mut cfg = KickConfig::new(method);
    cfg.log = log;
    let played = play_kick(kick, &cfg, &mut |_, _| {}).expect("the kick plays");
    let log = played
        .log
        .map(|b| PlayLog::from_bytes(&b, "kick log").expect("the log reads back"));
    (played.summary, log)
}

fn outcome(s: &PlaySummary) -> &KickOutcome {
    s.kick.as_ref().expect("a kick's summary has its outcome")
}

fn show(s: &PlaySummary) -> String {
    format!("{:?} {:?}", s.method, s.kick)
}

/// The bundled kick (Table 4's timing): neither method falls, the stance foot stays flat, and
/// after the kick the ZMP swings less with the RMC than with IK only, in x and in y (thesis
/// Fig. 12: 0.08 / 0.04 m against 0.15 / 0.07 m).
#[test]
fn the_rmc_kick_moves_the_zmp_less_than_ik_only() {
    let file = compile("kick", &[]);
    let kick = KickFile::read(&file).unwrap();
    let (rmc, log) = play(&kick, Method::Rmc, true);
    let (ik, _) = play(&kick, Method::IkOnly, false);
    for s in [&rmc, &ik] {
        assert!(!s.fell, "{:?}: {:?}", s.method, s.fall_reason);
        assert_eq!(s.zmp_at_edge_s, 0.0, "the stance foot rolled: {}", show(s));
        assert!(s.zmp_margin_min_m.unwrap() > 0.01, "{}", show(s));
        // The swing foot follows its reference to about a centimetre (servo lag).
        assert!(outcome(s).kick_swing_foot_error_max_m < 0.02, "{}", show(s));
    }
    assert_eq!(rmc.method.as_deref(), Some("rmc"));
    assert_eq!(ik.method.as_deref(), Some("ik-only"));
    let (a, b) = (
        outcome(&rmc).kick_zmp_deflection_after_m,
        outcome(&ik).kick_zmp_deflection_after_m,
    );
    assert!(
        a[0] < 0.5 * b[0] && a[1] < b[1],
        "ZMP after the kick: RMC {a:?} m, IK only {b:?} m"
    );
    assert_eq!(outcome(&rmc).kick_end_s, 4.0);
    // The log: the left foot leaves the floor and comes back to its reference's height, the
    // ZMP beside the plan's, the base's attitude.
    let log = log.expect("logged");
    assert_eq!(log.feet.len(), log.zmp.len());
    let lifted = log.feet.iter().filter(|(_, f)| !f.support[1]).count();
    assert!(lifted > 500 && log.feet.iter().all(|(_, f)| f.support[0]));
    let (_, last) = log.feet.last().unwrap();
    assert!(
        (last.actual[1][2] - last.target[1][2]).abs() < 0.01,
        "{last:?}"
    );
    assert!(log.zmp.iter().all(|(_, z)| z.planned.is_some()));
    assert_eq!(log.base.len(), log.zmp.len());
    assert_eq!(log.summary.as_ref(), Some(&rmc), "the summary reads back");
    let _ = std::fs::remove_file(file);
}

/// With the CoM itself shifted by minimum jerk, its ZMP runs 3 cm past the sole's centre as it
/// stops, and the stance foot rolls on its outer edge for most of a second with either method
/// (docs/results/kick-play.md): that is why the shift is planned by preview control. Neither
/// falls, and the RMC still moves the ZMP less along the kick (x).
#[test]
fn a_minimum_jerk_shift_rolls_the_stance_foot() {
    let file = compile(
        "kick_min_jerk",
        &[("shift_s = 1.0", "shift_s = 1.0\nshift = \"min_jerk\"")],
    );
    let kick = KickFile::read(&file).unwrap();
    let (rmc, _) = play(&kick, Method::Rmc, false);
    let (ik, _) = play(&kick, Method::IkOnly, false);
    for s in [&rmc, &ik] {
        assert!(!s.fell, "{:?}: {:?}", s.method, s.fall_reason);
        assert!(s.zmp_at_edge_s > 0.5, "{}: {} s", show(s), s.zmp_at_edge_s);
    }
    let (a, b) = (
        outcome(&rmc).kick_zmp_deflection_after_m,
        outcome(&ik).kick_zmp_deflection_after_m,
    );
    assert!(
        a[0] < 0.5 * b[0],
        "ZMP after the kick in x: RMC {a:?} m, IK only {b:?} m"
    );
    let _ = std::fs::remove_file(file);
}

/// `wbc play` takes a kick plan and `--method`; the push and pull options are refused by name.
#[test]
fn wbc_play_plays_a_kick_and_refuses_push_options() {
    let file = compile("cli-kick", &[]);
    let f = file.to_str().unwrap();
    let o = wbc(&["play", f, "--method", "ik-only", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["method"], "ik-only");
    assert_eq!(v["scene"], "floor");
    assert_eq!(
        v["kick_zmp_deflection_after_m"].as_array().unwrap().len(),
        2
    );
    let log = scratch("cli-kick.log.mcap");
    let o = wbc(&["play", f, "--log", log.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("ZMP after the kick") && text.contains(" m in y"),
        "{text}"
    );
    // Its log re-renders on the floor scene (no re-simulation).
    let board = scratch("cli-kick-board.png");
    let o = wbc(&[
        "render",
        log.to_str().unwrap(),
        "--storyboard",
        board.to_str().unwrap(),
        "--size",
        "64x48",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata(&board).unwrap().len() > 0);
    for p in [&log, &board] {
        let _ = std::fs::remove_file(p);
    }
    for bad in [
        &["--object-mass", "5"][..],
        &["--conventional"],
        &["--scene", "push_box"],
    ] {
        let mut args = vec!["play", f];
        args.extend(bad);
        let o = wbc(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(stderr(&o).contains(bad[0]), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("kick"), "{}", stderr(&o));
    }
    let _ = std::fs::remove_file(file);
}
