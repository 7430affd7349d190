//! Composition: from a [`RunConfig`] to environments, episodes, the model and its layout.

use std::sync::Arc;

use avn_acoustics::sources::SoundSet;
use avn_acoustics::{RirConfig, SourceSampler, SpectrogramConfig};
use avn_augment::{AfsoSampler, AfsoSamplerConfig};
use avn_core::seed::derive_named;
use avn_env::sensors::{DepthConfig, RenderedRirs, RirSource};
use avn_env::soundspaces::{Dataset, Layout, LoadOptions, SoundSpacesData, SoundSpacesRirs};
use avn_env::{
    AudioGoalConfig, AudioGoalEnv, EpisodeIter, EpisodeSampling, EpisodeSpec, MultiSceneEnv,
    Preset, SamplerHooks, Scene, SceneSet, VecEnv,
};
use avn_models::{AvNavConfig, Visual};
use avn_rl::ObsLayout;

use super::agent::{RunAgent, agent_scene_env};
use super::choices::{DataSource, ModelPreset};
use super::config::RunConfig;
use super::error::{Context, Result, invalid};

/// Bytes of impulse-response spectra each scene's environment may cache.
const RIR_CACHE_BYTES: usize = 24 << 20;

/// Evaluation environments (one per scene) and each one's episodes.
pub type EvalEnvs<E> = (Vec<E>, Vec<Vec<EpisodeSpec>>);

/// Scenes, each with its episodes.
pub type SceneEpisodes = Vec<(Scene, Vec<EpisodeSpec>)>;

/// Where a run's scenes, episodes, sounds and impulse responses come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum WorldData {
    /// The procedural homes: scene sets `train` / `val` / `test`, episodes drawn on them, sounds
    /// by name, responses rendered from the geometry.
    Embedded,
    /// SoundSpaces' files: a scene set is a split (`train_telephone`, …) whose episode files
    /// give the scenes, the episodes and their sounds (the sound settings are not used), and
    /// responses are read from the RIR tree. Scenes have no meshes: audio-only agents.
    SoundSpaces(Layout),
}

/// The most episodes a scene's list or an evaluation of the embedded world may hold, checked
/// before any is made.
pub const MAX_EPISODES: usize = 1_000_000;

/// `Ok` when `n` episodes are within [`MAX_EPISODES`], else an error naming `name`.
pub(crate) fn check_episode_count(name: &'static str, n: usize) -> Result<()> {
    if n > MAX_EPISODES {
        return Err(invalid(
            name,
            n,
            "at most 1 000 000 per scene or evaluation (MAX_EPISODES)",
        ));
    }
    Ok(())
}

/// The world of a configuration: preset, data and impulse-response source.
pub struct World {
    /// The world preset (for SoundSpaces data, the dataset's: its grid and audio rate).
    pub preset: Preset,
    /// Where impulse responses come from.
    pub rirs: Arc<dyn RirSource>,
    /// Where scenes and episodes come from.
    pub data: WorldData,
}

impl World {
    /// The world of `cfg`: `world.data` is `embedded` or `soundspaces:ROOT` (SoundSpaces' `data/`
    /// folder), whose dataset `world.preset` names (`mp3d-like` → `mp3d`, `replica-like` →
    /// `replica`).
    ///
    /// # Errors
    /// A SoundSpaces root that is not a folder, the `compact` preset with SoundSpaces data, or
    /// `world.max_steps = 0`.
    pub fn new(cfg: &RunConfig) -> Result<Self> {
        let preset = cfg.world.preset;
        if cfg.world.max_steps == 0 {
            return Err(invalid(
                "world.max_steps",
                0,
                "must be at least 1 (SoundSpaces: 500)",
            ));
        }
        let root = match &cfg.world.data {
            DataSource::SoundSpaces(root) => root,
            DataSource::Embedded => {
                let rirs: Arc<dyn RirSource> = Arc::new(RenderedRirs::new(RirConfig {
                    sample_rate: preset.params().sample_rate,
                    ..RirConfig::default()
                })?);
                return Ok(Self {
                    preset,
                    rirs,
                    data: WorldData::Embedded,
                });
            }
        };
        let dataset = match preset {
            Preset::MpLike => Dataset::Mp3d,
            Preset::ReplicaLike => Dataset::Replica,
            Preset::Compact => {
                return Err(invalid(
                    "world.preset",
                    "compact",
                    "SoundSpaces data is mp3d-like (Matterport3D) or replica-like (Replica)",
                ));
            }
        };
        Self::soundspaces(root.clone(), dataset)
    }

