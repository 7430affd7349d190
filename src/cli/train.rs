//! `avn train`: a training run from a configuration file, with a progress bar, then the test
//! table.

use std::io::Write;
use std::path::PathBuf;

use avn::train::{DeviceChoice, RunConfig, RunOptions, StopRequest, train};

use super::eval::{print_ends, print_table};
use super::progress::{show_update, training_bar};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The run configuration (TOML), e.g. `configs/av_nav_cpu.toml`. Not needed with `--resume`.
    #[arg(long, required_unless_present = "resume")]
    config: Option<PathBuf>,
    /// The run's length in updates (overrides `train.num_updates`; the decays run over it unless
    /// `ppo.decay_updates` sets their horizon).
    #[arg(long)]
    updates: Option<u64>,
    /// The run's seed (overrides `train.seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Turn AFSO on as released: the contrastive term (`afso.enabled`) and the swap of each
    /// training episode's sound (`augment.episode_sound`), with the file's other AFSO values.
    #[arg(long)]
    afso: bool,
    /// The run directory (default `runs/<config name>[-afso]-seed<S>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in this directory from its latest checkpoint (a run stopped before its
    /// first checkpoint starts again from its `config.toml`).
    #[arg(long, conflicts_with_all = ["config", "updates", "seed", "afso", "out"])]
    resume: Option<PathBuf>,
    /// Do not write TensorBoard event files (`events.out.tfevents.*` beside `metrics.jsonl`;
    /// `tensorboard --logdir runs/` shows them).
    #[arg(long)]
    no_tensorboard: bool,
    /// Where the networks run: `cpu` (burn-flex, the default), `wgpu`, `wgpu:cpu`, `wgpu:N`,
    /// `cuda[:N]` (builds with `--features wgpu` or `cuda`); overrides `model.device`, also on
    /// `--resume`.
    #[arg(long, value_name = "DEVICE")]
    device: Option<DeviceChoice>,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let (cfg, opts) = match (&args.resume, &args.config) {
        (Some(dir), _) => (
            RunConfig::default(),
            RunOptions {
                out: dir.clone(),
                resume: true,
                tensorboard: !args.no_tensorboard,
                device: args.device,
                stop: StopRequest::on_signals()?,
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
            if args.afso {
                cfg.enable_afso();
            }
            let mut stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "run".into());
            if args.afso && !stem.contains("afso") {
                stem.push_str("-afso");
            }
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("runs/{stem}-seed{}", cfg.train.seed)));
            (
                cfg,
                RunOptions {
                    tensorboard: !args.no_tensorboard,
                    device: args.device,
                    stop: StopRequest::on_signals()?,
                    ..RunOptions::new(out)
                },
            )
        }
        (None, None) => anyhow::bail!("pass --config CONFIG.toml or --resume RUN_DIR"),
    };
    let mut bar = training_bar()?;
    let summary = train(cfg, &opts, &mut |p| show_update(&mut bar, &p))?;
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
        print_ends(&mut out, agg)?;
    }
    Ok(())
}
