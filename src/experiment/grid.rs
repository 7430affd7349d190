//! Running an experiment's grid: each run started, resumed or skipped, then evaluated.

use std::path::{Path, PathBuf};

use avn_env::metrics::Aggregate;

use super::spec::{CheckpointPick, ExperimentSpec};
use crate::train::{
    Context, EvalRecord, FolderLock, Progress, Result, RunConfig, RunOptions, SetKeys, TrainError,
    World, check_run_settings, checkpoint_config, checkpoints, eval_episode_ids,
    evaluate_checkpoint, invalid, io, tested_checkpoint, train,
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

/// Whether the run in `dir` has all its updates and, when configured, its test.
fn finished(cfg: &RunConfig, dir: &Path) -> Result<bool> {
    let last = checkpoints(dir)?.first().map(|c| c.0);
    Ok(last == Some(cfg.train.num_updates)
        && (cfg.eval.test_episodes == 0 || dir.join("test.json").exists()))
}

fn refuse(dir: &Path, reason: &str) -> TrainError {
    invalid("run directory", dir.display(), reason)
}

/// Trains every run of `spec` that is not finished and evaluates each run's tested checkpoint
/// on the spec's extra evaluations (skipping those already written). An unfinished run is
/// continued only with `resume`; without it, it is an error, so that a second invocation never
/// silently extends a run. A run directory made from another configuration is refused. With
/// `tensorboard`, each run writes TensorBoard event files into its directory.
/// Returns the run directories, in grid order.
///
/// # Errors
/// Configuration, training, evaluation and file errors, each naming the run.
pub fn run_experiment(
    spec: &ExperimentSpec,
    resume: bool,
    tensorboard: bool,
    events: &mut dyn FnMut(RunEvent<'_>),
) -> Result<Vec<PathBuf>> {
    let runs = spec.runs()?;
    // Every run's settings, its validation and test sets and every extra evaluation are checked
    // in every run's world before the first update, so that a bad second config fails now
    // rather than after the first has trained for hours.
    for (cfg, dir) in &runs {
        let context = || format!("run {}", dir.display());
        check_run_settings(cfg).context_with(context)?;
        let world = World::new(cfg).context_with(context)?;
        let e = &cfg.eval;
        for (keys, scenes, sounds, n) in [
            (SetKeys::VAL, &e.val_scenes, &e.val_sounds, e.val_episodes),
            (
                SetKeys::TEST,
                &e.test_scenes,
                &e.test_sounds,
                e.test_episodes,
            ),
        ] {
            if n > 0 {
                world
                    .check_set(keys, scenes, sounds, n)
                    .context_with(context)?;
            }
        }
        for e in &spec.evaluations {
            world
                .check_set(SetKeys::EXPERIMENT, &e.scenes, &e.sounds, e.episodes)
                .context_with(|| format!("evaluation {:?}", e.name))?;
        }
    }
    // One `avn experiment` per grid folder at a time (each run's folder is locked by `train`).
    let out = spec.out.clone().unwrap_or_else(|| PathBuf::from("runs"));
    std::fs::create_dir_all(&out).map_err(io(&out))?;
    let _grid_lock = FolderLock::acquire(&out)?;
    let total = runs.len();
    let mut dirs = Vec::with_capacity(total);
    for (index, (cfg, dir)) in runs.into_iter().enumerate() {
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
            let opts = RunOptions {
                out: dir.clone(),
                resume: restart || status == RunStatus::Resumed,
                tensorboard,
                device: None,
            };
            train(cfg.clone(), &opts, &mut |p| events(RunEvent::Update(p)))
                .context_with(|| format!("run {}", dir.display()))?;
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