    /// The world of SoundSpaces data under `root` (SoundSpaces' `data/` folder).
    ///
    /// # Errors
    /// A root that is not a readable folder.
    pub fn soundspaces(root: impl Into<std::path::PathBuf>, dataset: Dataset) -> Result<Self> {
        let layout = Layout::new(root, dataset)?;
        Ok(Self {
            preset: dataset.preset(),
            rirs: Arc::new(SoundSpacesRirs::new(layout.clone())),
            data: WorldData::SoundSpaces(layout),
        })
    }

    /// How the sounds of an evaluation are named in records: `sounds` on the embedded world,
    /// `episodes` on SoundSpaces data (the episode files name them).
    pub fn sounds_label<'a>(&self, sounds: &'a str) -> &'a str {
        match self.data {
            WorldData::Embedded => sounds,
            WorldData::SoundSpaces(_) => "episodes",
        }
    }

    /// The scenes of `set` with their episodes, and the sounds those play.
    ///
    /// Embedded: the scene set's homes, `per_scene` episodes drawn on each (seeded by `seed` and
    /// `tag`), sounds from `sounds`. SoundSpaces: the split `set`'s scenes and episodes (the
    /// first `limit` in file order, if given) and the sounds they name; `sounds`, `per_scene`,
    /// `seed` and `tag` are not used.
    ///
    /// # Errors
    /// An unknown scene set, split or sound set; data files that cannot be read.
    pub fn scene_episodes(
        &self,
        set: &str,
        sounds: &str,
        per_scene: usize,
        limit: Option<usize>,
        seed: u64,
        tag: &str,
    ) -> Result<(SceneEpisodes, SoundSet)> {
        match &self.data {
            WorldData::Embedded => {
                // Made here, so bounded here (SoundSpaces' come from files, bounded by size).
                for n in [Some(per_scene), limit].into_iter().flatten() {
                    check_episode_count("episodes", n)?;
                }
                let scene_set: SceneSet = set.parse()?;
                let sound_set =
                    avn_env::sound_set_by_name(sounds, self.preset.params().sample_rate)
                        .context_with(|| format!("sounds {sounds:?}"))?;
                let names: Vec<&str> = sound_set.names().iter().map(String::as_str).collect();
                let mut left = limit.unwrap_or(usize::MAX);
                let mut out = Vec::new();
                for s in scene_set.scenes(self.preset)? {
                    if left == 0 {
                        break;
                    }
                    let mut eps = episodes(std::slice::from_ref(&s), &names, per_scene, seed, tag)?;
                    eps.truncate(left);
                    left -= eps.len();
                    out.push((s, eps));
                }
                Ok((out, sound_set))
            }
            WorldData::SoundSpaces(layout) => {
                let data = SoundSpacesData::load(
                    layout,
                    set,
                    &LoadOptions {
                        max_episodes: limit,
                        ..LoadOptions::default()
                    },
                )
                .context_with(|| {
                    format!("SoundSpaces split {set:?} of {}", layout.root().display())
                })?;
                let out = data
                    .episodes_by_scene()
                    .into_iter()
                    .filter(|(_, eps)| !eps.is_empty())
                    .map(|(s, eps)| ((*s).clone(), eps))
                    .collect();
                Ok((out, data.sounds))
            }
        }
    }
}

/// The spectrogram `[freq, time]` of one second at the preset's rate.
pub fn spectrogram_shape(preset: Preset) -> Result<[usize; 2]> {
    let rate = preset.params().sample_rate;
    let [_, f, t] = SpectrogramConfig::default()
        .build(rate.0 as usize)?
        .shape(2);
    Ok([f, t])
}

/// The network of `cfg` for the preset's spectrogram.
///
/// # Errors
/// A preset whose spectrogram cannot be planned.
pub fn model_config(cfg: &RunConfig, preset: Preset) -> Result<AvNavConfig> {
    let spec = spectrogram_shape(preset)?;
    let mut m = match cfg.model.preset {
        ModelPreset::Cpu => AvNavConfig::cpu(spec),
        ModelPreset::Paper => AvNavConfig::paper(spec),
    };
    m.visual = cfg.model.visual.into();
    if cfg.afso.projection > 0 {
        m.projection = Some(cfg.afso.projection);
    }
    m.kernels = cfg.model.kernels();
    Ok(m)
}

