//! One episode of a trained agent, recorded step by step: what `avn render-episode` draws from
//! above and what the episode videos show frame by frame ([`crate::video`]).
//!
//! A step is one decision of the agent: a primitive action for AV-NAV, a waypoint for AV-WaN
//! (which then walks up to ten primitive steps). Each step keeps the pose the agent decided at
//! (with the source: enough to render again exactly the second of audio it heard there), the
//! image it saw, the action it took and, for an agent that maps, its map at that moment.

mod draw;

pub use draw::{draw_trace, path_of};

use std::sync::Arc;

use avn_env::sensors::Listening;
use avn_env::waypoint::WaypointStats;
use avn_env::{
    Environment, EpisodeMetrics, EpisodeSpec, Heading, NodeHandle, Scene, SceneEnvironment,
};
use avn_rl::{PolicyAction, PolicyAgent, PolicyInput};

use super::agents::{
    ForAgent, Heard, OccupancyCells, RunAgent, StepNote, agent_scene_env, eval_action_choice,
};
use super::config::RunConfig;
use super::device::Devices;
use super::error::Result;
use super::evaluate::{CheckpointOverrides, checkpoint_config, load_checkpoint_model_on};
use super::world::World;

/// What the agent saw at a step, as one image channel in `[0, 1]`, row-major, top row first.
#[derive(Clone, Debug)]
pub struct StepView {
    /// What the image is (shown above it).
    pub title: &'static str,
    /// Side in pixels (the image is square).
    pub size: usize,
    /// `size²` values in `[0, 1]`.
    pub values: Arc<[f32]>,
}

impl StepView {
    /// The depth image of `obs` when it has one, else its egocentric geometric map crop
    /// (obstacle 1, explored 0.5, unknown 0; agent at the centre facing up), else nothing.
    pub fn of(obs: &impl PolicyInput) -> Option<Self> {
        if let Some(d) = obs.depth() {
            let size = d.len().isqrt();
            return Some(Self {
                title: "depth",
                size,
                values: d.into(),
            });
        }
        let maps = obs.maps()?;
        let n = maps.geometric.len() / 2;
        let size = n.isqrt();
        let (obstacle, explored) = maps.geometric.split_at(n);
        let values = obstacle
            .iter()
            .zip(explored)
            .map(|(&o, &e)| if o > 0.5 { 1.0 } else { 0.5 * e.min(1.0) })
            .collect();
        Some(Self {
            title: "geometric map (agent facing up)",
            size,
            values,
        })
    }
}

/// One decision of the agent.
#[derive(Clone, Debug)]
pub struct TraceStep {
    /// Where it stood and faced, and where the source was.
    pub at: Listening,
    /// What it saw there.
    pub view: Option<StepView>,
    /// What it did.
    pub note: StepNote,
    /// Its map when it decided (agents that map).
    pub map: Option<OccupancyCells>,
    /// How many primitive poses of [`EpisodeTrace::trajectory`] it had walked when it decided
    /// (the start pose counts).
    pub walked: usize,
}

/// A recorded episode.
#[derive(Clone, Debug)]
pub struct EpisodeTrace {
    /// The episode.
    pub episode: EpisodeSpec,
    /// Every decision, in order (as many as the agent took actions).
    pub steps: Vec<TraceStep>,
    /// Every primitive pose of the episode, the start included.
    pub trajectory: Vec<(NodeHandle, Heading)>,
    /// The map at the end (agents that map).
    pub final_map: Option<OccupancyCells>,
    /// How the episode ended.
    pub metrics: EpisodeMetrics,
    /// Its waypoint counts, for an agent that acts by waypoints.
    pub waypoints: Option<WaypointStats>,
}

impl EpisodeTrace {
    /// The plan positions (metres) walked up to step `k` (all of them for `k ≥` the number of
    /// steps), turns in place removed.
    pub fn path_until(&self, scene: &Scene, k: usize) -> Vec<(f64, f64)> {
        let n = self
            .steps
            .get(k)
            .map_or(self.trajectory.len(), |s| s.walked);
        path_of(scene, &self.trajectory[..n.min(self.trajectory.len())])
    }

