//! `wbc probe`: learn an unknown box's force, mass and friction with a slow force-feedback
//! push against MuJoCo, and write a task file for the fast motion.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Result, bail};
use wbc_compiler::format;
use wbc_compiler::task::TaskSpec;
use wbc_player::probe::ProbeReport;
use wbc_player::sim::probe::{ProbeSetup, probe};
use wbc_player::sim::scene::ObjectMass;

use super::args::{self, ProbeSceneArg};
use super::{Outcome, emit, emit_json};

/// `wbc probe` arguments.
#[derive(clap::Args)]
pub struct ProbeArgs {
    /// Scene.
    #[arg(long, value_enum, default_value_t = ProbeSceneArg::PushBox)]
    pub scene: ProbeSceneArg,
    /// The box's true mass [kg], in (0, 1000], or `inf` (for the simulation only: the probe
    /// does not see it) [default: the template's].
    #[arg(long, allow_negative_numbers = true, value_parser = args::object_mass)]
    pub object_mass: Option<ObjectMass>,
    /// The box's true friction coefficient, in [0, 2] (for the simulation only) [default: the
    /// template's].
    #[arg(long, allow_negative_numbers = true, value_parser = args::real("--friction", |m| (0.0..=2.0).contains(&m), "[0, 2]"))]
    pub friction: Option<f64>,
    /// The task whose geometry the probe uses and the learned task keeps [default: the
    /// bundled push_box_10kg].
    #[arg(long)]
    pub template: Option<PathBuf>,
    /// The learned task file to write (atomically; nothing is written when the probe does
    /// not learn the object).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: ProbeArgs) -> Result<Outcome> {
    let (template, source) = match &args.template {
        Some(p) => TaskSpec::from_file(p)?,
        None => (
            TaskSpec::from_toml(wbc_compiler::bundled::PUSH_BOX_10KG, "push_box_10kg.toml")?,
            wbc_compiler::bundled::PUSH_BOX_10KG.to_string(),
        ),
    };
    if template.kind != wbc_compiler::task::TaskKind::Push {
        bail!(
            "--template {}: the probe pushes; give a push task",
            template.name
        );
    }
    let setup = ProbeSetup {
        template,
        template_source: source,
        scene: args.scene.into(),
        object_mass: args.object_mass,
        friction: args.friction,
    };
    let bar = (!args.json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} probing: {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        b
    });
    let report = probe(&setup, &mut |t, phase| {
        if let Some(b) = &bar {
            b.set_message(format!("{t:.2} s, {phase}"));
            b.tick();
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(text) = &report.task_toml {
        format::write_atomic(&args.output, text.as_bytes())?;
    }
    if args.json {
        emit_json(&report)?;
    } else {
        emit(&text(&report, &args.output))?;
    }
    Ok(if report.outcome == "learned" {
        Outcome::Success
    } else {
        Outcome::CheckFailed
    })
}

fn opt(v: Option<f64>, unit: &str, d: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.d$}{unit}"))
}

fn text(r: &ProbeReport, out: &std::path::Path) -> String {
    let mut o = String::new();
    w!(o, "outcome             {} — {}", r.outcome, r.message);
    let pm = |v: Option<f64>, s: Option<f64>, unit: &str, d: usize| match (v, s) {
        (Some(v), Some(s)) => format!("{v:.d$} ± {s:.d$}{unit}"),
        (Some(v), None) => format!("{v:.d$}{unit}"),
        _ => "—".into(),
    };
    w!(
        o,
        "mass M              {}",
        pm(r.mass_kg, r.mass_sigma_kg, " kg", 3)
    );
    w!(
        o,
        "friction μ          {}",
        pm(r.friction, r.friction_sigma, "", 4)
    );
    w!(
        o,
        "F_max = μ M g       {}",
        pm(r.force_n, r.force_sigma_n, " N", 2)
    );
    w!(
        o,
        "breakaway force     {}",
        opt(r.breakaway_force_n, " N", 2)
    );
    w!(
        o,
        "largest force       {:.1} N over 50 ms, {:.1} N in a 5 ms cycle (safe limit {:.1} N)",
        r.max_force_50ms_n,
        r.max_force_n,
        r.safe_force_n
    );
    if let Some(a) = r.acceleration_amplitude_mps2 {
        w!(
            o,
            "sliding regimes     ± {a:.2} m/s² ({} samples, {} chunks)",
            r.fit_samples,
            r.fit_chunks
        );
    }
    w!(
        o,
        "fell                {}",
        if r.fell { "yes" } else { "no" }
    );
    w!(
        o,
        "ZMP margin min      {}",
        opt(r.zmp_margin_min_m, " m", 4)
    );
    w!(
        o,
        "GZMP margin min     {}",
        opt(r.gzmp_margin_min_m, " m", 4)
    );
    w!(o, "object moved        {:.4} m", r.object_displacement_m);
    w!(
        o,
        "probe took          {:.2} s simulated ({:.2} s pushing)",
        r.duration_s,
        r.push_s
    );
    if let (Some(f), Some(fp), Some(s), Some(sp)) =
        (r.fast_motion_s, r.fast_push_s, r.speedup, r.push_speedup)
    {
        w!(
            o,
            "fast motion         {f:.2} s ({fp:.2} s pushing): {s:.1}× faster than the probe ({sp:.1}× pushing)"
        );
    }
    if let Some(e) = &r.fast_motion_error {
        w!(o, "fast motion         does not plan: {e}");
    }
    w!(o, "realtime factor     {:.1}×", r.realtime_factor);
    if r.task_toml.is_some() {
        w!(o, "task                {}", out.display());
    }
    o
}
