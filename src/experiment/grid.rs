//! Running an experiment's grid: each run started, resumed or skipped, then evaluated.

use std::path::{Path, PathBuf};

use avn_env::metrics::Aggregate;

use super::spec::{CheckpointPick, ExperimentSpec};
use crate::train::{
    Context, EvalRecord, FolderLock, Progress, Result, RunConfig, RunOptions, SetKeys, StopRequest,
    TrainError, World, check_eval_sets, check_run_settings, checkpoint_config, checkpoints,
    eval_episode_ids, evaluate_checkpoint, invalid, io, tested_checkpoint, train,
};

/// What is done with a run of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// Trained from the start.
    Fresh,
    /// Continued from its latest checkpoint.
    Resumed,
    /// Finished earlier: only missing evaluations are run.
    Done,
}

/// What the caller hears while an experiment runs.
#[derive(Debug)]
pub enum RunEvent<'a> {
    /// Run `index` of `total` (from 0) begins.
    Run {
        /// The run directory.
        dir: &'a Path,
        /// What is done with it.
        status: RunStatus,
        /// Its place in the grid.
        index: usize,
        /// The grid's size.
        total: usize,
    },
    /// An update of the current run.
    Update(Progress<'a>),
    /// An extra evaluation of the current run starts.
    Evaluation {
        /// Its name.
        name: &'a str,
    },
}

/// Which part of an experiment's grid one call does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GridPart {
    /// Every run, then the evaluations (one process for the whole grid).
    #[default]
    All,
    /// Only the run of this grid index (from 0), started or continued, without evaluations:
    /// one task of a cluster's job array (`avn experiment --run N`).
    Run(usize),
    /// Only the evaluations of finished runs (`avn experiment --collect`, the job after the
    /// array); an unfinished run is an error naming it.
    Collect,
}

/// How [`run_experiment`] runs.
#[derive(Clone, Debug, Default)]
pub struct GridOptions {
    /// Continue unfinished runs (without it an unfinished run is an error, so that a second
    /// invocation never silently extends a run). [`GridPart::Run`] always continues.
    pub resume: bool,
    /// Write TensorBoard event files into each run directory.
    pub tensorboard: bool,
    /// A stop request passed to each run ([`crate::train::RunOptions::stop`]).
    pub stop: StopRequest,
    /// Which part of the grid.
    pub part: GridPart,
}

/// Whether the run in `dir` has all its updates and, when configured, its test.
pub(crate) fn finished(cfg: &RunConfig, dir: &Path) -> Result<bool> {
    let last = checkpoints(dir)?.first().map(|c| c.0);
    Ok(last == Some(cfg.train.num_updates)
        && (cfg.eval.test_episodes == 0 || dir.join("test.json").exists()))
}

fn refuse(dir: &Path, reason: &str) -> TrainError {
    invalid("run directory", dir.display(), reason)
}

