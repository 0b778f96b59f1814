//! `wbc sim …`

use std::path::PathBuf;

use anyhow::Result;
use clap::Subcommand;
use wbc_player::sim::{load, stand};

use super::{Outcome, args, emit, emit_json};

#[derive(Subcommand)]
pub enum SimCommand {
    /// HRP-4 holds a key-frame posture (half-sitting) on the floor under its position servos.
    ///
    /// Exits 1 when the robot falls.
    Stand {
        /// Simulated duration [s], in (0, 3600].
        #[arg(long, default_value_t = 10.0, allow_negative_numbers = true,
              value_parser = args::real("--seconds", |s| s > 0.0 && s <= stand::MAX_SECONDS, "(0, 3600] s"))]
        seconds: f64,
        /// Key frame to stand in.
        #[arg(long, default_value = "half_sitting")]
        key: String,
        /// Bundled scene to load.
        #[arg(long, default_value = "floor", conflicts_with = "model")]
        scene: String,
        /// An MJCF scene of your own instead (needs the HRP-4 names: waist, r_sole, … and a
        /// geom named floor).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(cmd: SimCommand) -> Result<Outcome> {
    match cmd {
        SimCommand::Stand {
            seconds,
            key,
            scene,
            model,
            json,
        } => {
            let m = load::load_scene(model.as_deref(), &scene)?;
            let report = stand::stand(&m, &stand::StandConfig { seconds, key })?;
            if json {
                emit_json(&report)?;
            } else {
                emit(&stand_text(&report))?;
            }
            Ok(if report.fell {
                Outcome::CheckFailed
            } else {
                Outcome::Success
            })
        }
    }
}

fn stand_text(r: &stand::StandReport) -> String {
    let mut o = String::new();
    w!(
        o,
        "stood in '{}' for {:.3} s ({} steps of {} s)",
        r.key,
        r.duration_s,
        r.steps,
        r.timestep_s
    );
    match (&r.fall_reason, r.fall_time_s) {
        (Some(why), Some(t)) => w!(o, "fell          yes, at {t:.3} s: {why}"),
        _ => w!(o, "fell          no"),
    }
    w!(o, "waist drift   {:.4} m (max)", r.waist_drift_m);
    w!(o, "CoM drift     {:.4} m (max)", r.com_drift_m);
    match r.zmp_margin_min_m {
        Some(m) => w!(
            o,
            "ZMP margin    {m:.4} m (min, inside the support polygon)"
        ),
        None => w!(
            o,
            "ZMP margin    - (the feet were never loaded flat on the floor)"
        ),
    }
    w!(
        o,
        "ZMP final     ({:.4}, {:.4}) m",
        r.zmp_final_m[0],
        r.zmp_final_m[1]
    );
    w!(
        o,
        "support       {:.1} N on the feet, weight {:.1} N",
        r.support_force_n,
        r.weight_n
    );
    w!(o, "realtime      {:.1}x", r.realtime_factor);
    w!(
        o,
        "verdict       {}",
        if r.passed() {
            "pass (not fallen, drift < 0.01 m, ZMP margin > 0.02 m)"
        } else {
            "FAIL (needs: not fallen, drift < 0.01 m, ZMP margin > 0.02 m)"
        }
    );
    o
}
