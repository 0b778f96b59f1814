//! Walking (issue 19's stepping stone to pushing while walking): `tasks/walk_1m.toml`
//! compiled by the real `wbc compile` and played against the real MuJoCo on the floor scene.

mod common;

use std::path::{Path, PathBuf};

use common::{stderr, wbc};

use wbc_compiler::format::{KickFile, WalkOutcome};
use wbc_player::control::Method;
use wbc_player::sim::kick::{KickConfig, play_kick};
use wbc_player::sim::play::PlaySummary;

fn scratch(name: &str) -> PathBuf {
    common::scratch("walk", name)
}

/// `tasks/walk_1m.toml` with `edits`, compiled into a file named after `name`.
fn compile(name: &str, edits: &[(&str, &str)]) -> PathBuf {
    common::compile_variant("walk", "walk_1m", name, edits)
}

/// `wbc compile task` exits 2 naming `field`, and writes no file.
fn assert_refused(task: &Path, field: &str) {
    let out = scratch("refused.mcap");
    let o = wbc(&[
        "compile",
        task.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{field}: {}", stderr(&o));
    assert!(stderr(&o).contains(field), "{field}: {}", stderr(&o));
    assert!(!out.exists(), "no file for a refused task");
}

/// Plays a walk file, with the walking feedback or open loop.
fn play(file: &Path, stabilized: bool) -> PlaySummary {
    let walk = KickFile::read(file).expect("a walk file reads");
    let mut cfg = KickConfig::new(Method::Rmc);
    if stabilized {
        cfg.controller = cfg.controller.walking();
    }
    play_kick(&walk, &cfg, &mut |_, _| {})
        .expect("the walk plays")
        .summary
}

fn outcome(s: &PlaySummary) -> &WalkOutcome {
    s.walk.as_ref().expect("a walk's summary has its outcome")
}

/// HRP-4 walks 1.0 m forward in eight footsteps without falling: every foot lands within
/// 5 mm of its plan (the leg odometry anchored where the feet stand), and the measured ZMP
/// stays inside the support polygon through every step.
/// Open loop (no stabilizer), the same plan falls.
#[test]
fn walk_1m_lands_every_footstep_within_5_mm() {
    let file = compile("walk_1m", &[]);
    let s = play(&file, true);
    assert!(!s.fell, "{:?}", s.fall_reason);
    let w = outcome(&s);
    assert_eq!(w.walk_steps, 8, "{w:?}");
    assert_eq!(
        w.walk_landing_error_m.len(),
        8,
        "every footstep lands: {w:?}"
    );
    assert!(w.walk_landing_error_max_m.unwrap() <= 0.005, "{w:?}");
    assert_eq!(w.walk_step_zmp_margin_min_m.len(), 8);
    for (k, m) in w.walk_step_zmp_margin_min_m.iter().enumerate() {
        assert!(
            m.is_some_and(|m| m > 0.005),
            "step {}: ZMP margin {m:?} m",
            k + 1
        );
    }
    assert!((w.walk_distance_m - 1.0).abs() < 0.01, "{w:?}");
    assert!(
        s.zmp_margin_min_m.unwrap() > 0.005,
        "{:?}",
        s.zmp_margin_min_m
    );
    assert!(s.kick.is_none(), "a walk has no kick outcome");

    let open = play(&file, false);
    assert!(open.fell, "open loop, walk_1m falls: {:?}", outcome(&open));
    let _ = std::fs::remove_file(file);
}

/// Longer, faster steps (0.2 m in 0.7 s, the left foot first) walk too.
#[test]
fn a_faster_walk_with_the_left_foot_first_stands() {
    let file = compile(
        "walk_fast",
        &[
            (
                "step_length_m = 0.15",
                "step_length_m = 0.2\nfirst_foot = \"left\"",
            ),
            ("step_s = 0.8", "step_s = 0.7"),
        ],
    );
    let s = play(&file, true);
    assert!(!s.fell, "{:?}", s.fall_reason);
    let w = outcome(&s);
    assert_eq!(w.walk_landing_error_m.len(), w.walk_steps);
    assert!(w.walk_landing_error_max_m.unwrap() < 0.02, "{w:?}");
    assert!(
        w.walk_step_zmp_margin_min_m
            .iter()
            .all(|m| m.is_some_and(|m| m > 0.0)),
        "{w:?}"
    );
    let _ = std::fs::remove_file(file);
}

/// The same task compiles to the same bytes; `wbc play` prints the footsteps; a walk's options
/// are checked.
#[test]
fn walk_files_are_deterministic_and_bad_walks_are_refused() {
    let a = compile("walk_a", &[]);
    let b = compile("walk_b", &[]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());

    let bad = scratch("bad.toml");
    for (from, to, field) in [
        (
            "step_length_m = 0.15",
            "step_length_m = 0.5",
            "walk.step_length_m = 0.5",
        ),
        (
            "double_support_s = 0.2",
            "double_support_s = 0.7",
            "walk.double_support_s = 0.7",
        ),
        (
            "step_length_m = 0.15",
            "step_length_m = 0.15\nfootsteps = [{ foot = \"right\", x_m = 0.1, y_m = 0.0 }]",
            "either distance_m and step_length_m, footsteps, or goal",
        ),
        (
            "distance_m = 1.0",
            "distance_m = 1.0\ngoal = { yaw_rad = 1.0 }",
            "walk.goal",
        ),
        (
            "distance_m = 1.0",
            "goal = { yaw_rad = 4.0 }",
            "walk.goal.yaw_rad = 4",
        ),
        (
            "step_s = 0.8",
            "step_s = 0.8\nturn_step_rad = 0.9",
            "walk.turn_step_rad = 0.9",
        ),
    ] {
        common::task_variant("walk_1m", &[(from, to)], &bad);
        assert_refused(&bad, field);
    }
    // The floor view from above: the footsteps, the CoM and the ZMP, planned and played.
    let log = scratch("walk_a.play.mcap");
    let o = wbc(&["play", a.to_str().unwrap(), "--log", log.to_str().unwrap()]);
    assert!(o.status.success(), "play: {}", stderr(&o));
    for (file, needles) in [
        (
            &a,
            &[
                "footsteps (planned soles)",
                "ZMP (planned)",
                "CoM (planned)",
            ][..],
        ),
        (
            &log,
            &[
                "footsteps (simulated soles)",
                "ZMP (foot sensors)",
                "CoM (simulated)",
                "x [m]",
                "y [m]",
            ][..],
        ),
    ] {
        let svg = scratch("floor.svg");
        let o = wbc(&[
            "plot",
            file.to_str().unwrap(),
            "--floor",
            "-o",
            svg.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "plot --floor: {}", stderr(&o));
        let text = std::fs::read_to_string(&svg).unwrap();
        for n in needles {
            assert!(
                text.contains(n),
                "{n} missing from the floor view of {file:?}"
            );
        }
        // One sole outline per stance: the eight footsteps and the two feet's start.
        assert!(text.matches("<polygon").count() >= 10, "{file:?}");
        let _ = std::fs::remove_file(svg);
    }
    // A push plan has no stabilizer to turn off.
    let push = scratch("push.mcap");
    common::compile_bundled("push_box_10kg", &push, &[]);
    let o = wbc(&["play", push.to_str().unwrap(), "--no-stabilizer"]);
    assert!(!o.status.success() && stderr(&o).contains("--no-stabilizer is for walks"));
    // Nor a shove for the stepping or footsteps to adjust: its feet stay planted.
    let o = wbc(&["play", push.to_str().unwrap(), "--shove", "50,0@1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--shove is for plans that walk"),
        "{}",
        stderr(&o)
    );
    let o = wbc(&["play", push.to_str().unwrap(), "--no-step-adjust"]);
    assert!(
        stderr(&o).contains("--no-step-adjust is for walks"),
        "{}",
        stderr(&o)
    );
    for f in [a, b, bad, push, log] {
        let _ = std::fs::remove_file(f);
    }
}

/// A bundled push that walks, compiled, and `wbc check --json`'s verdict on it (which must
/// exit 0).
fn checked_push(task: &str) -> (PathBuf, serde_json::Value) {
    let plan = scratch(&format!("{task}.mcap"));
    common::compile_bundled(task, &plan, &[]);
    let o = wbc(&["check", plan.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "check: {}", stderr(&o));
    (plan, serde_json::from_slice(&o.stdout).unwrap())
}

/// Plays a push plan that walks against a box of `mass` [kg] (`None`: the planned one), with
/// the walking feedback (`walking`; the wrist sensors' lean when `force_lean`) or open loop.
fn play_push(plan: &Path, mass: Option<f64>, walking: bool, force_lean: bool) -> PlaySummary {
    use wbc_compiler::stream::ReferenceStream;
    use wbc_player::sim::play::{PlayConfig, play};

    let mut stream = ReferenceStream::open(plan).unwrap();
    assert!(stream.plan().walks());
    let mut cfg = PlayConfig {
        object_mass: mass.map(wbc_player::sim::scene::ObjectMass::Kg),
        ..PlayConfig::default()
    };
    if walking {
        cfg.controller = cfg.controller.walking();
    }
    if !force_lean && let Some(g) = cfg.controller.stabilizer.as_mut() {
        g.max_force_lean_m = 0.0;
    }
    play(&mut stream, &cfg, &mut |_, _| {}).unwrap().summary
}

/// Pushing while walking (issue 19): the push_walk_10kg plan (10 kg, μ 0.3) passes
/// `wbc check` (balanced with the hands on the box, every limb follows, the force range
/// inside each step's support polygon) and in MuJoCo moves the box more than 1.0 m in under
/// 15 s without a fall, the measured ZMP inside the support polygon throughout.
#[test]
fn push_walk_10kg_pushes_the_box_a_metre_while_walking() {
    let (plan, check) = checked_push("push_walk_10kg");
    assert_eq!(check["balanced"], true, "{check}");
    assert_eq!(check["feasible"], true, "{check}");
    assert!(
        check["feet_only_margin_min_m"].as_f64().unwrap() > 0.0,
        "{check}"
    );
    // The cart's handle is for pulls.
    let o = wbc(&["play", plan.to_str().unwrap(), "--scene", "cart"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the cart scene plays pulls"),
        "{}",
        stderr(&o)
    );

    let s = play_push(&plan, None, true, true);
    assert!(!s.fell, "{:?}", s.fall_reason);
    assert!(s.aborted_at_s.is_none(), "{:?}", s.abort_reason);
    assert!(s.duration_s <= 15.0, "{} s", s.duration_s);
    assert!(
        s.object_displacement_m >= 1.0,
        "{} m",
        s.object_displacement_m
    );
    assert!(
        s.zmp_margin_min_m.unwrap() > 0.0,
        "{:?}",
        s.zmp_margin_min_m
    );
    // Every footstep lands within 5 mm (the soles fell behind the plan by about 2 mm a step
    // under the push, 22 mm by the eleventh, until the leg odometry was anchored where the
    // feet stand, 6 mm with the swing correction's integral alone, 2.6 mm with its
    // proportional part), the ZMP inside the support polygon through each.
    let w = s.walk.as_ref().expect("a walking push's footsteps");
    assert!(w.walk_steps >= 8, "{w:?}");
    assert_eq!(w.walk_landing_error_m.len(), w.walk_steps, "{w:?}");
    assert!(w.walk_landing_error_max_m.unwrap() <= 0.005, "{w:?}");
    assert!(
        w.walk_step_zmp_margin_min_m
            .iter()
            .all(|m| m.is_some_and(|m| m > 0.0)),
        "{w:?}"
    );
    // Open loop the same plan does not push the box its metre upright.
    let open = play_push(&plan, None, false, false);
    assert!(
        open.fell || open.aborted_at_s.is_some() || open.object_displacement_m < 1.0,
        "open loop: {open:?}"
    );
    a_push_abandoned_in_a_step_puts_the_foot_down(&plan);
    let _ = std::fs::remove_file(plan);
}

/// Shoved sideways in a step (80 N for 0.1 s at 6.0 s), push_walk_10kg's guard abandons the
/// plan with a foot in the air; the recovery puts it down where it is and the robot stands on
/// both feet. Before, the recovery held the foot where the abort left it, in the air, for the
/// rest of the run.
fn a_push_abandoned_in_a_step_puts_the_foot_down(plan: &Path) {
    use wbc_compiler::format::log::PlayLog;
    use wbc_compiler::stream::ReferenceStream;
    use wbc_player::sim::plant::{SHOVE_S, Shove};
    use wbc_player::sim::play::{PlayConfig, play};

    let mut stream = ReferenceStream::open(plan).unwrap();
    let mut cfg = PlayConfig {
        log: true,
        shove: Some(Shove {
            at_s: 6.0,
            duration_s: SHOVE_S,
            force_n: [0.0, 80.0],
        }),
        ..PlayConfig::default()
    };
    cfg.controller = cfg.controller.walking();
    let played = play(&mut stream, &cfg, &mut |_, _| {}).unwrap();
    let s = &played.summary;
    assert!(!s.fell, "{:?}", s.fall_reason);
    let abort = s
        .aborted_at_s
        .expect("the shove makes the guard abandon the plan");
    let log = PlayLog::from_bytes(played.log.as_deref().unwrap(), "shoved").unwrap();
    let at_abort = log.feet.iter().find(|(t, _)| *t >= abort).unwrap();
    assert!(
        at_abort.1.support.contains(&false),
        "the abort at {abort} s is in a step: {at_abort:?}"
    );
    let (t_end, end) = log.feet.last().unwrap();
    assert!(*t_end > abort + 0.5, "{t_end} s");
    assert_eq!(end.support, [true, true], "at {t_end} s: {end:?}");
    for (foot, p) in end.target.iter().zip(end.actual) {
        assert!(
            foot[2].abs() < 1e-9 && p[2].abs() < 0.005,
            "a foot off the floor at the end: {end:?}"
        );
    }
}

/// A 20 kg box pushed a metre while walking (push_walk_20kg, μ 0.3: 58.9 N to keep it
/// sliding): the plan passes the contract without a warning and in MuJoCo the box moves at
/// least 1.0 m with no fall. A box 0.6 times as heavy as planned is pushed too, with the
/// stabilizer taking back the lean the wrist sensors say it does not need; without that
/// (the lean as planned) the robot falls onto the light box.
#[test]
fn push_walk_20kg_pushes_the_box_a_metre_and_carries_a_lighter_one() {
    let (plan, check) = checked_push("push_walk_20kg");
    assert_eq!(check["feasible"], true, "{check}");
    assert_eq!(check["warnings"], serde_json::json!([]), "{check}");

    let run = |mass, force_lean| play_push(&plan, mass, true, force_lean);
    let s = run(None, true);
    assert!(!s.fell, "{:?}", s.fall_reason);
    assert!(s.aborted_at_s.is_none(), "{:?}", s.abort_reason);
    assert!(
        s.zmp_margin_min_m.unwrap() > 0.0,
        "{:?}",
        s.zmp_margin_min_m
    );
    assert!(
        s.object_displacement_m >= 1.0,
        "{} m",
        s.object_displacement_m
    );
    let light = run(Some(12.0), true);
    assert!(!light.fell && light.aborted_at_s.is_none(), "{light:?}");
    assert!(light.object_displacement_m >= 1.0, "{light:?}");
    let planned_lean = run(Some(12.0), false);
    assert!(
        planned_lean.fell || planned_lean.aborted_at_s.is_some(),
        "{planned_lean:?}"
    );
    let _ = std::fs::remove_file(plan);
    // The hands at 0.96 m lean the body further: the trailing knee straightens, its foot
    // drags as it lifts and the robot falls in MuJoCo; the contract refuses the plan.
    let higher = scratch("push_walk_20kg_high.toml");
    common::task_variant(
        "push_walk_20kg",
        &[("height_m = 0.90", "height_m = 0.96")],
        &higher,
    );
    assert_refused(&higher, "knee straightens");
    let _ = std::fs::remove_file(higher);
}

/// A cart pulled while walking backwards (issue 34; `tasks/pull_walk_cart.toml`: 20 kg, rolling
/// resistance 0.1, 19.6 N to keep it rolling): the plan passes `wbc check` without a warning,
/// and in the cart scene both hands grip its handle and it rolls at least 1.0 m towards the
/// robot, with no fall, no abort and the measured ZMP at least 1 cm inside the feet, at the
/// planned mass and at 0.6× and 1.5× it; the robot walks back as far; the grips open at the
/// release (the cart stops there, though the hands move on).
#[test]
fn pull_walk_cart_pulls_the_cart_a_metre_walking_backwards() {
    let (plan, check) = checked_push("pull_walk_cart");
    assert_eq!(check["feasible"], true, "{check}");
    assert_eq!(check["warnings"], serde_json::json!([]), "{check}");
    for mass in [None, Some(12.0), Some(30.0)] {
        let s = play_push(&plan, mass, true, true);
        assert_eq!(s.scene, "cart", "{mass:?}");
        assert!(!s.fell, "{mass:?}: {:?}", s.fall_reason);
        assert!(s.aborted_at_s.is_none(), "{mass:?}: {:?}", s.abort_reason);
        assert!(s.object_displacement_m >= 1.0, "{mass:?}: {s:?}");
        assert!(s.zmp_margin_min_m.unwrap() > 0.01, "{mass:?}: {s:?}");
        let w = s.walk.as_ref().expect("a walking pull's outcome");
        assert!(w.walk_distance_m <= -1.0, "{mass:?}: {w:?}");
        // The release ends at 13.4 s.
        assert!(s.object_settled_at_s.unwrap() < 13.6, "{mass:?}: {s:?}");
    }
    let _ = std::fs::remove_file(plan);
}

/// A push's walk follows the object: footsteps, a walk distance or walk timings of its own
/// are refused, naming the field.
#[test]
fn a_push_refuses_walk_fields_that_the_object_decides() {
    let bad = scratch("bad_push.toml");
    for (to, field) in [
        (
            "step_height_m = 0.04\nfootsteps = [{ foot = \"right\", x_m = 0.1, y_m = 0.0 }]",
            "walk.footsteps",
        ),
        ("step_height_m = 0.04\ndistance_m = 0.5", "walk.distance_m"),
        ("step_height_m = 0.04\nstart_s = 3.0", "walk.start_s"),
    ] {
        common::task_variant("push_walk_10kg", &[("step_height_m = 0.04", to)], &bad);
        assert_refused(&bad, field);
    }
    let _ = std::fs::remove_file(bad);
}

/// A pull that walks walks backwards behind the object: push_walk_10kg turned into a 0.6 m
/// pull of a cart rolling at 0.1 M g compiles (the contract's plays in the cart scene pass) and
/// every footstep lands behind where the foot started, the feet ending side by side about
/// where the object's slide ends. (At the box's μ = 0.3, 29 N, the robot falls pulling 1.5×
/// the mass, and the contract refuses the pull.)
#[test]
fn a_pull_that_walks_walks_backwards() {
    let plan = common::compile_variant(
        "walk",
        "push_walk_10kg",
        "pull_walk",
        &[
            ("kind = \"push\"", "kind = \"pull\""),
            ("distance_m = 1.2", "distance_m = 0.6"),
            ("friction = 0.3", "friction = 0.1"),
        ],
    );
    let p = wbc_compiler::format::PlanFile::read(&plan).expect("a plan file");
    let [right, left] = &p.feet;
    let (x0, x1) = (right[0].1.pos[0], right.last().unwrap().1.pos[0]);
    assert!(x1 < x0 - 0.5, "the right foot from {x0} m to {x1} m");
    let (l0, l1) = (left[0].1.pos[0], left.last().unwrap().1.pos[0]);
    assert!(
        (x1 - x0 - (l1 - l0)).abs() < 1e-9,
        "side by side at the end"
    );
    assert!(right.iter().all(|(_, f)| f.pos[0] <= x0 + 1e-9));
    let _ = std::fs::remove_file(plan);
}

/// Capture-point stepping (issue 34): walk_1m shoved backwards at the waist (160 N for 0.1 s
/// in its fourth step) falls with its footsteps as planned; with the next landings moved by
/// the DCM's error it walks on and stands. Unshoved, no landing moves.
#[test]
fn a_shoved_walk_stands_by_moving_its_next_footsteps() {
    use wbc_player::sim::plant::{SHOVE_S, Shove};
    let file = compile("walk_1m_shoved", &[]);
    let walk = KickFile::read(&file).expect("a walk file reads");
    let run = |stepping: bool, shove: Option<Shove>| {
        let mut cfg = KickConfig::new(Method::Rmc);
        cfg.controller = cfg.controller.walking();
        if !stepping {
            cfg.controller.step_adjust = None;
        }
        cfg.shove = shove;
        play_kick(&walk, &cfg, &mut |_, _| {}).unwrap().summary
    };
    let shove = Some(Shove {
        at_s: 4.0,
        duration_s: SHOVE_S,
        force_n: [-160.0, 0.0],
    });
    let planned = run(false, shove);
    assert!(planned.fell, "{planned:?}");
    let stepped = run(true, shove);
    assert!(!stepped.fell, "{:?}", stepped.fall_reason);
    let w = outcome(&stepped);
    assert!(w.walk_landings_moved.unwrap() >= 1, "{w:?}");
    assert!(w.walk_landing_move_max_m.unwrap() > 0.02, "{w:?}");
    let calm = run(true, None);
    assert_eq!(outcome(&calm).walk_landings_moved, Some(0), "{calm:?}");
    // A shove beyond its range is refused naming the value and the range.
    let o = wbc(&["play", file.to_str().unwrap(), "--shove", "900,0@4"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("FX = 900 N is outside [-500, 500] N"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_file(file);
}

/// `tasks/walk_turn.toml`: 1 m forward, then 90° to the left in place. Every footstep lands
/// within 5 mm of its plan, and the base ends within 5 cm and 5° of the goal: the start's
/// base carried 1 m forward and turned with the feet about their midpoint.
#[test]
fn walk_turn_walks_a_metre_and_turns_left_to_its_goal() {
    let file = common::compile_variant("walk", "walk_turn", "walk_turn", &[]);
    let s = play(&file, true);
    assert!(!s.fell, "{:?}", s.fall_reason);
    let w = outcome(&s);
    assert_eq!(w.walk_steps, 22, "{w:?}");
    assert_eq!(w.walk_landing_error_m.len(), 22, "{w:?}");
    assert!(w.walk_landing_error_max_m.unwrap() <= 0.005, "{w:?}");
    // The key frame's base stands 0.0116 m ahead of the soles' midpoint (x = −0.02 m).
    let (mid0, base0) = (-0.02, -0.008_444_161_751);
    let yaw_goal = std::f64::consts::FRAC_PI_2;
    let goal = [mid0 + 1.0, (base0 - mid0) * yaw_goal.sin()];
    let [x, y] = w.base_xy_final_m.expect("the base's end");
    let off = ((x - goal[0]).powi(2) + (y - goal[1]).powi(2)).sqrt();
    assert!(
        off <= 0.05,
        "the base ends {off} m from its goal ({x}, {y})"
    );
    let yaw = w.base_yaw_final_rad.expect("the base's heading");
    assert!(
        (yaw - yaw_goal).abs() <= 5f64.to_radians(),
        "the base ends turned {yaw} rad"
    );
    let _ = std::fs::remove_file(file);
}
