//! The agents a run can train, behind one trait ([`RunAgent`]): their networks, their
//! environments and how they are evaluated. Each agent is one file; [`AgentKind::dispatch`]
//! is the one place that turns the config's `model.agent` into a type.

mod av_nav;
mod av_wan;
mod notes;

use std::sync::Arc;

use avn_acoustics::SoundSet;
use avn_env::{AudioGoalConfig, AudioGoalEnv, SceneEnvironment};
use avn_models::{AudioEmbedder, AvNav, AvWan, Policy};
use avn_rl::{ActionChoice, ObsLayout, PolicyAction, PolicyInput};
use burn::prelude::*;

pub use av_nav::{layout, model_config, with_cameras};
pub use av_wan::{map_config, wan_config};
pub use notes::{Heard, OccupancyCells, StepNote};

use super::choices::AgentKind;
use super::config::RunConfig;
use super::error::Result;
use super::world::{self, World};

/// What the facade needs of an agent to train and evaluate it.
pub trait RunAgent: Policy + AudioEmbedder + Clone + Send + 'static {
    /// The environment on one scene.
    type SceneEnv: SceneEnvironment<
            Observation: PolicyInput + Heard + Clone + Send,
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
        world::task(cfg)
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

    /// How evaluation picks actions when `eval.sample` is unset (as the agent was released).
    fn eval_actions() -> ActionChoice;

    /// What the agent's action `index`, chosen at `obs`, is, for the pictures and videos of
    /// an episode ([`crate::train::trace_policy_episode`]); the default names a primitive action.
    ///
    /// # Errors
    /// An index the agent's environment does not have.
    fn note_step(
        env: &Self::SceneEnv,
        obs: &<Self::SceneEnv as avn_env::Environment>::Observation,
        index: usize,
    ) -> Result<StepNote> {
        let _ = (env, obs);
        Ok(StepNote::primitive(index))
    }

    /// The agent's own map of the current `episode` in plan coordinates, for an agent that
    /// maps (the default: none).
    fn agent_map(env: &Self::SceneEnv, episode: &avn_env::EpisodeSpec) -> Option<OccupancyCells> {
        let _ = (env, episode);
        None
    }

    /// The current episode's waypoint counts, for an agent that acts by waypoints (the
    /// default: none).
    fn waypoint_stats(env: &Self::SceneEnv) -> Option<avn_env::waypoint::WaypointStats> {
        let _ = env;
        None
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
    let env = world::primitive_env(world, scene, sounds, A::task(cfg), seed)?;
    let env = A::with_sensors(cfg, world, env)?;
    let env = match sampler {
        Some((s, hooks)) => env.with_sampler(s, hooks),
        None => env,
    };
    A::wrap(cfg, world, env, seed)
}

/// How agent `A` picks its actions when `cfg` is evaluated: `eval.sample` when set, else as
/// the agent was released ([`RunAgent::eval_actions`]).
pub fn eval_action_choice<A: RunAgent>(cfg: &RunConfig) -> ActionChoice {
    cfg.eval
        .sample
        .map_or_else(A::eval_actions, ActionChoice::sampled)
}

/// Work done with whichever agent a run trains: [`AgentKind::dispatch`] calls
/// [`ForAgent::run`] with the agent's type.
pub trait ForAgent {
    /// What the work returns.
    type Output;

    /// The work for agent `A`.
    fn run<A: RunAgent>(self) -> Self::Output;
}

impl AgentKind {
    /// Runs `work` with this agent's type: the one `match` from the config's `model.agent` to
    /// a [`RunAgent`].
    pub fn dispatch<W: ForAgent>(self, work: W) -> W::Output {
        match self {
            Self::AvNav => work.run::<AvNav>(),
            Self::AvWan => work.run::<AvWan>(),
        }
    }
}
