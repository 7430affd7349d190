//! N environments stepped in parallel with Gymnasium's "next step" autoreset: the step after
//! an episode ends resets that environment (its action is ignored) and returns the new
//! episode's first observation with reward 0, so the ending step keeps its own final
//! observation. Without autoreset (a single `gymnasium.Env`), a step after the end is an error.

use avn_env::{
    Environment, EpisodeIter, EpisodeMetrics, EpisodeSpec, Heading, MultiSceneEnv, NodeHandle,
};
use rayon::prelude::*;

use crate::error::{BindingError, Result};
use crate::fields::Task;
use crate::options::{EnvOptions, check_env_count};
use crate::world::{Shared, episode_pool, multi_scene};

/// Where one environment's episode stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Never reset.
    New,
    /// An episode in progress.
    Running,
    /// The last step ended the episode.
    Ended,
}

/// One environment: its homes, its episode order, the episode in progress.
struct Slot<E> {
    env: MultiSceneEnv<E>,
    episodes: EpisodeIter,
    phase: Phase,
    episode: Option<EpisodeSpec>,
    /// Hops from every node of the episode's home to its goal.
    hops_to_goal: Vec<u32>,
}

impl<E: Task> Slot<E> {
    /// The heading of a first step of a shortest path from where the agent stands to the goal
    /// (0 north, 1 east, 2 south, 3 west; the first such heading clockwise from north where
    /// several tie), or −1 on the goal and before the first reset.
    fn path_heading(&self) -> i64 {
        let Some((env, task)) = self.env.current().and_then(|e| Some((e, e.task()?))) else {
            return -1;
        };
        let g = env.scene().graph();
        let here = task.node();
        let hops = |n: NodeHandle| {
            self.hops_to_goal
                .get(n.index())
                .copied()
                .unwrap_or(u32::MAX)
        };
        let h = hops(here);
        if h == 0 || h == u32::MAX {
            return -1;
        }
        Heading::ALL
            .into_iter()
            .find(|&d| g.neighbour(here, d).is_some_and(|m| hops(m) + 1 == h))
            .map_or(-1, |d| d.index() as i64)
    }
}

/// What one environment's step gave.
#[derive(Debug)]
pub struct Outcome<O> {
    /// The observation after the step (the new episode's first one after an autoreset).
    pub observation: O,
    /// The step's reward (0 for an autoreset).
    pub reward: f32,
    /// The episode ended by STOP.
    pub terminated: bool,
    /// The episode ended by the step limit.
    pub truncated: bool,
    /// The ended episode's metrics, on its last step.
    pub metrics: Option<EpisodeMetrics>,
    /// This step reset the environment instead of stepping it.
    pub reset: bool,
}

/// Whether a step after an episode's end resets the environment (vector environments) or is
/// refused (a single environment, which the caller resets).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AutoReset {
    /// Gymnasium's `AutoresetMode.NEXT_STEP`.
    NextStep,
    /// No autoreset.
    Off,
}

/// `n` environments of one task, environment `i` seeded `seed + i` (Gymnasium's convention).
pub struct Slots<E: Task> {
    options: EnvOptions,
    shared: Shared,
    slots: Vec<Slot<E>>,
    autoreset: AutoReset,
}

