//! A training run in a run directory: the resolved config, `metrics.jsonl`, checkpoints
//! (`ckpt-<update>.avnckpt`, `best.avnckpt`), `curves.png`, and the final test in `test.json`.

use std::io::Write;
use std::path::{Path, PathBuf};

use avn_contrastive::AfsoConfig;
use avn_env::metrics::Aggregate;
use avn_env::{EpisodeMetrics, MultiSceneEnv};
use avn_models::{AvNav, AvWan};
use avn_rl::{EvalConfig, Ppo, Trainer, TrainerConfig, UpdateReport, evaluate_policy};
use burn::prelude::*;

use super::agent::RunAgent;
use super::build::{self, World};
use super::choices::AgentKind;
use super::config::RunConfig;
use super::curves::draw_curves;
use super::error::{Context, Result, invalid, io};

/// How to start or continue a run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The run directory (created; it must not hold a run already unless `resume`).
    pub out: PathBuf,
    /// Continue the run in `out` from its latest checkpoint.
    pub resume: bool,
}

/// What the caller hears after each update.
#[derive(Debug)]
pub struct Progress<'a> {
    /// The update's report.
    pub report: &'a UpdateReport,
    /// The run's length in updates.
    pub total_updates: u64,
    /// The validation SPL and success, on updates that validated.
    pub validation: Option<(f64, f64)>,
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

/// An evaluation of a run's checkpoint, as written to the run directory (`test.json`, and an
/// experiment's `eval-<name>.json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvalRecord {
    /// The checkpoint's file name in the run directory.
    pub checkpoint: Option<String>,
    /// The scene set.
    pub scenes: String,
    /// The sound set.
    pub sounds: String,
    /// Means with 95 % bootstrap intervals.
    pub results: Aggregate,
    /// Every episode's metrics, in the episode set's order (the same order for every agent
    /// evaluated on the same set and seed, so that two records pair episode by episode); empty
    /// in records written before this field existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub episodes: Vec<EpisodeMetrics>,
}

impl EvalRecord {
    /// The record of evaluating `checkpoint` on `scenes` × `sounds`.
    pub fn new(checkpoint: &Path, scenes: &str, sounds: &str, results: Aggregate) -> Self {
        Self {
            checkpoint: checkpoint
                .file_name()
                .map(|n| n.to_string_lossy().into_owned()),
            scenes: scenes.to_owned(),
            sounds: sounds.to_owned(),
            results,
            episodes: Vec::new(),
        }
    }

    /// The same record holding every episode's metrics.
    #[must_use]
    pub fn with_episodes(mut self, episodes: Vec<EpisodeMetrics>) -> Self {
        self.episodes = episodes;
        self
    }

    /// Reads a record.
    ///
    /// # Errors
    /// An unreadable or malformed file, naming it.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(io(path))?;
        serde_json::from_str(&text).context_with(|| format!("reading {}", path.display()))
    }

    /// Writes the record atomically: indented, except that each episode takes one line.
    ///
    /// # Errors
    /// A file error.
    pub fn write(&self, path: &Path) -> Result<()> {
        let head = Self {
            episodes: Vec::new(),
            ..self.clone()
        };
        let mut text = serde_json::to_string_pretty(&head)?;
        if !self.episodes.is_empty() {
            // Drop the closing brace (and the newline before it), then append the episodes.
            let body_end = text.trim_end().trim_end_matches('}').trim_end().len();
            text.truncate(body_end);
            text.push_str(",\n  \"episodes\": [\n");
            let lines = self
                .episodes
                .iter()
                .map(|e| Ok(format!("    {}", serde_json::to_string(e)?)))
                .collect::<Result<Vec<_>>>()?;
            text.push_str(&lines.join(",\n"));
            text.push_str("\n  ]\n}");
        }
        text.push('\n');
        avn_rl::write_atomic(path, text.as_bytes())?;
        Ok(())
    }
}

/// The extra state a run keeps in its checkpoints.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
struct RunState {
    best_val_spl: Option<f64>,
    best_update: Option<u64>,
}

fn ckpt_name(update: u64) -> String {
    format!("ckpt-{update}.avnckpt")
}

/// The run's checkpoints `ckpt-<update>.avnckpt`, newest first.
pub fn checkpoints(dir: &Path) -> Result<Vec<(u64, PathBuf)>> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(io(dir))? {
        let p = e.map_err(io(dir))?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(u) = name
            .strip_prefix("ckpt-")
            .and_then(|r| r.strip_suffix(".avnckpt"))
            .and_then(|u| u.parse::<u64>().ok())
        {
            out.push((u, p));
        }
    }
    out.sort_by_key(|c| std::cmp::Reverse(c.0));
    Ok(out)
}

