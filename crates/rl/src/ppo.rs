//! PPO as SoundSpaces runs it (`docs/reference/soundspaces.md` §7): GAE, normalised advantages,
//! epochs over recurrent minibatches split by environment, clipped losses, global-norm
//! clipping, Adam, linear decay of the learning rate and the clip.

use avn_core::seed::SplitMixRng;
use avn_models::{AuxNeeds, AuxiliaryLoss, Policy};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;

use crate::advantage::{explained_variance, gae, normalise};
use crate::data_parallel::Replica;
use crate::finite::{ensure_finite, ensure_finite_parameters};
use crate::grad_clip::clip_global_norm;
use crate::minibatch::{Targets, minibatch_loss};
use crate::rollout::Rollout;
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

/// What one update did, averaged over its minibatches.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UpdateStats {
    /// The clipped policy loss.
    pub policy_loss: f32,
    /// The clipped value loss (before its weight).
    pub value_loss: f32,
    /// The mean entropy.
    pub entropy: f32,
    /// The global gradient norm before clipping.
    pub grad_norm: f32,
    /// The rollout's value estimates' explained variance of its returns
    /// ([`crate::advantage::explained_variance`]).
    #[serde(default)]
    pub explained_variance: f32,
    /// The learning rate used.
    pub lr: f64,
    /// The clip used.
    pub clip: f32,
    /// Each auxiliary loss, in the order they were added.
    pub aux: Vec<AuxStat>,
}

/// One auxiliary loss's mean over an update's minibatches.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AuxStat {
    /// The loss's name (the metrics key is `<name>_loss`).
    pub name: String,
    /// The loss, before its weight.
    pub loss: f32,
    /// Its weight.
    pub weight: f32,
}

/// A weighted auxiliary loss.
pub type WeightedAux<A> = (f32, Box<dyn AuxiliaryLoss<A>>);

/// The PPO learner: the model on the autodiff device, Adam, and the auxiliary losses (none by
/// default: an empty list is the opt-out).
pub struct Ppo<A> {
    pub(crate) model: A,
    pub(crate) optim: ModuleOptimizer,
    pub(crate) config: PpoConfig,
    pub(crate) aux: Vec<WeightedAux<A>>,
    pub(crate) device: Device,
    /// Copies of the model on further devices, each computing the gradient of its share of
    /// every minibatch (none: one device).
    pub(crate) replicas: Vec<Replica<A>>,
}

impl<A> std::fmt::Debug for Ppo<A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ppo")
            .field("config", &self.config)
            .field(
                "aux",
                &self
                    .aux
                    .iter()
                    .map(|(w, a)| (w, a.name()))
                    .collect::<Vec<_>>(),
            )
            .finish_non_exhaustive()
    }
}

