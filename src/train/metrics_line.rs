//! One line of `metrics.jsonl`: an update's report and, on updates that validated, the
//! validation's means. The keys are what `curves.png`, TensorBoard and `avn compare` read.

use avn_env::metrics::Aggregate;
use avn_rl::UpdateReport;

/// The JSON object of update `report` (timings in seconds, rates in [0, 1], the waypoint goal
/// angle in degrees), with `validation`'s means as `val_*` when given.
pub(crate) fn metrics_line(
    report: &UpdateReport,
    validation: Option<&Aggregate>,
) -> serde_json::Value {
    let mut line = serde_json::json!({
        "update": report.update,
        "frames": report.frames,
        "fps": report.frames_per_second(),
        "lr": report.stats.lr,
        "clip": report.stats.clip,
        "policy_loss": report.stats.policy_loss,
        "value_loss": report.stats.value_loss,
        "entropy": report.stats.entropy,
        "grad_norm": report.stats.grad_norm,
        "explained_variance": report.stats.explained_variance,
        "episodes": report.episodes,
        "env_s": report.seconds.env,
        "infer_s": report.seconds.infer,
        "learn_s": report.seconds.learn,
    });
    if let Some(w) = report.window {
        line["reward"] = w.reward.into();
        line["success"] = w.success.into();
        line["spl"] = w.spl.into();
        line["stopped"] = w.stopped.into();
        line["stop_hops"] = w.stop_hops.into();
        line["goal_visited"] = w.goal_visited.into();
        line["episode_length"] = w.length.into();
        if let Some(c) = w.waypoints {
            line["wp_repeated"] = c.repeated_rate().into();
            line["wp_stalled"] = c.stalled_rate().into();
            line["wp_outside"] = c.outside_rate().into();
            line["wp_stop"] = c.stop_rate().into();
            line["wp_goal_angle"] = c.mean_goal_angle_deg().into();
        }
    }
    for a in &report.stats.aux {
        line[format!("{}_loss", a.name)] = a.loss.into();
        line[format!("{}_weight", a.name)] = a.weight.into();
    }
    if let Some(agg) = validation {
        line["val_spl"] = agg.spl.mean.into();
        line["val_success"] = agg.success.mean.into();
        line["val_stopped"] = agg.stopped.mean.into();
        line["val_stop_hops"] = agg.mean_stop_hops().into();
        line["val_goal_visited"] = agg.goal_visited.mean.into();
    }
    line
}
