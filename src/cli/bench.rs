//! `avn bench`: speed figures of the parts that decide an experiment's wall time.

use std::io::Write;
use std::path::PathBuf;

use avn::train::{KernelChoice, ModelPreset, RunConfig, TrainBench, bench_train};

#[derive(Debug, clap::Subcommand)]
pub(crate) enum Command {
    /// The learner (ms per PPO step on 750 samples), rollout inference (ms per step for 5 and
    /// 16 environments) and the whole training loop (environment steps per second).
    Train(TrainArgs),
}

#[derive(Debug, clap::Args)]
pub(crate) struct TrainArgs {
    /// The network.
    #[arg(long, value_enum, default_value = "cpu")]
    preset: ModelPreset,
    /// The loop's configuration (environments, rollout length, epochs).
    #[arg(long, default_value = "configs/av_nav_cpu.toml")]
    config: PathBuf,
    /// Samples per figure (medians are printed).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Measure twice, AFSO off and on (the config's AFSO values, switched on as `train
    /// --afso` does), and print AFSO's overhead.
    #[arg(long)]
    afso: bool,
    /// With `--afso`: N, the pairs drawn per PPO minibatch (overrides `afso.samples`).
    #[arg(long, requires = "afso")]
    afso_samples: Option<usize>,
    /// Print one JSON object (with `--afso`: `{"off": …, "on": …}`).
    #[arg(long)]
    json: bool,
    /// The kernels, `avn` or `burn` (overrides `model.kernels`; compare the two with one run
    /// each).
    #[arg(long, value_enum)]
    kernels: Option<KernelChoice>,
    /// Where the networks run (overrides `model.device`: `cpu`, `wgpu`, `wgpu:cpu`, `cuda[:N]`).
    /// On `wgpu:cpu` (lavapipe, Vulkan on the CPU) the figures check that it runs, they say
    /// nothing of a GPU's speed.
    #[arg(long, value_name = "DEVICE")]
    device: Option<avn::train::DeviceChoice>,
}

pub(crate) fn run(cmd: &Command) -> anyhow::Result<()> {
    match cmd {
        Command::Train(a) => {
            let mut cfg = RunConfig::from_file(&a.config)?;
            if let Some(k) = a.kernels {
                cfg.model.kernels = k;
            }
            if let Some(d) = a.device {
                cfg.model.device = d;
            }
            let kernels = if cfg.model.device.is_cpu() {
                format!(", {} kernels", cfg.model.kernels)
            } else {
                format!(", on {} (burn's operations)", cfg.model.device)
            };
            let mut out = std::io::stdout().lock();
            if !a.afso {
                let b = bench_train(a.preset, cfg, a.repeats)?;
                if a.json {
                    serde_json::to_writer(&mut out, &b)?;
                    writeln!(out)?;
                } else {
                    print_bench(&mut out, a, &kernels, &b)?;
                }
                return Ok(());
            }
            let mut off = cfg.clone();
            off.afso.enabled = false;
            off.augment.episode_sound = false;
            let mut on = cfg;
            on.enable_afso();
            if let Some(n) = a.afso_samples {
                on.afso.samples = n;
            }
            let samples = on.afso.samples;
            let b_off = bench_train(a.preset, off, a.repeats)?;
            let b_on = bench_train(a.preset, on, a.repeats)?;
            if a.json {
                serde_json::to_writer(&mut out, &serde_json::json!({"off": b_off, "on": b_on}))?;
                writeln!(out)?;
                return Ok(());
            }
            print_bench(&mut out, a, &format!("{kernels}, AFSO off"), &b_off)?;
            print_bench(
                &mut out,
                a,
                &format!("{kernels}, AFSO on (N = {samples})"),
                &b_on,
            )?;
            writeln!(
                out,
                "AFSO overhead: PPO step {:+.1} %, whole loop wall time {:+.1} %",
                100.0 * (b_on.update_ms / b_off.update_ms - 1.0),
                100.0 * (b_off.loop_steps_per_s / b_on.loop_steps_per_s - 1.0)
            )?;
            Ok(())
        }
    }
}

fn print_bench(
    out: &mut dyn Write,
    a: &TrainArgs,
    label: &str,
    b: &TrainBench,
) -> std::io::Result<()> {
    let threads = rayon::current_num_threads();
    writeln!(
        out,
        "preset {}{label} ({threads} threads), medians of {}:",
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
    )
}
