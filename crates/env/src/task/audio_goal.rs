//! The SoundSpaces 1.0 AudioGoal task: actions, transitions, reward, success, episode end.

use crate::metrics::EpisodeMetrics;
use crate::scene::{Heading, NodeHandle, Scene};
use crate::task::EpisodeSpec;
use crate::{Error, Result};

/// The four discrete actions, with SoundSpaces' indices (`docs/reference/soundspaces.md` §1.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Action {
    /// 0: end the episode here.
    Stop,
    /// 1: one grid step along the heading, if the edge exists (else a collision).
    Forward,
    /// 2: turn 90° counter-clockwise.
    Left,
    /// 3: turn 90° clockwise.
    Right,
}

impl Action {
    /// All four, by index.
    pub const ALL: [Action; 4] = [Action::Stop, Action::Forward, Action::Left, Action::Right];

    /// SoundSpaces' index.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The action of a SoundSpaces index.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for an index above 3.
    pub fn from_index(i: usize) -> Result<Self> {
        Self::ALL.get(i).copied().ok_or(Error::InvalidConfig {
            name: "action",
            value: i.to_string(),
            reason: "must be 0 (STOP), 1 (FORWARD), 2 (LEFT) or 3 (RIGHT)",
        })
    }
}

/// Settings of the task; the default is SoundSpaces' AudioGoal (§1.2, §4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AudioGoalConfig {
    /// Episode limit in actions, STOP included (500).
    pub max_steps: u32,
    /// Reward per action (−0.01).
    pub slack_reward: f32,
    /// Reward per metre of geodesic progress (1.0; AV-WaN uses 0.25).
    pub distance_reward_scale: f32,
    /// Reward for STOP on the goal (10).
    pub success_reward: f32,
    /// Reported success also when STOP is called closer than 1 m (strictly), as SoundSpaces
    /// HEAD reports; the reward and the episode end still need the goal node.
    pub lenient: bool,
}

impl Default for AudioGoalConfig {
    fn default() -> Self {
        Self {
            max_steps: 500,
            slack_reward: -0.01,
            distance_reward_scale: 1.0,
            success_reward: 10.0,
            lenient: false,
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// The reward of this step.
    pub reward: f32,
    /// The episode ended by STOP.
    pub terminated: bool,
    /// The episode ended by the step limit.
    pub truncated: bool,
    /// FORWARD hit a wall or furniture.
    pub collided: bool,
    /// STOP on the goal node (the reward's and `done`'s success).
    pub success: bool,
}

/// The task's state for one episode on one scene.
#[derive(Clone, Debug)]
pub struct AudioGoal {
    config: AudioGoalConfig,
    episode: EpisodeSpec,
    node: NodeHandle,
    heading: Heading,
    steps: u32,
    path_m: f64,
    distance_m: f64,
    hops_to_goal: Vec<u32>,
    done: bool,
    stopped: bool,
    success: bool,
    goal_visited: bool,
    trajectory: Vec<(NodeHandle, Heading)>,
}

impl AudioGoal {
    /// Starts `episode` on `scene`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the episode names a node that is not on the scene's graph
    /// or another scene.
    pub fn reset(scene: &Scene, episode: &EpisodeSpec, config: AudioGoalConfig) -> Result<Self> {
        let g = scene.graph();
        for (what, n) in [("start node", episode.start), ("goal node", episode.goal)] {
            if n.index() >= g.len() {
                return Err(Error::InvalidConfig {
                    name: what,
                    value: format!("{} in episode {}", n.0, episode.episode_id),
                    reason: "is not a node of the scene's graph",
                });
            }
        }
        if episode.scene_id != scene.id() {
            return Err(Error::InvalidConfig {
                name: "scene_id",
                value: episode.scene_id.clone(),
                reason: "the episode belongs to another scene",
            });
        }
        let hops_to_goal = g.hops_from(episode.goal);
        Ok(Self {
            config,
            episode: episode.clone(),
            node: episode.start,
            heading: episode.heading,
            steps: 0,
            path_m: 0.0,
            // SoundSpaces takes d₀ from the episode's info, not recomputed.
            distance_m: episode.geodesic_m,
            hops_to_goal,
            done: false,
            stopped: false,
            success: false,
            goal_visited: episode.start == episode.goal,
            trajectory: vec![(episode.start, episode.heading)],
        })
    }

    /// Applies one action.
    ///
    /// # Panics
    /// When called after the episode ended (a programming error: reset first).
    pub fn step(&mut self, scene: &Scene, action: Action) -> Transition {
        assert!(!self.done, "step() after the episode ended; reset first");
        let g = scene.graph();
        self.steps += 1;
        let mut collided = false;
        match action {
            Action::Forward => match g.neighbour(self.node, self.heading) {
                Some(next) => {
                    self.path_m += g.node(self.node).position.distance(g.node(next).position);
                    self.node = next;
                }
                None => collided = true,
            },
            Action::Left => self.heading = self.heading.left(),
            Action::Right => self.heading = self.heading.right(),
            Action::Stop => {}
        }
        let before = self.distance_m;
        self.distance_m = f64::from(self.hops_to_goal[self.node.index()]) * g.grid_m();
        let success = action == Action::Stop && self.node == self.episode.goal;
        let c = &self.config;
        let reward = c.slack_reward
            + c.distance_reward_scale * (before - self.distance_m) as f32
            + if success { c.success_reward } else { 0.0 };
        let terminated = action == Action::Stop;
        let truncated = !terminated && self.steps >= c.max_steps;
        self.done = terminated || truncated;
        self.stopped = terminated;
        self.success = success;
        self.goal_visited |= self.node == self.episode.goal;
        self.trajectory.push((self.node, self.heading));
        Transition {
            reward,
            terminated,
            truncated,
            collided,
            success,
        }
    }

    /// The episode.
    pub fn episode(&self) -> &EpisodeSpec {
        &self.episode
    }

    /// Where the agent stands.
    pub fn node(&self) -> NodeHandle {
        self.node
    }

    /// Where the agent faces.
    pub fn heading(&self) -> Heading {
        self.heading
    }

    /// Actions taken so far.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Whether the episode has ended.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Geodesic distance to the goal, metres.
    pub fn distance_to_goal_m(&self) -> f64 {
        self.distance_m
    }

    /// Every (node, heading) visited, the start included.
    pub fn trajectory(&self) -> &[(NodeHandle, Heading)] {
        &self.trajectory
    }

    /// The episode's metrics (meaningful once it has ended).
    pub fn metrics(&self) -> EpisodeMetrics {
        let reported =
            self.success || (self.config.lenient && self.stopped && self.distance_m < 1.0);
        EpisodeMetrics::new(
            reported,
            self.episode.geodesic_m,
            self.path_m,
            self.distance_m,
            self.episode.num_action,
            self.steps,
        )
        .with_end(
            self.stopped.then(|| self.hops_to_goal[self.node.index()]),
            self.goal_visited,
        )
    }
}
