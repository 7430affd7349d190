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
use crate::ppo::Ppo;
use crate::rollout::Rollout;
use crate::{Error, Result};

/// A copy of the learner's model on another autodiff device.
#[derive(Clone, Debug)]
pub(crate) struct Replica<A> {
    pub(crate) model: A,
    pub(crate) device: Device,
}

impl<A: Policy + 'static> Ppo<A> {
    /// Shards every minibatch over the learner's device and `devices` (autodiff devices; the
    /// learner's first): each computes the gradient of its share of the environments.
    /// `devices` empty is the one-device learner.
    pub fn with_replicas(mut self, devices: Vec<Device>) -> Self {
        self.replicas = devices
            .into_iter()
            .map(|device| Replica {
                model: self.model.clone().fork(&device),
                device,
            })
            .collect();
        self
    }

    /// The devices the learner computes gradients on: its own and its replicas'.
    pub fn devices(&self) -> usize {
        1 + self.replicas.len()
    }

    /// Refuses minibatches of fewer environments than devices (a device would get no rows).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the devices and the minibatch size.
    pub(crate) fn check_shards(&self, n_envs: usize) -> Result<()> {
        let smallest = n_envs / self.config.minibatches.max(1);
        if smallest < self.devices() {
            return Err(Error::InvalidConfig {
                name: "data-parallel devices",
                value: format!(
                    "{} devices for minibatches of {smallest} environments",
                    self.devices()
                ),
                reason: "each device takes whole environments: use at most as many devices as \
                         environments per minibatch (train.n_envs / ppo.minibatches)",
            });
        }
        Ok(())
    }

    /// Gives the replicas the learner's current weights.
    pub(crate) fn sync_replicas(&mut self) {
        for r in &mut self.replicas {
            r.model = self.model.clone().fork(&r.device);
        }
    }

    /// The gradient of the minibatch of environments `envs` as the sum of the devices' shares,
    /// on the learner's device, with the losses weighted the same way.
    ///
    /// # Errors
    /// As [`minibatch_loss`].
    pub(crate) fn sharded_gradients(
        &self,
        r: &Rollout,
        envs: &[usize],
        targets: Targets<'_>,
        rng: &mut SplitMixRng,
    ) -> Result<(GradientsParams, [f32; 3], Vec<f32>)> {
        let models = std::iter::once((&self.model, &self.device))
            .chain(self.replicas.iter().map(|p| (&p.model, &p.device)));
        let mut sum = GradientsAccumulator::<A>::new();
        let mut scalars = [0.0_f32; 3];
        let mut aux = vec![0.0_f32; self.aux.len()];
        for ((model, device), share) in models.zip(shares(envs, self.devices())) {
            let w = share.len() as f32 / envs.len() as f32;
            let l = minibatch_loss(
                model,
                &self.aux,
                &self.config,
                device,
                r,
                share,
                targets,
                rng,
            )?;
            let grads = GradientsParams::from_grads(l.total.mul_scalar(w).backward(), model)
                .to_device(&self.device, model);
            sum.accumulate(&self.model, grads);
            for (s, v) in scalars.iter_mut().zip(l.scalars) {
                *s += w * v;
            }
            for (s, v) in aux.iter_mut().zip(l.aux) {
                *s += w * v;
            }
        }
        Ok((sum.grads(), scalars, aux))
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
