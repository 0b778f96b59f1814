//! `wbc sweep`: a plan's robustness map against wrong prior knowledge, in parallel and in
//! shards (`player/src/sweep`); `wbc sweep merge` joins the shards' parts.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use wbc_player::sweep::{self, SweepOptions, SweepResults, SweepSpec};

use super::{Outcome, emit, emit_json};

/// `wbc sweep` arguments.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep spec (TOML; see sweeps/).
    #[arg(required = true)]
    pub spec: Option<PathBuf>,
    /// The output folder: results.json, results.csv, the heat maps, plans/ (or, with
    /// --shard, this shard's part).
    #[arg(short, long, required = true)]
    pub output: Option<PathBuf>,
    /// Plays at once, in [1, 256] [default: the CPUs this process may use: its affinity mask,
    /// cgroup CPU quota and, in a Slurm job, SLURM_CPUS_PER_TASK].
    #[arg(long, value_parser = super::args::count("--jobs", 1usize, 256))]
    pub jobs: Option<usize>,
    /// Run only the K-th of N deterministic slices of the cells (1 ≤ K ≤ N), writing
    /// shard-K-of-N.json; join the parts with `wbc sweep merge`.
    #[arg(long, value_name = "K/N", value_parser = shard)]
    pub shard: Option<(usize, usize)>,
    /// Print the summary as JSON (and no progress bar).
    #[arg(long)]
    pub json: bool,
}

/// `wbc sweep merge`.
#[derive(clap::Subcommand)]
pub enum SweepCommand {
    /// Join shards' parts (shard-K-of-N.json) into the results one unsharded run writes.
    Merge {
        /// The output folder.
        output: PathBuf,
        /// The parts, every shard of one sweep once.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
}

fn shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard {s}: give K/N with 1 ≤ K ≤ N, e.g. 2/8");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n >= 1 && (1..=n).contains(&k) {
        Ok((k, n))
    } else {
        Err(bad())
    }
}

pub fn run(args: SweepArgs) -> Result<Outcome> {
    if let Some(SweepCommand::Merge {
        output,
        parts,
        json,
    }) = args.command
    {
        return merge(&output, &parts, json);
    }
    let (Some(spec_path), Some(out)) = (args.spec, args.output) else {
        bail!("give the sweep spec and -o OUT");
    };
    // Everything is checked before anything is written.
    let spec = SweepSpec::read(&spec_path)?;
    let jobs = args.jobs.unwrap_or_else(sweep::cpus::usable_cpus);
    let (_, cells) = sweep::cells::enumerate(&spec)?;
    let to_run = args
        .shard
        .map_or(cells.len(), |s| sweep::cells::shard(&cells, s).len());
    std::fs::create_dir_all(&out).with_context(|| format!("-o {}", out.display()))?;
    let bar = progress(to_run as u64, args.json);
    let t0 = Instant::now();
    let results = sweep::run(
        &spec,
        &out,
        SweepOptions {
            jobs,
            shard: args.shard,
        },
        &|n, _| {
            if let Some(b) = &bar {
                b.set_position(n as u64);
            }
        },
    )?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let wall_s = t0.elapsed().as_secs_f64();
    finish(&results, &out, Some((wall_s, jobs)), args.json)
}

fn merge(out: &Path, parts: &[PathBuf], json: bool) -> Result<Outcome> {
    let parts = parts
        .iter()
        .map(|p| SweepResults::read(p))
        .collect::<Result<Vec<_>, _>>()?;
    let results = SweepResults::merge(parts)?;
    std::fs::create_dir_all(out).with_context(|| format!("{}", out.display()))?;
    finish(&results, out, None, json)
}

/// Writes the results (and, for a whole sweep, the maps) and prints the summary.
fn finish(
    results: &SweepResults,
    out: &Path,
    timing: Option<(f64, usize)>,
    json: bool,
) -> Result<Outcome> {
    sweep::write_results(results, out)?;
    let mut files = vec![out.join(results.file_name())];
    if results.shard.is_none() {
        files.push(out.join("results.csv"));
        for (name, svg) in super::sweep_map::maps(results)? {
            let path = out.join(name);
            wbc_compiler::format::write_atomic(&path, svg.as_bytes())?;
            files.push(path);
        }
    }
    let count = |o: &str| results.rows.iter().filter(|r| r.outcome() == o).count();
    let accepted = results.rows.iter().filter(|r| r.accepted).count();
    let accepted_fell = results
        .rows
        .iter()
        .filter(|r| r.accepted && r.outcome() == "fell")
        .count();
    if json {
        #[derive(serde::Serialize)]
        struct Summary<'a> {
            sweep: &'a str,
            cells: usize,
            ran: usize,
            shard: Option<[usize; 2]>,
            ok: usize,
            aborted: usize,
            fell: usize,
            error: usize,
            accepted: usize,
            accepted_fell: usize,
            wall_s: Option<f64>,
            jobs: Option<usize>,
            files: Vec<String>,
        }
        emit_json(&Summary {
            sweep: &results.sweep,
            cells: results.cells,
            ran: results.rows.len(),
            shard: results.shard,
            ok: count("ok"),
            aborted: count("aborted"),
            fell: count("fell"),
            error: count("error"),
            accepted,
            accepted_fell,
            wall_s: timing.map(|t| t.0),
            jobs: timing.map(|t| t.1),
            files: files.iter().map(|f| f.display().to_string()).collect(),
        })?;
    } else {
        let mut o = String::new();
        w!(
            o,
            "sweep               {}: {} of {} cells{}",
            results.sweep,
            results.rows.len(),
            results.cells,
            results
                .shard
                .map_or(String::new(), |[k, n]| format!(" (shard {k}/{n})"))
        );
        w!(
            o,
            "outcome             {} ok, {} aborted (let go and stood up), {} fell, {} not played",
            count("ok"),
            count("aborted"),
            count("fell"),
            count("error")
        );
        w!(
            o,
            "contract            {accepted} plays of accepted plans, {accepted_fell} of them fell"
        );
        if let Some((wall, jobs)) = timing {
            w!(
                o,
                "wall clock          {wall:.1} s on {jobs} threads ({:.2} plays/s)",
                results.rows.len() as f64 / wall.max(1e-9)
            );
        }
        for f in &files {
            w!(o, "wrote               {}", f.display());
        }
        emit(&o)?;
    }
    Ok(Outcome::Success)
}

fn progress(n: u64, json: bool) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    (!json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(n);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} sweeping [{bar:40}] {pos}/{len} plays, ETA {eta} ({elapsed} wall)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        b
    })
}