/// The checkpoint a run is tested with: `best.avnckpt` (best validation SPL) when the run has
/// one, else its latest `ckpt-<update>.avnckpt`.
///
/// # Errors
/// An unreadable run directory.
pub fn tested_checkpoint(dir: &Path) -> Result<Option<PathBuf>> {
    let best = dir.join("best.avnckpt");
    Ok(if best.exists() {
        Some(best)
    } else {
        checkpoints(dir)?.first().map(|c| c.1.clone())
    })
}

/// The trainer of agent `A` on its environments.
pub type AgentTrainer<A> = Trainer<A, MultiSceneEnv<<A as RunAgent>::SceneEnv>>;

/// Builds a trainer of agent `A` for `cfg` (fresh weights from the seed).
///
/// # Errors
/// Invalid settings; environment errors.
pub fn build_trainer<A: RunAgent>(cfg: &RunConfig, world: &World) -> Result<AgentTrainer<A>> {
    let dev = Device::flex().autodiff();
    let model = A::init(cfg, world, cfg.train.seed, &dev)?;
    let envs = build::training_envs::<A>(cfg, world)?;
    let trainer_cfg = TrainerConfig {
        ppo: cfg.ppo,
        num_steps: cfg.train.num_steps,
        num_updates: cfg.train.num_updates,
    };
    let mut ppo = Ppo::new(cfg.ppo, model, dev);
    if cfg.afso.enabled {
        let w = cfg.afso.weight;
        if !(w.is_finite() && w >= 0.0) {
            return Err(invalid("afso.weight", w, "must be finite and non-negative"));
        }
        let afso = AfsoConfig {
            temperature: cfg.afso.temperature,
            samples: cfg.afso.samples,
        }
        .build()?;
        ppo = ppo.with_aux(cfg.afso.weight, Box::new(afso));
    }
    Ok(Trainer::new(
        trainer_cfg,
        ppo,
        envs,
        A::layout(cfg, world, cfg.afso.enabled)?,
        cfg.train.seed,
    )?)
}

/// Refuses an evaluation on an unheard split (`val`, `test`) that contains a sound the run
/// trained on, as AFSO's released code exits when a training sound appears at evaluation. On
/// SoundSpaces data the episode files' splits decide the sounds, and nothing is checked.
///
/// # Errors
/// [`super::TrainError::Invalid`] naming the sound.
pub fn check_unheard(cfg: &RunConfig, world: &World, sounds: &str) -> Result<()> {
    if !matches!(sounds, "val" | "test") || world.data != super::WorldData::Embedded {
        return Ok(());
    }
    let rate = world.preset.params().sample_rate;
    let trained = avn_env::sound_set_by_name(&cfg.world.sounds, rate)?;
    let eval = avn_env::sound_set_by_name(sounds, rate)?;
    match eval.names().iter().find(|n| trained.names().contains(n)) {
        Some(name) => Err(invalid(
            "evaluation sounds",
            sounds,
            format!(
                "the unheard split contains {name:?}, a sound the run trained on \
                 (world.sounds = {:?}); evaluate it as heard sounds instead",
                cfg.world.sounds
            ),
        )),
        None => Ok(()),
    }
}

/// Evaluates `model` (plain device) on `n` episodes of `scenes` × `sounds`, with no
/// augmentation (evaluation environments have no sampler); actions are sampled or the argmax
/// as `eval.sample` says (unset: as the agent was released).
///
/// # Errors
/// As [`check_unheard`]; environment errors.
pub fn evaluate_model<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    model: &A,
    scenes: &str,
    sounds: &str,
    n: usize,
    seed: u64,
) -> Result<Vec<EpisodeMetrics>> {
    check_unheard(cfg, world, sounds)?;
    let (mut envs, lists) = build::eval_envs::<A>(cfg, world, scenes, sounds, n, seed)?;
    let sample = cfg.eval.sample.unwrap_or_else(A::samples_at_eval);
    Ok(evaluate_policy(
        model,
        A::layout(cfg, world, false)?,
        &mut envs,
        &lists,
        EvalConfig { sample, seed },
        &Device::flex(),
    )?)
}

/// Loads agent `A`'s model from a checkpoint in a run directory (its `config.toml` beside it).
///
/// # Errors
/// A missing or unreadable config or checkpoint; a checkpoint of another network.
pub fn load_checkpoint_model<A: RunAgent>(ckpt: &Path) -> Result<(RunConfig, World, A)> {
    let cfg = checkpoint_config(ckpt)?;
    let world = World::new(&cfg)?;
    let fresh = A::init(&cfg, &world, cfg.train.seed, &Device::flex())?;
    let (model, _) = avn_rl::load_model(ckpt, fresh)?;
    Ok((cfg, world, model))
}

