//! The world a run lives in (the embedded homes or SoundSpaces' files), and the pieces every
//! agent's environment is made of: the task, the spectrogram shape, the episodes and the
//! primitive AudioGoal environment.

use std::sync::Arc;

use avn_acoustics::sources::SoundSet;
use avn_acoustics::{RirConfig, SpectrogramConfig};
use avn_core::seed::derive_named;
use avn_env::sensors::{RenderedRirs, RirSource};
use avn_env::soundspaces::{Dataset, Layout, LoadOptions, SoundSpacesData, SoundSpacesRirs};
use avn_env::{
    AudioGoalConfig, AudioGoalEnv, EpisodeSampling, EpisodeSpec, Preset, Scene, SceneSet,
};

use super::choices::DataSource;
use super::config::RunConfig;
use super::error::{Context, Result, invalid};

/// Bytes of impulse-response spectra each scene's environment may cache.
const RIR_CACHE_BYTES: usize = 24 << 20;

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

    /// The scenes of the SoundSpaces split `split` with their episodes (the first `limit` in
    /// file order, if given), and the sounds they name.
    ///
    /// # Errors
    /// The embedded world (its episodes are drawn on its scenes: [`World::scene_episodes`]); an
    /// unknown split; data files that cannot be read.
    pub fn split_episodes(
        &self,
        split: &str,
        limit: Option<usize>,
    ) -> Result<(SceneEpisodes, SoundSet)> {
        match self.data {
            WorldData::SoundSpaces(_) => self.scene_episodes(split, "", 0, limit, 0, ""),
            WorldData::Embedded => Err(invalid(
                "split",
                split,
                "the embedded world has no episode files; its episodes are drawn on its scenes",
            )),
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
    let default = AudioGoalConfig::default();
    AudioGoalConfig {
        max_steps: cfg.world.max_steps,
        distance_reward_scale: cfg
            .world
            .distance_reward_scale
            .unwrap_or(default.distance_reward_scale),
        ..default
    }
}
