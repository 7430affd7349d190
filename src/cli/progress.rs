//! Progress display: the training progress shared by `avn train` and `avn experiment` (a bar on
//! a terminal, plain lines otherwise), and a spinner for work of unknown length.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use anyhow::Context;
use avn::train::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// How often a plain progress line is printed when stderr is not a terminal.
const PLAIN_EVERY: Duration = Duration::from_secs(30);

/// Training progress: a bar of updates with elapsed time and ETA on a terminal; where stderr
/// is not one (a log file, CI, a batch job), a plain line every 30 s and at the last update
/// instead, so that a redirected run still says where it is.
pub(crate) struct TrainingProgress {
    bar: ProgressBar,
    /// Plain mode's state.
    plain: Option<Plain>,
}

/// When this process's first update began, when the last line was printed, and the index of
/// the first update this process ran (a resumed run starts its clock at the resume).
struct Plain {
    start: Instant,
    last: Instant,
    first: Option<u64>,
}

impl TrainingProgress {
    /// Ends the bar (plain mode: nothing to end).
    pub(crate) fn finish(&self) {
        self.bar.finish();
    }
}

/// A new training display.
pub(crate) fn training_bar() -> anyhow::Result<TrainingProgress> {
    if !std::io::stderr().is_terminal() {
        let now = Instant::now();
        return Ok(TrainingProgress {
            bar: ProgressBar::hidden(),
            plain: Some(Plain {
                start: now,
                last: now,
                first: None,
            }),
        });
    }
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} updates  {elapsed_precise}<{eta_precise}  {msg}",
        )
        .context("progress bar template")?,
    );
    Ok(TrainingProgress { bar, plain: None })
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

/// Shows the reported update: throughput, the training window's return, success and SPL,
/// auxiliary losses, and the validation SPL when there is one.
pub(crate) fn show_update(progress: &mut TrainingProgress, p: &Progress<'_>) {
    let mut msg = format!("{:.0} fps", p.report.frames_per_second());
    if let Some(w) = &p.report.window {
        msg.push_str(&format!(
            "  return {:.2}  SR {:.2}  SPL {:.2}  stop {:.2}",
            w.reward, w.success, w.spl, w.stopped
        ));
    }
    for a in &p.report.stats.aux {
        msg.push_str(&format!("  {} {:.3}", a.name, a.loss));
    }
    if let Some(v) = p.validation {
        msg.push_str(&format!("  val SPL {:.3}", v.spl.mean));
    }
    if let Some(b) = p.best_val_spl {
        msg.push_str(&format!(" (best {b:.3})"));
    }
    let done = p.report.update + 1;
    match &mut progress.plain {
        None => {
            progress.bar.set_length(p.total_updates);
            progress.bar.set_position(done);
            progress.bar.set_message(msg);
        }
        Some(plain) => {
            let first = *plain.first.get_or_insert(p.report.update);
            let now = Instant::now();
            if now.duration_since(plain.last) >= PLAIN_EVERY || done == p.total_updates {
                plain.last = now;
                let elapsed = now.duration_since(plain.start).as_secs_f64();
                let rate = (done - first) as f64 / elapsed.max(1e-9);
                let left = p.total_updates.saturating_sub(done) as f64 / rate.max(1e-9);
                eprintln!(
                    "update {done}/{}  {} frames  {}  elapsed {}  ETA {}",
                    p.total_updates,
                    p.report.frames,
                    msg,
                    clock(elapsed),
                    clock(left)
                );
            }
        }
    }
}

/// `h:mm:ss`.
fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}
