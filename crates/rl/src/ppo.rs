//! PPO as SoundSpaces runs it (`docs/reference/soundspaces.md` §7): GAE, normalised advantages,
//! epochs over recurrent minibatches split by environment, clipped losses, global-norm
//! clipping, Adam, linear decay of the learning rate and the clip.

use avn_core::seed::SplitMixRng;
use avn_models::{AuxNeeds, AuxiliaryLoss, Policy};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;

use crate::Result;
use crate::advantage::{explained_variance, gae, normalise};
use crate::data_parallel::Replicas;
use crate::finite::{ensure_finite, ensure_finite_parameters};
use crate::grad_clip::clip_global_norm;
use crate::minibatch::{Targets, minibatch_loss};
use crate::ppo_config::{PpoConfig, WeightedAux};
use crate::rollout::Rollout;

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
    pub(crate) replicas: Replicas<A>,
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
            replicas: Replicas::default(),
        }
    }

    /// Shards every minibatch over the learner's device and `devices` (autodiff devices; the
    /// learner's first): each computes the gradient of its share of the environments
    /// (data parallelism without a collective operation). `devices` empty is the one-device
    /// learner.
    pub fn with_replicas(mut self, devices: Vec<Device>) -> Self {
        self.replicas = Replicas::fork(&self.model, devices);
        self
    }

    /// The devices the learner computes gradients on: its own and its replicas'.
    pub fn devices(&self) -> usize {
        1 + self.replicas.len()
    }

    /// Refuses minibatches of fewer environments than devices (a device would get no rows).
    ///
    /// # Errors
    /// [`crate::Error::InvalidConfig`] naming the devices and the minibatch size.
    pub(crate) fn check_shards(&self, n_envs: usize) -> Result<()> {
        self.replicas.check_shards(n_envs, self.config.minibatches)
    }

    /// Gives the replicas the learner's current weights.
    pub(crate) fn sync_replicas(&mut self) {
        self.replicas.sync(&self.model);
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
    /// [`crate::Error::Diverged`] when a loss, the gradient norm or, after the update's steps, a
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
            self.replicas.sharded_gradients(
                (&self.model, &self.device),
                &self.aux,
                &self.config,
                r,
                envs,
                targets,
                rng,
            )?
        };
        let norm = clip_global_norm(&self.model, &mut grads, self.config.max_grad_norm);
        ensure_finite(update, "the gradient norm", norm)?;
        let model = self.model.clone();
        self.model = self.optim.step(lr, model, grads);
        self.sync_replicas();
        Ok(([scalars[0], scalars[1], scalars[2], norm], aux_values))
    }
}
