//! The two agents a run can train, behind one trait: their networks, their environments and
//! how they are evaluated.

use std::sync::Arc;

use avn_acoustics::SoundSet;
use avn_env::mapping::MapConfig;
use avn_env::sensors::DepthConfig;
use avn_env::waypoint::{WaypointConfig, WaypointEnv};
use avn_env::{AudioGoalConfig, AudioGoalEnv, Preset, SceneEnvironment};
use avn_models::{AudioEmbedder, AvNav, AvWan, AvWanConfig, Policy, Visual};
use avn_rl::{MapLayout, ObsLayout, PolicyAction, PolicyInput};
use burn::prelude::*;

use super::build::{self, World};
use super::choices::{ModelPreset, VisualInput};
use super::config::RunConfig;
use super::error::Result;

/// What the facade needs of an agent to train and evaluate it.
pub trait RunAgent: Policy + AudioEmbedder + Clone + Send + 'static {
    /// The environment on one scene.
    type SceneEnv: SceneEnvironment<
            Observation: PolicyInput + Clone + Send,
            Action: PolicyAction + Send + Sync,
            Snapshot: Send + Sync,
        > + Send;

    /// The network of `cfg`, weights from `seed`.
    ///
    /// # Errors
    /// Invalid model settings.
    fn init(cfg: &RunConfig, world: &World, seed: u64, device: &Device) -> Result<Self>;

    /// What the network takes from observations.
    ///
    /// # Errors
    /// Invalid model settings.
    fn layout(cfg: &RunConfig, world: &World, extra_views: bool) -> Result<ObsLayout>;

    /// The primitive task's settings (AV-WaN scales the distance reward by 0.25).
    fn task(cfg: &RunConfig) -> AudioGoalConfig {
        build::task(cfg)
    }

    /// The sensors the primitive environment needs, added to `env`.
    ///
    /// # Errors
    /// Invalid sensor settings; a scene without the geometry a camera needs.
    fn with_sensors(cfg: &RunConfig, world: &World, env: AudioGoalEnv) -> Result<AudioGoalEnv>;

    /// The agent's environment over a primitive one (which has its sensors and sampler).
    ///
    /// # Errors
    /// Invalid settings.
    fn wrap(cfg: &RunConfig, world: &World, env: AudioGoalEnv, seed: u64)
    -> Result<Self::SceneEnv>;

    /// Whether evaluation samples actions when `eval.sample` is unset.
    fn samples_at_eval() -> bool;
}

impl RunAgent for AvNav {
    type SceneEnv = AudioGoalEnv;

    fn init(cfg: &RunConfig, world: &World, seed: u64, device: &Device) -> Result<Self> {
        Ok(build::model_config(cfg, world.preset)?.init(seed, device)?)
    }

    fn layout(cfg: &RunConfig, world: &World, extra_views: bool) -> Result<ObsLayout> {
        Ok(build::layout(
            &build::model_config(cfg, world.preset)?,
            extra_views,
        ))
    }

    fn with_sensors(cfg: &RunConfig, world: &World, env: AudioGoalEnv) -> Result<AudioGoalEnv> {
        let m = build::model_config(cfg, world.preset)?;
        build::with_cameras(env, m.visual, m.image_size)
    }

    fn wrap(_: &RunConfig, _: &World, env: AudioGoalEnv, _: u64) -> Result<AudioGoalEnv> {
        Ok(env)
    }

    fn samples_at_eval() -> bool {
        true
    }
}

/// AV-WaN's network settings for `cfg`.
///
/// # Errors
/// Maps or spectrograms the preset cannot give.
pub fn wan_config(cfg: &RunConfig, preset: Preset) -> Result<AvWanConfig> {
    let spec = build::spectrogram_shape(preset)?;
    let maps = map_config(cfg, preset)?;
    let mut m = match cfg.model.preset {
        ModelPreset::Cpu => AvWanConfig::cpu(spec),
        ModelPreset::Paper => AvWanConfig::paper(spec, maps.crop_size),
    };
    m.geometric = maps.crop_size;
    m.acoustic = maps.acoustic_crop;
    m.kernels = cfg.model.kernels();
    if cfg.afso.projection > 0 {
        m.projection = Some(cfg.afso.projection);
    }
    Ok(m)
}

