//! A run directory's files: its checkpoints (`ckpt-<update>.avnckpt`, `best.avnckpt`) and
//! `metrics.jsonl`.

use std::path::{Path, PathBuf};

use super::error::{Result, io};

/// The file name of the checkpoint after `update` updates.
pub(crate) fn ckpt_name(update: u64) -> String {
    format!("ckpt-{update}.avnckpt")
}

/// The run's checkpoints `ckpt-<update>.avnckpt`, newest first.
pub fn checkpoints(dir: &Path) -> Result<Vec<(u64, PathBuf)>> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(io(dir))? {
        let p = e.map_err(io(dir))?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(u) = name
            .strip_prefix("ckpt-")
            .and_then(|r| r.strip_suffix(".avnckpt"))
            .and_then(|u| u.parse::<u64>().ok())
        {
            out.push((u, p));
        }
    }
    out.sort_by_key(|c| std::cmp::Reverse(c.0));
    Ok(out)
}

/// The checkpoint a run is tested with: `best.avnckpt` (best validation SPL) when the run has
/// one, else its latest `ckpt-<update>.avnckpt`.
///
/// # Errors
/// An unreadable run directory.
pub fn tested_checkpoint(dir: &Path) -> Result<Option<PathBuf>> {
    let best = dir.join("best.avnckpt");
    Ok(if best.exists() {
        Some(best)
    } else {
        checkpoints(dir)?.first().map(|c| c.1.clone())
    })
}

/// Cuts `metrics.jsonl` back to the lines of updates before `updates` (a resumed run redoes
/// the later ones).
pub(crate) fn keep_metrics_up_to(path: &Path, updates: u64) -> Result<()> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(());
    };
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            serde_json::from_str::<serde_json::Value>(l)
                .ok()
                .and_then(|v| v["update"].as_u64())
                .is_some_and(|u| u < updates)
        })
        .collect();
    let mut s = kept.join("\n");
    if !s.is_empty() {
        s.push('\n');
    }
    avn_rl::write_atomic(path, s.as_bytes())?;
    Ok(())
}
