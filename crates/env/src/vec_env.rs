//! `VecEnv`: N environments stepped in parallel, with automatic resets.

use avn_core::seed::SplitMixRng;
use rayon::prelude::*;

use crate::env::{Environment, Resumable, Step};
use crate::task::EpisodeSpec;
use crate::{Error, Result};

/// Cycles through an episode list, reshuffled (seeded) at every pass.
#[derive(Debug)]
pub struct EpisodeIter {
    episodes: Vec<EpisodeSpec>,
    order: Vec<usize>,
    pos: usize,
    rng: SplitMixRng,
}

/// Where an [`EpisodeIter`] stands: enough to continue it exactly after a restart.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeIterState {
    /// The current pass's order of episode indices.
    pub order: Vec<usize>,
    /// Episodes handed out in this pass.
    pub pos: usize,
    /// The shuffle RNG's state.
    pub rng: u64,
}

impl EpisodeIter {
    /// # Errors
    /// [`Error::InvalidConfig`] for an empty list.
    pub fn new(episodes: Vec<EpisodeSpec>, seed: u64) -> Result<Self> {
        if episodes.is_empty() {
            return Err(Error::InvalidConfig {
                name: "episodes",
                value: "[]".into(),
                reason: "an environment needs at least one episode",
            });
        }
        let order = (0..episodes.len()).collect();
        let mut it = Self {
            episodes,
            order,
            pos: 0,
            rng: SplitMixRng::new(seed),
        };
        it.shuffle();
        Ok(it)
    }

    fn shuffle(&mut self) {
        for i in (1..self.order.len()).rev() {
            self.order.swap(i, self.rng.below(i + 1));
        }
        self.pos = 0;
    }

    /// Where the iterator stands.
    pub fn state(&self) -> EpisodeIterState {
        EpisodeIterState {
            order: self.order.clone(),
            pos: self.pos,
            rng: self.rng.state(),
        }
    }

    /// Continues from a saved state of an iterator over the same episodes.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the state does not fit this episode list (another length,
    /// an index out of range, a position past the end).
    pub fn restore(&mut self, state: &EpisodeIterState) -> Result<()> {
        let n = self.episodes.len();
        let mut seen = vec![false; n];
        let permutation = state.order.len() == n
            && state
                .order
                .iter()
                .all(|&i| i < n && !std::mem::replace(&mut seen[i], true));
        if !permutation || state.pos > n {
            return Err(Error::InvalidConfig {
                name: "episode iterator state",
                value: format!("order of {} at {}", state.order.len(), state.pos),
                reason: "does not fit this episode list (another episode set?)",
            });
        }
        self.order.clone_from(&state.order);
        self.pos = state.pos;
        self.rng = SplitMixRng::from_state(state.rng);
        Ok(())
    }

    /// The next episode.
    pub fn next_episode(&mut self) -> &EpisodeSpec {
        if self.pos == self.order.len() {
            self.shuffle();
        }
        self.pos += 1;
        &self.episodes[self.order[self.pos - 1]]
    }
}

/// N environments, each with its own episode iterator, stepped in parallel (rayon). A step
/// that ends an episode returns the next episode's first observation, with the ending step's
/// reward and flags (SoundSpaces' `auto_reset_done`). Each environment's results depend only on
/// its own state, so the run is the same for any number of threads.
pub struct VecEnv<E> {
    envs: Vec<E>,
    episodes: Vec<EpisodeIter>,
}

impl<E> std::fmt::Debug for VecEnv<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VecEnv")
            .field("n_envs", &self.envs.len())
            .finish_non_exhaustive()
    }
}

impl<E> VecEnv<E>
where
    E: Environment + Send,
    E::Observation: Send,
    E::Action: Sync,
{
    /// # Errors
    /// [`Error::InvalidConfig`] when the lists differ in length or are empty.
    pub fn new(envs: Vec<E>, episodes: Vec<EpisodeIter>) -> Result<Self> {
        if envs.is_empty() || envs.len() != episodes.len() {
            return Err(Error::InvalidConfig {
                name: "n_envs",
                value: format!(
                    "{} environments, {} episode lists",
                    envs.len(),
                    episodes.len()
                ),
                reason: "need one episode list per environment, at least one",
            });
        }
        Ok(Self { envs, episodes })
    }

    /// The number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The environments.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// Resets every environment to its next episode.
    ///
    /// # Errors
    /// The first environment error.
    pub fn reset(&mut self) -> Result<Vec<E::Observation>> {
        self.envs
            .par_iter_mut()
            .zip(self.episodes.par_iter_mut())
            .map(|(env, eps)| env.reset(eps.next_episode()))
            .collect()
    }

    /// Steps environment `i` with `actions[i]`, resetting those whose episode ended.
    ///
    /// # Errors
    /// The first environment error.
    ///
    /// # Panics
    /// If `actions.len()` differs from the number of environments.
    pub fn step(&mut self, actions: &[E::Action]) -> Result<Vec<Step<E::Observation>>> {
        assert_eq!(actions.len(), self.envs.len(), "one action per environment");
        self.envs
            .par_iter_mut()
            .zip(self.episodes.par_iter_mut())
            .zip(actions.par_iter())
            .map(|((env, eps), a)| {
                let mut step = env.step(a)?;
                if step.terminated || step.truncated {
                    step.observation = env.reset(eps.next_episode())?;
                }
                Ok(step)
            })
            .collect()
    }
}

/// One environment's part of a [`VecEnv`] snapshot.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct VecEnvSlot<S> {
    /// The environment's episode in progress.
    pub env: S,
    /// Its episode iterator.
    pub episodes: EpisodeIterState,
}

impl<E> VecEnv<E>
where
    E: Resumable + Send,
    E::Observation: Send,
    E::Action: Sync,
    E::Snapshot: Send + Sync,
{
    /// Every environment's episode in progress and iterator, for a checkpoint.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when an environment has not been reset yet.
    pub fn snapshot(&self) -> Result<Vec<VecEnvSlot<E::Snapshot>>> {
        self.envs
            .iter()
            .zip(&self.episodes)
            .map(|(env, eps)| {
                Ok(VecEnvSlot {
                    env: env.snapshot().ok_or(Error::InvalidConfig {
                        name: "snapshot",
                        value: "an environment before its first reset".into(),
                        reason: "reset the environments before taking a snapshot",
                    })?,
                    episodes: eps.state(),
                })
            })
            .collect()
    }

    /// Puts every environment back where a [`VecEnv::snapshot`] left it and returns their
    /// current observations (the same ones the snapshot's run saw).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the snapshot has another number of environments or does
    /// not fit their episodes; environment errors.
    pub fn restore(&mut self, slots: &[VecEnvSlot<E::Snapshot>]) -> Result<Vec<E::Observation>> {
        if slots.len() != self.envs.len() {
            return Err(Error::InvalidConfig {
                name: "snapshot environments",
                value: slots.len().to_string(),
                reason: "differs from the number of environments",
            });
        }
        self.envs
            .par_iter_mut()
            .zip(self.episodes.par_iter_mut())
            .zip(slots.par_iter())
            .map(|((env, eps), slot)| {
                eps.restore(&slot.episodes)?;
                env.restore(&slot.env)
            })
            .collect()
    }
}
