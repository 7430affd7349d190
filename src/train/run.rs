//! A training run in a run directory: the resolved config, `metrics.jsonl`, checkpoints
//! (`ckpt-<update>.avnckpt`, `best.avnckpt`), `curves.png`, and the final test in `test.json`.

use std::path::PathBuf;

use avn_env::metrics::Aggregate;
use avn_rl::{AppendFile, UpdateReport};

use super::agents::{ForAgent, RunAgent};
use super::choices::DeviceChoice;
use super::config::RunConfig;
use super::curves::draw_curves;
use super::envs::eval_episode_ids;
use super::error::{Context, Result, TrainError, invalid, io};
use super::evaluate::{evaluate_model, load_checkpoint_model_on};
use super::lock::FolderLock;
use super::metrics_line::metrics_line;
use super::record::EvalRecord;
use super::run_checks::{
    check_eval_sets, check_new_run_folder, check_run_settings, refuse_links_in_run,
    refuse_restart_of_a_run_that_had_checkpoints, run_tested_checkpoint,
};
use super::run_dir::{checkpoints, ckpt_name, keep_metrics_up_to};
use super::stop::{StopRequest, signal_name};
use super::tensorboard::TensorBoardLog;
use super::trainer::build_trainer;
use super::world::World;

/// How to start or continue a run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The run directory (created; it must not hold a run already unless `resume`).
    pub out: PathBuf,
    /// Continue the run in `out` from its latest checkpoint.
    pub resume: bool,
    /// Write TensorBoard event files beside `metrics.jsonl` (`avn train --no-tensorboard`
    /// turns it off).
    pub tensorboard: bool,
    /// Where to run, over the config's `model.device` (a resumed run may continue on another
    /// device: checkpoints hold no device).
    pub device: Option<DeviceChoice>,
    /// Checked after every update: once set, the run writes a checkpoint at that update and
    /// returns [`TrainError::Stopped`] (`avn` sets it from SIGTERM, SIGUSR1 and Ctrl-C).
    pub stop: StopRequest,
}

impl RunOptions {
    /// A new run in `out`, with TensorBoard event files.
    pub fn new(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            resume: false,
            tensorboard: true,
            device: None,
            stop: StopRequest::new(),
        }
    }
}

/// What the caller hears after each update.
#[derive(Debug)]
pub struct Progress<'a> {
    /// The update's report.
    pub report: &'a UpdateReport,
    /// The run's length in updates.
    pub total_updates: u64,
    /// The validation's means and intervals, on updates that validated.
    pub validation: Option<&'a Aggregate>,
    /// The best validation SPL so far.
    pub best_val_spl: Option<f64>,
}

/// The end of a run.
#[derive(Debug)]
pub struct RunSummary {
    /// The run directory.
    pub dir: PathBuf,
    /// Updates done.
    pub updates: u64,
    /// Environment steps done.
    pub frames: u64,
    /// The checkpoint that was tested (best validation SPL, else the last).
    pub tested: Option<PathBuf>,
    /// The final test, when configured.
    pub test: Option<Aggregate>,
}

/// The extra state a run keeps in its checkpoints.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
struct RunState {
    best_val_spl: Option<f64>,
    best_update: Option<u64>,
}

/// Runs (or continues) a training run, calling `progress` after every update.
///
/// # Errors
/// Configuration, environment, checkpoint and file errors, each naming what failed.
pub fn train(
    cfg: RunConfig,
    opts: &RunOptions,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<RunSummary> {
    let dir = &opts.out;
    let config_path = dir.join("config.toml");
    // A resumed run is locked before anything of it is read; a new one once its folder is
    // made (train_agent), after every check that needs no folder.
    let _lock = if opts.resume {
        if !dir.is_dir() {
            return Err(invalid(
                "--resume",
                dir.display(),
                "is not a folder (a run folder made by `avn train --out`)",
            ));
        }
        let lock = FolderLock::acquire(dir)?;
        refuse_links_in_run(dir)?;
        Some(lock)
    } else {
        None
    };
    let mut cfg = if opts.resume {
        let cfg = RunConfig::from_file(&config_path)
            .context_with(|| format!("--resume {}: the run's config", dir.display()))?;
        check_run_settings(&cfg)
            .context_with(|| format!("--resume {}: the run's config.toml", dir.display()))?;
        cfg
    } else {
        check_new_run_folder(dir)?;
        check_run_settings(&cfg)?;
        cfg
    };
    if let Some(d) = opts.device {
        cfg.model.device = d;
    }
    struct Work<'a> {
        cfg: RunConfig,
        opts: &'a RunOptions,
        progress: &'a mut dyn FnMut(Progress<'_>),
    }
    impl ForAgent for Work<'_> {
        type Output = Result<RunSummary>;
        fn run<A: RunAgent>(self) -> Self::Output {
            train_agent::<A>(self.cfg, self.opts, self.progress)
        }
    }
    cfg.model.agent.dispatch(Work {
        cfg,
        opts,
        progress,
    })
}

