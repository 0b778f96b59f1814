//! `wbc diff`: compare two trajectory files field by field (exit 0 within tolerance, 1 not).

use std::path::PathBuf;

use anyhow::{Result, bail};
use wbc_compiler::{diff, mcap_io};

use super::{Outcome, args, emit, emit_json};

/// `wbc diff` arguments.
#[derive(clap::Args)]
pub struct DiffArgs {
    /// The reference file.
    pub a: PathBuf,
    /// The file to compare with it.
    pub b: PathBuf,
    /// Largest absolute difference accepted, in each field's own unit (m, N, s, …), ≥ 0.
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true, value_parser = args::real("--tol", |t| t >= 0.0, "[0, ∞)"))]
    pub tol: f64,
    /// Leave this channel out of the comparison (repeatable), e.g. `--ignore /play/timing`
    /// when comparing two `wbc play` logs: the controller's wall-clock time is the one thing
    /// in them that differs from run to run.
    #[arg(long, value_name = "TOPIC")]
    pub ignore: Vec<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: DiffArgs) -> Result<Outcome> {
    let mut a = mcap_io::read(&args.a)?;
    let mut b = mcap_io::read(&args.b)?;
    for topic in &args.ignore {
        if a.channels.remove(topic).is_none() & b.channels.remove(topic).is_none() {
            bail!("--ignore {topic}: neither file has that channel");
        }
    }
    if a.channels.is_empty() && b.channels.is_empty() {
        // "Within tolerance" having compared nothing would pass any regression test.
        bail!(
            "nothing to compare: no channel is left in either file{}",
            if args.ignore.is_empty() {
                String::new()
            } else {
                format!(" after {} --ignore", args.ignore.len())
            }
        );
    }
    let report = diff::diff(&a, &b, args.tol);
    if args.json {
        emit_json(&report)?;
    } else {
        let mut o = String::new();
        w!(
            o,
            "{:<14} {:>9} {:>9} {:>14}  {:<22} first over {}",
            "channel",
            "msgs A",
            "msgs B",
            "max |A − B|",
            "field",
            args.tol
        );
        for c in &report.channels {
            w!(
                o,
                "{:<14} {:>9} {:>9} {:>14.3e}  {:<22} {}",
                c.topic,
                c.messages[0],
                c.messages[1],
                c.max_abs_error,
                c.worst_field,
                c.first_exceeded_s
                    .map_or("-".into(), |t| format!("{t:.3} s"))
            );
        }
        for t in &report.only_in_a {
            w!(o, "{t:<14} only in {}", args.a.display());
        }
        for t in &report.only_in_b {
            w!(o, "{t:<14} only in {}", args.b.display());
        }
        w!(
            o,
            "{}",
            if report.within_tolerance {
                "within tolerance"
            } else {
                "DIFFERENT"
            }
        );
        emit(&o)?;
    }
    Ok(if report.within_tolerance {
        Outcome::Success
    } else {
        Outcome::CheckFailed
    })
}
