//! Rollout storage: `steps + 1` observation slots per environment, with the actions, rewards,
//! masks, values and log-probabilities of `steps` steps, on the host (SoundSpaces'
//! `RolloutStorage`, `docs/reference/soundspaces.md` §7).

use crate::Result;
use crate::input::PolicyInput;
use crate::obs::{HostRows, ObsLayout};
use crate::obs_rows::ObsRows;

/// One rollout of `steps × n_envs`, time-major (index `t·n_envs + i`).
///
/// Slot `t` holds the observation the agent acted on at step `t`; `masks[t]` is 0 when that
/// observation starts an episode (it multiplies the GRU state before step `t`); `hidden0` is
/// the GRU state before step 0. After an update, [`Rollout::roll_over`] moves slot `steps` to 0.
#[derive(Clone, Debug)]
pub struct Rollout {
    pub(crate) layout: ObsLayout,
    pub(crate) steps: usize,
    pub(crate) n_envs: usize,
    pub(crate) hidden_size: usize,
    /// The observations of every slot, row `t·n_envs + i`.
    pub(crate) obs: ObsRows,
    pub(crate) masks: Vec<f32>,
    pub(crate) hidden0: Vec<f32>,
    pub(crate) hidden_last: Vec<f32>,
    pub(crate) actions: Vec<i64>,
    pub(crate) log_probs: Vec<f32>,
    pub(crate) values: Vec<f32>,
    pub(crate) rewards: Vec<f32>,
}

impl Rollout {
    /// Empty storage (zero observations, masks 0, zero states).
    pub fn new(layout: ObsLayout, steps: usize, n_envs: usize, hidden_size: usize) -> Self {
        let slots = (steps + 1) * n_envs;
        Self {
            layout,
            steps,
            n_envs,
            hidden_size,
            obs: ObsRows::new(layout, slots),
            masks: vec![0.0; slots],
            hidden0: vec![0.0; n_envs * hidden_size],
            hidden_last: vec![0.0; n_envs * hidden_size],
            actions: vec![0; steps * n_envs],
            log_probs: vec![0.0; steps * n_envs],
            values: vec![0.0; steps * n_envs],
            rewards: vec![0.0; steps * n_envs],
        }
    }

    /// Steps per rollout.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Environments.
    pub fn n_envs(&self) -> usize {
        self.n_envs
    }

    /// Writes environment `env`'s observation into slot `t` with its mask.
    ///
    /// # Errors
    /// An observation that does not fit the layout.
    pub fn insert_obs<O: PolicyInput + ?Sized>(
        &mut self,
        t: usize,
        env: usize,
        obs: &O,
        mask: f32,
    ) -> Result<()> {
        let k = t * self.n_envs + env;
        self.masks[k] = mask;
        self.obs.write(k, obs)
    }

    /// The host rows of slot `t` (all environments) and their masks.
    pub(crate) fn slot(&self, t: usize) -> (HostRows<'_>, &[f32]) {
        let n = self.n_envs;
        (
            self.obs.host(t * n..(t + 1) * n),
            &self.masks[t * n..(t + 1) * n],
        )
    }

    /// Moves the last slot to the first, and the last state to the initial one.
    pub fn roll_over(&mut self) {
        let (n, t) = (self.n_envs, self.steps);
        // The extra view belongs to the slot's observation, so it moves with it.
        self.obs.copy_within(t * n..(t + 1) * n, 0);
        self.masks.copy_within(t * n..(t + 1) * n, 0);
        self.hidden0.copy_from_slice(&self.hidden_last);
    }
}
