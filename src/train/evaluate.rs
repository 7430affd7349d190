//! Evaluating a model or a run's checkpoint on an evaluation set: the same episodes for every
//! agent, no augmentation, and a refusal of "unheard" sounds the run trained on.

use std::path::Path;

use avn_env::EpisodeMetrics;
use avn_rl::{EvalConfig, evaluate_policy};

use super::agents::{ForAgent, RunAgent, eval_action_choice};
use super::choices::DeviceChoice;
use super::config::RunConfig;
use super::device::Devices;
use super::envs::eval_envs;
use super::error::{Context, Result, invalid};
use super::world::{World, WorldData, spectrogram_shape};

/// Refuses an evaluation on an unheard split (`val`, `test`) that contains a sound the run
/// trained on, as AFSO's released code exits when a training sound appears at evaluation. On
/// SoundSpaces data the episode files' splits decide the sounds, and nothing is checked.
///
/// # Errors
/// [`super::TrainError::Invalid`] naming the sound.
pub fn check_unheard(cfg: &RunConfig, world: &World, sounds: &str) -> Result<()> {
    if !matches!(sounds, "val" | "test") || world.data != WorldData::Embedded {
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
    let (mut envs, lists) = eval_envs::<A>(cfg, world, scenes, sounds, n, seed)?;
    Ok(evaluate_policy(
        model,
        A::layout(cfg, world, false)?,
        &mut envs,
        &lists,
        EvalConfig {
            actions: eval_action_choice::<A>(cfg),
            seed,
        },
        &Devices::of(cfg.model.device)?.infer,
    )?)
}

/// Loads agent `A`'s model from a checkpoint in a run directory (its `config.toml` beside it).
///
/// # Errors
/// A missing or unreadable config or checkpoint; a checkpoint of another network.
pub fn load_checkpoint_model<A: RunAgent>(ckpt: &Path) -> Result<(RunConfig, World, A)> {
    load_checkpoint_model_on(ckpt, None)
}

/// [`load_checkpoint_model`] on `device` (plain, for inference) instead of the run's
/// `model.device`; the returned config says the device the model is on. A checkpoint holds no
/// device: one trained on any backend loads on any other.
///
/// # Errors
/// As [`load_checkpoint_model`]; a device this build does not have.
pub fn load_checkpoint_model_on<A: RunAgent>(
    ckpt: &Path,
    device: Option<DeviceChoice>,
) -> Result<(RunConfig, World, A)> {
    let mut cfg = checkpoint_config(ckpt)?;
    if let Some(d) = device {
        cfg.model.device = d;
    }
    let world = World::new(&cfg)?;
    let dev = Devices::of(cfg.model.device)?.infer;
    let fresh = A::init(&cfg, &world, cfg.train.seed, &dev)?;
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
/// `over` changes how the run's checkpoint is evaluated ([`CheckpointOverrides`]).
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
    over: CheckpointOverrides,
) -> Result<Vec<EpisodeMetrics>> {
    struct Work<'a> {
        ckpt: &'a Path,
        world: Option<&'a World>,
        scenes: &'a str,
        sounds: &'a str,
        n: usize,
        seed: u64,
        over: CheckpointOverrides,
    }
    impl ForAgent for Work<'_> {
        type Output = Result<Vec<EpisodeMetrics>>;
        fn run<A: RunAgent>(self) -> Self::Output {
            let Work {
                ckpt,
                world,
                scenes,
                sounds,
                n,
                seed,
                over,
            } = self;
            let (mut cfg, own, model) = load_checkpoint_model_on::<A>(ckpt, over.device)?;
            if over.sample.is_some() {
                cfg.eval.sample = over.sample;
            }
            let world = match world {
                Some(w) => {
                    let (ours, theirs) =
                        (spectrogram_shape(own.preset)?, spectrogram_shape(w.preset)?);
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
    }
    checkpoint_config(ckpt)?.model.agent.dispatch(Work {
        ckpt,
        world,
        scenes,
        sounds,
        n,
        seed,
        over,
    })
}

/// How an evaluation of a checkpoint departs from its run's config.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CheckpointOverrides {
    /// Sample actions (`true`) or take the argmax, over the run's `eval.sample` (`None`: the
    /// run's setting, else the agent's release default).
    pub sample: Option<bool>,
    /// Where the network runs, over the run's `model.device`.
    pub device: Option<DeviceChoice>,
}
