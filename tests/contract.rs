//! The plan-to-play contract on seeded random push tasks (issue 21): every task inside the
//! documented ranges that `wbc compile` and `wbc check` accept plays in MuJoCo without falling,
//! against the box it was planned for and against 0.6× and 1.5× its mass (speed limit on).
//! `scripts/contract-truth.py` draws more tasks (its own RNG) and also plays the refused ones.

mod common;

use common::{scratch_dir, wbc};
use serde_json::Value;
use wbc_model::workloads::Rng;
use wbc_player::sweep::random_push_task;

fn mass_of(toml: &str) -> f64 {
    toml.lines()
        .find_map(|l| l.strip_prefix("mass_kg = "))
        .and_then(|v| v.parse().ok())
        .expect("the task's mass")
}

#[test]
fn accepted_random_plans_play_without_falling() {
    let d = scratch_dir("contract", "random");
    let mut rng = Rng(0xC0_47_2A_C7);
    let (mut accepted, mut played) = (0, 0);
    for i in 0..24 {
        let toml = random_push_task(&mut rng, i);
        let path = d.join(format!("random_{i}.toml"));
        std::fs::write(&path, &toml).unwrap();
        let plan = d.join(format!("random_{i}.mcap"));
        let (p, f) = (path.to_str().unwrap(), plan.to_str().unwrap());
        if !wbc(&["compile", p, "-o", f]).status.success() {
            assert!(!plan.exists(), "a refused plan leaves no file");
            continue;
        }
        if !wbc(&["check", f]).status.success() {
            continue;
        }
        accepted += 1;
        let m = mass_of(&toml);
        for factor in [1.0, 0.6, 1.5] {
            let mass = format!("{:.3}", factor * m);
            let o = wbc(&["play", f, "--object-mass", &mass, "--json"]);
            let s: Value = serde_json::from_slice(&o.stdout)
                .unwrap_or_else(|e| panic!("{toml}: {e}: {}", String::from_utf8_lossy(&o.stderr)));
            assert_eq!(
                s["fell"], false,
                "accepted plan fell against {mass} kg:\n{toml}\n{s}"
            );
            played += 1;
        }
    }
    eprintln!("contract: {accepted} of 24 random tasks accepted, {played} plays, none fell");
    // The contract's other half: it must not refuse everything (24 draws: a third or more).
    assert!(
        accepted >= 8,
        "only {accepted} of 24 random tasks accepted: the contract refuses too much"
    );
    let _ = std::fs::remove_dir_all(&d);
}
