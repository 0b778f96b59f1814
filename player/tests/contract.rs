//! The plan-to-play contract's verifier (`wbc_player::contract`), pure Rust: the bundled
//! plans pass the dry run through the player's controller; a task whose hands must reach far
//! beyond the arms is refused naming the limb, the time and the amount, and compiles with
//! --allow-infeasible with that as a warning.

use std::path::PathBuf;

use wbc_compiler::{CompileOptions, TaskSource};
use wbc_player::contract::{self, ControllerVerifier, DryRunPlan, dry_run};
use wbc_player::control::ControllerOptions;

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

#[test]
fn bundled_plans_keep_the_contract() {
    for task in [
        "tasks/push_box_10kg.toml",
        "tasks/push_box_20kg.toml",
        "tasks/pull_fridge_door.toml",
        "tasks/push_force_sensor_10kg.toml",
    ] {
        let c = contract::compile(
            &TaskSource::read(&repo(task)).unwrap(),
            &CompileOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{task}: {e}"));
        let m = c.motion().unwrap();
        let d = dry_run(
            &wbc_model::RobotModel::hrp4(),
            &DryRunPlan::of(&m.spec, &m.traj),
            ControllerOptions::default(),
        )
        .unwrap();
        assert_eq!(d.cycles as usize + 1, m.traj.samples.len(), "{task}");
        for (l, t) in d.limbs.iter().enumerate() {
            assert!(
                t.before_breakaway.is_none(),
                "{task}: limb {l} out of reach before the breakaway: {t:?}"
            );
        }
    }
}

#[test]
fn plans_the_arms_cannot_follow_are_refused_with_the_limb_and_time() {
    let text = std::fs::read_to_string(repo("tasks/push_box_10kg.toml"))
        .unwrap()
        .replace("contact_x_m = 0.40", "contact_x_m = 0.75");
    let task = TaskSource::from_text(text, "far.toml", &repo("tasks"));
    // The planner alone accepts it (the lean is small)…
    wbc_compiler::compile(&task, &CompileOptions::default()).unwrap();
    // … the player's controller cannot reach it.
    let e = contract::compile(&task, &CompileOptions::default())
        .expect_err("the hands cannot reach 0.75 m ahead")
        .to_string();
    assert!(
        e.contains("infeasible plan") && e.contains(" arm at ") && e.contains(" mm short"),
        "{e}"
    );
    let c = contract::compile(
        &task,
        &CompileOptions {
            allow_infeasible: true,
            ..CompileOptions::default()
        },
    )
    .unwrap();
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("--allow-infeasible") && w.contains(" arm at ")),
        "{:?}",
        c.warnings
    );
    // The same verdict from the verifier on the compiled trajectory.
    let m = c.motion().unwrap();
    let v = wbc_compiler::verify::Verifier::verify(
        &ControllerVerifier::default(),
        &wbc_model::RobotModel::hrp4(),
        &m.spec,
        &m.traj,
    );
    assert!(v.is_err(), "{v:?}");
}

/// Issue 21's cases, refused with the reason: a contact 1.5 m ahead (it compiled, checked and
/// fell at 1.39 s), and 15 kg / μ 0.4 / hands at 1.10 m (it fell at 5.56 s).
#[test]
fn the_issues_falling_plans_are_refused_with_the_reason() {
    let base = std::fs::read_to_string(repo("tasks/push_box_10kg.toml")).unwrap();
    let far = base.replace("contact_x_m = 0.40", "contact_x_m = 1.5");
    let e = contract::compile(
        &TaskSource::from_text(far, "far.toml", &repo("tasks")),
        &CompileOptions::default(),
    )
    .expect_err("1.5 m is beyond the arms")
    .to_string();
    assert!(
        e.contains("right arm at") && e.contains("before it gives way"),
        "{e}"
    );
    let heavy = base
        .replace("mass_kg = 10.0", "mass_kg = 15.0")
        .replace("friction = 0.3", "friction = 0.4")
        .replace("height_m = 1.23", "height_m = 1.10");
    let e = contract::compile(
        &TaskSource::from_text(heavy, "k15.toml", &repo("tasks")),
        &CompileOptions::default(),
    )
    .expect_err("the lean is more than the feet hold for 40 % of the force")
    .to_string();
    assert!(e.contains("40 %") && e.contains("the ZMP moves"), "{e}");
}
