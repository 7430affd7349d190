//! `avn bench`: speed figures of the parts that decide an experiment's wall time.

use std::io::Write;
use std::path::PathBuf;

use avn::train::{RunConfig, bench_train};

#[derive(Debug, clap::Subcommand)]
pub(crate) enum Command {
    /// The learner (ms per PPO step on 750 samples), rollout inference (ms per step for 5 and
    /// 16 environments) and the whole training loop (environment steps per second).
    Train(TrainArgs),
}

#[derive(Debug, clap::Args)]
pub(crate) struct TrainArgs {
    /// The network: `cpu` or `paper`.
    #[arg(long, default_value = "cpu")]
    preset: String,
    /// The loop's configuration (environments, rollout length, epochs).
    #[arg(long, default_value = "configs/av_nav_cpu.toml")]
    config: PathBuf,
    /// Samples per figure (medians are printed).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(cmd: &Command) -> anyhow::Result<()> {
    match cmd {
        Command::Train(a) => {
            let cfg = RunConfig::from_file(&a.config)?;
            let b = bench_train(&a.preset, cfg, a.repeats)?;
            let mut out = std::io::stdout().lock();
            if a.json {
                serde_json::to_writer(&mut out, &b)?;
                writeln!(out)?;
            } else {
                let threads = rayon::current_num_threads();
                writeln!(
                    out,
                    "preset {} ({threads} threads), medians of {}:",
                    a.preset, a.repeats
                )?;
                writeln!(
                    out,
                    "  PPO step, 750 samples       {:>9.1} ms  (a SoundSpaces update = 4 of them: {:.0} ms)",
                    b.update_ms,
                    4.0 * b.update_ms
                )?;
                writeln!(
                    out,
                    "  rollout inference, 5 envs   {:>9.2} ms",
                    b.infer_ms_b5
                )?;
                writeln!(
                    out,
                    "  rollout inference, 16 envs  {:>9.2} ms",
                    b.infer_ms_b16
                )?;
                writeln!(
                    out,
                    "  whole loop ({})  {:>9.0} env steps/s",
                    a.config.display(),
                    b.loop_steps_per_s
                )?;
            }
            Ok(())
        }
    }
}