    /// The trace of an agent known only by its walk (the agents without a network: oracle,
    /// random, direction follower): one step per action, read off consecutive poses of
    /// `trajectory` (the start and one pose per action, as [`avn_env::AudioGoal`] records it);
    /// the last action is STOP when the episode ended by STOP, a pose kept otherwise is a
    /// FORWARD into a wall.
    pub fn from_walk(
        episode: &EpisodeSpec,
        trajectory: &[(NodeHandle, Heading)],
        metrics: EpisodeMetrics,
    ) -> Self {
        let n = trajectory.len().saturating_sub(1);
        let steps = trajectory
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let ((node, heading), (next, next_heading)) = (w[0], w[1]);
                let action = if i + 1 == n && metrics.stop_hops.is_some() {
                    "STOP"
                } else if next != node {
                    "FORWARD"
                } else if next_heading == heading.left() {
                    "LEFT"
                } else if next_heading == heading.right() {
                    "RIGHT"
                } else {
                    "FORWARD (blocked)"
                };
                TraceStep {
                    at: Listening::new(episode.goal, node, heading),
                    view: None,
                    note: StepNote {
                        action: action.to_owned(),
                        waypoint: None,
                    },
                    map: None,
                    walked: i + 1,
                }
            })
            .collect();
        Self {
            episode: episode.clone(),
            steps,
            trajectory: trajectory.to_vec(),
            final_map: None,
            metrics,
            waypoints: None,
        }
    }

    /// How the episode ended, for a caption: `success: SPL 0.600, 18 actions`.
    pub fn outcome(&self) -> String {
        let m = &self.metrics;
        let how = if m.success > 0.5 {
            "success"
        } else {
            "failure"
        };
        format!("{how}: SPL {:.3}, {} actions", m.spl, m.num_actions)
    }

    /// The waypoints chosen before step `k` (all of them for `k ≥` the number of steps).
    pub fn waypoints_until(&self, k: usize) -> Vec<(f64, f64)> {
        self.steps
            .iter()
            .take(k)
            .filter_map(|s| s.note.waypoint)
            .collect()
    }
}

/// Runs `episode` on `scene` with agent `A`'s trained `model` (actions as
/// [`eval_action_choice`] says; `seed` for sampled actions and the environment) and records
/// every step.
///
/// # Errors
/// Environment errors; observations that do not fit the model.
#[allow(clippy::too_many_arguments)]
pub fn trace_policy_episode<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    model: A,
    scene: Arc<Scene>,
    episode: &EpisodeSpec,
    sounds: avn_acoustics::SoundSet,
    seed: u64,
) -> Result<EpisodeTrace> {
    let mut env = agent_scene_env::<A>(cfg, world, scene, sounds, None, seed)?;
    let layout = A::layout(cfg, world, false)?;
    let actions = eval_action_choice::<A>(cfg);
    let device = Devices::of(cfg.model.device)?.infer;
    let mut agent = PolicyAgent::new(model, layout, actions, seed, device);
    let mut obs = env.reset(episode)?;
    agent.start_episode();
    let walked = |env: &A::SceneEnv| env.task().map_or(0, |t| t.trajectory().len());
    let mut steps = Vec::new();
    let metrics = loop {
        let a = agent.act_index(&obs)?;
        steps.push(TraceStep {
            at: obs.listening(),
            view: StepView::of(&obs),
            note: A::note_step(&env, &obs, a)?,
            map: A::agent_map(&env, episode),
            walked: walked(&env),
        });
        let step = env.step(&<A::SceneEnv as Environment>::Action::from_index(a)?)?;
        if let Some(m) = step.metrics {
            break m;
        }
        obs = step.observation;
    };
    Ok(EpisodeTrace {
        episode: episode.clone(),
        steps,
        trajectory: env
            .task()
            .map_or_else(Vec::new, |t| t.trajectory().to_vec()),
        final_map: A::agent_map(&env, episode),
        metrics,
        waypoints: A::waypoint_stats(&env),
    })
}

/// The episode of a checkpoint of any agent, recorded ([`trace_policy_episode`] with the
/// checkpoint's config and model; the `world` may be another than the run's, as SoundSpaces
/// data), with `over` applied to the run's config.
///
/// # Errors
/// A checkpoint that cannot be read; as [`trace_policy_episode`].
pub fn trace_checkpoint_episode(
    ckpt: &std::path::Path,
    world: &World,
    scene: Arc<Scene>,
    episode: &EpisodeSpec,
    sounds: avn_acoustics::SoundSet,
    seed: u64,
    over: CheckpointOverrides,
) -> Result<EpisodeTrace> {
    let cfg = checkpoint_config(ckpt)?;
    cfg.model.agent.dispatch(TraceCheckpoint {
        ckpt,
        world,
        scene,
        episode,
        sounds,
        seed,
        over,
    })
}

struct TraceCheckpoint<'a> {
    ckpt: &'a std::path::Path,
    world: &'a World,
    scene: Arc<Scene>,
    episode: &'a EpisodeSpec,
    sounds: avn_acoustics::SoundSet,
    seed: u64,
    over: CheckpointOverrides,
}

impl ForAgent for TraceCheckpoint<'_> {
    type Output = Result<EpisodeTrace>;

    fn run<A: RunAgent>(self) -> Self::Output {
        let (mut cfg, _, model) = load_checkpoint_model_on::<A>(self.ckpt, self.over.device)?;
        if self.over.sample.is_some() {
            cfg.eval.sample = self.over.sample;
        }
        trace_policy_episode::<A>(
            &cfg,
            self.world,
            model,
            self.scene,
            self.episode,
            self.sounds,
            self.seed,
        )
    }
}
