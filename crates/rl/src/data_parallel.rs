//! Data parallelism over several devices without a collective operation: the learner keeps a
//! replica of its model on each further device, splits every minibatch's environments among
//! them, sums the replicas' gradients on its own device, clips and steps there (Adam's state
//! lives only there), and then hands the new weights to the replicas.
//!
//! This is burn-train's "multi-device, optimiser on the main device" strategy, written for
//! PPO's recurrent minibatches; it needs no backend support, so it runs on any devices burn
//! has, flex included (where it only checks the arithmetic: flex has one device). burn 0.22's
//! all-reduce, which would keep the gradients on their devices, exists only on CUDA through
//! NCCL (`docs/scale.md`).
//!
//! Every loss of PPO is a mean over the minibatch's rows, and each replica's share is whole
//! environments (`steps` rows each), so the loss of the whole minibatch is the sum of the
//! shares' losses weighted by their share of the environments, and so is its gradient: the
//! update equals the one-device update up to the order of floating-point sums. An auxiliary
//! loss is weighted the same way, but a contrastive one (AFSO's InfoNCE) then draws its
//! negatives within each share, which is a different objective from drawing them in the whole
//! minibatch.
//!
//! The shares run one after the other on the calling thread; on GPUs, whose kernels queue
//! asynchronously, the devices can overlap until the gradients are read back.

use avn_core::seed::SplitMixRng;
use avn_models::Policy;
use burn::optim::{GradientsAccumulator, GradientsParams};
use burn::prelude::*;

use crate::minibatch::{Targets, minibatch_loss};
use crate::ppo_config::{PpoConfig, WeightedAux};
use crate::rollout::Rollout;
use crate::{Error, Result};

/// A copy of the learner's model on another autodiff device.
#[derive(Clone, Debug)]
struct Replica<A> {
    model: A,
    device: Device,
}

/// The learner's replicas on further devices (none: one device).
#[derive(Clone, Debug)]
pub(crate) struct Replicas<A> {
    list: Vec<Replica<A>>,
}

impl<A> Default for Replicas<A> {
    fn default() -> Self {
        Self { list: Vec::new() }
    }
}

impl<A: Policy + 'static> Replicas<A> {
    /// A copy of `model` on each of `devices`.
    pub(crate) fn fork(model: &A, devices: Vec<Device>) -> Self {
        Self {
            list: devices
                .into_iter()
                .map(|device| Replica {
                    model: model.clone().fork(&device),
                    device,
                })
                .collect(),
        }
    }

    /// The number of replicas (the learner's own device not counted).
    pub(crate) fn len(&self) -> usize {
        self.list.len()
    }

    /// No replicas: the one-device learner.
    pub(crate) fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Refuses minibatches (`n_envs` environments in `minibatches` groups) of fewer
    /// environments than devices (a device would get no rows).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the devices and the minibatch size.
    pub(crate) fn check_shards(&self, n_envs: usize, minibatches: usize) -> Result<()> {
        let smallest = n_envs / minibatches.max(1);
        let devices = 1 + self.len();
        if smallest < devices {
            return Err(Error::InvalidConfig {
                name: "data-parallel devices",
                value: format!("{devices} devices for minibatches of {smallest} environments"),
                reason: "each device takes whole environments: use at most as many devices as \
                         environments per minibatch (train.n_envs / ppo.minibatches)",
            });
        }
        Ok(())
    }

    /// Gives the replicas `model`'s current weights.
    pub(crate) fn sync(&mut self, model: &A) {
        for r in &mut self.list {
            r.model = model.clone().fork(&r.device);
        }
    }

    /// The gradient of the minibatch of environments `envs` as the sum of the devices' shares
    /// (the learner's `(model, device)` first), on the learner's device, with the losses
    /// weighted the same way.
    ///
    /// # Errors
    /// As [`minibatch_loss`].
    #[allow(clippy::too_many_arguments)] // The minibatch loss's inputs, and the learner's model.
    pub(crate) fn sharded_gradients(
        &self,
        learner: (&A, &Device),
        aux: &[WeightedAux<A>],
        config: &PpoConfig,
        r: &Rollout,
        envs: &[usize],
        targets: Targets<'_>,
        rng: &mut SplitMixRng,
    ) -> Result<(GradientsParams, [f32; 3], Vec<f32>)> {
        let models =
            std::iter::once(learner).chain(self.list.iter().map(|p| (&p.model, &p.device)));
        let mut sum = GradientsAccumulator::<A>::new();
        let mut scalars = [0.0_f32; 3];
        let mut aux_sums = vec![0.0_f32; aux.len()];
        for ((model, device), share) in models.zip(shares(envs, 1 + self.len())) {
            let w = share.len() as f32 / envs.len() as f32;
            let l = minibatch_loss(model, aux, config, device, r, share, targets, rng)?;
            let grads = GradientsParams::from_grads(l.total.mul_scalar(w).backward(), model)
                .to_device(learner.1, model);
            sum.accumulate(learner.0, grads);
            for (s, v) in scalars.iter_mut().zip(l.scalars) {
                *s += w * v;
            }
            for (s, v) in aux_sums.iter_mut().zip(l.aux) {
                *s += w * v;
            }
        }
        Ok((sum.grads(), scalars, aux_sums))
    }
}

/// `envs` in `k` contiguous shares whose sizes differ by at most one (the first ones larger).
fn shares(envs: &[usize], k: usize) -> Vec<&[usize]> {
    let (base, extra) = (envs.len() / k, envs.len() % k);
    let mut out = Vec::with_capacity(k);
    let mut start = 0;
    for i in 0..k {
        let len = base + usize::from(i < extra);
        out.push(&envs[start..start + len]);
        start += len;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::shares;

    #[test]
    fn shares_cover_every_environment_once_in_balanced_parts() {
        let envs: Vec<usize> = (10..17).collect();
        let s = shares(&envs, 3);
        assert_eq!(s, [&[10, 11, 12][..], &[13, 14], &[15, 16]]);
        assert_eq!(shares(&envs, 1), [&envs[..]]);
        assert_eq!(shares(&envs[..2], 2), [&[10][..], &[11]]);
    }
}