/// The run configuration beside a checkpoint.
///
/// # Errors
/// A missing or malformed `config.toml`.
pub fn checkpoint_config(ckpt: &Path) -> Result<RunConfig> {
    let dir = ckpt.parent().unwrap_or(Path::new("."));
    RunConfig::from_file(&dir.join("config.toml"))
        .context_with(|| format!("the run configuration beside {}", ckpt.display()))
}

/// Evaluates a run's checkpoint, whichever agent it trained, in its own world or in `world`
/// (e.g. SoundSpaces data for an agent trained on the embedded world; the spectrograms must
/// have the same shape).
///
/// `sample` overrides the run's `eval.sample` (`None`: the run's setting, else the agent's
/// release default).
///
/// # Errors
/// As [`load_checkpoint_model`] and [`evaluate_model`]; a world whose spectrograms differ.
pub fn evaluate_checkpoint(
    ckpt: &Path,
    world: Option<&World>,
    scenes: &str,
    sounds: &str,
    n: usize,
    seed: u64,
    sample: Option<bool>,
) -> Result<Vec<EpisodeMetrics>> {
    fn run<A: RunAgent>(
        ckpt: &Path,
        world: Option<&World>,
        (scenes, sounds, n, seed): (&str, &str, usize, u64),
        sample: Option<bool>,
    ) -> Result<Vec<EpisodeMetrics>> {
        let (mut cfg, own, model) = load_checkpoint_model::<A>(ckpt)?;
        if sample.is_some() {
            cfg.eval.sample = sample;
        }
        let world = match world {
            Some(w) => {
                let (ours, theirs) = (
                    build::spectrogram_shape(own.preset)?,
                    build::spectrogram_shape(w.preset)?,
                );
                if ours != theirs {
                    return Err(invalid(
                        "evaluation world",
                        w.preset.as_str(),
                        format!(
                            "{} was trained on {ours:?} spectrograms ({}), this world gives \
                             {theirs:?}",
                            ckpt.display(),
                            own.preset.as_str()
                        ),
                    ));
                }
                w
            }
            None => &own,
        };
        evaluate_model(&cfg, world, &model, scenes, sounds, n, seed)
    }
    let what = (scenes, sounds, n, seed);
    match checkpoint_config(ckpt)?.model.agent {
        AgentKind::AvNav => run::<AvNav>(ckpt, world, what, sample),
        AgentKind::AvWan => run::<AvWan>(ckpt, world, what, sample),
    }
}

fn keep_metrics_up_to(path: &Path, updates: u64) -> Result<()> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(());
    };
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            serde_json::from_str::<serde_json::Value>(l)
                .ok()
                .and_then(|v| v["update"].as_u64())
                .is_some_and(|u| u < updates)
        })
        .collect();
    let mut s = kept.join("\n");
    if !s.is_empty() {
        s.push('\n');
    }
    avn_rl::write_atomic(path, s.as_bytes())?;
    Ok(())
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
    let cfg = if opts.resume {
        RunConfig::from_file(&config_path)
            .context_with(|| format!("--resume {}: the run's config", dir.display()))?
    } else {
        let leftovers =
            dir.is_dir() && (dir.join("metrics.jsonl").exists() || !checkpoints(dir)?.is_empty());
        if config_path.exists() || leftovers {
            return Err(invalid(
                "--out",
                dir.display(),
                "already holds a run (config.toml, metrics.jsonl or checkpoints); pass --resume \
                 to continue it or choose another --out",
            ));
        }
        if cfg.train.checkpoint_interval == 0 {
            return Err(invalid(
                "train.checkpoint_interval",
                0,
                "must be at least 1",
            ));
        }
        if cfg.train.keep_checkpoints == Some(0) {
            return Err(invalid(
                "train.keep_checkpoints",
                0,
                "must be at least 1 (leave it out to keep every checkpoint)",
            ));
        }
        cfg
    };
    match cfg.model.agent {
        AgentKind::AvNav => train_agent::<AvNav>(cfg, opts, progress),
        AgentKind::AvWan => train_agent::<AvWan>(cfg, opts, progress),
    }
}

