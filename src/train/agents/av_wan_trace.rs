//! One AV-WaN episode recorded for drawing: the primitive path, the chosen waypoints and the
//! occupancy map the agent built.

use std::path::Path;
use std::sync::Arc;

use avn_acoustics::SoundSet;
use avn_env::waypoint::{WaypointEnv, WaypointStats};
use avn_env::{Environment, EpisodeMetrics, EpisodeSpec, Scene};
use avn_models::AvWan;
use avn_rl::PolicyAgent;
use burn::prelude::*;

use super::{RunAgent, agent_scene_env, eval_action_choice, path_of};
use crate::train::config::RunConfig;
use crate::train::error::Result;
use crate::train::world::World;

/// What [`trace_waypoint_episode`] recorded, in plan coordinates (metres).
#[derive(Clone, Debug)]
pub struct WaypointTrace {
    /// Every primitive pose's position, consecutive repeats removed.
    pub path: Vec<(f64, f64)>,
    /// The target of every waypoint action, in order (STOP targets the agent's own cell).
    pub waypoints: Vec<(f64, f64)>,
    /// Centres of the map's obstacle cells.
    pub obstacles: Vec<(f64, f64)>,
    /// Centres of its explored cells that are not obstacles.
    pub explored: Vec<(f64, f64)>,
    /// The map's cell side.
    pub cell_m: f64,
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
    /// Its waypoint counts.
    pub stats: WaypointStats,
}

/// Runs `episode` in `env` with `agent` and records it.
///
/// # Errors
/// Environment errors; observations that do not fit the agent.
pub fn trace_waypoint_episode(
    env: &mut WaypointEnv,
    agent: &mut PolicyAgent<AvWan>,
    episode: &EpisodeSpec,
) -> Result<WaypointTrace> {
    let mut obs = env.reset(episode)?;
    agent.start_episode();
    let scene = env.inner().scene().clone();
    let g = scene.graph();
    let grid = g.grid_m();
    let mut waypoints = Vec::new();
    let metrics = loop {
        let a = agent.act_index(&obs)?;
        let (dx, dy) = env.action_map().world_offset_m(a, obs.heading, grid)?;
        let here = g.node(obs.node).position;
        waypoints.push((here.x + dx, here.y + dy));
        let step = env.step(&a)?;
        if let Some(m) = step.metrics {
            break m;
        }
        obs = step.observation;
    };
    let path = path_of(&scene, env.inner().task().map_or(&[], |t| t.trajectory()));
    // The map's frame is north-up with the episode's start at the origin cell.
    let maps = env.config().maps;
    let (r0, c0) = maps.origin();
    let start = g.node(episode.start).position;
    let map = env.geometric_map();
    let (mut obstacles, mut explored) = (Vec::new(), Vec::new());
    for r in 0..map.size() as i32 {
        for c in 0..map.size() as i32 {
            let at = || {
                (
                    start.x + f64::from(c - c0) * maps.cell_m,
                    start.y - f64::from(r - r0) * maps.cell_m,
                )
            };
            if map.is_obstacle(r, c) {
                obstacles.push(at());
            } else if map.is_explored(r, c) {
                explored.push(at());
            }
        }
    }
    Ok(WaypointTrace {
        path,
        waypoints,
        obstacles,
        explored,
        cell_m: maps.cell_m,
        metrics,
        stats: env.stats(),
    })
}

/// Runs `episode` on `scene` with a trained AV-WaN `model` (actions as `eval.sample` says,
/// unset: the argmax) and draws the path, the waypoints it chose, the occupancy map it built
/// and the source into `png`.
///
/// # Errors
/// Environment errors; [`crate::plot::PlotError`] when the picture cannot be written.
#[allow(clippy::too_many_arguments)]
pub fn draw_waypoint_episode(
    cfg: &RunConfig,
    world: &World,
    model: AvWan,
    scene: Arc<Scene>,
    episode: &EpisodeSpec,
    sounds: SoundSet,
    seed: u64,
    png: &Path,
) -> Result<WaypointTrace> {
    let mut env = agent_scene_env::<AvWan>(cfg, world, scene.clone(), sounds, None, seed)?;
    let layout = AvWan::layout(cfg, world, false)?;
    let actions = eval_action_choice::<AvWan>(cfg);
    let mut agent = PolicyAgent::new(model, layout, actions, seed, Device::flex());
    let t = trace_waypoint_episode(&mut env, &mut agent, episode)?;
    let goal = scene.graph().node(episode.goal).position;
    crate::plot::scene_top_down_with(
        png,
        &scene,
        &crate::plot::TopDown {
            trajectory: &t.path,
            source: Some((goal.x, goal.y)),
            waypoints: &t.waypoints,
            occupancy: Some(crate::plot::Occupancy {
                obstacles: &t.obstacles,
                explored: &t.explored,
                cell_m: t.cell_m,
            }),
        },
    )?;
    Ok(t)
}
