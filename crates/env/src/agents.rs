//! The one seam of every agent that acts episode by episode ([`NavAgent`]), the agents without
//! learning or sensors (random, oracle), and the episode loop on the task alone.

use std::collections::VecDeque;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use crate::env::Observation;
use crate::metrics::EpisodeMetrics;
use crate::scene::{Heading, NodeHandle, Scene};
use crate::task::{Action, AudioGoal, AudioGoalConfig, EpisodeSpec};
use crate::{Error, Result};

/// What an agent may look at when it acts: the scene and the task's state (the oracle plans
/// on them), and the sensors' observation when the episode runs through an environment.
#[derive(Clone, Copy, Debug)]
pub struct AgentView<'a> {
    /// The scene of the episode.
    pub scene: &'a Scene,
    /// The task: the agent's pose, the goal, the steps taken.
    pub task: &'a AudioGoal,
    /// What the sensors report now, or `None` on the task alone ([`run_episode`]).
    pub observation: Option<&'a Observation>,
}

impl<'a> AgentView<'a> {
    /// The view of `task` on `scene` without sensors.
    pub fn of_task(scene: &'a Scene, task: &'a AudioGoal) -> Self {
        Self {
            scene,
            task,
            observation: None,
        }
    }

    /// The observation, or [`Error::InvalidConfig`] naming `agent` when the episode runs on the
    /// task alone (an agent whose [`NavAgent::listens`] is wrongly `false`).
    pub fn require_observation(&self, agent: &'static str) -> Result<&'a Observation> {
        self.observation.ok_or_else(|| needs_sensors(agent))
    }
}

/// The refusal of an agent that acts on observations where there are none.
fn needs_sensors(agent: &str) -> Error {
    Error::InvalidConfig {
        name: "agent",
        value: agent.to_owned(),
        reason: "acts on the sensors' observations: run it through an environment \
                 (listening::run_listening_episode)",
    }
}

/// An agent acting episode by episode: the agents without learning (random, oracle, the
/// direction follower) and a trained policy (`avn_rl::PolicyAgent`) all implement it, and one
/// loop runs each kind: [`run_episode`] on the task alone, or
/// [`crate::listening::run_listening_episode`] through an environment's sensors.
pub trait NavAgent {
    /// Whether [`NavAgent::act`] reads the sensors' observation. Such an agent runs only
    /// through an environment; [`run_episode`] refuses it. One that does not also runs on the
    /// task alone, without rendering audio.
    fn listens(&self) -> bool;

    /// Called at the start of every episode.
    fn reset(&mut self, view: &AgentView<'_>);

    /// The next action.
    ///
    /// # Errors
    /// An agent that cannot act on `view` (no observation where it needs one; a policy whose
    /// inputs do not fit the observation).
    fn act(&mut self, view: &AgentView<'_>) -> Result<Action>;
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
    fn listens(&self) -> bool {
        false
    }

    fn reset(&mut self, _: &AgentView<'_>) {}

    fn act(&mut self, _: &AgentView<'_>) -> Result<Action> {
        Ok(Action::ALL[self.rng.random_range(0..4)])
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
    fn listens(&self) -> bool {
        false
    }

    fn reset(&mut self, view: &AgentView<'_>) {
        let task = view.task;
        self.plan = Self::plan(view.scene, task.node(), task.heading(), task.episode().goal).into();
    }

    fn act(&mut self, _: &AgentView<'_>) -> Result<Action> {
        Ok(self.plan.pop_front().unwrap_or(Action::Stop))
    }
}

/// Runs `agent` on every episode (each on its scene, found by id in `scenes`) and returns the
/// per-episode metrics.
///
/// # Errors
/// [`crate::Error::InvalidConfig`] for an episode whose scene is not in `scenes` or whose nodes
/// are not on its graph, and for an agent that [listens](NavAgent::listens).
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

/// Runs `agent` on one episode of `scene` to its end, on the task alone (no sensors, no
/// audio rendered), and returns the finished task (its metrics and trajectory): the episode
/// loop of [`evaluate`] and `avn render-episode`.
///
/// # Errors
/// [`Error::InvalidConfig`] for an agent that [listens](NavAgent::listens); an episode whose
/// nodes are not on the scene's graph; the agent's own errors.
pub fn run_episode(
    scene: &Scene,
    episode: &EpisodeSpec,
    agent: &mut dyn NavAgent,
    config: AudioGoalConfig,
) -> Result<AudioGoal> {
    if agent.listens() {
        return Err(needs_sensors("an agent that listens"));
    }
    let mut task = AudioGoal::reset(scene, episode, config)?;
    agent.reset(&AgentView::of_task(scene, &task));
    while !task.is_done() {
        let a = agent.act(&AgentView::of_task(scene, &task))?;
        task.step(scene, a);
    }
    Ok(task)
}
