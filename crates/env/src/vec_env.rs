//! `VecEnv`: N environments stepped in parallel, with automatic resets.

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

use crate::env::{Environment, Step};
use crate::task::EpisodeSpec;
use crate::{Error, Result};

/// Cycles through an episode list, reshuffled (seeded) at every pass.
#[derive(Debug)]
pub struct EpisodeIter {
    episodes: Vec<EpisodeSpec>,
    order: Vec<usize>,
    pos: usize,
    rng: StdRng,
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
            rng: StdRng::seed_from_u64(seed),
        };
        it.shuffle();
        Ok(it)
    }

    fn shuffle(&mut self) {
        for i in (1..self.order.len()).rev() {
            self.order.swap(i, self.rng.random_range(0..=i));
        }
        self.pos = 0;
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
    E: Environment<Action = crate::task::Action> + Send,
    E::Observation: Send,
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
    pub fn step(&mut self, actions: &[crate::task::Action]) -> Result<Vec<Step<E::Observation>>> {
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