/// Trains every run of `spec` that is not finished and evaluates each run's tested checkpoint
/// on the spec's extra evaluations (skipping those already written), or the part of that
/// `opts.part` names. A run directory made from another configuration is refused. One process
/// at a time holds the grid folder ([`GridPart::Run`] holds only its run's folder, so that a
/// job array's tasks run side by side).
/// Returns the run directories, in grid order ([`GridPart::Run`]: the one run's).
///
/// # Errors
/// Configuration, training, evaluation and file errors, each naming the run;
/// [`TrainError::Stopped`] when `opts.stop` stopped a run.
pub fn run_experiment(
    spec: &ExperimentSpec,
    opts: &GridOptions,
    events: &mut dyn FnMut(RunEvent<'_>),
) -> Result<Vec<PathBuf>> {
    let mut runs = spec.runs()?;
    let total = runs.len();
    let mut first_index = 0;
    if let GridPart::Run(i) = opts.part {
        if i >= total {
            return Err(invalid(
                "--run",
                i,
                format!("the grid has {total} runs, numbered 0 to {}", total - 1),
            ));
        }
        runs = vec![runs.swap_remove(i)];
        first_index = i;
    }
    // Every run's settings, its validation and test sets and every extra evaluation are checked
    // in every run's world before the first update, so that a bad second config fails now
    // rather than after the first has trained for hours.
    for (cfg, dir) in &runs {
        let context = || format!("run {}", dir.display());
        check_run_settings(cfg).context_with(context)?;
        let world = World::new(cfg).context_with(context)?;
        check_eval_sets(cfg, &world).context_with(context)?;
        for e in &spec.evaluations {
            world
                .check_set(SetKeys::EXPERIMENT, &e.scenes, &e.sounds, e.episodes)
                .context_with(|| format!("evaluation {:?}", e.name))?;
        }
    }
    // One `avn experiment` per grid folder at a time (each run's folder is locked by `train`).
    let out = spec.out.clone().unwrap_or_else(|| PathBuf::from("runs"));
    std::fs::create_dir_all(&out).map_err(io(&out))?;
    let _grid_lock = match opts.part {
        GridPart::Run(_) => None,
        GridPart::All | GridPart::Collect => Some(FolderLock::acquire(&out)?),
    };
    if opts.part == GridPart::Collect {
        let unfinished: Vec<String> = runs
            .iter()
            .filter(|(cfg, dir)| !finished(cfg, dir).unwrap_or(false))
            .map(|(_, dir)| dir.display().to_string())
            .collect();
        if !unfinished.is_empty() {
            return Err(invalid(
                "--collect",
                out.display(),
                format!(
                    "{} of {total} runs are not finished: {} (see `avn experiment SPEC --status`)",
                    unfinished.len(),
                    unfinished.join(", ")
                ),
            ));
        }
    }
    let resume = opts.resume || matches!(opts.part, GridPart::Run(_));
    let mut dirs = Vec::with_capacity(runs.len());
    for (offset, (cfg, dir)) in runs.into_iter().enumerate() {
        let index = first_index + offset;
        let config_path = dir.join("config.toml");
        // A run interrupted before its first checkpoint is started again from its own
        // config.toml (`train` with `resume` and no checkpoint), under its lock.
        let mut restart = false;
        let status = if !config_path.exists() {
            RunStatus::Fresh
        } else {
            let saved = RunConfig::from_file(&config_path)?;
            if saved != cfg {
                return Err(refuse(
                    &dir,
                    "holds a run of a different configuration (its config.toml differs from \
                     the experiment's); move it away or change the experiment's out",
                ));
            }
            if finished(&cfg, &dir)? {
                RunStatus::Done
            } else if checkpoints(&dir)?.is_empty() {
                restart = true;
                RunStatus::Fresh
            } else if resume {
                RunStatus::Resumed
            } else {
                return Err(refuse(
                    &dir,
                    "holds an unfinished run; pass --resume to continue it",
                ));
            }
        };
        events(RunEvent::Run {
            dir: &dir,
            status,
            index,
            total,
        });
        if status != RunStatus::Done {
            let run_opts = RunOptions {
                out: dir.clone(),
                resume: restart || status == RunStatus::Resumed,
                tensorboard: opts.tensorboard,
                device: None,
                stop: opts.stop.clone(),
            };
            train(cfg.clone(), &run_opts, &mut |p| events(RunEvent::Update(p)))
                .context_with(|| format!("run {}", dir.display()))?;
        }
        if matches!(opts.part, GridPart::Run(_)) {
            dirs.push(dir);
            continue;
        }
        for e in &spec.evaluations {
            let path = dir.join(format!("eval-{}.json", e.name));
            if path.exists() {
                continue;
            }
            let ckpt = match e.checkpoint {
                CheckpointPick::Best => tested_checkpoint(&dir)?,
                CheckpointPick::Last => checkpoints(&dir)?.first().map(|c| c.1.clone()),
            };
            let Some(ckpt) = ckpt else {
                return Err(refuse(&dir, "has no checkpoint to evaluate"));
            };
            events(RunEvent::Evaluation { name: &e.name });
            let world = World::new(&checkpoint_config(&ckpt)?)?;
            let m = evaluate_checkpoint(
                &ckpt,
                None,
                &e.scenes,
                &e.sounds,
                e.episodes,
                e.seed,
                Default::default(),
            )
            .context_with(|| format!("run {}", dir.display()))?;
            let ids = eval_episode_ids(&world, &e.scenes, &e.sounds, e.episodes, e.seed)?;
            EvalRecord::new(
                &ckpt,
                &e.scenes,
                world.sounds_label(&e.sounds),
                Aggregate::new(&m, e.seed),
            )
            .with_episode_set(e.seed, ids)
            .with_episodes(m)
            .write(&path)?;
        }
        dirs.push(dir);
    }
    Ok(dirs)
}
