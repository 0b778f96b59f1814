//! Where recorded frames go, chosen by the output's name: a folder of PNG frames, an animated
//! GIF (`.gif`), or a video through `ffmpeg` when it is installed (`.mp4`, `.mkv`, `.mov`,
//! `.webm`, `.avi`); any other extension is refused. Outputs are written under a temporary
//! name and renamed when complete: a failed recording leaves nothing.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use wbc_compiler::format::atomic::{NamedTempFile, TempDir, temp_dir_beside, temp_file_beside};

use super::render::{Image, RenderError, png_bytes};

/// Recording settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Frames (folder, .gif, or a video through ffmpeg: [`OUTPUTS`]); `None`: no video.
    pub output: Option<PathBuf>,
    /// A storyboard PNG; `None`: none.
    pub storyboard: Option<PathBuf>,
    /// The storyboard's times [s]; `None`: spread over the phases
    /// ([`super::render::default_times`]).
    pub storyboard_times: Option<Vec<f64>>,
    /// Frames per second of the video.
    pub fps: f64,
    /// Picture size and camera.
    pub picture: super::render::PictureOptions,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self {
            output: None,
            storyboard: None,
            storyboard_times: None,
            fps: 30.0,
            picture: super::render::PictureOptions::default(),
        }
    }
}

/// Largest video frame rate accepted [frames/s].
pub const MAX_FPS: f64 = 120.0;

impl RecordOptions {
    /// Checks the options' ranges.
    pub fn check(&self) -> Result<(), RenderError> {
        if !(self.fps > 0.0 && self.fps <= MAX_FPS) {
            return Err(RenderError::OutOfRange {
                field: "--fps",
                value: wbc_model::number::short(self.fps),
                allowed: "(0, 120] frames/s",
            });
        }
        if let Some(t) = &self.storyboard_times
            && (t.is_empty() || t.len() > 12 || t.iter().any(|x| !(x.is_finite() && *x >= 0.0)))
        {
            return Err(RenderError::OutOfRange {
                field: "--storyboard-times",
                value: format!("{t:?}"),
                allowed: "1 to 12 times ≥ 0 s",
            });
        }
        Ok(())
    }
}

/// A video file that ffmpeg writes: the name's extension, ffmpeg's muxer, and the encoder's
/// options (none: the container's default encoder, H.264 for .mp4, .mkv and .mov).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FfmpegVideo {
    /// The extension, lower case, without the dot.
    pub ext: &'static str,
    muxer: &'static str,
    encoder: &'static [&'static str],
}

/// The videos written through ffmpeg.
const FFMPEG_VIDEOS: [FfmpegVideo; 5] = [
    FfmpegVideo {
        ext: "mp4",
        muxer: "mp4",
        encoder: &[],
    },
    FfmpegVideo {
        ext: "mkv",
        muxer: "matroska",
        encoder: &[],
    },
    FfmpegVideo {
        ext: "mov",
        muxer: "mov",
        encoder: &[],
    },
    FfmpegVideo {
        ext: "webm",
        muxer: "webm",
        encoder: &["-c:v", "libvpx-vp9", "-crf", "32", "-b:v", "0"],
    },
    FfmpegVideo {
        ext: "avi",
        muxer: "avi",
        encoder: &["-c:v", "mpeg4", "-q:v", "3"],
    },
];

/// What a recording's output can be, for messages.
pub const OUTPUTS: &str = "a folder for PNG frames (a name without an extension), a .gif, or a \
                           video through ffmpeg: .mp4, .mkv, .mov, .webm or .avi";

/// What an output's name asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// A folder of PNG frames: a name without an extension, one ending in `/`, or a folder
    /// that exists.
    Frames,
    /// An animated GIF.
    Gif,
    /// A video written by ffmpeg.
    Video(FfmpegVideo),
}

impl OutputKind {
    /// The output `path` names; `Err` holds an extension that is none of [`OUTPUTS`].
    pub fn of(path: &Path) -> Result<Self, String> {
        let folder = path.is_dir() || path.as_os_str().to_string_lossy().ends_with('/');
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            _ if folder => Ok(Self::Frames),
            None => Ok(Self::Frames),
            Some("gif") => Ok(Self::Gif),
            Some(e) => FFMPEG_VIDEOS
                .iter()
                .find(|v| v.ext == e)
                .map(|v| Self::Video(*v))
                .ok_or_else(|| e.to_string()),
        }
    }
}

