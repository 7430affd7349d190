//! `avn weights`: a checkpoint's weights alone, for sharing trained agents.

use std::path::PathBuf;

use anyhow::Context;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// A checkpoint (`ckpt-<update>.avnckpt` or `best.avnckpt`).
    checkpoint: PathBuf,
    /// Where to write the weights-only checkpoint. `avn eval`, `avn probe`, `avn report` and
    /// `avn render-episode` read it as the full one (with the run's `config.toml` beside it);
    /// `avn train --resume` refuses it.
    #[arg(short, long, value_name = "OUT.avnckpt")]
    output: PathBuf,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.output != args.checkpoint,
        "--output {}: is the checkpoint itself; write the weights to another file",
        args.output.display()
    );
    let bytes = avn::rl::weights_only(&args.checkpoint)?;
    avn::rl::write_atomic(&args.output, &bytes)?;
    let full = std::fs::metadata(&args.checkpoint)
        .with_context(|| format!("reading {}", args.checkpoint.display()))?
        .len();
    println!(
        "{}: {:.1} MB of weights ({:.1} MB with the optimizer's state)",
        args.output.display(),
        bytes.len() as f64 / 1e6,
        full as f64 / 1e6
    );
    Ok(())
}
