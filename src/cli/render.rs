//! `wbc render`: pictures of a logged `wbc play` run, re-rendered from its logged states
//! (no re-simulation); and the recording options `wbc play` shares.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use wbc_compiler::mcap_io;
use wbc_compiler::task::TaskSpec;
use wbc_player::sim::record::{RecordOptions, Recorder};
use wbc_player::sim::render::{PictureOptions, View, default_times, prepare_model};
use wbc_player::sim::scene::{self, ObjectMass, Scene};

use super::{Outcome, emit, emit_json};

/// Recording options (shared by `wbc play` and `wbc render`).
#[derive(clap::Args, Debug, Clone)]
pub struct RecordArgs {
    /// Frames per second of the video.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub fps: f64,
    /// Picture size, WIDTHxHEIGHT [px].
    #[arg(long, default_value = "640x480")]
    pub size: String,
    /// Camera: side (from the robot's right, as the thesis's photos) or front.
    #[arg(long, default_value = "side")]
    pub view: String,
    /// Also write a storyboard: frames side by side with their times (thesis Fig. 16).
    #[arg(long, value_name = "OUT.png")]
    pub storyboard: Option<PathBuf>,
    /// The storyboard's times [s], comma-separated [default: the start, the contact, the
    /// motion's start and the release's end, from the plan's phases].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub storyboard_times: Option<Vec<f64>>,
}

impl RecordArgs {
    /// The options, with `output` the video (folder, .gif, .mp4) or none.
    pub fn options(&self, output: Option<PathBuf>) -> Result<RecordOptions> {
        let (w, h) = self
            .size
            .split_once(['x', 'X'])
            .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
            .with_context(|| {
                format!(
                    "--size = {}: give WIDTHxHEIGHT in pixels, e.g. 640x480",
                    self.size
                )
            })?;
        let view = View::from_name(&self.view)
            .with_context(|| format!("--view '{}' is not one of: side, front", self.view))?;
        Ok(RecordOptions {
            output,
            storyboard: self.storyboard.clone(),
            storyboard_times: self.storyboard_times.clone(),
            fps: self.fps,
            picture: PictureOptions {
                width: w,
                height: h,
                view,
                from_left: false,
            },
        })
    }
}

/// `wbc render` arguments.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// A log written by `wbc play --log`.
    pub log: PathBuf,
    /// The video: a folder of PNG frames, a .gif, or a .mp4 (needs ffmpeg).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub record: RecordArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: RenderArgs) -> Result<Outcome> {
    if args.output.is_none() && args.record.storyboard.is_none() {
        bail!("nothing to render: give -o OUT (frames, .gif, .mp4) and/or --storyboard OUT.png");
    }
    let mut opts = args.record.options(args.output.clone())?;
    opts.check()?;
    let c = mcap_io::read(&args.log)?;
    let meta = c.metadata.get("wbc.play").with_context(|| {
        format!(
            "{}: no wbc.play metadata: not a log from `wbc play --log`",
            args.log.display()
        )
    })?;
    let states = c.messages("/play/state");
    if states.is_empty() {
        bail!(
            "{}: no /play/state channel (logs from before wbc render carry no states; play the plan again with --log)",
            args.log.display()
        );
    }
    let spec = TaskSpec::from_toml(
        meta.get("task_source").map_or("", String::as_str),
        "the log's task_source",
    )?;
    let scene_name = meta.get("play_scene").map_or("", String::as_str);
    let scene = Scene::from_name(scene_name)?;
    let mass = match meta.get("play_object_mass_kg").map(String::as_str) {
        Some("inf") => Some(ObjectMass::Fixed),
        Some(m) => m.parse().ok().map(ObjectMass::Kg),
        None => None,
    };
    let mut setup = scene::prepare(&spec, scene, mass, None)?;
    opts.picture.from_left = setup.camera_from_left(&spec);
    prepare_model(&mut setup.model, &opts.picture)?;
    let model = &setup.model;
    let mut data = model.make_data();
    let key = scene::key_id(model, &spec.initial_key)?;
    scene::reset(&mut data, key, &spec.initial_key, setup.object.as_ref())?;
    let phases: Vec<(String, f64, f64)> = serde_json::from_str::<
        Vec<wbc_compiler::trajectory::Phase>,
    >(meta.get("phases").map_or("[]", String::as_str))
    .unwrap_or_default()
    .into_iter()
    .map(|p| (p.name, p.start, p.end))
    .collect();
    let duration = states.last().map_or(0.0, |(t, _)| *t as f64 * 1e-9);
    let mut rec = Recorder::new(model, &opts, default_times(&phases, duration))?;
    let nq = model.ffi().nq as usize;
    rec.capture(0.0, &mut data)?;
    for (ns, v) in states {
        let q = v["qpos"].as_array().context("/play/state: qpos")?;
        if q.len() != nq {
            bail!(
                "{}: /play/state has {} positions, the scene {nq}: the log is from another model",
                args.log.display(),
                q.len()
            );
        }
        for (dst, src) in data.qpos_mut().iter_mut().zip(q) {
            *dst = src
                .as_f64()
                .context("/play/state: a position is not a number")?;
        }
        data.forward();
        rec.capture(*ns as f64 * 1e-9, &mut data)?;
    }
    let report = rec.finish()?;
    if args.json {
        emit_json(&report)?;
    } else {
        let mut o = String::new();
        if let Some(v) = &report.video {
            w!(
                o,
                "video       {v} ({} frames at {} frames/s)",
                report.frames,
                opts.fps
            );
        }
        if let Some(s) = &report.storyboard {
            let times: Vec<String> = report
                .storyboard_times_s
                .iter()
                .map(|t| format!("{t:.1} s"))
                .collect();
            w!(o, "storyboard  {s} ({})", times.join(", "));
        }
        w!(o, "rendered in {:.2} s", report.wall_s);
        emit(&o)?;
    }
    Ok(Outcome::Success)
}
