//! One environment over several scenes: each episode runs in the scene it names (habitat's
//! environments switch scenes between episodes the same way).

use crate::env::{AudioGoalEnv, AudioGoalSnapshot, Environment, Resumable, Step};
use crate::scene::Scene;
use crate::task::EpisodeSpec;
use crate::{Error, Result};

/// An environment on one scene whose episodes can be saved: what a [`MultiSceneEnv`] holds
/// ([`AudioGoalEnv`], and AV-WaN's [`crate::waypoint::WaypointEnv`] over one).
pub trait SceneEnvironment: Resumable {
    /// The scene.
    fn scene(&self) -> &Scene;
    /// The state of the environment's own RNG (AFSO's draws), which runs on across episodes.
    fn rng_state(&self) -> u64;
    /// Sets the state [`SceneEnvironment::rng_state`] returned.
    fn set_rng_state(&mut self, state: u64);
    /// The episode a snapshot holds.
    fn snapshot_episode(snapshot: &Self::Snapshot) -> &EpisodeSpec;
    /// The primitive AudioGoal task of the current episode (its trajectory and metrics), once
    /// an episode has been reset.
    fn task(&self) -> Option<&crate::AudioGoal>;
}

impl SceneEnvironment for AudioGoalEnv {
    fn scene(&self) -> &Scene {
        AudioGoalEnv::scene(self)
    }
    fn rng_state(&self) -> u64 {
        AudioGoalEnv::rng_state(self)
    }
    fn set_rng_state(&mut self, state: u64) {
        AudioGoalEnv::set_rng_state(self, state);
    }
    fn snapshot_episode(snapshot: &AudioGoalSnapshot) -> &EpisodeSpec {
        &snapshot.episode
    }
    fn task(&self) -> Option<&crate::AudioGoal> {
        AudioGoalEnv::task(self)
    }
}

/// Several environments, one per scene ([`AudioGoalEnv`]s by default); `reset` picks the one
/// of the episode's scene.
#[derive(Debug)]
pub struct MultiSceneEnv<E = AudioGoalEnv> {
    envs: Vec<E>,
    current: Option<usize>,
}

impl<E: SceneEnvironment> MultiSceneEnv<E> {
    /// # Errors
    /// [`Error::InvalidConfig`] for an empty list or two environments on the same scene.
    pub fn new(envs: Vec<E>) -> Result<Self> {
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
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// The environment of the episode in progress.
    pub fn current(&self) -> Option<&E> {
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

impl<E: SceneEnvironment> Environment for MultiSceneEnv<E> {
    type Observation = E::Observation;
    type Action = E::Action;

    fn reset(&mut self, episode: &EpisodeSpec) -> Result<E::Observation> {
        let i = self.find(&episode.scene_id)?;
        self.current = Some(i);
        self.envs[i].reset(episode)
    }

    fn step(&mut self, action: &E::Action) -> Result<Step<E::Observation>> {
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
pub struct MultiSceneSnapshot<S = AudioGoalSnapshot> {
    /// The episode in progress.
    pub episode: S,
    /// [`SceneEnvironment::rng_state`] of each scene's environment, in order.
    pub rng_states: Vec<u64>,
}

impl<E: SceneEnvironment> Resumable for MultiSceneEnv<E> {
    type Snapshot = MultiSceneSnapshot<E::Snapshot>;

    fn snapshot(&self) -> Option<Self::Snapshot> {
        let episode = self.current.and_then(|i| self.envs[i].snapshot())?;
        Some(MultiSceneSnapshot {
            episode,
            rng_states: self.envs.iter().map(SceneEnvironment::rng_state).collect(),
        })
    }

    fn restore(&mut self, snapshot: &Self::Snapshot) -> Result<E::Observation> {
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
        let i = self.find(&E::snapshot_episode(&snapshot.episode).scene_id)?;
        self.current = Some(i);
        self.envs[i].restore(&snapshot.episode)
    }
}