/// [`train`] for agent `A`.
fn train_agent<A: RunAgent>(
    cfg: RunConfig,
    opts: &RunOptions,
    progress: &mut dyn FnMut(Progress<'_>),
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
        let trainer = build_trainer::<A>(&cfg, &world)?;
        for (what, scenes, sounds, n) in [
            (
                "eval.val",
                &cfg.eval.val_scenes,
                &cfg.eval.val_sounds,
                cfg.eval.val_episodes,
            ),
            (
                "eval.test",
                &cfg.eval.test_scenes,
                &cfg.eval.test_sounds,
                cfg.eval.test_episodes,
            ),
        ] {
            build::check_episode_count("eval.val_episodes / eval.test_episodes", n)?;
            if n > 0 {
                build::eval_episodes(&world, scenes, sounds, 1, 0)
                    .context_with(|| format!("{what}_scenes / {what}_sounds"))?;
            }
        }
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let metrics = dir.join("metrics.jsonl");
        if opts.resume && metrics.exists() {
            std::fs::remove_file(&metrics).map_err(io(&metrics))?;
        }
        avn_rl::write_atomic(&config_path, cfg.to_toml().as_bytes())?;
        (trainer, RunState::default(), world)
    };
    let metrics_path = dir.join("metrics.jsonl");
    let mut metrics = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&metrics_path)
        .map_err(io(&metrics_path))?;
    let total = cfg.train.num_updates;
    let val_seed = avn_core::seed::derive_named(cfg.train.seed, "val");
    while trainer.updates_done() < total {
        let report = trainer.update()?;
        let done = trainer.updates_done();
        let mut validation = None;
        let mut val_agg = None;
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
            let agg = Aggregate::new(&m, val_seed);
            validation = Some((agg.spl.mean, agg.success.mean));
            val_agg = Some(agg);
        }
        let mut line = serde_json::json!({
            "update": report.update,
            "frames": report.frames,
            "fps": report.frames_per_second(),
            "lr": report.stats.lr,
            "clip": report.stats.clip,
            "policy_loss": report.stats.policy_loss,
            "value_loss": report.stats.value_loss,
            "entropy": report.stats.entropy,
            "grad_norm": report.stats.grad_norm,
            "episodes": report.episodes,
            "env_s": report.seconds[0],
            "infer_s": report.seconds[1],
            "learn_s": report.seconds[2],
        });
        if let Some(w) = report.window {
            line["reward"] = w.reward.into();
            line["success"] = w.success.into();
            line["spl"] = w.spl.into();
            line["stopped"] = w.stopped.into();
            line["stop_hops"] = w.stop_hops.into();
            line["goal_visited"] = w.goal_visited.into();
            line["episode_length"] = w.length.into();
        }
        for (name, value, weight) in &report.stats.aux {
            line[format!("{name}_loss")] = (*value).into();
            line[format!("{name}_weight")] = (*weight).into();
        }
        if let Some(agg) = val_agg {
            line["val_spl"] = agg.spl.mean.into();
            line["val_success"] = agg.success.mean.into();
            line["val_stopped"] = agg.stopped.mean.into();
            line["val_stop_hops"] = agg.mean_stop_hops().into();
            line["val_goal_visited"] = agg.goal_visited.mean.into();
        }
        writeln!(metrics, "{line}").map_err(io(&metrics_path))?;
        let improved =
            validation.is_some_and(|(spl, _)| state.best_val_spl.is_none_or(|b| spl > b));
        if improved {
            state.best_val_spl = validation.map(|v| v.0);
            state.best_update = Some(done);
        }
        let extra = serde_json::to_value(state)?;
        if done % cfg.train.checkpoint_interval == 0 || done == total {
            trainer.save_checkpoint(&dir.join(ckpt_name(done)), extra.clone())?;
            if let Some(keep) = cfg.train.keep_checkpoints {
                for (_, old) in checkpoints(dir)?.into_iter().skip(keep) {
                    std::fs::remove_file(&old).map_err(io(&old))?;
                }
            }
            draw_curves(&metrics_path, &dir.join("curves.png"))?;
        }
        if improved {
            trainer.save_checkpoint(&dir.join("best.avnckpt"), extra)?;
        }
        progress(Progress {
            report: &report,
            total_updates: total,
            validation,
            best_val_spl: state.best_val_spl,
        });
    }
    draw_curves(&metrics_path, &dir.join("curves.png"))?;
    let tested = tested_checkpoint(dir)?;
    let mut test = None;
    if cfg.eval.test_episodes > 0
        && let Some(ckpt) = &tested
    {
        let (_, _, model) = load_checkpoint_model::<A>(ckpt)?;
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
        EvalRecord::new(
            ckpt,
            &cfg.eval.test_scenes,
            world.sounds_label(&cfg.eval.test_sounds),
            agg,
        )
        .with_episodes(m)
        .write(&dir.join("test.json"))?;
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
