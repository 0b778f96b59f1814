//! Readers that cannot be crashed: the task parser and the plan readers (the stream `wbc play`
//! reads, the whole-file readers of `inspect`, `check`, `plot`) take byte-mutated copies of
//! valid inputs and must answer with a value or a typed error — never a panic, an abort or a
//! huge allocation.
//!
//! A seeded proptest byte-mutation harness. The test suite runs a short fixed-seed run;
//! `WBC_FUZZ_CASES=N` runs N cases per target (e.g. `WBC_FUZZ_CASES=200000 cargo test
//! --release -p wbc-compiler --test fuzz` for a long run) with the seed in `WBC_FUZZ_SEED`.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use wbc_compiler::format::{PlanFile, WbcFile};
use wbc_compiler::stream::{ReferenceStream, StreamError};
use wbc_compiler::task::TaskSpec;
use wbc_compiler::trajectory::Sample;
use wbc_compiler::{CompileOptions, TaskSource, compile};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn runner(default_cases: u32) -> TestRunner {
    let cases = std::env::var("WBC_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_cases);
    let seed = std::env::var("WBC_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x5eed_2026);
    TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    })
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    /// Overwrite the byte at (position mod length).
    Set(usize, u8),
    /// Overwrite 8 bytes with a little-endian u64 (a record length, a count).
    Word(usize, u64),
    /// Insert bytes.
    Insert(usize, Vec<u8>),
    /// Delete a run.
    Delete(usize, usize),
    /// Cut the end off.
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Set(p, b)),
        (
            any::<usize>(),
            prop_oneof![
                Just(u64::MAX),
                Just(1u64 << 32),
                Just(1u64 << 48),
                any::<u64>()
            ]
        )
            .prop_map(|(p, w)| Edit::Word(p, w)),
        (
            any::<usize>(),
            proptest::collection::vec(any::<u8>(), 1..16)
        )
            .prop_map(|(p, v)| Edit::Insert(p, v)),
        (any::<usize>(), 1usize..64).prop_map(|(p, n)| Edit::Delete(p, n)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for e in edits {
        let n = b.len().max(1);
        match e {
            Edit::Set(p, v) => {
                if !b.is_empty() {
                    b[p % n] = *v;
                }
            }
            Edit::Word(p, w) => {
                if b.len() >= 8 {
                    let at = p % (b.len() - 7);
                    b[at..at + 8].copy_from_slice(&w.to_le_bytes());
                }
            }
            Edit::Insert(p, v) => {
                let at = p % (b.len() + 1);
                b.splice(at..at, v.iter().copied());
            }
            Edit::Delete(p, k) => {
                if !b.is_empty() {
                    let at = p % b.len();
                    let end = (at + k).min(b.len());
                    b.drain(at..end);
                }
            }
            Edit::Truncate(p) => b.truncate(p % n),
        }
    }
    b
}

/// A small valid plan's bytes: the bundled 10 kg push, shortened.
fn plan_bytes() -> Vec<u8> {
    let text = std::fs::read_to_string(repo("tasks/push_box_10kg.toml"))
        .unwrap()
        .replace("approach_s = 2.0", "approach_s = 0.1")
        .replace("t_max_s = 2.0", "t_max_s = 0.1")
        .replace("move_s = 1.6", "move_s = 0.1")
        .replace("hold_s = 1.0", "hold_s = 0.0");
    let task = TaskSource::from_text(text, "fuzz.toml", &repo("tasks"));
    // Too fast for the arms, but the readers are what is tested here.
    let opts = CompileOptions {
        allow_infeasible: true,
        ..CompileOptions::default()
    };
    compile(&task, &opts).unwrap().to_bytes().unwrap()
}

/// Every reader over `bytes` (written to `path`): errors are fine, panics are not.
fn read_all(bytes: &[u8], path: &Path) {
    std::fs::write(path, bytes).unwrap();
    if let Ok(mut s) = ReferenceStream::open(path) {
        for _ in 0..10_000 {
            match s.next_sample() {
                Ok(Some(x)) => assert!(x.t.is_finite()),
                Ok(None) | Err(_) => break,
            }
        }
    }
    // Read ahead on a second thread: the same samples and the same error, in the same order.
    if let (Ok(mut a), Ok(mut b)) = (ReferenceStream::open(path), ReferenceStream::open(path)) {
        let drain = |next: &mut dyn FnMut() -> Result<Option<Sample>, StreamError>| {
            let mut out = Vec::new();
            while out.len() < 10_000 {
                match next() {
                    Ok(Some(x)) => out.push(format!("{x:?}")),
                    Ok(None) => break,
                    Err(e) => {
                        out.push(e.to_string());
                        break;
                    }
                }
            }
            out
        };
        let direct = drain(&mut || a.next_sample());
        let ahead = b.read_ahead(|r| drain(&mut || r.next_sample())).unwrap();
        assert_eq!(direct, ahead);
    }
    let _ = PlanFile::from_bytes(bytes, "fuzz");
    let _ = WbcFile::read(path);
    let _ = wbc_compiler::mcap_io::read_bytes(bytes, "fuzz");
}

#[test]
fn mutated_plans_give_errors_not_crashes() {
    let good = plan_bytes();
    let path = std::env::temp_dir().join(format!("wbc-fuzz-plan-{}.mcap", std::process::id()));
    read_all(&good, &path);
    let mut r = runner(300);
    r.run(&proptest::collection::vec(edit(), 1..6), |edits| {
        read_all(&apply(&good, &edits), &path);
        Ok(())
    })
    .unwrap();
    let _ = std::fs::remove_file(&path);
}

#[test]
fn the_crafted_huge_record_is_refused_in_one_line() {
    // Issue 21: a record stating a 2⁴⁸-byte length, which the stream reader once allocated.
    let bytes = b"\x89MCAP0\r\n\x01\xff\xff\xff\xff\xff\xff\x00\x00\x89MCAP0\r\n";
    let path = std::env::temp_dir().join(format!("wbc-fuzz-crafted-{}.mcap", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    let e = ReferenceStream::open(&path).err().expect("refused");
    let msg = e.to_string();
    assert!(
        !msg.contains('\n') && msg.contains("not a readable MCAP file"),
        "{msg}"
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn mutated_task_files_give_errors_not_crashes() {
    let good = std::fs::read(repo("tasks/push_box_10kg.toml")).unwrap();
    let mut r = runner(300);
    r.run(&proptest::collection::vec(edit(), 1..4), |edits| {
        let b = apply(&good, &edits);
        let text = String::from_utf8_lossy(&b).into_owned();
        if let Ok(spec) = TaskSpec::from_toml(&text, "fuzz.toml") {
            // What parses also plans or says why, and never writes a NaN.
            let task = TaskSource::from_text(text, "fuzz.toml", &repo("tasks"));
            if let Ok(c) = compile(&task, &CompileOptions::default())
                && let Some(m) = c.motion()
            {
                for s in &m.traj.samples {
                    prop_assert!(
                        s.com
                            .pos
                            .iter()
                            .chain(&s.hands[0].pos)
                            .all(|x| x.is_finite())
                            && s.force.planned.is_finite(),
                        "{} at t = {}: a non-finite reference",
                        spec.name,
                        s.t
                    );
                }
            }
        }
        Ok(())
    })
    .unwrap();
}