/// The file where a run that ended with an error (or was stopped) says why, for
/// `avn experiment --status`; removed when the run finishes.
pub const LAST_ERROR_FILE: &str = "last_error.txt";

/// [`train`] for agent `A`: the run, then its outcome recorded in [`LAST_ERROR_FILE`] while its
/// folder is still locked.
fn train_agent<A: RunAgent>(
    cfg: RunConfig,
    opts: &RunOptions,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<RunSummary> {
    let mut hold = RunHold::default();
    let dir = &opts.out;
    let result = run_agent::<A>(cfg, opts, progress, &mut hold).map_err(|e| {
        // "--resume continues from the last one" is wrong before the first checkpoint.
        let early = matches!(e, TrainError::Rl(avn_rl::Error::Diverged { .. }))
            && checkpoints(dir).is_ok_and(|c| c.is_empty());
        if early {
            TrainError::Context {
                context: format!(
                    "{}: no checkpoint had been written yet, so there is nothing to resume: \
                     change the settings and train into a new --out (or remove this folder)",
                    dir.display()
                ),
                source: Box::new(e),
            }
        } else {
            e
        }
    });
    // Only a run that began training records how it ended: a refusal leaves the folder as it
    // was, and another process's folder is never written.
    let ours = opts.resume || hold.lock.is_some();
    if ours && hold.started && dir.join("config.toml").exists() {
        let record = dir.join(LAST_ERROR_FILE);
        match &result {
            Ok(_) => {
                if record.exists() {
                    std::fs::remove_file(&record).map_err(io(&record))?;
                }
            }
            Err(e) => {
                let _ = avn_rl::write_atomic(&record, format!("{e}\n").as_bytes());
            }
        }
    }
    result
}

/// What [`run_agent`] leaves to [`train_agent`]: a new run's lock (a resumed run's is held by
/// [`train`]), kept until the outcome is recorded, and whether training began.
#[derive(Default)]
struct RunHold {
    lock: Option<FolderLock>,
    started: bool,
}

fn run_agent<A: RunAgent>(
    cfg: RunConfig,
    opts: &RunOptions,
    progress: &mut dyn FnMut(Progress<'_>),
    hold: &mut RunHold,
) -> Result<RunSummary> {
    let dir = &opts.out;
    let config_path = dir.join("config.toml");
    // A run stopped before its first checkpoint has nothing to continue from: --resume starts
    // it again from its config.toml, dropping the metrics of the lost updates.
    let ckpts = if opts.resume {
        checkpoints(dir)?
    } else {
        Vec::new()
    };
    if opts.resume && ckpts.is_empty() {
        refuse_restart_of_a_run_that_had_checkpoints(&cfg, dir)?;
    }
    let (mut trainer, mut state, world) = if let Some((_, latest)) = ckpts.first() {
        let world = World::new(&cfg)?;
        let mut trainer = build_trainer::<A>(&cfg, &world)?;
        let extra = trainer.load_checkpoint(latest).context_with(|| {
            format!(
                "resuming from {} (older checkpoints: {})",
                latest.display(),
                ckpts
                    .iter()
                    .skip(1)
                    .map(|c| c.0.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?;
        let state: RunState = serde_json::from_value(extra).unwrap_or_default();
        keep_metrics_up_to(&dir.join("metrics.jsonl"), trainer.updates_done())?;
        (trainer, state, world)
    } else {
        // Everything is checked before the run directory is touched, so that a bad value
        // leaves nothing behind that would block the corrected config or --resume.
        let world = World::new(&cfg)?;
        check_eval_sets(&cfg, &world)?;
        let trainer = build_trainer::<A>(&cfg, &world)?;
        if !opts.resume {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
            hold.lock = Some(FolderLock::acquire(dir)?);
            // Again under the lock: another process may have started a run here meanwhile.
            check_new_run_folder(dir)?;
        }
        // A restart (a run stopped before its first checkpoint) drops what that run wrote: the
        // metrics of its lost updates and a best checkpoint from before its first numbered one
        // (the same updates write it again).
        if opts.resume {
            for stale in [dir.join("metrics.jsonl"), dir.join("best.avnckpt")] {
                if stale.exists() {
                    std::fs::remove_file(&stale).map_err(io(&stale))?;
                }
            }
        }
        avn_rl::write_atomic(&config_path, cfg.to_toml().as_bytes())?;
        (trainer, RunState::default(), world)
    };
    let metrics_path = dir.join("metrics.jsonl");
    let mut metrics = AppendFile::open(&metrics_path)?;
    let mut tensorboard = if opts.tensorboard {
        Some(TensorBoardLog::create(dir)?)
    } else {
        None
    };
    hold.started = true;
    let total = cfg.train.num_updates;
    let val_seed = avn_core::seed::derive_named(cfg.train.seed, "val");
    while trainer.updates_done() < total {
        let report = trainer.update()?;
        let done = trainer.updates_done();
        let mut validation = None;
        if cfg.eval.interval > 0 && cfg.eval.val_episodes > 0 && done % cfg.eval.interval == 0 {
            let m = evaluate_model(
                &cfg,
                &world,
                &trainer.inference_model(),
                &cfg.eval.val_scenes,
                &cfg.eval.val_sounds,
                cfg.eval.val_episodes,
                val_seed,
            )?;
            validation = Some(Aggregate::new(&m, val_seed));
        }
        let line = metrics_line(&report, validation.as_ref());
        metrics.append(format!("{line}\n").as_bytes())?;
        if let Some(tb) = &mut tensorboard {
            tb.write_line(&line)?;
        }
        let improved =
            validation.is_some_and(|v| state.best_val_spl.is_none_or(|b| v.spl.mean > b));
        if improved {
            state.best_val_spl = validation.map(|v| v.spl.mean);
            state.best_update = Some(done);
        }
        let extra = serde_json::to_value(state)?;
        // The best checkpoint is written before the numbered one whose state names it: a crash
        // between the two leaves an older numbered checkpoint, and the resumed run repeats this
        // update bit for bit, validates the same and writes the same best again. (The other
        // order let a crash leave a numbered checkpoint naming a best that was never written.)
        if improved {
            trainer.save_checkpoint(&dir.join("best.avnckpt"), extra.clone())?;
        }
        let stop = opts.stop.requested().filter(|_| done < total);
        if done % cfg.train.checkpoint_interval == 0 || done == total || stop.is_some() {
            trainer.save_checkpoint(&dir.join(ckpt_name(done)), extra)?;
            if let Some(keep) = cfg.train.keep_checkpoints {
                for (_, old) in checkpoints(dir)?.into_iter().skip(keep) {
                    std::fs::remove_file(&old).map_err(io(&old))?;
                }
            }
            draw_curves(&metrics_path, &dir.join("curves.png"))?;
        }
        progress(Progress {
            report: &report,
            total_updates: total,
            validation: validation.as_ref(),
            best_val_spl: state.best_val_spl,
        });
        if let Some(signal) = stop {
            return Err(TrainError::Stopped {
                dir: dir.clone(),
                update: done,
                signal: signal_name(signal),
            });
        }
    }
    draw_curves(&metrics_path, &dir.join("curves.png"))?;
    let tested = run_tested_checkpoint(dir, state.best_update)?;
    let mut test = None;
    if cfg.eval.test_episodes > 0
        && let Some(ckpt) = &tested
    {
        let (_, _, model) = load_checkpoint_model_on::<A>(ckpt, Some(cfg.model.device))?;
        let seed = avn_core::seed::derive_named(cfg.train.seed, "test");
        let m = evaluate_model(
            &cfg,
            &world,
            &model,
            &cfg.eval.test_scenes,
            &cfg.eval.test_sounds,
            cfg.eval.test_episodes,
            seed,
        )?;
        let agg = Aggregate::new(&m, seed);
        let (scenes, sounds) = (&cfg.eval.test_scenes, &cfg.eval.test_sounds);
        let ids = eval_episode_ids(&world, scenes, sounds, cfg.eval.test_episodes, seed)?;
        EvalRecord::new(ckpt, scenes, world.sounds_label(sounds), agg)
            .with_episode_set(seed, ids)
            .with_episodes(m)
            .write(&dir.join("test.json"))?;
        if let Some(tb) = &mut tensorboard {
            tb.write_test(&agg, trainer.frames() as i64)?;
        }
        test = Some(agg);
    }
    Ok(RunSummary {
        dir: dir.clone(),
        updates: trainer.updates_done(),
        frames: trainer.frames(),
        tested,
        test,
    })
}
