//! Episodes: where the agent starts, where the source is, what it plays.

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use crate::scene::{Heading, NodeHandle, Scene};
use crate::{Error, Result};

/// One AudioGoal episode on a scene: the agent starts at `start` facing `heading`, the source
/// plays `sound` at `goal`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeSpec {
    /// Unique within its set.
    pub episode_id: String,
    /// The scene's id.
    pub scene_id: String,
    /// The start node.
    pub start: NodeHandle,
    /// The start heading.
    pub heading: Heading,
    /// The goal (source) node.
    pub goal: NodeHandle,
    /// The sound's name.
    pub sound: String,
    /// Geodesic start–goal distance, metres (`info.geodesic_distance`).
    pub geodesic_m: f64,
    /// The fewest actions to reach the goal and stop (`info.num_action`).
    pub num_action: u32,
}

/// How episodes are drawn (SoundSpaces' filters, `docs/reference/soundspaces.md` §1.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeSampling {
    /// Smallest start–goal geodesic, in grid steps (SoundSpaces: 4).
    pub min_steps: u32,
    /// Smallest geodesic / Euclidean ratio, kept "where possible" (SoundSpaces: 1.1).
    pub min_ratio: f64,
    /// Draws per episode before the ratio filter is dropped for that episode.
    pub attempts: u32,
}

impl Default for EpisodeSampling {
    fn default() -> Self {
        Self {
            min_steps: 4,
            min_ratio: 1.1,
            attempts: 50,
        }
    }
}

impl EpisodeSampling {
    /// Draws `n` episodes on `scene`, sounds drawn uniformly from `sounds`, from `seed`.
    ///
    /// Each episode takes a start and a goal node whose geodesic is at least `min_steps` grid
    /// steps; among up to `attempts` such draws the first with geodesic/Euclidean above
    /// `min_ratio` wins, else the last draw stands (small homes may have no such pair).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for an empty sound list or a scene with no pair of nodes
    /// `min_steps` apart.
    pub fn sample(
        &self,
        scene: &Scene,
        n: usize,
        sounds: &[&str],
        seed: u64,
    ) -> Result<Vec<EpisodeSpec>> {
        if sounds.is_empty() {
            return Err(Error::InvalidConfig {
                name: "sounds",
                value: "[]".into(),
                reason: "at least one sound is needed",
            });
        }
        let g = scene.graph();
        let handles: Vec<NodeHandle> = g.handles().collect();
        let mut rng = StdRng::seed_from_u64(avn_core::seed::derive_named(seed, scene.id()));
        let mut out = Vec::with_capacity(n);
        for idx in 0..n {
            let mut chosen = None;
            for _ in 0..self.attempts.max(1) * 20 {
                let start = handles[rng.random_range(0..handles.len())];
                let hops = g.hops_from(start);
                let far: Vec<NodeHandle> = handles
                    .iter()
                    .copied()
                    .filter(|h| hops[h.index()] >= self.min_steps && hops[h.index()] != u32::MAX)
                    .collect();
                if far.is_empty() {
                    continue;
                }
                let goal = far[rng.random_range(0..far.len())];
                let geo = f64::from(hops[goal.index()]) * g.grid_m();
                let euclid = g.node(start).position.distance(g.node(goal).position);
                let ratio_ok = geo / euclid.max(1e-9) > self.min_ratio;
                let attempts_left = chosen.as_ref().map_or(0, |(_, _, k)| *k) + 1;
                chosen = Some((start, goal, attempts_left));
                if ratio_ok || attempts_left >= self.attempts {
                    break;
                }
            }
            let Some((start, goal, _)) = chosen else {
                return Err(Error::InvalidConfig {
                    name: "min_steps",
                    value: self.min_steps.to_string(),
                    reason: "no two nodes of the scene are that far apart",
                });
            };
            let heading = Heading::ALL[rng.random_range(0..4)];
            let sound = sounds[rng.random_range(0..sounds.len())].to_owned();
            out.push(EpisodeSpec {
                episode_id: format!("{}-{idx}", scene.id()),
                scene_id: scene.id().to_owned(),
                start,
                heading,
                goal,
                sound,
                geodesic_m: g.geodesic_m(start, goal),
                num_action: g.num_actions(start, heading, goal),
            });
        }
        Ok(out)
    }
}