impl<A: Policy + 'static> Ppo<A> {
    /// A learner for `model`, which must live on an autodiff `device`.
    pub fn new(config: PpoConfig, model: A, device: Device) -> Self {
        Self {
            model,
            optim: AdamConfig::new().with_epsilon(config.adam_eps).init(),
            config,
            aux: Vec::new(),
            device,
            replicas: Vec::new(),
        }
    }

    /// Adds an auxiliary loss with `weight`.
    pub fn with_aux(mut self, weight: f32, loss: Box<dyn AuxiliaryLoss<A>>) -> Self {
        self.aux.push((weight, loss));
        self
    }

    /// What the auxiliary losses need from the observations, together.
    pub fn aux_needs(&self) -> AuxNeeds {
        self.aux
            .iter()
            .fold(AuxNeeds::default(), |acc, (_, l)| acc.union(l.needs()))
    }

    /// The model (autodiff).
    pub fn model(&self) -> &A {
        &self.model
    }

    /// The settings.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }

    /// One update on `rollout`, whose `bootstrap` values are `V(s_steps)`: `epochs` passes over
    /// `minibatches` groups of environments (shuffled with `rng`), each one optimiser step.
    ///
    /// # Errors
    /// [`Error::Diverged`] when a loss, the gradient norm or, after the update's steps, a
    /// parameter is not finite. No step is taken from a non-finite loss or gradient; after a
    /// step that made a parameter non-finite the learner is unusable, and the caller must not
    /// save it.
    pub fn update(
        &mut self,
        rollout: &Rollout,
        bootstrap: &[f32],
        update: u64,
        total_updates: u64,
        rng: &mut SplitMixRng,
    ) -> Result<UpdateStats> {
        let cfg = self.config;
        let (steps, n) = (rollout.steps, rollout.n_envs);
        // masks_next[t·n + i] is the mask of slot t+1.
        let masks_next = &rollout.masks[n..(steps + 1) * n];
        let (adv, returns) = gae(
            &rollout.rewards,
            &rollout.values,
            bootstrap,
            masks_next,
            cfg.gamma,
            cfg.gae_lambda,
        );
        let adv = normalise(&adv);
        let lr = cfg.lr_at(update, total_updates);
        let clip = cfg.clip_at(update, total_updates);
        let mut stats = UpdateStats {
            lr,
            clip,
            explained_variance: explained_variance(&rollout.values, &returns),
            aux: self
                .aux
                .iter()
                .map(|(w, a)| AuxStat {
                    name: a.name().to_owned(),
                    loss: 0.0,
                    weight: *w,
                })
                .collect(),
            ..Default::default()
        };
        let mut count = 0f32;
        for _ in 0..cfg.epochs {
            let mut perm: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                perm.swap(i, rng.below(i + 1));
            }
            let per = n / cfg.minibatches;
            for mb in 0..cfg.minibatches {
                let envs = &perm[mb * per..if mb + 1 == cfg.minibatches {
                    n
                } else {
                    (mb + 1) * per
                }];
                let (parts, aux_values) =
                    self.step_minibatch(rollout, envs, &adv, &returns, clip, lr, update, rng)?;
                stats.policy_loss += parts[0];
                stats.value_loss += parts[1];
                stats.entropy += parts[2];
                stats.grad_norm += parts[3];
                for (s, v) in stats.aux.iter_mut().zip(aux_values) {
                    s.loss += v;
                }
                count += 1.0;
            }
        }
        stats.policy_loss /= count;
        stats.value_loss /= count;
        stats.entropy /= count;
        stats.grad_norm /= count;
        for s in &mut stats.aux {
            s.loss /= count;
        }
        // Once per update: a parameter made non-finite by an earlier minibatch's step already
        // makes the next minibatch's losses non-finite, which stops the update there.
        ensure_finite_parameters(update, &self.model)?;
        Ok(stats)
    }

    /// One optimiser step on the rows of environments `envs`: their gradient (on the model, or
    /// summed over the replicas' shares), clipped by the global norm, then Adam; the replicas
    /// then take the new weights.
    #[allow(clippy::too_many_arguments)]
    fn step_minibatch(
        &mut self,
        r: &Rollout,
        envs: &[usize],
        adv: &[f32],
        returns: &[f32],
        clip: f32,
        lr: f64,
        update: u64,
        rng: &mut SplitMixRng,
    ) -> Result<([f32; 4], Vec<f32>)> {
        let targets = Targets {
            advantages: adv,
            returns,
            clip,
            update,
        };
        let (mut grads, scalars, aux_values) = if self.replicas.is_empty() {
            let l = minibatch_loss(
                &self.model,
                &self.aux,
                &self.config,
                &self.device,
                r,
                envs,
                targets,
                rng,
            )?;
            let grads = GradientsParams::from_grads(l.total.backward(), &self.model);
            (grads, l.scalars, l.aux)
        } else {
            self.sharded_gradients(r, envs, targets, rng)?
        };
        let norm = clip_global_norm(&self.model, &mut grads, self.config.max_grad_norm);
        ensure_finite(update, "the gradient norm", norm)?;
        let model = self.model.clone();
        self.model = self.optim.step(lr, model, grads);
        self.sync_replicas();
        Ok(([scalars[0], scalars[1], scalars[2], norm], aux_values))
    }
}
