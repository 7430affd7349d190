//! Progress display: the training bar shared by `avn train` and `avn experiment`, and a spinner
//! for work of unknown length.

use anyhow::Context;
use avn::train::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// A bar of updates with elapsed time and ETA.
pub(crate) fn training_bar() -> anyhow::Result<ProgressBar> {
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} updates  {elapsed_precise}<{eta_precise}  {msg}",
        )
        .context("progress bar template")?,
    );
    Ok(bar)
}

/// A spinner with elapsed time and a message (the step in progress), ticking on its own.
pub(crate) fn spinner(msg: &str) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    if let Ok(style) = ProgressStyle::with_template("{spinner} {elapsed_precise}  {msg}") {
        bar.set_style(style);
    }
    bar.set_message(msg.to_owned());
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// Moves `bar` to the reported update: throughput, the training window's return, success and
/// SPL, auxiliary losses, and the validation SPL when there is one.
pub(crate) fn show_update(bar: &ProgressBar, p: &Progress<'_>) {
    bar.set_length(p.total_updates);
    bar.set_position(p.report.update + 1);
    let mut msg = format!("{:.0} fps", p.report.frames_per_second());
    if let Some(w) = &p.report.window {
        msg.push_str(&format!(
            "  return {:.2}  SR {:.2}  SPL {:.2}  stop {:.2}",
            w.reward, w.success, w.spl, w.stopped
        ));
    }
    for (name, value, _) in &p.report.stats.aux {
        msg.push_str(&format!("  {name} {value:.3}"));
    }
    if let Some((v, _)) = p.validation {
        msg.push_str(&format!("  val SPL {v:.3}"));
    }
    if let Some(b) = p.best_val_spl {
        msg.push_str(&format!(" (best {b:.3})"));
    }
    bar.set_message(msg);
}