/// AV-WaN's maps for `cfg`: SoundSpaces' for the paper preset (MP3D's on a 1 m grid,
/// Replica's on 0.5 m), the laptop-sized ones for cpu (cells of a fifth of the grid).
///
/// # Errors
/// None today (the signature leaves room for presets that can fail).
pub fn map_config(cfg: &RunConfig, preset: Preset) -> Result<MapConfig> {
    let grid = preset.params().grid_m;
    Ok(match (cfg.model.preset, preset) {
        (ModelPreset::Paper, Preset::ReplicaLike) => MapConfig::replica(),
        (ModelPreset::Paper, _) => MapConfig::mp3d(),
        (ModelPreset::Cpu, _) => MapConfig {
            grid_m: grid,
            cell_m: grid / 5.0,
            ..MapConfig::cpu()
        },
    })
}

/// The depth camera AV-WaN maps with: 64 px for the cpu preset, 128 for paper.
fn wan_camera(cfg: &RunConfig) -> DepthConfig {
    DepthConfig {
        size: match cfg.model.preset {
            ModelPreset::Paper => 128,
            ModelPreset::Cpu => 64,
        },
        ..DepthConfig::default()
    }
}

impl RunAgent for AvWan {
    type SceneEnv = WaypointEnv;

    fn init(cfg: &RunConfig, world: &World, seed: u64, device: &Device) -> Result<Self> {
        Ok(wan_config(cfg, world.preset)?.init(seed, device)?)
    }

    fn layout(cfg: &RunConfig, world: &World, extra_views: bool) -> Result<ObsLayout> {
        let m = wan_config(cfg, world.preset)?;
        Ok(ObsLayout {
            visual: Visual::Blind,
            image_size: 0,
            spectrogram: m.spectrogram,
            pointgoal: false,
            extra_views,
            maps: Some(MapLayout {
                geometric: m.geometric,
                acoustic: m.acoustic,
                actions: m.n_actions,
            }),
        })
    }

    fn task(cfg: &RunConfig) -> AudioGoalConfig {
        AudioGoalConfig {
            // AV-WaN's train configs (`docs/reference/av_wan_and_afso.md` §1.6).
            distance_reward_scale: 0.25,
            ..build::task(cfg)
        }
    }

    fn with_sensors(cfg: &RunConfig, _: &World, env: AudioGoalEnv) -> Result<AudioGoalEnv> {
        if cfg.model.visual == VisualInput::Blind {
            return Ok(env);
        }
        // Fail here, not at the first reset: a scene read from data has no geometry to image.
        env.scene().require_plan(
            "AV-WaN's geometric map (a depth camera); set model.visual = \"blind\"",
        )?;
        Ok(env.with_depth(wan_camera(cfg).build()?))
    }

    fn wrap(cfg: &RunConfig, world: &World, env: AudioGoalEnv, seed: u64) -> Result<WaypointEnv> {
        let config = WaypointConfig {
            maps: map_config(cfg, world.preset)?,
            max_primitive_steps: 10,
            camera: wan_camera(cfg),
            seed,
        };
        Ok(WaypointEnv::new(env, config)?)
    }

    fn samples_at_eval() -> bool {
        false
    }
}

/// A scene's environment for agent `A`: the primitive one with `A`'s sensors, the sampler (when
/// given) and `A`'s wrapper.
///
/// # Errors
/// As [`RunAgent::with_sensors`] and [`RunAgent::wrap`].
pub fn agent_scene_env<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    scene: Arc<avn_env::Scene>,
    sounds: SoundSet,
    sampler: Option<(Arc<dyn avn_acoustics::SourceSampler>, avn_env::SamplerHooks)>,
    seed: u64,
) -> Result<A::SceneEnv> {
    let env = build::primitive_env(world, scene, sounds, A::task(cfg), seed)?;
    let env = A::with_sensors(cfg, world, env)?;
    let env = match sampler {
        Some((s, hooks)) => env.with_sampler(s, hooks),
        None => env,
    };
    A::wrap(cfg, world, env, seed)
}
