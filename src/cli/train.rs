//! `avn train`: a training run from a configuration file, with a progress bar, then the test
//! table.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use avn::train::{RunConfig, RunOptions, train};
use indicatif::{ProgressBar, ProgressStyle};

use super::eval::print_table;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The run configuration (TOML), e.g. `configs/av_nav_cpu.toml`. Not needed with `--resume`.
    #[arg(long, required_unless_present = "resume")]
    config: Option<PathBuf>,
    /// The run's length in updates (overrides `train.num_updates`; the decays run over it).
    #[arg(long)]
    updates: Option<u64>,
    /// The run's seed (overrides `train.seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// The run directory (default `runs/<config name>-seed<S>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in this directory from its latest checkpoint.
    #[arg(long, conflicts_with_all = ["config", "updates", "seed", "out"])]
    resume: Option<PathBuf>,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let (cfg, opts) = match (&args.resume, &args.config) {
        (Some(dir), _) => (
            RunConfig::default(),
            RunOptions {
                out: dir.clone(),
                resume: true,
            },
        ),
        (None, Some(path)) => {
            let mut cfg = RunConfig::from_file(path)?;
            if let Some(u) = args.updates {
                cfg.train.num_updates = u;
            }
            if let Some(s) = args.seed {
                cfg.train.seed = s;
            }
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "run".into());
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("runs/{stem}-seed{}", cfg.train.seed)));
            (cfg, RunOptions { out, resume: false })
        }
        (None, None) => anyhow::bail!("pass --config CONFIG.toml or --resume RUN_DIR"),
    };
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} updates  {elapsed_precise}<{eta_precise}  {msg}",
        )
        .context("progress bar template")?,
    );
    let summary = train(cfg, &opts, &mut |p| {
        bar.set_length(p.total_updates);
        bar.set_position(p.report.update + 1);
        let (r, s, spl) = p.report.window.unwrap_or((f32::NAN, f64::NAN, f64::NAN));
        let mut msg = format!(
            "{:.0} fps  return {r:.2}  SR {s:.2}  SPL {spl:.2}",
            p.report.frames_per_second()
        );
        if let Some((v, _)) = p.validation {
            msg.push_str(&format!("  val SPL {v:.3}"));
        }
        if let Some(b) = p.best_val_spl {
            msg.push_str(&format!(" (best {b:.3})"));
        }
        bar.set_message(msg);
    })?;
    bar.finish();
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "run {}: {} updates, {} frames; curves in {}",
        summary.dir.display(),
        summary.updates,
        summary.frames,
        summary.dir.join("curves.png").display()
    )?;
    if let (Some(agg), Some(ckpt)) = (&summary.test, &summary.tested) {
        writeln!(out, "test of {}:", ckpt.display())?;
        print_table(&mut out, agg)?;
    }
    Ok(())
}