/// The source sampler of `cfg`'s augmentation over the training `sounds` (AFSO's positives and
/// the episode-sound swap).
///
/// # Errors
/// A reversal probability outside `[0, 1]` or a negative α.
pub fn source_sampler(cfg: &RunConfig, sounds: SoundSet) -> Result<AfsoSampler> {
    let a = cfg.augment;
    if a.mixup_alpha < 0.0 {
        return Err(invalid(
            "augment.mixup_alpha",
            a.mixup_alpha,
            "must be positive (or 0 to turn mix-up off)",
        ));
    }
    AfsoSamplerConfig {
        reverse_p: a.reverse_p,
        mixup_alpha: (a.mixup_alpha > 0.0).then_some(a.mixup_alpha),
    }
    .build(sounds)
    .context_with(|| {
        format!(
            "augment.reverse_p = {}, augment.mixup_alpha = {}",
            a.reverse_p, a.mixup_alpha
        )
    })
}

/// What the model takes from observations.
pub fn layout(m: &AvNavConfig, extra_views: bool) -> ObsLayout {
    ObsLayout {
        visual: m.visual,
        image_size: m.image_size,
        spectrogram: m.spectrogram,
        pointgoal: m.pointgoal,
        extra_views,
        maps: None,
    }
}

/// The primitive AudioGoal environment on `scene`, without sensors beyond audio.
///
/// # Errors
/// Sounds at another rate than the impulse responses.
pub fn primitive_env(
    world: &World,
    scene: Arc<Scene>,
    sounds: SoundSet,
    task: AudioGoalConfig,
    seed: u64,
) -> Result<AudioGoalEnv> {
    Ok(AudioGoalEnv::new(
        scene,
        sounds,
        world.rirs.clone(),
        task,
        RIR_CACHE_BYTES,
        seed,
    )?)
}

/// `env` with the cameras an AV-NAV `visual` input needs (`size` pixels).
///
/// # Errors
/// A scene without a floor plan (read from data) for a camera model, naming the setting.
pub fn with_cameras(mut env: AudioGoalEnv, visual: Visual, size: usize) -> Result<AudioGoalEnv> {
    if visual != Visual::Blind {
        // Fail here, not at the first reset: a scene read from data has no geometry to image.
        env.scene().require_plan(match visual {
            Visual::Rgb => "model.visual = \"rgb\" (a colour camera)",
            Visual::RgbDepth => "model.visual = \"rgb-depth\" (depth and colour cameras)",
            _ => "model.visual = \"depth\" (a depth camera)",
        })?;
    }
    let camera = || {
        DepthConfig {
            size,
            ..DepthConfig::default()
        }
        .build()
    };
    if matches!(visual, Visual::Depth | Visual::RgbDepth) {
        env = env.with_depth(camera()?);
    }
    if matches!(visual, Visual::Rgb | Visual::RgbDepth) {
        env = env.with_rgb(camera()?);
    }
    Ok(env)
}

/// One scene's AV-NAV environment with the sensors the model needs.
///
/// # Errors
/// As [`primitive_env`] and [`with_cameras`].
pub fn scene_env(
    world: &World,
    scene: Arc<Scene>,
    sounds: SoundSet,
    m: &AvNavConfig,
    task: AudioGoalConfig,
    seed: u64,
) -> Result<AudioGoalEnv> {
    with_cameras(
        primitive_env(world, scene, sounds, task, seed)?,
        m.visual,
        m.image_size,
    )
}

/// `per_scene` episodes on each scene, sounds drawn from `names`, seeded by `seed` and `tag`.
pub fn episodes(
    scenes: &[Scene],
    names: &[&str],
    per_scene: usize,
    seed: u64,
    tag: &str,
) -> Result<Vec<EpisodeSpec>> {
    let mut out = Vec::new();
    for s in scenes {
        out.extend(EpisodeSampling::default().sample(
            s,
            per_scene,
            names,
            derive_named(seed, tag),
        )?);
    }
    Ok(out)
}

/// The task of `cfg`.
pub fn task(cfg: &RunConfig) -> AudioGoalConfig {
    AudioGoalConfig {
        max_steps: cfg.world.max_steps,
        ..AudioGoalConfig::default()
    }
}

