//! One environment over several scenes: each episode runs in the scene it names (habitat's
//! environments switch scenes between episodes the same way).

use crate::env::{AudioGoalEnv, AudioGoalSnapshot, Environment, Observation, Resumable, Step};
use crate::task::{Action, EpisodeSpec};
use crate::{Error, Result};

/// Several [`AudioGoalEnv`]s, one per scene; `reset` picks the one of the episode's scene.
#[derive(Debug)]
pub struct MultiSceneEnv {
    envs: Vec<AudioGoalEnv>,
    current: Option<usize>,
}

impl MultiSceneEnv {
    /// # Errors
    /// [`Error::InvalidConfig`] for an empty list or two environments on the same scene.
    pub fn new(envs: Vec<AudioGoalEnv>) -> Result<Self> {
        let mut ids: Vec<&str> = envs.iter().map(|e| e.scene().id()).collect();
        ids.sort_unstable();
        if ids.is_empty() || ids.windows(2).any(|w| w[0] == w[1]) {
            return Err(Error::InvalidConfig {
                name: "scenes",
                value: format!("{ids:?}"),
                reason: "need at least one scene, each once",
            });
        }
        Ok(Self {
            envs,
            current: None,
        })
    }

    /// The scenes' environments.
    pub fn envs(&self) -> &[AudioGoalEnv] {
        &self.envs
    }

    /// The environment of the episode in progress.
    pub fn current(&self) -> Option<&AudioGoalEnv> {
        self.current.map(|i| &self.envs[i])
    }

    fn find(&self, scene_id: &str) -> Result<usize> {
        self.envs
            .iter()
            .position(|e| e.scene().id() == scene_id)
            .ok_or_else(|| Error::InvalidConfig {
                name: "scene_id",
                value: scene_id.to_owned(),
                reason: "no environment of this set has that scene",
            })
    }
}

impl Environment for MultiSceneEnv {
    type Observation = Observation;
    type Action = Action;

    fn reset(&mut self, episode: &EpisodeSpec) -> Result<Observation> {
        let i = self.find(&episode.scene_id)?;
        self.current = Some(i);
        self.envs[i].reset(episode)
    }

    fn step(&mut self, action: &Action) -> Result<Step<Observation>> {
        let i = self.current.expect("step after reset");
        self.envs[i].step(action)
    }

    fn max_steps(&self) -> u32 {
        self.envs[0].max_steps()
    }
}

/// A [`MultiSceneEnv`]'s state: the episode in progress in its scene's environment, and the
/// RNG state of every scene's environment (the idle ones keep their AFSO draws' stream, so a
/// resumed run meets the same augmented sounds when it returns to a scene).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MultiSceneSnapshot {
    /// The episode in progress.
    pub episode: AudioGoalSnapshot,
    /// [`AudioGoalEnv::rng_state`] of each scene's environment, in order.
    pub rng_states: Vec<u64>,
}

impl Resumable for MultiSceneEnv {
    type Snapshot = MultiSceneSnapshot;

    fn snapshot(&self) -> Option<MultiSceneSnapshot> {
        let episode = self.current.and_then(|i| self.envs[i].snapshot())?;
        Some(MultiSceneSnapshot {
            episode,
            rng_states: self.envs.iter().map(AudioGoalEnv::rng_state).collect(),
        })
    }

    fn restore(&mut self, snapshot: &MultiSceneSnapshot) -> Result<Observation> {
        if snapshot.rng_states.len() != self.envs.len() {
            return Err(Error::InvalidConfig {
                name: "snapshot rng_states",
                value: snapshot.rng_states.len().to_string(),
                reason: "must hold one state per scene of this environment",
            });
        }
        for (env, &state) in self.envs.iter_mut().zip(&snapshot.rng_states) {
            env.set_rng_state(state);
        }
        let i = self.find(&snapshot.episode.episode.scene_id)?;
        self.current = Some(i);
        self.envs[i].restore(&snapshot.episode)
    }
}
