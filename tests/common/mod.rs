//! Helpers shared by the integration tests that run the `wbc` binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `wbc` with `args` from the temporary folder (the binary must not depend on the
/// working directory).
pub fn wbc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(args)
        .current_dir(std::env::temp_dir())
        .output()
        .expect("wbc runs")
}

/// Runs `wbc` with `args` from the folder `dir`.
pub fn wbc_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("wbc runs")
}

/// Compiles the bundled `tasks/{task}.toml` into `out` with `wbc compile` (`extra`: more
/// arguments); panics with its error when it fails.
pub fn compile_bundled(task: &str, out: &Path, extra: &[&str]) {
    let task = repo(&format!("tasks/{task}.toml"));
    let mut args = vec!["compile", &task, "-o", out.to_str().expect("a UTF-8 path")];
    args.extend(extra);
    let o = wbc(&args);
    assert!(o.status.success(), "compile: {}", stderr(&o));
}

/// `wbc compile TASK -o OUT EXTRA…` that must refuse the task: exit code 2 and no plan
/// written. Returns what it printed on stderr.
pub fn compile_refused(task: &str, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["compile", task, "-o", out.to_str().expect("a UTF-8 path")];
    args.extend(extra);
    let o = wbc(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!out.exists(), "no plan is written");
    err
}

/// A path in the repository.
pub fn repo(p: &str) -> String {
    repo_path(p).display().to_string()
}

/// A path in the repository.
pub fn repo_path(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// What a run printed on standard error.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh, empty scratch folder for one test.
pub fn scratch_dir(prefix: &str, name: &str) -> PathBuf {
    let d = scratch(prefix, name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("a scratch folder");
    d
}

/// A scratch path for one test binary, unique to this process.
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("wbc-{prefix}-{}-{name}", std::process::id()))
}

/// A bundled task `tasks/{task}.toml` with each (from, to) edit made, written to `out`, its
/// model path made absolute (so that it compiles from anywhere). Panics when an edit's text is
/// not in the task.
pub fn task_variant(task: &str, edits: &[(&str, &str)], out: &Path) {
    let mut text = std::fs::read_to_string(repo_path(&format!("tasks/{task}.toml"))).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{task}: no '{from}'");
        text = text.replace(from, to);
    }
    let text = text.replace(
        "model = \"../models/hrp4.xml\"",
        &format!("model = {:?}", repo("models/hrp4.xml")),
    );
    std::fs::write(out, text).expect("the task variant is written");
}

/// `tasks/{task}.toml` with `edits` (see [`task_variant`]), compiled by the real
/// `wbc compile` into a scratch file of test binary `prefix` named after `name`.
pub fn compile_variant(prefix: &str, task: &str, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let toml = scratch(prefix, &format!("{name}.toml"));
    task_variant(task, edits, &toml);
    let out = scratch(prefix, &format!("{name}.mcap"));
    let o = wbc(&[
        "compile",
        toml.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "compile {name}: {}", stderr(&o));
    let _ = std::fs::remove_file(toml);
    out
}
