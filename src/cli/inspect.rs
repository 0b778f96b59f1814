//! `wbc inspect`: what a trajectory or log file holds.

use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;
use wbc_compiler::format::{WbcFile, to_metadata};

use super::{Outcome, emit, emit_json};

/// `wbc inspect` arguments.
#[derive(clap::Args)]
pub struct InspectArgs {
    /// An MCAP file written by `wbc compile` (or `wbc play --log`).
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Channel {
    topic: String,
    schema: String,
    messages: usize,
}

#[derive(Serialize)]
struct Inspect {
    file: String,
    duration_s: f64,
    channels: Vec<Channel>,
    metadata: std::collections::BTreeMap<String, String>,
    force_reference_peak_n: Option<f64>,
    force_planned_peak_n: Option<f64>,
    com_x_range_m: Option<(f64, f64)>,
    hand_speed_peak_m_s: Option<f64>,
    zmp_margin_min_m: Option<f64>,
}

/// `f` over `values` from `init`; `None` when there are none.
fn fold(values: impl Iterator<Item = f64>, f: fn(f64, f64) -> f64, init: f64) -> Option<f64> {
    let mut any = false;
    let r = values.fold(init, |a, b| {
        any = true;
        f(a, b)
    });
    any.then_some(r)
}

/// The peaks of a plan (a kick has only the CoM; a log none of them).
#[derive(Default)]
struct Peaks {
    force_reference: Option<f64>,
    force_planned: Option<f64>,
    com_x_range: Option<(f64, f64)>,
    hand_speed: Option<f64>,
    zmp_margin_min: Option<f64>,
}

fn com_x_range(com: &[(f64, wbc_compiler::trajectory::ComRef)]) -> Option<(f64, f64)> {
    let x = || com.iter().map(|(_, c)| c.pos[0]);
    fold(x(), f64::min, f64::INFINITY).zip(fold(x(), f64::max, f64::NEG_INFINITY))
}

fn peaks(file: &WbcFile) -> Peaks {
    match file {
        WbcFile::Plan(p) => {
            let speed = |h: &wbc_compiler::trajectory::HandRef| {
                let [x, y, z] = h.vel;
                (x * x + y * y + z * z).sqrt()
            };
            let hands = p.hands.iter().flatten().map(|(_, h)| speed(h));
            Peaks {
                force_reference: fold(
                    p.force.iter().map(|(_, f)| f.reference.abs()),
                    f64::max,
                    0.0,
                ),
                force_planned: fold(p.force.iter().map(|(_, f)| f.planned.abs()), f64::max, 0.0),
                com_x_range: com_x_range(&p.com),
                hand_speed: fold(hands, f64::max, 0.0),
                zmp_margin_min: fold(
                    p.zmp.iter().map(|(_, z)| z.support_margin),
                    f64::min,
                    f64::INFINITY,
                ),
            }
        }
        WbcFile::Kick(k) => Peaks {
            com_x_range: com_x_range(&k.com),
            ..Peaks::default()
        },
        WbcFile::Log(_) => Peaks::default(),
    }
}

pub fn run(args: InspectArgs) -> Result<Outcome> {
    let file = WbcFile::read(&args.file)?;
    let duration = file
        .channels()
        .iter()
        .filter_map(|c| c.last_log_time_ns)
        .max()
        .unwrap_or(0) as f64
        * 1e-9;
    let p = peaks(&file);
    let mut metadata = file.record()?;
    for k in ["task_source", "task_spec", "gains"] {
        metadata.remove(k);
    }
    let report = Inspect {
        file: args.file.display().to_string(),
        duration_s: duration,
        channels: file
            .channels()
            .iter()
            .map(|c| Channel {
                topic: c.topic.clone(),
                schema: c.schema.clone(),
                messages: c.messages,
            })
            .collect(),
        metadata,
        force_reference_peak_n: p.force_reference,
        force_planned_peak_n: p.force_planned,
        com_x_range_m: p.com_x_range,
        hand_speed_peak_m_s: p.hand_speed,
        zmp_margin_min_m: p.zmp_margin_min,
    };
    if args.json {
        emit_json(&report)?;
    } else {
        let mut o = String::new();
        w!(o, "{}: {:.3} s", report.file, report.duration_s);
        for (k, v) in &report.metadata {
            w!(o, "  {k:<20} {v}");
        }
        if let WbcFile::Log(log) = &file
            && let Some(summary) = &log.summary
        {
            w!(o, "played (wbc play's summary; units in the field names):");
            for (k, v) in to_metadata(summary)? {
                w!(o, "  {k:<26} {v}");
            }
        }
        w!(o, "channels:");
        for ch in &report.channels {
            w!(
                o,
                "  {:<14} {:>7} messages  ({})",
                ch.topic,
                ch.messages,
                ch.schema
            );
        }
        let opt =
            |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |x| format!("{x:.4} {unit}"));
        w!(
            o,
            "force peak        {} (reference), {} (planned)",
            opt(report.force_reference_peak_n, "N"),
            opt(report.force_planned_peak_n, "N")
        );
        w!(
            o,
            "CoM x             {}",
            report
                .com_x_range_m
                .map_or("-".into(), |(a, b)| format!("[{a:.4}, {b:.4}] m"))
        );
        w!(
            o,
            "hand speed peak   {}",
            opt(report.hand_speed_peak_m_s, "m/s")
        );
        w!(o, "ZMP margin min    {}", opt(report.zmp_margin_min_m, "m"));
        emit(&o)?;
    }
    Ok(Outcome::Success)
}
