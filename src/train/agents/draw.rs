//! One episode of a trained agent, run and drawn from above: what `avn render-episode` shows for
//! a checkpoint of any agent ([`RunAgent::draw_episode`]; AV-WaN adds its waypoints and map).

use std::path::Path;
use std::sync::Arc;

use avn_acoustics::SoundSet;
use avn_env::waypoint::WaypointStats;
use avn_env::{
    Environment, EpisodeMetrics, EpisodeSpec, Heading, NodeHandle, Scene, SceneEnvironment,
};
use avn_rl::{PolicyAction, PolicyAgent};
use burn::prelude::*;

use super::{RunAgent, agent_scene_env, eval_action_choice};
use crate::train::config::RunConfig;
use crate::train::error::Result;
use crate::train::world::World;

/// The plan positions (metres) of a trajectory's nodes, consecutive repeats (turns in place)
/// removed: the path the top-down pictures draw.
pub fn path_of(scene: &Scene, trajectory: &[(NodeHandle, Heading)]) -> Vec<(f64, f64)> {
    let g = scene.graph();
    let mut path: Vec<(f64, f64)> = trajectory
        .iter()
        .map(|(n, _)| (g.node(*n).position.x, g.node(*n).position.y))
        .collect();
    path.dedup();
    path
}

/// What drawing an episode reports.
#[derive(Clone, Debug)]
pub struct DrawnEpisode {
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
    /// Its waypoint counts, for an agent that acts by waypoints.
    pub waypoints: Option<WaypointStats>,
}

/// Runs `episode` on `scene` with agent `A`'s trained `model` (actions as
/// [`eval_action_choice`] says) and draws the home, the path and the source into `png`.
///
/// # Errors
/// Environment errors; a picture that cannot be written.
#[allow(clippy::too_many_arguments)]
pub fn draw_policy_episode<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    model: A,
    scene: Arc<Scene>,
    episode: &EpisodeSpec,
    sounds: SoundSet,
    seed: u64,
    png: &Path,
) -> Result<DrawnEpisode> {
    let mut env = agent_scene_env::<A>(cfg, world, scene.clone(), sounds, None, seed)?;
    let layout = A::layout(cfg, world, false)?;
    let actions = eval_action_choice::<A>(cfg);
    let mut agent = PolicyAgent::new(model, layout, actions, seed, Device::flex());
    let mut obs = env.reset(episode)?;
    agent.start_episode();
    let metrics = loop {
        let a = agent.act_index(&obs)?;
        let step = env.step(&PolicyAction::from_index(a)?)?;
        if let Some(m) = step.metrics {
            break m;
        }
        obs = step.observation;
    };
    let path = path_of(&scene, env.task().map_or(&[], |t| t.trajectory()));
    let goal = scene.graph().node(episode.goal).position;
    crate::plot::scene_top_down(png, &scene, &path, Some((goal.x, goal.y)))?;
    Ok(DrawnEpisode {
        metrics,
        waypoints: None,
    })
}