/// Why an output's name was refused: its extension and what is written instead.
pub fn unknown_output(ext: &str) -> String {
    format!(".{ext} is not an output wbc writes; give {OUTPUTS}")
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> RenderError {
    RenderError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

enum Kind {
    /// PNG frames in a temporary folder.
    Frames { dir: TempDir, n: usize },
    /// An encoder writing into a temporary file.
    Gif(Box<gif::Encoder<std::fs::File>>, NamedTempFile),
    /// ffmpeg writing into a temporary file.
    Ffmpeg(Child, NamedTempFile),
}

/// A video being written. Dropped unfinished, it leaves nothing behind.
pub struct VideoSink {
    path: PathBuf,
    kind: Option<Kind>,
    delay_cs: u16,
    frames: usize,
}

/// The environment variable naming the ffmpeg program to run (an absolute path, say
/// `.tools/bin/ffmpeg`, which `make tools` fetches and the Makefile sets); unset or empty,
/// `ffmpeg` is looked up on `PATH`.
pub const FFMPEG_VAR: &str = "WBC_FFMPEG";

/// The ffmpeg program: `$WBC_FFMPEG` when set, else `ffmpeg` from `PATH`.
pub fn ffmpeg_program() -> std::ffi::OsString {
    std::env::var_os(FFMPEG_VAR)
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "ffmpeg".into())
}

/// Whether `program` can be run as ffmpeg.
fn have_ffmpeg(program: &std::ffi::OsStr) -> bool {
    Command::new(program)
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// ffmpeg reading raw RGB frames on its standard input and writing `video` into a temporary
/// file beside `path`.
fn spawn_ffmpeg(
    path: &Path,
    video: FfmpegVideo,
    width: u32,
    height: u32,
    fps: f64,
) -> Result<Kind, RenderError> {
    let program = ffmpeg_program();
    if !have_ffmpeg(&program) {
        let found = match std::env::var_os(FFMPEG_VAR).filter(|p| !p.is_empty()) {
            Some(p) => format!("{FFMPEG_VAR}={} does not run", p.to_string_lossy()),
            None => format!("none on PATH and {FFMPEG_VAR} unset"),
        };
        return Err(write_err(
            path,
            format!(
                "writing .{} needs ffmpeg ({found}): apt-get install ffmpeg, or `make tools` \
                 and {FFMPEG_VAR}=$PWD/.tools/bin/ffmpeg; or record to .gif or a folder of \
                 PNG frames instead",
                video.ext
            ),
        ));
    }
    let tmp = temp_file_beside(path).map_err(|e| write_err(path, e))?;
    let child = Command::new(&program)
        .args(["-loglevel", "error", "-y"])
        .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
        .args(["-s", &format!("{width}x{height}"), "-r", &format!("{fps}")])
        .args(["-i", "-"])
        .args(video.encoder)
        // 4:2:0 chroma needs even sides: an odd one gets a copy of its last row or column.
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
        ])
        .args(["-f", video.muxer])
        .arg(tmp.path())
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .map_err(|e| write_err(path, format!("starting ffmpeg: {e}")))?;
    Ok(Kind::Ffmpeg(child, tmp))
}

