//! The run configuration file (TOML): the world, the model, the trainer, PPO and evaluation.
//! Every key has a default; unknown keys are errors, so a typo is never silently ignored.

use std::path::Path;

use avn_env::Preset;
use avn_rl::PpoConfig;

use super::choices::{AgentKind, DataSource, DeviceChoice, KernelChoice, ModelPreset, VisualInput};

/// A whole training run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// Where the agent trains.
    pub world: WorldConfig,
    /// The network.
    pub model: ModelConfig,
    /// The loop.
    pub train: TrainConfig,
    /// PPO (SoundSpaces' values by default).
    pub ppo: PpoConfig,
    /// Periodic validation and the final test.
    pub eval: EvalSettings,
    /// AFSO's contrastive audio loss (off by default).
    pub afso: AfsoSettings,
    /// Source-sound augmentation: the sampler of AFSO's positives and of the episode-sound swap.
    pub augment: AugmentSettings,
}

/// AFSO's contrastive term (Mao et al. 2022; `docs/reference/av_wan_and_afso.md` §2.2). On, the training
/// environments render an extra view per step and PPO adds `weight · InfoNCE`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AfsoSettings {
    /// Whether the term is on.
    pub enabled: bool,
    /// Its weight in the loss (paper 0.1; the released AV-NAV configs 0.2).
    pub weight: f32,
    /// The InfoNCE temperature τ (0.07).
    pub temperature: f32,
    /// Pairs drawn per PPO minibatch, N (paper 256; released 128 for AV-NAV on Replica).
    pub samples: usize,
    /// The width of a projection head on the audio features (0: none, as released).
    pub projection: usize,
}

impl Default for AfsoSettings {
    fn default() -> Self {
        Self {
            enabled: false,
            weight: 0.2,
            temperature: 0.07,
            samples: 256,
            projection: 0,
        }
    }
}

/// Source-sound augmentation (`docs/reference/av_wan_and_afso.md` §2.1): each sampled source is one or
/// two training sounds, each reversed with probability `reverse_p`, mixed with
/// `λ ~ Beta(α, α)`. It makes AFSO's positives, and with `episode_sound` it also replaces the
/// agent's own sound at each training reset (never at evaluation).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AugmentSettings {
    /// Replace each training episode's sound by a sampled one at reset (the released code's
    /// `switch_sound`).
    pub episode_sound: bool,
    /// Probability of reversing each drawn sound (0.5; 0 turns reversal off).
    pub reverse_p: f32,
    /// Mix-up's Beta parameter α (1.0; 0 turns mix-up off: one sound per source).
    pub mixup_alpha: f32,
}

impl Default for AugmentSettings {
    fn default() -> Self {
        Self {
            episode_sound: false,
            reverse_p: 0.5,
            mixup_alpha: 1.0,
        }
    }
}

impl RunConfig {
    /// Turns AFSO on as the released code trains: the contrastive term and the swap of the
    /// episode's sound (`avn train --afso`).
    pub fn enable_afso(&mut self) {
        self.afso.enabled = true;
        self.augment.episode_sound = true;
    }
}

/// The world and the task.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// `embedded` (the procedural homes) or `soundspaces:ROOT`, SoundSpaces' `data/` folder
    /// (the real data: audio-only agents, scene sets are split names, the episode files give
    /// the sounds).
    pub data: DataSource,
    /// `mp3d-like`, `replica-like` or `compact`; with SoundSpaces data, the dataset
    /// (`mp3d-like`: Matterport3D, `replica-like`: Replica).
    pub preset: Preset,
    /// The training scene set (`train`, `val`, `test`; a split such as `train_telephone` on
    /// SoundSpaces data).
    pub scenes: String,
    /// The training sounds: `heard` (telephone), `train`, `val`, `test` or `dir:PATH` (not used
    /// on SoundSpaces data).
    pub sounds: String,
    /// Training episodes drawn per scene (embedded world; SoundSpaces' splits list theirs).
    pub episodes_per_scene: usize,
    /// Episode limit in actions (500).
    pub max_steps: u32,
    /// The reward per metre of geodesic distance gained; unset, the agent's own (SoundSpaces:
    /// 1.0 for AV-NAV, 0.25 for AV-WaN, `docs/reference/av_wan_and_afso.md` §1.6).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance_reward_scale: Option<f32>,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            data: DataSource::Embedded,
            preset: Preset::MpLike,
            scenes: "train".into(),
            sounds: "heard".into(),
            episodes_per_scene: 200,
            max_steps: 500,
            distance_reward_scale: None,
        }
    }
}

