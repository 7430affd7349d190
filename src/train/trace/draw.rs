//! A recorded episode drawn from above: what `avn render-episode` writes for a checkpoint of
//! any agent (AV-WaN adds its waypoints and its map).

use std::path::Path;

use avn_env::{Heading, NodeHandle, Scene};

use super::EpisodeTrace;
use crate::train::error::Result;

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

/// Draws `trace` on `scene` into `png`: the home, the whole path, the source and, for an agent
/// that has them, its waypoints and its map at the end.
///
/// # Errors
/// [`crate::plot::PlotError`] when the picture cannot be written.
pub fn draw_trace(png: &Path, scene: &Scene, trace: &EpisodeTrace) -> Result<()> {
    let path = path_of(scene, &trace.trajectory);
    let waypoints = trace.waypoints_until(usize::MAX);
    let goal = scene.graph().node(trace.episode.goal).position;
    crate::plot::scene_top_down_with(
        png,
        scene,
        &crate::plot::TopDown {
            trajectory: &path,
            source: Some((goal.x, goal.y)),
            waypoints: &waypoints,
            occupancy: trace.final_map.as_ref().map(|m| crate::plot::Occupancy {
                obstacles: &m.obstacles,
                explored: &m.explored,
                cell_m: m.cell_m,
            }),
            facing: None,
        },
    )?;
    Ok(())
}
