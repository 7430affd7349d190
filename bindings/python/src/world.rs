//! Building one environment from [`EnvOptions`] and a seed: the scene set's homes, one
//! simulator per home, the episode pool and its seeded order, the way avn's training
//! environments are built (`src/train/world.rs`, `src/train/envs.rs` of the `avn` crate).

use std::sync::Arc;

use avn_acoustics::RirConfig;
use avn_acoustics::SourceSampler;
use avn_acoustics::sources::SoundSet;
use avn_augment::AfsoSamplerConfig;
use avn_core::seed::{derive, derive_named};
use avn_env::mapping::MapConfig;
use avn_env::sensors::{DepthConfig, RenderedRirs, RirSource};
use avn_env::waypoint::{WaypointConfig, WaypointEnv};
use avn_env::{
    AudioGoalConfig, AudioGoalEnv, EpisodeIter, EpisodeSampling, EpisodeSpec, MultiSceneEnv,
    SamplerHooks, Scene, SceneEnvironment,
};

use crate::error::Result;
use crate::options::{EnvOptions, TaskKind};

/// The homes and sounds every sub-environment of a vector environment shares (made once).
pub struct Shared {
    /// The scene set's homes.
    pub scenes: Vec<Arc<Scene>>,
    /// The sound set.
    pub sounds: SoundSet,
    /// The impulse-response renderer.
    pub rirs: Arc<dyn RirSource>,
    /// AFSO's source sampler over the sounds, when the observations carry its positive view.
    pub sampler: Option<Arc<dyn SourceSampler>>,
}

impl Shared {
    /// The homes, sounds and renderer of `options`.
    ///
    /// # Errors
    /// An unknown sound set or missing `dir:` folder; settings the renderer refuses.
    pub fn new(options: &EnvOptions) -> Result<Self> {
        options.check()?;
        let rate = options.preset.params().sample_rate;
        let scenes = options
            .scenes
            .scenes(options.preset)?
            .into_iter()
            .map(Arc::new)
            .collect();
        let sounds = avn_env::sound_set_by_name(&options.sounds, rate)?;
        let rirs: Arc<dyn RirSource> = Arc::new(RenderedRirs::new(RirConfig {
            sample_rate: rate,
            ..RirConfig::default()
        })?);
        let sampler: Option<Arc<dyn SourceSampler>> = if options.extra_view {
            Some(Arc::new(
                AfsoSamplerConfig::default().build(sounds.clone())?,
            ))
        } else {
            None
        };
        Ok(Self {
            scenes,
            sounds,
            rirs,
            sampler,
        })
    }
}

/// The episode pool of an environment seeded `seed`: `per_scene` episodes on each home, sounds
/// drawn from the set (the `avn` crate's training pool with tag `"train"`), in the order an
/// [`EpisodeIter`] seeded from `seed` cycles them.
///
/// # Errors
/// A home with no two nodes far enough apart; an empty sound set.
pub fn episode_pool(shared: &Shared, per_scene: usize, seed: u64) -> Result<EpisodeIter> {
    let names: Vec<&str> = shared.sounds.names().iter().map(String::as_str).collect();
    let mut episodes: Vec<EpisodeSpec> = Vec::new();
    for s in &shared.scenes {
        episodes.extend(EpisodeSampling::default().sample(
            s,
            per_scene,
            &names,
            derive_named(seed, "train"),
        )?);
    }
    Ok(EpisodeIter::new(episodes, derive(seed, 1000))?)
}

/// The AudioGoal task of `options` (`distance_reward_scale` 0.25 for the waypoint task, as
/// AV-WaN's configs set it; SoundSpaces' 1 for AudioGoal).
fn task(options: &EnvOptions) -> AudioGoalConfig {
    let default = AudioGoalConfig::default();
    AudioGoalConfig {
        max_steps: options.max_steps,
        distance_reward_scale: match options.kind {
            TaskKind::AudioGoal => default.distance_reward_scale,
            TaskKind::Waypoint => 0.25,
        },
        ..default
    }
}

/// The depth camera of `options`.
fn camera(options: &EnvOptions) -> DepthConfig {
    DepthConfig {
        size: options.depth_size,
        ..DepthConfig::default()
    }
}

/// The simulator of one home: audio, the depth camera when asked for (always for the waypoint
/// task, which maps with it), AFSO's sampler when its view is asked for.
fn primitive(
    options: &EnvOptions,
    shared: &Shared,
    scene: &Arc<Scene>,
    seed: u64,
) -> Result<AudioGoalEnv> {
    let per_scene_cache = (options.rir_cache_bytes / shared.scenes.len().max(1)).max(1 << 20);
    let mut env = AudioGoalEnv::new(
        Arc::clone(scene),
        shared.sounds.clone(),
        Arc::clone(&shared.rirs),
        task(options),
        per_scene_cache,
        derive_named(seed, &format!("env-{}", scene.id())),
    )?;
    if options.depth || options.kind == TaskKind::Waypoint {
        env = env.with_depth(camera(options).build()?);
    }
    if let Some(s) = &shared.sampler {
        env = env.with_sampler(
            Arc::clone(s),
            SamplerHooks {
                extra_view: true,
                swap_sound_at_reset: false,
            },
        );
    }
    Ok(env)
}

/// AV-WaN's maps over `options`' world (avn's cpu preset: five cells per grid step, a
/// 100-cell crop, a 20-step acoustic crop, a 9×9 action map on the world's grid).
pub fn map_config(options: &EnvOptions) -> MapConfig {
    let grid = options.preset.params().grid_m;
    MapConfig {
        grid_m: grid,
        cell_m: grid / 5.0,
        ..MapConfig::cpu()
    }
}

/// The waypoint layer's settings over `options`' world.
fn waypoint_config(options: &EnvOptions, seed: u64) -> WaypointConfig {
    WaypointConfig {
        maps: map_config(options),
        max_primitive_steps: 10,
        camera: camera(options),
        seed,
    }
}

/// An environment that can be made for one home ([`AudioGoalEnv`] or [`WaypointEnv`]).
pub trait Buildable: SceneEnvironment + Sized {
    /// The environment of `scene`.
    ///
    /// # Errors
    /// Settings the simulator refuses.
    fn build(options: &EnvOptions, shared: &Shared, scene: &Arc<Scene>, seed: u64) -> Result<Self>;
}

impl Buildable for AudioGoalEnv {
    fn build(options: &EnvOptions, shared: &Shared, scene: &Arc<Scene>, seed: u64) -> Result<Self> {
        primitive(options, shared, scene, seed)
    }
}

impl Buildable for WaypointEnv {
    fn build(options: &EnvOptions, shared: &Shared, scene: &Arc<Scene>, seed: u64) -> Result<Self> {
        let inner = primitive(options, shared, scene, seed)?;
        Ok(WaypointEnv::new(inner, waypoint_config(options, seed))?)
    }
}

/// One environment over all the homes of `shared`, seeded `seed`.
///
/// # Errors
/// Settings the simulator refuses.
pub fn multi_scene<E: Buildable>(
    options: &EnvOptions,
    shared: &Shared,
    seed: u64,
) -> Result<MultiSceneEnv<E>> {
    let envs = shared
        .scenes
        .iter()
        .map(|s| E::build(options, shared, s, seed))
        .collect::<Result<Vec<_>>>()?;
    Ok(MultiSceneEnv::new(envs)?)
}
