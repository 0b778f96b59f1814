//! `wbc inspect`: what a trajectory or log file holds.

use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;
use wbc_compiler::mcap_io;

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

fn fold<'a>(
    values: impl Iterator<Item = Option<f64>> + 'a,
    f: fn(f64, f64) -> f64,
    init: f64,
) -> Option<f64> {
    let mut any = false;
    let r = values.flatten().fold(init, |a, b| {
        any = true;
        f(a, b)
    });
    any.then_some(r)
}

pub fn run(args: InspectArgs) -> Result<Outcome> {
    let c = mcap_io::read(&args.file)?;
    let duration = c
        .channels
        .values()
        .flat_map(|ch| ch.messages.last())
        .map(|m| m.0)
        .max()
        .unwrap_or(0) as f64
        * 1e-9;
    let num = |v: &serde_json::Value, path: &[&str]| -> Option<f64> {
        let mut v = v;
        for p in path {
            v = match p.parse::<usize>() {
                Ok(i) => v.get(i)?,
                Err(_) => v.get(*p)?,
            };
        }
        v.as_f64()
    };
    let force = c.messages("/force");
    let com = c.messages("/com");
    let speed = |topic: &str| {
        c.messages(topic).iter().map(move |(_, v)| {
            let (x, y, z) = (
                num(v, &["vel", "0"])?,
                num(v, &["vel", "1"])?,
                num(v, &["vel", "2"])?,
            );
            Some((x * x + y * y + z * z).sqrt())
        })
    };
    let report = Inspect {
        file: args.file.display().to_string(),
        duration_s: duration,
        channels: c
            .channels
            .iter()
            .map(|(t, ch)| Channel {
                topic: t.clone(),
                schema: ch.schema.clone(),
                messages: ch.messages.len(),
            })
            .collect(),
        metadata: [mcap_io::METADATA_NAME, "wbc.play"]
            .iter()
            .find_map(|k| c.metadata.get(*k))
            .map(|m| {
                m.iter()
                    .filter(|(k, _)| k.as_str() != "task_source" && k.as_str() != "gains")
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect()
            })
            .unwrap_or_default(),
        force_reference_peak_n: fold(
            force
                .iter()
                .map(|(_, v)| num(v, &["reference"]).map(f64::abs)),
            f64::max,
            0.0,
        ),
        force_planned_peak_n: fold(
            force
                .iter()
                .map(|(_, v)| num(v, &["planned"]).map(f64::abs)),
            f64::max,
            0.0,
        ),
        com_x_range_m: fold(
            com.iter().map(|(_, v)| num(v, &["pos", "0"])),
            f64::min,
            f64::INFINITY,
        )
        .zip(fold(
            com.iter().map(|(_, v)| num(v, &["pos", "0"])),
            f64::max,
            f64::NEG_INFINITY,
        )),
        hand_speed_peak_m_s: fold(
            speed("/hand/right").chain(speed("/hand/left")),
            f64::max,
            0.0,
        ),
        zmp_margin_min_m: fold(
            c.messages("/zmp")
                .iter()
                .map(|(_, v)| num(v, &["support_margin"])),
            f64::min,
            f64::INFINITY,
        ),
    };
    if args.json {
        emit_json(&report)?;
    } else {
        let mut o = String::new();
        w!(o, "{}: {:.3} s", report.file, report.duration_s);
        for (k, v) in &report.metadata {
            w!(o, "  {k:<20} {v}");
        }
        if let Some(p) = c.metadata.get(wbc_player::sim::play::SUMMARY_METADATA) {
            w!(o, "played (wbc play's summary; units in the field names):");
            for (k, v) in p {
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
