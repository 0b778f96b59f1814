//! The guide's shell examples stay true: every code block fenced as ```` ```sh runnable ```` in
//! README.md and docs/**/*.md runs here, and a block that fails fails the test with its file,
//! its line, the block and what it printed on stderr.
//!
//! How a block runs:
//! - `bash -euo pipefail -c BLOCK`, from the repository root, so that paths such as
//!   `tasks/push_box_10kg.toml` resolve;
//! - with the directory of the `wbc` under test first on `PATH`: examples say `wbc …`, never
//!   `./target/release/wbc` (a runnable block that does is refused);
//! - with `OUT` set to a fresh, empty folder of its own: examples write what they make into
//!   `$OUT` and nowhere else. The folder is removed when the block passes and kept (its path
//!   printed) when it fails. To paste an example into a shell, set `OUT` first
//!   (`export OUT=target/examples; mkdir -p "$OUT"`);
//! - with a time limit ([`BLOCK_TIMEOUT`]): a block that hangs is killed and fails.
//!
//! Mark a block runnable only when it is cheap (a few seconds at most: compiling a bundled
//! task, inspect, diff, plot, check, a short play, a tiny sweep, a refusal) and self-contained
//! (no network, no EGL, no ffmpeg, nothing outside the repository and `$OUT`). Plain ```` ```sh ````
//! blocks are shown, not run. Any other fence info that mentions `runnable` is a typo and fails
//! the test, as does finding fewer than [`MIN_BLOCKS`] runnable blocks (a broken scanner).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The fewest runnable blocks the documents hold today, less a margin; fewer means the
/// scanner broke (or examples were dropped: then lower it on purpose).
const MIN_BLOCKS: usize = 15;

/// The longest one block may run.
const BLOCK_TIMEOUT: Duration = Duration::from_secs(120);

/// One fenced block.
struct Block {
    /// The Markdown file, relative to the repository root.
    file: PathBuf,
    /// The line of the opening fence (1-based).
    line: usize,
    /// Its text, the fence's indentation taken off.
    text: String,
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every `.md` under docs/, sorted.
fn markdown_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("a directory entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut files = vec![repo().join("README.md")];
    walk(&repo().join("docs"), &mut files);
    files
}

/// The fence that opens or closes a block: its indentation, the backtick count, the info.
fn fence(line: &str) -> Option<(usize, usize, &str)> {
    let indent = line.len() - line.trim_start().len();
    let rest = &line[indent..];
    let ticks = rest.len() - rest.trim_start_matches('`').len();
    (ticks >= 3).then_some((indent, ticks, rest[ticks..].trim()))
}

/// The `sh runnable` blocks of one file; panics on a misspelt runnable fence or an unclosed
/// block.
fn runnable_blocks(file: &Path, text: &str) -> Vec<Block> {
    let rel = file.strip_prefix(repo()).unwrap_or(file).to_path_buf();
    let mut blocks = Vec::new();
    let mut lines = text.lines().enumerate();
    while let Some((i, line)) = lines.next() {
        let Some((indent, ticks, info)) = fence(line) else {
            continue;
        };
        let words: Vec<&str> = info.split_whitespace().collect();
        let runnable = words == ["sh", "runnable"];
        assert!(
            runnable || !info.contains("runnable"),
            "{}:{}: fence info {info:?}: a runnable example is fenced exactly as ```sh runnable",
            rel.display(),
            i + 1
        );
        let mut body = Vec::new();
        let mut closed = false;
        for (_, l) in lines.by_ref() {
            if fence(l).is_some_and(|(_, t, rest)| t >= ticks && rest.is_empty()) {
                closed = true;
                break;
            }
            // The fence's indentation (a block inside a list item) is not the block's.
            let cut = l.len() - l.trim_start().len();
            body.push(&l[cut.min(indent)..]);
        }
        assert!(
            closed,
            "{}:{}: the block is never closed",
            rel.display(),
            i + 1
        );
        if runnable {
            blocks.push(Block {
                file: rel.clone(),
                line: i + 1,
                text: body.join("\n") + "\n",
            });
        }
    }
    blocks
}

/// A fresh folder for block `n` of this process: `out/` (the block's `$OUT`) and its
/// stdout and stderr beside it.
fn scratch(n: usize) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wbc-docs-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("out")).expect("a scratch folder");
    d
}

