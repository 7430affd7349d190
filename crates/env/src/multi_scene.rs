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

impl Resumable for MultiSceneEnv {
    type Snapshot = AudioGoalSnapshot;

    fn snapshot(&self) -> Option<AudioGoalSnapshot> {
        self.current.and_then(|i| self.envs[i].snapshot())
    }

    fn restore(&mut self, snapshot: &AudioGoalSnapshot) -> Result<Observation> {
        let i = self.find(&snapshot.episode.scene_id)?;
        self.current = Some(i);
        self.envs[i].restore(snapshot)
    }
}
