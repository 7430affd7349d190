//! `avn experiment`: a grid of configurations × seeds as resumable runs, then the comparison.

use std::path::PathBuf;

use avn::experiment::{ExperimentSpec, RunEvent, RunStatus, draw_comparison, run_experiment};

use super::compare::{Contrasts, print_comparison};
use super::progress::{TrainingProgress, show_update, training_bar};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The experiment file (TOML: `configs`, `seeds`, optional `out`, `updates`,
    /// `[[evaluations]]`), e.g. `configs/experiments/unheard_cpu.toml`.
    experiment: PathBuf,
    /// Continue unfinished runs from their latest checkpoints (without it they are an error).
    #[arg(long)]
    resume: bool,
    /// Do not write TensorBoard event files into the run directories.
    #[arg(long)]
    no_tensorboard: bool,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let spec = ExperimentSpec::from_file(&args.experiment)?;
    let mut bar: Option<TrainingProgress> = None;
    let dirs = run_experiment(&spec, args.resume, !args.no_tensorboard, &mut |e| match e {
        RunEvent::Run {
            dir,
            status,
            index,
            total,
        } => {
            if let Some(b) = bar.take() {
                b.finish();
            }
            let what = match status {
                RunStatus::Fresh => "training",
                RunStatus::Resumed => "resuming",
                RunStatus::Done => "finished earlier",
            };
            eprintln!("run {}/{total}: {} ({what})", index + 1, dir.display());
            if status != RunStatus::Done {
                bar = training_bar().ok();
            }
        }
        RunEvent::Update(p) => {
            if let Some(b) = &mut bar {
                show_update(b, &p);
            }
        }
        RunEvent::Evaluation { name } => {
            if let Some(b) = bar.take() {
                b.finish();
            }
            eprintln!("  evaluating {name}");
        }
    })?;
    if let Some(b) = bar.take() {
        b.finish();
    }
    let out = spec.out.unwrap_or_else(|| PathBuf::from("runs"));
    let plot = out.join("compare.png");
    draw_comparison(&dirs, &plot)?;
    print_comparison(
        &mut std::io::stdout().lock(),
        &dirs,
        &Contrasts {
            baseline: None,
            gap: None,
            primary: &[],
        },
    )?;
    eprintln!("curves of all runs: {}", plot.display());
    Ok(())
}