/// Runs one block; `Err` is the report of its failure.
fn run(block: &Block, n: usize) -> Result<Duration, String> {
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_wbc"))
        .parent()
        .expect("the binary's folder");
    let path = match std::env::var_os("PATH") {
        Some(p) => {
            let mut dirs = vec![bin_dir.to_path_buf()];
            dirs.extend(std::env::split_paths(&p));
            std::env::join_paths(dirs).expect("a PATH")
        }
        None => bin_dir.as_os_str().to_owned(),
    };
    let dir = scratch(n);
    let stdout = dir.join("stdout");
    let stderr = dir.join("stderr");
    let t0 = Instant::now();
    let mut child = {
        use std::os::unix::process::CommandExt;
        Command::new("bash")
            .args(["-euo", "pipefail", "-c", &block.text])
            .current_dir(repo())
            .env("PATH", path)
            .env("OUT", dir.join("out"))
            .stdin(Stdio::null())
            .stdout(File::create(&stdout).expect("a stdout file"))
            .stderr(File::create(&stderr).expect("a stderr file"))
            // Its own process group, so that a timeout kills wbc with the shell.
            .process_group(0)
            .spawn()
            .expect("bash runs")
    };
    let status = loop {
        if let Some(s) = child.try_wait().expect("waiting for bash") {
            break Some(s);
        }
        if t0.elapsed() > BLOCK_TIMEOUT {
            let _ = Command::new("kill")
                .args(["-KILL", "--", &format!("-{}", child.id())])
                .status();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let took = t0.elapsed();
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
    match status {
        Some(s) if s.success() => {
            let _ = std::fs::remove_dir_all(&dir);
            Ok(took)
        }
        _ => {
            let why = match status {
                Some(s) => format!("exited with {s}"),
                None => format!("was killed after {} s", BLOCK_TIMEOUT.as_secs()),
            };
            let tail = |s: String| {
                let lines: Vec<&str> = s.lines().collect();
                lines[lines.len().saturating_sub(40)..].join("\n")
            };
            Err(format!(
                "{}:{}: the block {why} after {:.1} s (its $OUT kept in {})\n\
                 --- block\n{}--- stderr\n{}\n--- stdout (last lines)\n{}\n",
                block.file.display(),
                block.line,
                took.as_secs_f64(),
                dir.join("out").display(),
                block.text,
                read(&stderr),
                tail(read(&stdout)),
            ))
        }
    }
}

#[test]
fn the_scanner_finds_runnable_blocks_and_only_them() {
    let text = "\
intro
```sh runnable
wbc --version
```
- a list item:

  ```sh runnable
  echo indented
  ```

```sh
not run
```
````md
```sh runnable
inside a longer fence: not a block of its own
```
````
";
    let blocks = runnable_blocks(Path::new("x.md"), text);
    let found: Vec<(usize, &str)> = blocks.iter().map(|b| (b.line, b.text.as_str())).collect();
    assert_eq!(
        found,
        [(2, "wbc --version\n"), (7, "echo indented\n")],
        "the blocks found"
    );
}

#[test]
fn the_documents_runnable_examples_run() {
    let mut blocks = Vec::new();
    for f in markdown_files() {
        let text = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        blocks.extend(runnable_blocks(&f, &text));
    }
    assert!(
        blocks.len() >= MIN_BLOCKS,
        "found {} runnable blocks in README.md and docs/, expected at least {MIN_BLOCKS}",
        blocks.len()
    );
    for b in &blocks {
        assert!(
            !b.text.contains("target/release/wbc"),
            "{}:{}: a runnable example runs `wbc` from PATH (the binary under test), not ./target/release/wbc",
            b.file.display(),
            b.line
        );
    }

    // A few at a time: most are one thread each.
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 4);
    let next = AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    let times = std::sync::Mutex::new(Vec::new());
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                let mut n = next.fetch_add(1, Ordering::Relaxed);
                while let Some(b) = blocks.get(n) {
                    match run(b, n) {
                        Ok(took) => times.lock().unwrap().push((took, n)),
                        Err(report) => failures.lock().unwrap().push((n, report)),
                    }
                    n = next.fetch_add(1, Ordering::Relaxed);
                }
            });
        }
    });
    let mut times = times.into_inner().unwrap();
    times.sort_by_key(|t| std::cmp::Reverse(t.0));
    eprintln!(
        "{} runnable blocks in {:.1} s on {workers} threads; slowest:",
        blocks.len(),
        t0.elapsed().as_secs_f64()
    );
    for (took, n) in times.iter().take(5) {
        let b = &blocks[*n];
        eprintln!(
            "  {:5.1} s  {}:{}",
            took.as_secs_f64(),
            b.file.display(),
            b.line
        );
    }
    let mut failures = failures.into_inner().unwrap();
    failures.sort();
    assert!(
        failures.is_empty(),
        "{} of {} runnable examples failed:\n\n{}",
        failures.len(),
        blocks.len(),
        failures
            .iter()
            .map(|(_, r)| r.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}
