//! Pictures of HRP-4, rendered offscreen through EGL (Mesa's llvmpipe on a CPU-only machine).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{repo, wbc};

use mujoco_rs::prelude::MjtObjBase;
use wbc_player::sim::{load, render};

fn scratch(name: &str) -> PathBuf {
    common::scratch("render", name)
}

fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// HRP-4 standing, from the side: the robot's silhouette (what changes when the robot is
/// taken out of the scene) covers a plausible share of the picture, and the floor is there.
#[test]
fn a_frame_of_hrp4_standing_shows_the_robot_and_the_floor() {
    let mut model = load::load_bundled(wbc_model::assets::SCENE_FLOOR).unwrap();
    let opts = render::PictureOptions::default();
    render::prepare_model(&mut model, &opts).unwrap();
    let mut data = model.make_data();
    let key = model
        .name_to_id(MjtObjBase::mjOBJ_KEY, "half_sitting")
        .unwrap();
    data.reset_keyframe(key).unwrap();
    data.forward();
    let mut r = render::FrameRenderer::new(&model, &opts).unwrap();
    let with = r.frame(&mut data).unwrap().to_vec();
    data.qpos_mut()[0] = 500.0; // the robot far away, out of the picture
    data.forward();
    let without = r.frame(&mut data).unwrap().to_vec();
    let n = (opts.width * opts.height) as usize;
    assert_eq!(with.len(), 3 * n);
    let changed = with
        .chunks(3)
        .zip(without.chunks(3))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 24))
        .count();
    let share = changed as f64 / n as f64;
    assert!(
        (0.02..0.40).contains(&share),
        "robot and shadow cover {share:.3} of the frame"
    );
    // The floor: the bottom rows of the empty scene are a checkerboard, unlike the sky above.
    let row = |y: u32| &without[(y * opts.width * 3) as usize..((y + 1) * opts.width * 3) as usize];
    let spread = |px: &[u8]| {
        let lum: Vec<f64> = px
            .chunks(3)
            .map(|p| p.iter().map(|&c| c as f64).sum::<f64>())
            .collect();
        let mean = lum.iter().sum::<f64>() / lum.len() as f64;
        (lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64).sqrt()
    };
    let floor = row(opts.height - 40);
    let sky = row(10);
    assert!(spread(floor) > 5.0, "no checkerboard in the bottom rows");
    let mean = |px: &[u8]| px.iter().map(|&c| c as f64).sum::<f64>() / px.len() as f64;
    assert!(
        (mean(floor) - mean(sky)).abs() > 10.0,
        "floor and sky look alike"
    );
}

