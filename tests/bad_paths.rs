//! Bad paths are refused at once (issue 35): a device, a FIFO, a directory or a file over its
//! kind's cap, given to any command that reads a file, is exit 2 and one line naming the path
//! and the limit, never an endless read. A watchdog kills a command that hangs, so a
//! regression fails here instead of blocking the test run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{repo, stderr};

/// Longer than any refusal takes (they take milliseconds), shorter than a hung CI job.
const WATCHDOG: Duration = Duration::from_secs(30);

/// Runs `wbc args` from `dir`, killing it if it runs past [`WATCHDOG`].
fn wbc_watched(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("wbc runs");
    let t0 = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if t0.elapsed() > WATCHDOG {
            let _ = child.kill();
            let _ = child.wait();
            panic!("wbc {args:?} still ran after {WATCHDOG:?}: it reads without end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

/// Exit 2, one line, naming `path` and each of `needles`.
fn assert_refused(o: &Output, args: &[&str], path: &str, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{args:?}: exit code; stderr: {err}"
    );
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line: {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(err.contains(path), "{args:?}: names {path}: {err}");
    for n in needles {
        assert!(
            err.contains(n),
            "{args:?}: stderr should contain {n:?}: {err}"
        );
    }
}

/// A scratch folder for one test, removed when dropped.
struct Scratch(PathBuf);
impl Scratch {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("wbc-badpath-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
    fn join(&self, name: &str) -> String {
        self.0.join(name).display().to_string()
    }
    /// A sparse file of `len` bytes (no disk used).
    fn sized(&self, name: &str, len: u64) -> String {
        let f = std::fs::File::create(self.0.join(name)).unwrap();
        f.set_len(len).unwrap();
        self.join(name)
    }
}
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Every command that reads a plan or log, given a character device that never ends.
#[test]
fn every_reader_refuses_a_device() {
    let s = Scratch::new("device");
    let (dev, out) = ("/dev/zero", s.join("out"));
    let cases: Vec<Vec<&str>> = vec![
        vec!["compile", dev, "-o", &out],
        vec!["play", dev],
        vec!["check", dev],
        vec!["inspect", dev],
        vec!["diff", dev, dev],
        vec!["plot", dev, "-o", &out],
        vec!["render", dev, "-o", &out],
        vec!["probe", "--template", dev, "-o", &out],
        vec!["sweep", dev, "-o", &out],
        vec!["model", "info", dev],
    ];
    for args in &cases {
        let o = wbc_watched(&s.0, args);
        assert_refused(&o, args, dev, &["a character device, not a regular file"]);
    }
    assert!(!Path::new(&out).exists(), "nothing written");
}

/// A FIFO would block an open for reading until a writer comes: refused before it is opened.
#[test]
fn a_fifo_is_refused_without_blocking() {
    let s = Scratch::new("fifo");
    let fifo = s.join("plan.mcap");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let out = s.join("out.svg");
    for args in [
        vec!["compile", &fifo, "-o", &out],
        vec!["inspect", &fifo],
        vec!["play", &fifo],
        vec!["plot", &fifo, "-o", &out],
    ] {
        let o = wbc_watched(&s.0, &args);
        assert_refused(&o, &args, &fifo, &["a FIFO"]);
    }
}

/// Each kind of file has its cap, named in the message: a task 1 MiB, a model 64 MiB.
#[test]
fn files_over_their_cap_are_refused_naming_it() {
    let s = Scratch::new("caps");
    let out = s.join("out.mcap");
    let big_task = s.sized("big.toml", (1 << 20) + 1);
    for args in [
        vec!["compile", &big_task, "-o", &out],
        vec!["probe", "--template", &big_task, "-o", &out],
    ] {
        let o = wbc_watched(&s.0, &args);
        assert_refused(
            &o,
            &args,
            &big_task,
            &["1048577 B", "over the 1 MiB", "task file"],
        );
    }
    let big_spec = s.sized("big_sweep.toml", (1 << 20) + 1);
    let args = ["sweep", &big_spec, "-o", &out];
    let o = wbc_watched(&s.0, &args);
    assert_refused(&o, &args, &big_spec, &["over the 1 MiB", "sweep spec"]);

    let big_model = s.sized("big.xml", (64 << 20) + 1);
    let args = ["model", "info", &big_model];
    let o = wbc_watched(&s.0, &args);
    assert_refused(&o, &args, &big_model, &["over the 64 MiB", "model file"]);
    assert!(!Path::new(&out).exists(), "nothing written");
}

/// A task whose `model` is a device, or a model over its cap: refused as the model, not read.
#[test]
fn a_task_naming_a_bad_model_is_refused() {
    let s = Scratch::new("model");
    let task = std::fs::read_to_string(repo("tasks/push_box_10kg.toml")).unwrap();
    let big_model = s.sized("big.xml", (64 << 20) + 1);
    for (name, model, needle) in [
        ("dev.toml", "/dev/zero", "a character device"),
        ("big.toml", big_model.as_str(), "over the 64 MiB"),
    ] {
        let text = with_model(&task, model);
        std::fs::write(s.0.join(name), text).unwrap();
        let (path, out) = (s.join(name), s.join("out.mcap"));
        let args = ["compile", path.as_str(), "-o", out.as_str()];
        let o = wbc_watched(&s.0, &args);
        assert_refused(&o, &args, model, &[needle]);
        assert!(!Path::new(&out).exists(), "nothing written");
    }
}

/// The bundled task with `model = "{model}"` (replacing its own line, or added at the top).
fn with_model(task: &str, model: &str) -> String {
    let line = format!("model = \"{model}\"");
    let mut replaced = false;
    let mut lines: Vec<String> = task
        .lines()
        .map(|l| {
            if !replaced && l.trim_start().starts_with("model") && l.contains('=') {
                replaced = true;
                line.clone()
            } else {
                l.to_string()
            }
        })
        .collect();
    if !replaced {
        // Before the first table, so the key belongs to the task's top level.
        let at = lines.iter().position(|l| l.starts_with('[')).unwrap_or(0);
        lines.insert(at, line);
    }
    lines.join("\n") + "\n"
}
