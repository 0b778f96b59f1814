//! `wbc plot`: CoM, ZMP and hand force over time from a trajectory or log file, as SVG (the
//! layout of thesis Figs. 17, 18 and 22).
//! `--floor` draws the floor from above instead ([`floor`] for pushes and pulls, [`walk_floor`]
//! for plans that walk).

mod args;
mod chart;
mod floor;
mod time;
mod walk_floor;

use anyhow::{Result, bail};
use plotters::prelude::*;
use wbc_compiler::format::{self, WbcFile};

pub use args::PlotArgs;
use time::{kick_panels, kicked_panels, panel, plan_curves, played_curves, push_panels};

use super::Outcome;

pub fn run(args: PlotArgs) -> Result<Outcome> {
    let file = WbcFile::read(&args.file)?;
    if args.floor {
        if let Some(done) = walk_floor::walk_floor(&args, &file)? {
            return Ok(done);
        }
        let plan = super::check::plan_of(file, &args.file)?;
        return floor::floor(&args, &plan);
    }
    let name = file.plan().task_name.clone();
    let panels = match &file {
        WbcFile::Plan(p) => push_panels(&name, plan_curves(p)),
        WbcFile::Kick(k) => kick_panels(&name, k),
        WbcFile::Log(l) if l.metadata.plan.task_kind.is_steps() => kicked_panels(&name, l),
        WbcFile::Log(l) => push_panels(&name, played_curves(l)),
    };
    if panels.iter().flat_map(|p| &p.2).all(|c| c.2.is_empty()) {
        bail!(
            "{}: no /com, /zmp, /force or /hand channel to plot",
            args.file.display()
        );
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (args.width, args.height)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|x| anyhow::anyhow!("drawing: {x}"))?;
        let rows = root.split_evenly((3, 1));
        for (row, (title, unit, curves)) in rows.iter().zip(&panels) {
            panel(row, title, unit, curves)?;
        }
        root.present()
            .map_err(|x| anyhow::anyhow!("drawing: {x}"))?;
    }
    format::write_atomic(&args.output, svg.as_bytes())?;
    Ok(Outcome::Success)
}
