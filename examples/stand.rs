//! HRP-4 standing in MuJoCo, from the library rather than the CLI:
//! `cargo run --release --example stand -- 5` simulates 5 s.

use wbc_model::assets;
use wbc_player::sim::{load, stand};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seconds: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(3.0);
    let model = load::load_bundled(assets::SCENE_FLOOR)?;
    let cfg = stand::StandConfig {
        seconds,
        ..Default::default()
    };
    let r = stand::stand(&model, &cfg)?;
    println!(
        "{:.1} s simulated at {:.0}x real time: fell = {}, waist drift {:.4} m, ZMP margin {} m",
        r.duration_s,
        r.realtime_factor,
        r.fell,
        r.waist_drift_m,
        r.zmp_margin_min_m
            .map_or("-".to_string(), |m| format!("{m:.4}"))
    );
    Ok(())
}
