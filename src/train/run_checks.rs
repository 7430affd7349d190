//! The checks a run's folder and settings pass before a run starts or resumes: one set for new
//! and resumed runs alike, and the refusal to start again a run whose checkpoints were removed.

use std::path::Path;

use super::config::RunConfig;
use super::error::{Result, invalid};

/// The checks of a run's own settings, the same for a new run and a resumed one (a resumed
/// run's `config.toml` may have been edited since it started).
pub(crate) fn check_run_settings(cfg: &RunConfig) -> Result<()> {
    if cfg.train.checkpoint_interval == 0 {
        return Err(invalid(
            "train.checkpoint_interval",
            0,
            "must be at least 1",
        ));
    }
    if cfg.train.keep_checkpoints == Some(0) {
        return Err(invalid(
            "train.keep_checkpoints",
            0,
            "must be at least 1 (leave it out to keep every checkpoint)",
        ));
    }
    Ok(())
}

/// A resumed run with no checkpoint left starts again from its `config.toml`, which is right for
/// a run stopped before its first checkpoint and wrong for one whose checkpoints were removed: it
/// would replace `metrics.jsonl`, `best.avnckpt` and `test.json` with a run from update 0. The
/// latter is refused: when the run has a `best.avnckpt` or a `test.json`, or more lines of
/// metrics than its checkpoint interval (the line after the first checkpoint's; a crash between a
/// line and its checkpoint leaves exactly that many).
pub(crate) fn refuse_restart_of_a_run_that_had_checkpoints(
    cfg: &RunConfig,
    dir: &Path,
) -> Result<()> {
    let lines = std::fs::read_to_string(dir.join("metrics.jsonl"))
        .map(|t| t.lines().filter(|l| !l.trim().is_empty()).count())
        .unwrap_or(0);
    let had = [dir.join("best.avnckpt"), dir.join("test.json")]
        .into_iter()
        .find(|p| p.exists())
        .map(|p| format!("it holds {}", p.display()))
        .or_else(|| {
            (lines as u64 > cfg.train.checkpoint_interval).then(|| {
                format!(
                    "its metrics.jsonl has {lines} updates, more than the checkpoint interval of {}",
                    cfg.train.checkpoint_interval
                )
            })
        });
    match had {
        Some(why) => Err(invalid(
            "--resume",
            dir.display(),
            format!(
                "has no ckpt-<update>.avnckpt to continue from, yet {why}: its checkpoints were \
                 removed. Starting again from update 0 would replace its metrics, best \
                 checkpoint and test; restore a checkpoint, or train into a new --out"
            ),
        )),
        None => Ok(()),
    }
}