/// The training environments of agent `A`: the scene set split across `n_envs` environments
/// (environment `i` gets scenes `i, i + n, …`, as habitat splits scenes across processes), each
/// cycling through its scenes' episodes in a seeded shuffled order.
pub fn training_envs<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
) -> Result<VecEnv<MultiSceneEnv<A::SceneEnv>>> {
    let n = cfg.train.n_envs;
    if n == 0 {
        return Err(invalid("train.n_envs", 0, "must be at least 1"));
    }
    let seed = cfg.train.seed;
    let (scenes, sounds) = world
        .scene_episodes(
            &cfg.world.scenes,
            &cfg.world.sounds,
            cfg.world.episodes_per_scene,
            None,
            seed,
            "train",
        )
        .context_with(|| format!("world.scenes = {:?}", cfg.world.scenes))?;
    if scenes.len() < n {
        return Err(invalid(
            "train.n_envs",
            n,
            format!(
                "exceeds the {} scenes of world.scenes = {:?}",
                scenes.len(),
                cfg.world.scenes
            ),
        ));
    }
    let sampler: Option<Arc<dyn SourceSampler>> = if cfg.uses_sampler() {
        Some(Arc::new(source_sampler(cfg, sounds.clone())?))
    } else {
        None
    };
    let hooks = SamplerHooks {
        extra_view: cfg.afso.enabled,
        swap_sound_at_reset: cfg.augment.episode_sound,
    };
    let mut groups: Vec<SceneEpisodes> = (0..n).map(|_| Vec::new()).collect();
    for (k, s) in scenes.into_iter().enumerate() {
        groups[k % n].push(s);
    }
    let mut envs = Vec::with_capacity(n);
    let mut iters = Vec::with_capacity(n);
    for (i, group) in groups.into_iter().enumerate() {
        let eps: Vec<EpisodeSpec> = group.iter().flat_map(|(_, e)| e.iter().cloned()).collect();
        iters.push(EpisodeIter::new(
            eps,
            avn_core::seed::derive(seed, 1000 + i as u64),
        )?);
        let per_scene = group
            .into_iter()
            .map(|(s, _)| {
                let env_seed = derive_named(seed, &format!("env-{i}-{}", s.id()));
                agent_scene_env::<A>(
                    cfg,
                    world,
                    Arc::new(s),
                    sounds.clone(),
                    sampler.as_ref().map(|sp| (Arc::clone(sp), hooks)),
                    env_seed,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        envs.push(MultiSceneEnv::new(per_scene)?);
    }
    Ok(VecEnv::new(envs, iters)?)
}

/// An evaluation set: embedded, `n_episodes` spread evenly over the scene set's scenes (the
/// first scenes get `⌈n / scenes⌉` each until `n` are drawn), sounds from `sounds`, seeded by
/// `seed`; SoundSpaces, the first `n_episodes` of the split `scene_set` (see
/// [`World::scene_episodes`]). Every agent, learned or not, is evaluated on these same episodes.
///
/// # Errors
/// An unknown scene set, split or sound set, or `n_episodes = 0`.
pub fn eval_episodes(
    world: &World,
    scene_set: &str,
    sounds: &str,
    n_episodes: usize,
    seed: u64,
) -> Result<(Vec<Scene>, Vec<Vec<EpisodeSpec>>, SoundSet)> {
    if n_episodes == 0 {
        return Err(invalid(
            "episodes",
            0,
            "an evaluation needs at least one episode",
        ));
    }
    let per_scene = match &world.data {
        WorldData::Embedded => n_episodes.div_ceil(scene_set.parse::<SceneSet>()?.seeds().count()),
        WorldData::SoundSpaces(_) => 0,
    };
    let (pairs, sound_set) =
        world.scene_episodes(scene_set, sounds, per_scene, Some(n_episodes), seed, "eval")?;
    let (scenes, lists) = pairs.into_iter().unzip();
    Ok((scenes, lists, sound_set))
}

/// Agent `A`'s evaluation environments (one per scene) for [`eval_episodes`]' set, with the
/// episodes; no sampler (evaluation never augments).
///
/// # Errors
/// As [`eval_episodes`]; environment errors.
pub fn eval_envs<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    scene_set: &str,
    sounds: &str,
    n_episodes: usize,
    seed: u64,
) -> Result<EvalEnvs<A::SceneEnv>> {
    let (scenes, lists, sound_set) = eval_episodes(world, scene_set, sounds, n_episodes, seed)?;
    let envs = scenes
        .into_iter()
        .map(|s| agent_scene_env::<A>(cfg, world, Arc::new(s), sound_set.clone(), None, seed))
        .collect::<Result<Vec<_>>>()?;
    Ok((envs, lists))
}