/// The network.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// `av-nav` (SoundSpaces' end-to-end agent) or `av-wan` (waypoints on a 9×9 map with
    /// geometric and acoustic memory and a planner).
    pub agent: AgentKind,
    /// `cpu` (AV-NAV: 64×64 depth, hidden 128; AV-WaN: 100-cell map crops at 0.2 m, hidden
    /// 128) or `paper` (AV-NAV: 128×128, hidden 512; AV-WaN: SoundSpaces' maps, hidden 512).
    pub preset: ModelPreset,
    /// AV-NAV's image input: `depth`, `rgb`, `rgb-depth` or `blind`. AV-WaN encodes no image
    /// (as released): `blind` there means no depth camera, so no geometric map.
    pub visual: VisualInput,
    /// Which implementation runs the convolutions and the GRU: `avn` (avn's kernels on
    /// burn-flex: im2col + GEMM convolutions, a fused GRU, forward and backward; the fast one)
    /// or `burn` (burn's `conv2d` and tensor operations, for comparison). Both compute the same
    /// function and gradients (to 1e-4 relative).
    pub kernels: KernelChoice,
    /// Where the networks run: `cpu` (burn-flex, the default), `wgpu`, `wgpu:cpu` (a CPU
    /// adapter such as lavapipe), `wgpu:N` or `cuda[:N]` (builds with the `wgpu` or `cuda`
    /// feature). avn's kernels run on flex; elsewhere the networks use burn's operations.
    /// Not written to a run's `config.toml` when `cpu`.
    #[serde(skip_serializing_if = "DeviceChoice::is_cpu")]
    pub device: DeviceChoice,
    /// Further devices the learner splits every PPO minibatch over, with `device` (data
    /// parallelism without a collective: each computes the gradient of its share of the
    /// environments, the sum is taken on `device`, which steps Adam and sends the new weights
    /// back), e.g. `["cuda:1", "cuda:2", "cuda:3"]` with `device = "cuda:0"`. Empty (the
    /// default, not written): one device. Rollout inference stays on `device`. `"cpu"` entries
    /// add flex replicas, which only check the arithmetic (flex is one device).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub data_parallel: Vec<DeviceChoice>,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            agent: AgentKind::AvNav,
            preset: ModelPreset::Cpu,
            visual: VisualInput::Depth,
            kernels: KernelChoice::Avn,
            device: DeviceChoice::Cpu,
            data_parallel: Vec::new(),
        }
    }
}

impl ModelConfig {
    /// The implementation `kernels` names.
    pub fn kernels(&self) -> avn_models::Kernels {
        self.kernels.into()
    }
}

/// The loop.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Parallel environments (SoundSpaces: 5 on Replica, 10 on MP3D).
    pub n_envs: usize,
    /// Steps per environment per rollout (150).
    pub num_steps: usize,
    /// Updates of the run; the linear decays run over them.
    pub num_updates: u64,
    /// The run's seed (model, environments, draws).
    pub seed: u64,
    /// A checkpoint every this many updates.
    pub checkpoint_interval: u64,
    /// Keep only the newest this many `ckpt-<update>.avnckpt` (unset: keep all). `best.avnckpt`
    /// is a file of its own and always kept; the newest checkpoint is what `--resume` and an
    /// experiment's `checkpoint = "last"` use.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub keep_checkpoints: Option<usize>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            n_envs: 5,
            num_steps: 150,
            num_updates: 40_000,
            seed: 0,
            checkpoint_interval: 50,
            keep_checkpoints: None,
        }
    }
}

/// Validation during training and the test at its end.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalSettings {
    /// Validate every this many updates (0: never), on `val_episodes` episodes.
    pub interval: u64,
    /// The validation scene set.
    pub val_scenes: String,
    /// The validation sounds.
    pub val_sounds: String,
    /// Validation episodes.
    pub val_episodes: usize,
    /// The final test's scene set.
    pub test_scenes: String,
    /// The final test's sounds.
    pub test_sounds: String,
    /// Test episodes (0: no final test).
    pub test_episodes: usize,
    /// Draw evaluation actions from the policy (`true`) or take the argmax (`false`); unset,
    /// each agent evaluates as released: AV-NAV samples, AV-WaN takes the argmax.
    pub sample: Option<bool>,
}

impl Default for EvalSettings {
    fn default() -> Self {
        Self {
            sample: None,
            interval: 50,
            val_scenes: "val".into(),
            val_sounds: "heard".into(),
            val_episodes: 50,
            test_scenes: "test".into(),
            test_sounds: "heard".into(),
            test_episodes: 200,
        }
    }
}

/// Errors of reading a run configuration.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a valid configuration.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (with the line).
        message: String,
    },
}

impl RunConfig {
    /// Reads a TOML file.
    ///
    /// # Errors
    /// [`ConfigError`] naming the file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        toml::from_str(&text).map_err(|e| ConfigError::Parse {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a RunConfig always serialises")
    }
}
