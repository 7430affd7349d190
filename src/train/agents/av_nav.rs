//! What a run needs of AV-NAV (Chen et al. 2020): its network settings, its observation
//! layout and the cameras its visual input needs.

use avn_env::sensors::DepthConfig;
use avn_env::{AudioGoalEnv, Preset};
use avn_models::{AvNav, AvNavConfig, Visual};
use avn_rl::{ActionChoice, ObsLayout};
use burn::prelude::*;

use super::RunAgent;
use crate::train::choices::ModelPreset;
use crate::train::config::RunConfig;
use crate::train::error::Result;
use crate::train::world::{World, spectrogram_shape};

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

impl RunAgent for AvNav {
    type SceneEnv = AudioGoalEnv;

    fn init(cfg: &RunConfig, world: &World, seed: u64, device: &Device) -> Result<Self> {
        Ok(model_config(cfg, world.preset)?.init(seed, device)?)
    }

    fn layout(cfg: &RunConfig, world: &World, extra_views: bool) -> Result<ObsLayout> {
        Ok(layout(&model_config(cfg, world.preset)?, extra_views))
    }

    fn with_sensors(cfg: &RunConfig, world: &World, env: AudioGoalEnv) -> Result<AudioGoalEnv> {
        let m = model_config(cfg, world.preset)?;
        with_cameras(env, m.visual, m.image_size)
    }

    fn wrap(_: &RunConfig, _: &World, env: AudioGoalEnv, _: u64) -> Result<AudioGoalEnv> {
        Ok(env)
    }

    fn eval_actions() -> ActionChoice {
        ActionChoice::Sample
    }
}