/// `wbc play --storyboard` of push_box_10kg: four panels (0, 2, 4, 6 s, as thesis Fig. 16);
/// `wbc render` makes the same storyboard and a folder of frames from the play's log.
#[test]
fn storyboard_of_push_box_10kg_has_four_panels() {
    let plan = scratch("push.mcap");
    common::compile_bundled("push_box_10kg", &plan, &[]);
    let (board, log) = (scratch("board.png"), scratch("log.mcap"));
    let o = wbc(&[
        "play",
        &plan.display().to_string(),
        "--storyboard",
        &board.display().to_string(),
        "--size",
        "160x120",
        "--log",
        &log.display().to_string(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        s["record"]["storyboard_times_s"],
        serde_json::json!([0.0, 2.0, 4.0, 6.0])
    );
    let (w, h, _) = read_png(&board);
    assert_eq!((w, h), (4 * 160 + 3 * 6, 120 + 30));

    let (board2, frames) = (scratch("board2.png"), scratch("frames"));
    let o = wbc(&[
        "render",
        &log.display().to_string(),
        "-o",
        &frames.display().to_string(),
        "--fps",
        "5",
        "--size",
        "160x120",
        "--storyboard",
        &board2.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (w2, h2, _) = read_png(&board2);
    assert_eq!((w2, h2), (w, h));
    let n = std::fs::read_dir(&frames).unwrap().count();
    assert_eq!(n, 36, "7 s at 5 frames/s, from t = 0");
    for p in [&plan, &board, &log, &board2] {
        let _ = std::fs::remove_file(p);
    }
    let _ = std::fs::remove_dir_all(frames);
}

/// Recording fails with one clear line, before anything runs, and leaves no file: when EGL
/// has no device, and when the output is unusable. Playing without recording still works.
#[test]
fn recording_without_egl_or_a_good_output_is_refused() {
    let plan = scratch("plan.mcap");
    let o = wbc(&[
        "compile",
        &repo("tasks/push_box_10kg.toml"),
        "-o",
        &plan.display().to_string(),
    ]);
    assert!(o.status.success());
    let p = plan.display().to_string();
    let gif = scratch("no-egl.gif");
    let o = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(["play", &p, "--record", &gif.display().to_string()])
        .env(
            "__EGL_VENDOR_LIBRARY_FILENAMES",
            "/nonexistent/egl_vendor.json",
        )
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("needs a usable EGL device"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!gif.exists());
    let o = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(["play", &p, "--json"])
        .env(
            "__EGL_VENDOR_LIBRARY_FILENAMES",
            "/nonexistent/egl_vendor.json",
        )
        .output()
        .unwrap();
    assert!(o.status.success(), "play without --record needs no EGL");
    // An output folder that is not empty.
    let dir = scratch("full");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("keep.txt"), "mine").unwrap();
    let o = wbc(&["play", &p, "--record", &dir.display().to_string()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is not an empty folder"), "{err}");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "the folder was touched"
    );
    // Sizes and rates out of range.
    for (args, want) in [
        (&["--size", "0x480"][..], "width = 0 px"),
        (&["--size", "big"][..], "--size = big"),
        (&["--fps", "-3"][..], "--fps = -3"),
        (&["--view", "top"][..], "--view 'top'"),
    ] {
        let mut all = vec!["play", &p, "--record"];
        let g = gif.display().to_string();
        all.push(&g);
        all.extend(args);
        let o = wbc(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: wanted '{want}' in {err}");
        assert!(!gif.exists());
    }
    let _ = std::fs::remove_dir_all(dir);
    let _ = std::fs::remove_file(plan);
}

/// push_box_10kg compiled and played with `--log` in `d`: the log, for `wbc render`.
fn played_log(d: &Path) -> PathBuf {
    let (plan, log) = (d.join("plan.mcap"), d.join("log.mcap"));
    common::compile_bundled("push_box_10kg", &plan, &[]);
    let o = wbc(&[
        "play",
        &plan.display().to_string(),
        "--log",
        &log.display().to_string(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    log
}

/// The ffmpeg the video tests run and hand to wbc: `$WBC_FFMPEG` (the Makefile points it at
/// `.tools/bin/ffmpeg`), else `.tools/bin/ffmpeg` when `make tools` fetched it, else `ffmpeg`
/// on the PATH.
fn ffmpeg() -> String {
    if let Some(p) = std::env::var("WBC_FFMPEG").ok().filter(|p| !p.is_empty()) {
        return p;
    }
    let fetched = common::repo_path(".tools/bin/ffmpeg");
    if fetched.is_file() {
        return fetched.display().to_string();
    }
    "ffmpeg".into()
}

/// `wbc ARGS…` with the tests' ffmpeg ([`ffmpeg`]) as `WBC_FFMPEG`.
fn wbc_video(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(args)
        .env("WBC_FFMPEG", ffmpeg())
        .output()
        .unwrap()
}

/// What ffmpeg finds in a video file's first video stream: the codec, the size [px], the
/// frames it decodes (raw RGB bytes over the frame's size) and the duration [s].
fn probe_video(path: &Path) -> (String, u64, u64, u64, f64) {
    let o = Command::new(ffmpeg())
        .args(["-hide_banner", "-i"])
        .arg(path)
        .args(["-map", "0:v:0", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .expect(
            "ffmpeg runs (`make tools` fetches one into .tools/bin; or apt-get install ffmpeg)",
        );
    let info = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{info}");
    let video = info
        .lines()
        .find_map(|l| l.split_once("Video: ").map(|(_, v)| v))
        .unwrap_or_else(|| panic!("no video stream in {info}"));
    let codec = video.split([' ', ',']).next().unwrap().to_string();
    let (w, h) = video
        .split([' ', ','])
        .find_map(|t| {
            let (w, h) = t.split_once('x')?;
            Some((w.parse::<u64>().ok()?, h.parse::<u64>().ok()?))
        })
        .unwrap_or_else(|| panic!("no size in {video}"));
    let hms = info
        .split_once("Duration: ")
        .and_then(|(_, d)| d.split(',').next())
        .unwrap_or_else(|| panic!("no duration in {info}"));
    let duration_s = hms
        .split(':')
        .map(|x| x.trim().parse::<f64>().unwrap())
        .fold(0.0, |acc, x| acc * 60.0 + x);
    let frame_bytes = w * h * 3;
    assert_eq!(o.stdout.len() as u64 % frame_bytes, 0, "{info}");
    (codec, w, h, o.stdout.len() as u64 / frame_bytes, duration_s)
}

/// Nothing but `keep` in `d`: no output and no temporary file was left.
fn assert_only(d: &Path, keep: &[&str]) {
    let mut names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = keep.iter().map(ToString::to_string).collect();
    want.sort();
    assert_eq!(names, want, "in {}", d.display());
}

/// `wbc render -o r.avi` writes an AVI video through ffmpeg (not a folder of PNGs named
/// r.avi); a name whose extension is none of the outputs is refused in one line that names
/// them, and so is a video when ffmpeg is missing; neither leaves a file.
#[test]
fn render_to_avi_makes_a_video_and_other_extensions_are_refused() {
    let d = common::scratch_dir("render", "avi");
    let log = played_log(&d).display().to_string();
    let avi = d.join("r.avi");
    let o = wbc_video(&[
        "render",
        &log,
        "-o",
        avi.to_str().unwrap(),
        "--fps",
        "5",
        "--size",
        "64x48",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(avi.is_file(), "r.avi is not a file");
    let (codec, w, h, frames, _) = probe_video(&avi);
    assert_eq!((codec.as_str(), w, h), ("mpeg4", 64, 48));
    assert_eq!(frames, 36, "7 s at 5 frames/s, from t = 0");
    std::fs::remove_file(&avi).unwrap();

    for (flag, name) in [("-o", "r.png"), ("-o", "r.wmv"), ("--record", "r.WMV")] {
        let out = d.join(name).display().to_string();
        let o = if flag == "-o" {
            wbc(&["render", &log, "-o", &out])
        } else {
            let plan = d.join("plan.mcap").display().to_string();
            wbc(&["play", &plan, "--record", &out])
        };
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        let ext = name.rsplit('.').next().unwrap().to_ascii_lowercase();
        for want in [
            format!("{flag} {out}: .{ext} is not an output wbc writes"),
            "a folder for PNG frames".into(),
            ".gif".into(),
            ".mp4".into(),
            ".avi".into(),
        ] {
            assert!(err.contains(&want), "wanted '{want}' in {err}");
        }
    }
    // Without ffmpeg on the PATH.
    let empty = d.join("bin");
    std::fs::create_dir(&empty).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(["render", &log, "-o", avi.to_str().unwrap()])
        .env("PATH", &empty)
        .env_remove("WBC_FFMPEG")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("writing .avi needs ffmpeg"), "{err}");
    assert!(err.contains("apt-get install ffmpeg"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    // WBC_FFMPEG naming a program that does not run is said so.
    let o = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(["render", &log, "-o", avi.to_str().unwrap()])
        .env("WBC_FFMPEG", empty.join("no-ffmpeg"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no-ffmpeg does not run"), "{err}");
    assert_only(&d, &["bin", "log.mcap", "plan.mcap"]);
    let _ = std::fs::remove_dir_all(&d);
}

/// `wbc play --record out.mp4`: an H.264 video that ffprobe reads, with the frames the play
/// reported, as long as the play at the chosen rate.
#[test]
fn play_records_an_mp4_video() {
    let d = common::scratch_dir("render", "mp4");
    let plan = d.join("plan.mcap");
    common::compile_bundled("push_box_10kg", &plan, &[]);
    let mp4 = d.join("out.mp4");
    let o = wbc_video(&[
        "play",
        &plan.display().to_string(),
        "--record",
        &mp4.display().to_string(),
        "--fps",
        "10",
        "--size",
        "96x72",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["record"]["frames"], 71, "7 s at 10 frames/s, from t = 0");
    let (codec, w, h, frames, duration_s) = probe_video(&mp4);
    assert_eq!((codec.as_str(), w, h), ("h264", 96, 72));
    assert_eq!(frames, 71);
    assert!(
        (duration_s - 7.1).abs() < 0.05,
        "71 frames at 10 frames/s last 7.1 s, not {duration_s} s"
    );
    assert_only(&d, &["out.mp4", "plan.mcap"]);
    let _ = std::fs::remove_dir_all(&d);
}
