//! `wbc model …`

use std::path::PathBuf;

use anyhow::Result;
use clap::Subcommand;
use wbc_player::sim::{info, load};

use super::{Outcome, emit, emit_json};

#[derive(Subcommand)]
pub enum ModelCommand {
    /// Summarise an MJCF model: degrees of freedom, actuators, mass, CoM, joints.
    Info {
        /// The MJCF file (e.g. models/hrp4.xml).
        model: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(cmd: ModelCommand) -> Result<Outcome> {
    match cmd {
        ModelCommand::Info { model, json } => {
            let m = load::load_file(&model)?;
            let info = info::model_info(&m)?;
            if json {
                emit_json(&info)?;
            } else {
                emit(&text(&model, &info))?;
            }
            Ok(Outcome::Success)
        }
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
}

fn text(path: &std::path::Path, i: &info::ModelInfo) -> String {
    let mut o = String::new();
    let [cx, cy, cz] = i.com_m;
    let at = i
        .key
        .as_deref()
        .map_or("the reference pose".to_string(), |k| {
            format!("key frame '{k}'")
        });
    w!(o, "model      {} ({})", i.name, path.display());
    w!(o, "dof        {} (nq {})", i.dof, i.nq);
    w!(o, "actuators  {}", i.actuators);
    w!(o, "bodies     {}", i.bodies);
    w!(o, "sensors    {}", i.sensors);
    w!(o, "mass       {:.4} kg", i.mass_kg);
    w!(o, "CoM        ({cx:.4}, {cy:.4}, {cz:.4}) m at {at}");
    w!(o, "timestep   {} s", i.timestep_s);
    w!(o,);
    w!(
        o,
        "{:<14} {:<6} {:<16} {:>9} {:>9} {:>13} {:>13}",
        "joint",
        "type",
        "axis",
        "min [rad]",
        "max [rad]",
        "vel [rad/s]",
        "effort [N m]"
    );
    for j in &i.joints {
        let axis = format!("({:.0}, {:.0}, {:.0})", j.axis[0], j.axis[1], j.axis[2]);
        let (lo, hi) = j.range.map_or((None, None), |r| (Some(r[0]), Some(r[1])));
        w!(
            o,
            "{:<14} {:<6} {:<16} {:>9} {:>9} {:>13} {:>13}",
            j.name,
            j.kind,
            if j.kind == "free" { "-".into() } else { axis },
            opt(lo, 4),
            opt(hi, 4),
            opt(j.velocity_limit, 3),
            opt(j.effort_limit, 2),
        );
    }
    o
}
