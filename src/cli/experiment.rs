//! `avn experiment`: a grid of configurations × seeds as resumable runs, then the comparison;
//! on a cluster, one run per Slurm task (`--slurm`, `--run`, `--collect`, `--status`).

use std::path::PathBuf;

use avn::experiment::{
    ExperimentSpec, GridOptions, GridPart, RunEvent, RunStatus, SlurmPaths, SlurmSettings,
    draw_comparison, grid_status, run_experiment, write_slurm_jobs,
};
use avn::train::StopRequest;

use super::compare::{Contrasts, print_comparison};
use super::progress::{TrainingProgress, show_update, training_bar};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The experiment file (TOML: `configs`, `seeds`, optional `out`, `updates`,
    /// `[[evaluations]]`, `[slurm]`), e.g. `configs/experiments/unheard_cpu.toml`.
    experiment: PathBuf,
    /// Continue unfinished runs from their latest checkpoints (without it they are an error).
    #[arg(long)]
    resume: bool,
    /// Do not write TensorBoard event files into the run directories.
    #[arg(long)]
    no_tensorboard: bool,
    /// Only the run of this grid index (0 to runs − 1, seeds outer, configs inner), started or
    /// continued, without the evaluations: one task of a job array.
    #[arg(long, value_name = "N", conflicts_with_all = ["collect", "status", "slurm"])]
    run: Option<usize>,
    /// Only the extra evaluations and the comparison, once every run has finished.
    #[arg(long, conflicts_with_all = ["status", "slurm"])]
    collect: bool,
    /// Print each run's state (not started, running, finished, ended with its last error) from
    /// the run folders, and exit.
    #[arg(long, conflicts_with = "slurm")]
    status: bool,
    /// Write Slurm jobs for the grid into this folder: `array.sbatch` (a task per run),
    /// `collect.sbatch` (after the array) and `submit.sh`; with `--submit`, submit them.
    #[arg(long, value_name = "DIR")]
    slurm: Option<PathBuf>,
    /// With `--slurm`: run `submit.sh` (`sbatch` must be on the PATH).
    #[arg(long, requires = "slurm")]
    submit: bool,
    /// With `--slurm`: the partition (over `[slurm] partition`).
    #[arg(long, requires = "slurm")]
    partition: Option<String>,
    /// With `--slurm`: each task's time limit, Slurm's format (over `[slurm] time`).
    #[arg(long, requires = "slurm")]
    time: Option<String>,
    /// With `--slurm`: CPUs per task (over `[slurm] cpus_per_task`; 2 when unset).
    #[arg(long, requires = "slurm")]
    cpus_per_task: Option<u32>,
    /// With `--slurm`: memory per task, Slurm's format such as `8G` (over `[slurm] mem`).
    #[arg(long, requires = "slurm")]
    mem: Option<String>,
    /// With `--slurm`: GPUs per task (over `[slurm] gpus`).
    #[arg(long, requires = "slurm")]
    gpus: Option<u32>,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let spec = ExperimentSpec::from_file(&args.experiment)?;
    if args.status {
        for line in grid_status(&spec)? {
            println!("{line}");
        }
        return Ok(());
    }
    if let Some(dir) = &args.slurm {
        return slurm(args, &spec, dir);
    }
    let opts = GridOptions {
        resume: args.resume,
        tensorboard: !args.no_tensorboard,
        stop: StopRequest::on_signals()?,
        part: match (args.run, args.collect) {
            (Some(i), _) => GridPart::Run(i),
            (None, true) => GridPart::Collect,
            (None, false) => GridPart::All,
        },
    };
    let mut bar: Option<TrainingProgress> = None;
    let dirs = run_experiment(&spec, &opts, &mut |e| match e {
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
    if matches!(opts.part, GridPart::Run(_)) {
        return Ok(());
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

/// `--slurm DIR [--submit]`.
fn slurm(args: &Args, spec: &ExperimentSpec, dir: &std::path::Path) -> anyhow::Result<()> {
    let tasks = spec.runs()?.len();
    let flags = SlurmSettings {
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task,
        mem: args.mem.clone(),
        gpus: args.gpus,
        ..Default::default()
    };
    let settings = spec.slurm.clone().unwrap_or_default().overridden_by(&flags);
    let avn = std::env::current_exe()?;
    let spec_path = std::fs::canonicalize(&args.experiment)?;
    let workdir = std::env::current_dir()?;
    let name = args
        .experiment
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "grid".into());
    std::fs::create_dir_all(dir)?;
    let dir = std::fs::canonicalize(dir)?;
    let jobs = write_slurm_jobs(
        &dir,
        &name,
        tasks,
        SlurmPaths {
            avn: &avn,
            spec: &spec_path,
            workdir: &workdir,
        },
        &settings,
    )?;
    eprintln!(
        "wrote {} ({} tasks), {} and {}",
        jobs.array.display(),
        jobs.tasks,
        jobs.collect.display(),
        jobs.submit.display()
    );
    // What each task asks for, as sbatch will read it.
    for line in std::fs::read_to_string(&jobs.array)?.lines() {
        if line.starts_with("#SBATCH") {
            eprintln!("  {line}");
        }
    }
    if args.submit {
        let out = std::process::Command::new("bash")
            .arg(&jobs.submit)
            .output()?;
        print!("{}", String::from_utf8_lossy(&out.stdout));
        if !out.status.success() {
            anyhow::bail!(
                "{} failed: {}",
                jobs.submit.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
    } else {
        eprintln!("submit with: bash {}", jobs.submit.display());
    }
    Ok(())
}
