//! `wbc render`: pictures of a logged `wbc play` run, re-rendered from its logged states
//! (no re-simulation); and the recording options `wbc play` shares.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use wbc_compiler::format::PlayLog;
use wbc_compiler::format::log::PlayedMass;
use wbc_player::sim::record::{RecordOptions, Recorder};
use wbc_player::sim::render::{PictureOptions, default_times, prepare_model};
use wbc_player::sim::scene::{self, ObjectMass, Scene};

use super::args::{self, Size, ViewArg};
use super::{Outcome, emit, emit_json};

/// Recording options (shared by `wbc play` and `wbc render`).
#[derive(clap::Args, Debug, Clone)]
pub struct RecordArgs {
    /// Frames per second of the video, in (0, 120].
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true,
          value_parser = args::real("--fps", |f| f > 0.0 && f <= wbc_player::sim::record::MAX_FPS, "(0, 120] frames/s"))]
    pub fps: f64,
    /// Picture size, WIDTHxHEIGHT [px], each in [16, 1920].
    #[arg(long, default_value = "640x480", allow_hyphen_values = true, value_parser = args::size)]
    pub size: Size,
    /// Camera: side (from the robot's right, as the thesis's photos) or front.
    #[arg(long, value_enum, default_value_t = ViewArg::Side)]
    pub view: ViewArg,
    /// Also write a storyboard: frames side by side with their times (thesis Fig. 16).
    #[arg(long, value_name = "OUT.png")]
    pub storyboard: Option<PathBuf>,
    /// The storyboard's times [s], comma-separated [default: the start, the contact, the
    /// motion's start and the release's end, from the plan's phases].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub storyboard_times: Option<Vec<f64>>,
}

impl RecordArgs {
    /// The options, with `output` the video (folder, .gif, a video through ffmpeg) or none.
    pub fn options(&self, output: Option<PathBuf>) -> RecordOptions {
        RecordOptions {
            output,
            storyboard: self.storyboard.clone(),
            storyboard_times: self.storyboard_times.clone(),
            fps: self.fps,
            picture: PictureOptions {
                width: self.size.width,
                height: self.size.height,
                view: self.view.into(),
                from_left: false,
                follow: false,
            },
        }
    }
}

/// `wbc render` arguments.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// A log written by `wbc play --log`.
    pub log: PathBuf,
    /// The video: a folder of PNG frames (a name without an extension), a .gif, or a video
    /// through ffmpeg (.mp4, .mkv, .mov, .webm, .avi).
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
        bail!(
            "nothing to render: give -o OUT (a folder for frames, .gif, .mp4, …) and/or \
             --storyboard OUT.png"
        );
    }
    if let Some(out) = &args.output {
        args::video_output("-o", out)?;
    }
    let mut opts = args.record.options(args.output.clone());
    opts.check()?;
    let log = PlayLog::read(&args.log)?;
    if log.state.is_empty() {
        bail!(
            "{}: no /play/state channel (logs from before wbc render carry no states; play the plan again with --log)",
            args.log.display()
        );
    }
    let meta = &log.metadata;
    let context = || format!("{}: the log's plan", args.log.display());
    let (mut setup, initial_key) = if meta.plan.task_kind.is_steps() {
        let key = meta
            .plan
            .task_kind
            .steps_initial_key(&meta.plan.task_source, &meta.plan.task_name)
            .with_context(context)?;
        (scene::prepare_floor()?, key)
    } else {
        let spec = meta.plan.spec().with_context(context)?;
        let scene = Scene::from_name(&meta.play.scene)?;
        let mass = match meta.play.object_mass_kg {
            PlayedMass::Fixed => ObjectMass::Fixed,
            PlayedMass::Kg(m) => ObjectMass::Kg(m),
        };
        let setup = scene::prepare(spec, scene, Some(mass), None)?;
        opts.picture.from_left = setup.camera_from_left(spec);
        (setup, spec.initial_key.clone())
    };
    prepare_model(&mut setup.model, &opts.picture)?;
    let model = &setup.model;
    let mut data = model.make_data();
    let key = scene::key_id(model, &initial_key)?;
    scene::reset(&mut data, key, &initial_key, setup.object.as_ref())?;
    let phases: Vec<(String, f64, f64)> = meta
        .plan
        .phases
        .iter()
        .map(|p| (p.name.clone(), p.start, p.end))
        .collect();
    let duration = log.state.last().map_or(0.0, |(t, _)| *t);
    let mut rec = Recorder::new(model, &opts, default_times(&phases, duration))?;
    let nq = model.ffi().nq as usize;
    rec.capture(0.0, &mut data)?;
    for (t, state) in &log.state {
        if state.qpos.len() != nq {
            bail!(
                "{}: /play/state has {} positions, the scene {nq}: the log is from another model",
                args.log.display(),
                state.qpos.len()
            );
        }
        data.qpos_mut().copy_from_slice(&state.qpos);
        data.forward();
        rec.capture(*t, &mut data)?;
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