impl VideoSink {
    /// Opens `path` for `width` × `height` frames at `fps`: a folder of PNG frames (which must
    /// not exist yet or be empty), a `.gif` or a video through ffmpeg ([`OutputKind::of`]).
    pub fn open(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, RenderError> {
        let kind = OutputKind::of(path).map_err(|ext| write_err(path, unknown_output(&ext)))?;
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
            && !parent.is_dir()
        {
            return Err(write_err(path, "its folder does not exist"));
        }
        let kind = match kind {
            OutputKind::Gif => {
                let tmp = temp_file_beside(path).map_err(|e| write_err(path, e))?;
                let f = tmp.reopen().map_err(|e| write_err(path, e))?;
                let w = u16::try_from(width).map_err(|e| write_err(path, e))?;
                let h = u16::try_from(height).map_err(|e| write_err(path, e))?;
                let mut enc = gif::Encoder::new(f, w, h, &[]).map_err(|e| write_err(path, e))?;
                enc.set_repeat(gif::Repeat::Infinite)
                    .map_err(|e| write_err(path, e))?;
                Kind::Gif(Box::new(enc), tmp)
            }
            OutputKind::Video(video) => spawn_ffmpeg(path, video, width, height, fps)?,
            OutputKind::Frames => {
                if path.exists() && std::fs::read_dir(path).map_or(true, |mut d| d.next().is_some())
                {
                    return Err(write_err(
                        path,
                        "exists and is not an empty folder (frames go to a new folder; name a \
                         .gif or .mp4 file for a video)",
                    ));
                }
                Kind::Frames {
                    dir: temp_dir_beside(path).map_err(|e| write_err(path, e))?,
                    n: 0,
                }
            }
        };
        Ok(Self {
            path: path.to_path_buf(),
            kind: Some(kind),
            delay_cs: (100.0 / fps).round().clamp(1.0, 65535.0) as u16,
            frames: 0,
        })
    }

    /// Appends one frame (RGB, rows top to bottom).
    pub fn push(&mut self, img: &Image) -> Result<(), RenderError> {
        let path = self.path.clone();
        match self.kind.as_mut() {
            Some(Kind::Frames { dir, n }) => {
                let f = dir.path().join(format!("frame_{n:05}.png"));
                std::fs::write(&f, png_bytes(img, false)?).map_err(|e| write_err(&path, e))?;
                *n += 1;
            }
            Some(Kind::Gif(enc, _)) => {
                let mut frame =
                    gif::Frame::from_rgb_speed(img.width as u16, img.height as u16, &img.rgb, 20);
                frame.delay = self.delay_cs;
                enc.write_frame(&frame).map_err(|e| write_err(&path, e))?;
            }
            Some(Kind::Ffmpeg(child, _)) => {
                let stdin = child
                    .stdin
                    .as_mut()
                    .ok_or_else(|| write_err(&path, "ffmpeg's input closed"))?;
                stdin
                    .write_all(&img.rgb)
                    .map_err(|e| write_err(&path, format!("ffmpeg: {e}")))?;
            }
            None => return Err(write_err(&path, "already finished")),
        }
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Completes the output and moves it to its name.
    pub fn finish(mut self) -> Result<PathBuf, RenderError> {
        let path = self.path.clone();
        let err = |e: std::io::Error| write_err(&path, e);
        match self.kind.take() {
            Some(Kind::Gif(enc, tmp)) => {
                let f = enc.into_inner().map_err(|e| write_err(&path, e))?;
                f.sync_all().map_err(err)?;
                tmp.persist(&path).map_err(|e| err(e.error))?;
            }
            Some(Kind::Ffmpeg(mut child, tmp)) => {
                drop(child.stdin.take());
                let s = child.wait().map_err(err)?;
                if !s.success() {
                    return Err(write_err(&path, format!("ffmpeg failed ({s})")));
                }
                tmp.persist(&path).map_err(|e| err(e.error))?;
            }
            Some(Kind::Frames { dir, .. }) => {
                if path.is_dir() {
                    // An empty folder given as the output: the frames replace it.
                    std::fs::remove_dir(&path).map_err(err)?;
                }
                std::fs::rename(dir.path(), &path).map_err(err)?;
                // Renamed: nothing is left to clean up.
                let _ = dir.keep();
            }
            None => return Err(write_err(&path, "already finished")),
        }
        Ok(path)
    }
}

impl Drop for VideoSink {
    fn drop(&mut self) {
        // Not finished: the temporary file or folder goes with its handle; ffmpeg is stopped.
        if let Some(Kind::Ffmpeg(mut child, _)) = self.kind.take() {
            drop(child.stdin.take());
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Writes `img` as a PNG at `path`, atomically.
pub fn write_png(path: &Path, img: &Image) -> Result<(), RenderError> {
    let bytes = png_bytes(img, true)?;
    wbc_compiler::format::write_atomic(path, &bytes).map_err(|e| write_err(path, e))
}

/// What a recording produced.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct RecordReport {
    /// Video frames written.
    pub frames: usize,
    /// The video (folder, .gif, or a video through ffmpeg).
    pub video: Option<String>,
    /// The storyboard PNG.
    pub storyboard: Option<String>,
    /// The storyboard's times [s].
    pub storyboard_times_s: Vec<f64>,
    /// Wall-clock time spent rendering and encoding [s].
    pub wall_s: f64,
}

/// Renders a run as it goes: video frames at the chosen rate and the storyboard's frames.
pub struct Recorder {
    renderer: super::render::FrameRenderer,
    video: Option<VideoSink>,
    period: f64,
    next_frame: f64,
    board_path: Option<PathBuf>,
    board_times: Vec<f64>,
    board: Vec<(f64, Image)>,
    wall: std::time::Duration,
}

impl Recorder {
    /// A recorder for `model` (prepared with [`super::render::prepare_model`]); `times` are the
    /// default storyboard times. Fails at once, before anything runs, when there is no usable
    /// EGL device or an output cannot be opened.
    pub fn new(
        model: &mujoco_rs::prelude::MjModel,
        opts: &RecordOptions,
        default_times: Vec<f64>,
    ) -> Result<Self, RenderError> {
        opts.check()?;
        let renderer = super::render::FrameRenderer::new(model, &opts.picture)?;
        let (w, h) = renderer.size();
        let video = match &opts.output {
            Some(p) => Some(VideoSink::open(p, w, h, opts.fps)?),
            None => None,
        };
        let mut board_times = opts.storyboard_times.clone().unwrap_or(default_times);
        board_times.sort_by(f64::total_cmp);
        Ok(Self {
            renderer,
            video,
            period: 1.0 / opts.fps,
            next_frame: 0.0,
            board_path: opts.storyboard.clone(),
            board_times,
            board: Vec::new(),
            wall: std::time::Duration::ZERO,
        })
    }

    /// Offers the state at time `t` [s]: renders it when a video frame or a storyboard frame
    /// is due.
    pub fn capture<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &mut self,
        t: f64,
        data: &mut mujoco_rs::prelude::MjData<M>,
    ) -> Result<(), RenderError> {
        let eps = 1e-9;
        let frame_due = self.video.is_some() && t + eps >= self.next_frame;
        let k = self.board.len();
        let board_due = self.board_path.is_some()
            && k < self.board_times.len()
            && t + eps >= self.board_times[k];
        if !(frame_due || board_due) {
            return Ok(());
        }
        let start = std::time::Instant::now();
        let (width, height) = self.renderer.size();
        let img = Image {
            width,
            height,
            rgb: self.renderer.frame(data)?.to_vec(),
        };
        if frame_due && let Some(v) = self.video.as_mut() {
            v.push(&img)?;
            while self.next_frame <= t + eps {
                self.next_frame += self.period;
            }
        }
        if board_due {
            // Every storyboard time this state stands for (times closer than a cycle).
            while self.board.len() < self.board_times.len()
                && t + eps >= self.board_times[self.board.len()]
            {
                self.board
                    .push((self.board_times[self.board.len()], img.clone()));
            }
        }
        self.wall += start.elapsed();
        Ok(())
    }

    /// Writes the storyboard and completes the video.
    pub fn finish(self) -> Result<RecordReport, RenderError> {
        let start = std::time::Instant::now();
        let mut report = RecordReport {
            storyboard_times_s: self.board.iter().map(|b| b.0).collect(),
            ..RecordReport::default()
        };
        if let Some(p) = &self.board_path {
            if self.board.is_empty() {
                return Err(write_err(p, "no storyboard time lies within the run"));
            }
            write_png(p, &super::render::storyboard(&self.board))?;
            report.storyboard = Some(p.display().to_string());
        }
        if let Some(v) = self.video {
            report.frames = v.frames();
            report.video = Some(v.finish()?.display().to_string());
        }
        report.wall_s = (self.wall + start.elapsed()).as_secs_f64();
        Ok(report)
    }
}
