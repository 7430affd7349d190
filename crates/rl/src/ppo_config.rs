//! PPO's settings (SoundSpaces' AV-NAV values by default) and the learner's weighted auxiliary
//! losses: what the learner ([`crate::Ppo`]), its minibatch loss and its data-parallel shards
//! all read.

use avn_models::AuxiliaryLoss;

use crate::{Error, Result};

/// PPO's settings; the defaults are SoundSpaces' AV-NAV values.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Initial clip ε (0.1), decayed linearly to 0 over the run when `linear_clip_decay`.
    pub clip: f32,
    /// Epochs per update (4).
    pub epochs: usize,
    /// Minibatches per epoch, split by environment (1).
    pub minibatches: usize,
    /// Weight of the value loss (0.5).
    pub value_coef: f32,
    /// Weight of the entropy bonus (0.20).
    pub entropy_coef: f32,
    /// Initial Adam learning rate (2.5e-4), decayed linearly when `linear_lr_decay`.
    pub lr: f64,
    /// Adam's ε (1e-5).
    pub adam_eps: f32,
    /// Global gradient-norm limit (0.5).
    pub max_grad_norm: f32,
    /// Discount γ (0.99).
    pub gamma: f32,
    /// GAE λ (0.95).
    pub gae_lambda: f32,
    /// Decay the learning rate linearly (true).
    pub linear_lr_decay: bool,
    /// Decay the clip linearly (true).
    pub linear_clip_decay: bool,
    /// The decays' horizon in updates: the learning rate and the clip reach 0 at this update
    /// and stay there. Unset (SoundSpaces' behaviour): the run's own length, so that a shorter
    /// run anneals sooner; set, runs of any length (and arms compared at equal frames) follow
    /// one schedule, and a short run is a prefix of a long one.
    pub decay_updates: Option<u64>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            clip: 0.1,
            epochs: 4,
            minibatches: 1,
            value_coef: 0.5,
            entropy_coef: 0.20,
            lr: 2.5e-4,
            adam_eps: 1e-5,
            max_grad_norm: 0.5,
            gamma: 0.99,
            gae_lambda: 0.95,
            linear_lr_decay: true,
            linear_clip_decay: true,
            decay_updates: None,
        }
    }
}

impl PpoConfig {
    /// Checks the values.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first value out of range.
    pub fn validate(&self, n_envs: usize) -> Result<()> {
        let bad = |name, value: String, reason| {
            Err(Error::InvalidConfig {
                name,
                value,
                reason,
            })
        };
        if !(self.clip > 0.0 && self.clip < 1.0) {
            return bad("ppo.clip", self.clip.to_string(), "must be in (0, 1)");
        }
        if !(1..=1000).contains(&self.epochs) {
            return bad(
                "ppo.epochs",
                self.epochs.to_string(),
                "must be between 1 and 1000",
            );
        }
        if self.minibatches == 0 || self.minibatches > n_envs {
            return bad(
                "ppo.minibatches",
                self.minibatches.to_string(),
                "must be between 1 and the number of environments",
            );
        }
        if !(self.lr > 0.0 && self.lr <= 1.0) {
            return bad("ppo.lr", self.lr.to_string(), "must be in (0, 1]");
        }
        if !(self.adam_eps > 0.0 && self.adam_eps <= 1.0) {
            return bad(
                "ppo.adam_eps",
                self.adam_eps.to_string(),
                "must be in (0, 1] (0 divides by zero where a gradient's second moment is 0)",
            );
        }
        if !(0.0..=1.0).contains(&self.gamma) || !(0.0..=1.0).contains(&self.gae_lambda) {
            return bad(
                "ppo.gamma / ppo.gae_lambda",
                format!("{} / {}", self.gamma, self.gae_lambda),
                "must be in [0, 1]",
            );
        }
        if !(self.max_grad_norm > 0.0 && self.max_grad_norm.is_finite()) {
            return bad(
                "ppo.max_grad_norm",
                self.max_grad_norm.to_string(),
                "must be positive and finite",
            );
        }
        for (name, w) in [
            ("ppo.entropy_coef", self.entropy_coef),
            ("ppo.value_coef", self.value_coef),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return bad(name, w.to_string(), "must be finite and non-negative");
            }
        }
        if self.decay_updates == Some(0) {
            return bad(
                "ppo.decay_updates",
                "0".to_owned(),
                "must be at least 1 (leave it out to decay over the run's length)",
            );
        }
        Ok(())
    }

    /// The decays' horizon for a run of `run_updates` updates: `decay_updates` when set, else
    /// the run's length.
    pub fn decay_horizon(&self, run_updates: u64) -> u64 {
        self.decay_updates.unwrap_or(run_updates)
    }

    /// The learning rate of update `u` (0-based) of a run of `run_updates`: SoundSpaces steps
    /// its `LambdaLR` before the update, so update `u` uses `lr·(1 − (u+1)/T)`, with `T` the
    /// [`decay_horizon`](Self::decay_horizon), and 0 past it.
    pub fn lr_at(&self, u: u64, run_updates: u64) -> f64 {
        let total = self.decay_horizon(run_updates);
        if self.linear_lr_decay {
            self.lr * (1.0 - (u + 1) as f64 / total.max(1) as f64).max(0.0)
        } else {
            self.lr
        }
    }

    /// The clip of update `u` of a run of `run_updates`: `clip·(1 − u/T)`, 0 past the horizon.
    pub fn clip_at(&self, u: u64, run_updates: u64) -> f32 {
        let total = self.decay_horizon(run_updates);
        if self.linear_clip_decay {
            self.clip * (1.0 - u as f32 / total.max(1) as f32).max(0.0)
        } else {
            self.clip
        }
    }
}

/// A weighted auxiliary loss.
pub type WeightedAux<A> = (f32, Box<dyn AuxiliaryLoss<A>>);
