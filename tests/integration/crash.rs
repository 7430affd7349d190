//! A run killed at every point a crash can hit it, then continued: `--resume` when the run wrote
//! its `config.toml`, the first command again when it had not. Built with
//! `--features fault-injection` (`.ci/run` does), where `AVN_FAULT_AT_WRITE=k` aborts the
//! process at the k-th write point of `avn_rl::files` (before a temporary file, before its
//! rename, before each appended metrics line).
//!
//! Before 2026-12-22 a run wrote `ckpt-N` (whose state names update N as the best) before
//! `best.avnckpt`: killed between the two, the resumed run tested a missing or stale best.
//!
//! Invariants after each crash and recovery: no update lost or repeated (`metrics.jsonl` equal
//! to the uninterrupted run's, line by line, timings aside), the tested checkpoint the same file
//! name with the same weights, and `test.json`'s results equal.

use std::path::Path;
use std::process::{Command, Output};

use avn::models::{AvNav, parameter_bits};
use avn::train::load_checkpoint_model;

use crate::train::{TINY, learning_lines, ok};

/// Validation and a checkpoint at every update: the best checkpoint is written beside a
/// numbered one (update 1, at least), the window a crash between the two hits.
fn run_config() -> String {
    TINY.replace("num_updates = 3", "num_updates = 4")
        .replace("seed = 5", "seed = 3")
        .replace("epochs = 2\nminibatches = 2", "epochs = 1\nminibatches = 1")
        .replace("[eval]\ninterval = 2", "[eval]\ninterval = 1")
}

fn avn(args: &[&str], fault_at: Option<usize>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_avn"));
    c.args(args).env("RAYON_NUM_THREADS", "1");
    if let Some(k) = fault_at {
        c.env("AVN_FAULT_AT_WRITE", k.to_string());
    }
    c.output().unwrap()
}

fn train(cfg: &Path, out: &Path, fault_at: Option<usize>) -> Output {
    avn(
        &[
            "train",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        fault_at,
    )
}

/// The tested checkpoint's file name, its weights and the test's results.
fn tested(dir: &Path) -> (String, Vec<u32>, serde_json::Value) {
    let text = std::fs::read_to_string(dir.join("test.json")).unwrap();
    let record: serde_json::Value = serde_json::from_str(&text).unwrap();
    let ckpt = record["checkpoint"].as_str().unwrap().to_owned();
    let name = Path::new(&ckpt)
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let (_, _, model) = load_checkpoint_model::<AvNav>(&dir.join(&name)).unwrap();
    (name, parameter_bits(&model), record["results"].clone())
}

#[test]
fn a_run_crashed_at_every_write_point_and_continued_equals_the_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("run.toml");
    let text = run_config();
    assert!(text.contains("interval = 1\nval_episodes") && text.contains("epochs = 1"));
    std::fs::write(&cfg, text).unwrap();
    let straight = tmp.path().join("straight");
    ok(&train(&cfg, &straight, None));
    let lines = learning_lines(&straight);
    assert_eq!(lines.len(), 4);
    let want = tested(&straight);
    let mut points = 0;
    for k in 1.. {
        let dir = tmp.path().join(format!("crash-{k}"));
        let crashed = train(&cfg, &dir, Some(k));
        if crashed.status.success() {
            // The run has fewer than k write points: every one has been crashed at.
            points = k - 1;
            break;
        }
        let stderr = String::from_utf8_lossy(&crashed.stderr);
        assert!(
            stderr.contains(&format!("fault injection: abort at write point {k}")),
            "write point {k}: the run failed otherwise: {stderr}"
        );
        let again = if dir.join("config.toml").exists() {
            avn(&["train", "--resume", dir.to_str().unwrap()], None)
        } else {
            train(&cfg, &dir, None)
        };
        assert!(
            again.status.success(),
            "crashed at write point {k} ({}), the run could not be continued: {}",
            stderr.trim(),
            String::from_utf8_lossy(&again.stderr)
        );
        assert_eq!(
            learning_lines(&dir),
            lines,
            "crashed at write point {k} ({}): metrics.jsonl differs",
            stderr.trim()
        );
        assert!(
            tested(&dir) == want,
            "crashed at write point {k} ({}): the tested checkpoint or its test differs",
            stderr.trim()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
    eprintln!("crashed and continued at each of {points} write points");
    // Two points per whole file (config.toml, 4 checkpoints with their curves, at least one
    // best, the last curves, test.json) and one per metrics line.
    assert!(
        points >= 2 * 11 + 4,
        "only {points} write points: is the hook wired?"
    );
}
