//! What a run needs of AV-WaN (Chen et al. 2021): its network and map settings, its
//! observation layout, its depth camera and the waypoint environment over the primitive one.

use avn_env::mapping::MapConfig;
use avn_env::sensors::DepthConfig;
use avn_env::waypoint::{WaypointConfig, WaypointEnv, WaypointObservation, WaypointStats};
use avn_env::{AudioGoalConfig, AudioGoalEnv, EpisodeSpec, Preset, SceneEnvironment};
use avn_models::{AvWan, AvWanConfig, Visual};
use avn_rl::{ActionChoice, MapLayout, ObsLayout};
use burn::prelude::*;

use super::{OccupancyCells, RunAgent, StepNote};
use crate::train::choices::{ModelPreset, VisualInput};
use crate::train::config::RunConfig;
use crate::train::error::Result;
use crate::train::world::{self, World, spectrogram_shape};

/// AV-WaN's network settings for `cfg`.
///
/// # Errors
/// Maps or spectrograms the preset cannot give.
pub fn wan_config(cfg: &RunConfig, preset: Preset) -> Result<AvWanConfig> {
    let spec = spectrogram_shape(preset)?;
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
            // AV-WaN's train configs (`docs/reference/av_wan_and_afso.md` §1.6), unless the
            // config sets its own.
            distance_reward_scale: cfg.world.distance_reward_scale.unwrap_or(0.25),
            ..world::task(cfg)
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

    fn eval_actions() -> ActionChoice {
        ActionChoice::Argmax
    }

    /// A waypoint's label and its target in plan coordinates (STOP targets the agent's cell).
    fn note_step(env: &WaypointEnv, obs: &WaypointObservation, index: usize) -> Result<StepNote> {
        let g = env.inner().scene().graph();
        let (dx, dy) = env
            .action_map()
            .world_offset_m(index, obs.heading, g.grid_m())?;
        let here = g.node(obs.node).position;
        let action = if index == env.action_map().stop() {
            "STOP".to_owned()
        } else {
            format!("waypoint ({dx:+.1}, {dy:+.1}) m")
        };
        Ok(StepNote {
            action,
            waypoint: Some((here.x + dx, here.y + dy)),
        })
    }

    /// The geometric map built so far, its cells placed in the plan: the map's frame is
    /// north-up with the episode's start at its origin cell.
    fn agent_map(env: &WaypointEnv, episode: &EpisodeSpec) -> Option<OccupancyCells> {
        let maps = env.config().maps;
        let (r0, c0) = maps.origin();
        let start = env.scene().graph().node(episode.start).position;
        let map = env.geometric_map();
        let mut cells = OccupancyCells {
            cell_m: maps.cell_m,
            ..OccupancyCells::default()
        };
        for r in 0..map.size() as i32 {
            for c in 0..map.size() as i32 {
                let at = (
                    start.x + f64::from(c - c0) * maps.cell_m,
                    start.y - f64::from(r - r0) * maps.cell_m,
                );
                if map.is_obstacle(r, c) {
                    cells.obstacles.push(at);
                } else if map.is_explored(r, c) {
                    cells.explored.push(at);
                }
            }
        }
        Some(cells)
    }

    fn waypoint_stats(env: &WaypointEnv) -> Option<WaypointStats> {
        Some(env.stats())
    }
}
