//! Training curves from `metrics.jsonl`: return, success and SPL (training window and
//! validation), losses, entropy, throughput and how episodes end (hops from the goal at STOP,
//! goal visited, share ended by STOP) against frames.

use std::path::Path;

use super::error::{Result, io};
use crate::plot::{LinePanel, line_panels};

/// Reads `metrics` and draws `out`.
///
/// # Errors
/// An unreadable file or a drawing error.
pub fn draw_curves(metrics: &Path, out: &Path) -> Result<()> {
    let rows = metric_rows(metrics)?;
    let series = |key: &str| -> Vec<(f64, f64)> {
        rows.iter()
            .filter_map(|r| Some((r["frames"].as_f64()?, r[key].as_f64()?)))
            .collect()
    };
    let panel = |title: &str, keys: &[(&str, &str)]| LinePanel {
        title: title.to_owned(),
        x_label: "frames".to_owned(),
        series: keys
            .iter()
            .map(|(name, key)| ((*name).to_owned(), series(key)))
            .collect(),
    };
    let mut panels = vec![
        panel("return (last 50 training episodes)", &[("train", "reward")]),
        panel("SPL", &[("train", "spl"), ("val", "val_spl")]),
        panel(
            "success rate",
            &[("train", "success"), ("val", "val_success")],
        ),
        panel(
            "losses",
            &[("policy", "policy_loss"), ("value", "value_loss")],
        ),
        panel("entropy", &[("entropy", "entropy")]),
        panel("frames per second", &[("fps", "fps")]),
    ];
    // How episodes end, for runs that log it (older metrics.jsonl files do not).
    if rows.iter().any(|r| r.get("stop_hops").is_some()) {
        panels.push(panel(
            "hops from the goal at STOP",
            &[("train", "stop_hops"), ("val", "val_stop_hops")],
        ));
        panels.push(panel(
            "goal visited / ended by STOP",
            &[
                ("visited (train)", "goal_visited"),
                ("visited (val)", "val_goal_visited"),
                ("STOP (train)", "stopped"),
            ],
        ));
    }
    let aux = aux_loss_keys(&rows);
    for k in aux {
        panels.push(panel(&k, &[(k.as_str(), k.as_str())]));
    }
    Ok(line_panels(out, &panels, 3)?)
}

/// The rows of a run's `metrics.jsonl` (lines that do not parse are skipped).
pub(crate) fn metric_rows(metrics: &Path) -> Result<Vec<serde_json::Value>> {
    let text = std::fs::read_to_string(metrics).map_err(io(metrics))?;
    Ok(text
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect())
}

/// The auxiliary losses logged in `rows` (`<name>_loss` keys besides PPO's own), in key order.
pub(crate) fn aux_loss_keys(rows: &[serde_json::Value]) -> Vec<String> {
    rows.first()
        .and_then(|r| r.as_object())
        .map(|o| {
            o.keys()
                .filter(|k| {
                    k.ends_with("_loss") && !matches!(k.as_str(), "policy_loss" | "value_loss")
                })
                .cloned()
                .collect()
        })
        .unwrap_or_default()
}