impl<E: Task> Slots<E> {
    /// `n` environments of `options`, seeded `seed`, `seed + 1`, …
    ///
    /// # Errors
    /// `n` outside `1..=256`; settings the simulator refuses.
    pub fn new(options: EnvOptions, n: usize, seed: u64, autoreset: AutoReset) -> Result<Self> {
        check_env_count(n)?;
        let shared = Shared::new(&options)?;
        let slots = (0..n)
            .into_par_iter()
            .map(|i| make_slot(&options, &shared, seed.wrapping_add(i as u64)))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            options,
            shared,
            slots,
            autoreset,
        })
    }

    /// The settings.
    pub fn options(&self) -> &EnvOptions {
        &self.options
    }

    /// The number of environments.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Always false.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Each environment's [`Slot::path_heading`]: where a shortest path to the goal starts.
    pub fn path_headings(&self) -> Vec<i64> {
        self.slots.iter().map(Slot::path_heading).collect()
    }

    /// Each environment's episode in progress (`None` before its first reset).
    pub fn episodes(&self) -> Vec<Option<&EpisodeSpec>> {
        self.slots.iter().map(|s| s.episode.as_ref()).collect()
    }

    /// Resets every environment to its next episode; `seeds[i]`, where given, first remakes
    /// environment `i` as if it had been made with that seed.
    ///
    /// # Errors
    /// `seeds` of another length than the environments; simulator errors.
    pub fn reset(&mut self, seeds: Option<&[u64]>) -> Result<Vec<E::Observation>> {
        if let Some(s) = seeds {
            if s.len() != self.slots.len() {
                return Err(BindingError::invalid(
                    "seed",
                    format!("{} seeds", s.len()),
                    "needs one seed per environment",
                ));
            }
            let (options, shared) = (&self.options, &self.shared);
            self.slots = s
                .par_iter()
                .map(|&seed| make_slot(options, shared, seed))
                .collect::<Result<Vec<_>>>()?;
        }
        self.slots.par_iter_mut().map(reset_slot).collect()
    }

    /// Steps environment `i` with `actions[i]` (autoresetting those whose episode ended, when
    /// the environments autoreset).
    ///
    /// # Errors
    /// One action per environment is needed; a step before the first reset, or (without
    /// autoreset) after the episode's end; simulator errors.
    pub fn step(&mut self, actions: &[E::Action]) -> Result<Vec<Outcome<E::Observation>>> {
        if actions.len() != self.slots.len() {
            return Err(BindingError::invalid(
                "actions",
                format!("{} actions", actions.len()),
                "needs one action per environment",
            ));
        }
        let autoreset = self.autoreset;
        self.slots
            .par_iter_mut()
            .zip(actions.par_iter())
            .map(|(slot, a)| step_slot(slot, a, autoreset))
            .collect()
    }
}

fn make_slot<E: Task>(options: &EnvOptions, shared: &Shared, seed: u64) -> Result<Slot<E>> {
    Ok(Slot {
        env: multi_scene(options, shared, seed)?,
        episodes: episode_pool(shared, options.episodes_per_scene, seed)?,
        phase: Phase::New,
        episode: None,
        hops_to_goal: Vec::new(),
    })
}

fn reset_slot<E: Task>(slot: &mut Slot<E>) -> Result<E::Observation> {
    let episode = slot.episodes.next_episode().clone();
    let obs = slot.env.reset(&episode)?;
    slot.hops_to_goal = slot
        .env
        .current()
        .map(|e| e.scene().graph().hops_from(episode.goal))
        .unwrap_or_default();
    slot.episode = Some(episode);
    slot.phase = Phase::Running;
    Ok(obs)
}

fn step_slot<E: Task>(
    slot: &mut Slot<E>,
    action: &E::Action,
    autoreset: AutoReset,
) -> Result<Outcome<E::Observation>> {
    match (slot.phase, autoreset) {
        (Phase::New, _) => Err(BindingError::Order("step() before the first reset()")),
        (Phase::Ended, AutoReset::Off) => Err(BindingError::Order(
            "step() after the episode ended (terminated or truncated): call reset() first",
        )),
        (Phase::Ended, AutoReset::NextStep) => Ok(Outcome {
            observation: reset_slot(slot)?,
            reward: 0.0,
            terminated: false,
            truncated: false,
            metrics: None,
            reset: true,
        }),
        (Phase::Running, _) => {
            let step = slot.env.step(action)?;
            if step.terminated || step.truncated {
                slot.phase = Phase::Ended;
            }
            Ok(Outcome {
                observation: step.observation,
                reward: step.reward,
                terminated: step.terminated,
                truncated: step.truncated,
                metrics: step.metrics,
                reset: false,
            })
        }
    }
}
