//! Agents that listen: the direction follower, and the episode loop through an environment's
//! sensors (for any [`NavAgent`]).

use crate::agents::{AgentView, NavAgent};
use crate::env::{AudioGoalEnv, Environment, Observation};
use crate::metrics::EpisodeMetrics;
use crate::task::{Action, EpisodeSpec};
use crate::{Error, Result};

/// The classic heuristic: turn toward the louder ear, walk forward, stop when the level stops
/// rising.
///
/// The level of an ear is the mean of its spectrogram above `first_band`; the interaural difference is
/// `(L − R)/(L + R)`. Above `threshold` (either way) it turns toward the louder side, at most
/// two turns in a row; otherwise it walks forward. When a forward step did not raise the total
/// level it has passed the loudest point: it turns around, steps back onto it and stops. After a
/// collision it turns right.
#[derive(Clone, Debug)]
pub struct DirectionFollower {
    threshold: f32,
    first_band: usize,
    before_forward: Option<f32>,
    turns_in_a_row: u32,
    queued: std::collections::VecDeque<Action>,
}

impl Default for DirectionFollower {
    fn default() -> Self {
        Self::new(0.02, 10)
    }
}

impl DirectionFollower {
    /// A follower that turns when `|L − R|/(L + R)` exceeds `threshold`, with the levels taken
    /// over the pooled frequency rows from `first_band` up (row 10 is 1.25 kHz at 16 kHz, where
    /// the head shadow starts to matter). The default is `new(0.02, 10)`.
    pub fn new(threshold: f32, first_band: usize) -> Self {
        Self {
            threshold,
            first_band,
            before_forward: None,
            turns_in_a_row: 0,
            queued: Default::default(),
        }
    }
}

/// Mean spectrogram value per ear over the bands from `first_band` up (pooled frequency rows).
fn ears(obs: &Observation, first_band: usize) -> (f32, f32) {
    let [_, n_freq, n_time] = obs.spectrogram.shape();
    let mean = |c: usize| {
        let v = &obs.spectrogram.channel(c)[first_band.min(n_freq - 1) * n_time..];
        v.iter().sum::<f32>() / v.len() as f32
    };
    (mean(0), mean(1))
}

impl NavAgent for DirectionFollower {
    fn listens(&self) -> bool {
        true
    }

    fn reset(&mut self, _: &AgentView<'_>) {
        self.before_forward = None;
        self.turns_in_a_row = 0;
        self.queued.clear();
    }

    fn act(&mut self, view: &AgentView<'_>) -> Result<Action> {
        let obs = view.require_observation("direction follower")?;
        Ok(self.next_action(obs))
    }
}

impl DirectionFollower {
    /// The rule itself, on one observation.
    fn next_action(&mut self, obs: &Observation) -> Action {
        if let Some(a) = self.queued.pop_front() {
            return a;
        }
        let (l, r) = ears(obs, self.first_band);
        let level = l + r;
        if let Some(before) = self.before_forward.take()
            && !obs.collided
            && level <= before
        {
            self.queued
                .extend([Action::Right, Action::Forward, Action::Stop]);
            return Action::Right;
        }
        if obs.collided {
            self.turns_in_a_row += 1;
            return Action::Right;
        }
        let ild = (l - r) / (l + r).max(1e-9);
        if ild.abs() > self.threshold && self.turns_in_a_row < 2 {
            self.turns_in_a_row += 1;
            return if ild > 0.0 {
                Action::Left
            } else {
                Action::Right
            };
        }
        self.turns_in_a_row = 0;
        self.before_forward = Some(level);
        Action::Forward
    }
}

/// Runs `agent` through `env` on every episode (all on the environment's scene).
///
/// # Errors
/// Errors of the environment's reset and step.
pub fn evaluate_listening(
    env: &mut AudioGoalEnv,
    episodes: &[EpisodeSpec],
    agent: &mut dyn NavAgent,
) -> Result<Vec<EpisodeMetrics>> {
    episodes
        .iter()
        .map(|ep| run_listening_episode(env, ep, agent))
        .collect()
}

/// Runs `agent` (any [`NavAgent`], listening or not) through `env` on one episode to its end
/// and returns its metrics; the finished task (its trajectory) stays in `env`
/// ([`AudioGoalEnv::task`]) until the next reset. The episode loop of [`evaluate_listening`]
/// and `avn render-episode`.
///
/// # Errors
/// Errors of the environment's reset and step, and the agent's.
pub fn run_listening_episode(
    env: &mut AudioGoalEnv,
    episode: &EpisodeSpec,
    agent: &mut dyn NavAgent,
) -> Result<EpisodeMetrics> {
    let mut obs = env.reset(episode)?;
    agent.reset(&view(env, &obs)?);
    loop {
        let a = agent.act(&view(env, &obs)?)?;
        let step = env.step(&a)?;
        if step.terminated || step.truncated {
            break;
        }
        obs = step.observation;
    }
    Ok(view(env, &obs)?.task.metrics())
}

/// What an agent sees of `env` after a reset: its scene, its task and `obs`.
fn view<'a>(env: &'a AudioGoalEnv, obs: &'a Observation) -> Result<AgentView<'a>> {
    Ok(AgentView {
        scene: env.scene(),
        task: env.task().ok_or(Error::InvalidConfig {
            name: "environment",
            value: "no task".to_owned(),
            reason: "an episode loop reads the task only after a reset",
        })?,
        observation: Some(obs),
    })
}
