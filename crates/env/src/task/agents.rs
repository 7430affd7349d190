//! Agents without learning, and the evaluation loop over an episode set.

use std::collections::VecDeque;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::{Action, AudioGoal, AudioGoalConfig, EpisodeSpec};
use crate::Result;
use crate::metrics::EpisodeMetrics;
use crate::scene::{Heading, NodeHandle, Scene};

/// An agent that picks actions from the task's state (no learning).
///
/// Agents that listen (the direction follower) arrive with the sensors; this seam is the one
/// they will implement.
pub trait NavAgent {
    /// Called at the start of every episode.
    fn reset(&mut self, scene: &Scene, task: &AudioGoal);

    /// The next action.
    fn act(&mut self, scene: &Scene, task: &AudioGoal) -> Action;
}

/// Uniformly random actions (STOP included), seeded.
#[derive(Debug)]
pub struct RandomAgent {
    rng: StdRng,
}

impl RandomAgent {
    /// A random agent drawing from `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: StdRng::seed_from_u64(seed),
        }
    }
}

impl NavAgent for RandomAgent {
    fn reset(&mut self, _: &Scene, _: &AudioGoal) {}

    fn act(&mut self, _: &Scene, _: &AudioGoal) -> Action {
        Action::ALL[self.rng.random_range(0..4)]
    }
}

/// Follows a shortest path on the graph (it knows the goal): the upper bound. Among the
/// hop-shortest paths it takes one with the fewest turns, so its SPL is 1 and its SNA as high
/// as a shortest path allows.
#[derive(Clone, Debug, Default)]
pub struct OracleAgent {
    plan: VecDeque<Action>,
}

impl OracleAgent {
    /// The actions from `(start, heading)` to `goal`, ending with STOP: fewest FORWARD moves
    /// first, then fewest actions (Dijkstra over (node, heading)).
    pub fn plan(
        scene: &Scene,
        start: NodeHandle,
        heading: Heading,
        goal: NodeHandle,
    ) -> Vec<Action> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        // A forward move costs more than any number of turns a path can need.
        const FORWARD: u64 = 1 << 32;
        let g = scene.graph();
        let state = |n: NodeHandle, h: Heading| n.index() * 4 + h.index();
        let mut dist = vec![u64::MAX; g.len() * 4];
        let mut prev: Vec<Option<(usize, Action)>> = vec![None; g.len() * 4];
        let mut heap = BinaryHeap::from([Reverse((0_u64, start.0, heading.index()))]);
        dist[state(start, heading)] = 0;
        let mut end = None;
        while let Some(Reverse((d, n, h))) = heap.pop() {
            let (n, h) = (NodeHandle(n), Heading::ALL[h]);
            if d > dist[state(n, h)] {
                continue;
            }
            if n == goal {
                end = Some((n, h));
                break;
            }
            let moves = [
                (
                    g.neighbour(n, h).map(|m| (m, h)),
                    Action::Forward,
                    FORWARD + 1,
                ),
                (Some((n, h.left())), Action::Left, 1),
                (Some((n, h.right())), Action::Right, 1),
            ];
            for (next, a, cost) in moves {
                if let Some((m, k)) = next {
                    let nd = d + cost;
                    if nd < dist[state(m, k)] {
                        dist[state(m, k)] = nd;
                        prev[state(m, k)] = Some((state(n, h), a));
                        heap.push(Reverse((nd, m.0, k.index())));
                    }
                }
            }
        }
        let mut actions = vec![Action::Stop];
        if let Some((n, h)) = end {
            let mut s = state(n, h);
            while let Some((p, a)) = prev[s] {
                actions.push(a);
                s = p;
            }
        }
        actions.reverse();
        actions
    }
}

impl NavAgent for OracleAgent {
    fn reset(&mut self, scene: &Scene, task: &AudioGoal) {
        self.plan = Self::plan(scene, task.node(), task.heading(), task.episode().goal).into();
    }

    fn act(&mut self, _: &Scene, _: &AudioGoal) -> Action {
        self.plan.pop_front().unwrap_or(Action::Stop)
    }
}

/// Runs `agent` on every episode (each on its scene, found by id in `scenes`) and returns the
/// per-episode metrics.
///
/// # Errors
/// [`crate::Error::InvalidConfig`] for an episode whose scene is not in `scenes` or whose nodes
/// are not on its graph.
pub fn evaluate(
    scenes: &[Scene],
    episodes: &[EpisodeSpec],
    agent: &mut dyn NavAgent,
    config: AudioGoalConfig,
) -> Result<Vec<EpisodeMetrics>> {
    episodes
        .iter()
        .map(|ep| {
            let scene = scenes
                .iter()
                .find(|s| s.id() == ep.scene_id)
                .ok_or_else(|| crate::Error::InvalidConfig {
                    name: "scene_id",
                    value: ep.scene_id.clone(),
                    reason: "no such scene in the evaluation set",
                })?;
            Ok(run_episode(scene, ep, agent, config)?.metrics())
        })
        .collect()
}

/// Runs `agent` on one episode of `scene` to its end and returns the finished task (its
/// metrics and trajectory): the episode loop of [`evaluate`] and `avn render-episode`.
///
/// # Errors
/// An episode whose nodes are not on the scene's graph.
pub fn run_episode(
    scene: &Scene,
    episode: &EpisodeSpec,
    agent: &mut dyn NavAgent,
    config: AudioGoalConfig,
) -> Result<AudioGoal> {
    let mut task = AudioGoal::reset(scene, episode, config)?;
    agent.reset(scene, &task);
    while !task.is_done() {
        let a = agent.act(scene, &task);
        task.step(scene, a);
    }
    Ok(task)
}
