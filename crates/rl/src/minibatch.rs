//! One PPO minibatch's loss on one copy of the model: the rows of a group of environments
//! gathered from the rollout (whole sequences, so the GRU runs them as in the rollout), the
//! clipped losses and the weighted auxiliary losses. The learner runs it on its model, or, data
//! parallel, on each replica's share of the group ([`crate::data_parallel`]).

use avn_core::seed::SplitMixRng;
use avn_models::{AuxContext, Policy};
use burn::prelude::*;

use crate::Result;
use crate::finite::ensure_finite;
use crate::obs::ObsField;
use crate::ppo_config::{PpoConfig, WeightedAux};
use crate::ppo_loss::{PpoBatch, ppo_loss};
use crate::rollout::Rollout;

/// What the rows are fitted to: the normalised advantages and the returns of every rollout row
/// (`t·n_envs + i`), the clip of this update and the update's index (for divergence errors).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Targets<'a> {
    pub advantages: &'a [f32],
    pub returns: &'a [f32],
    pub clip: f32,
    pub update: u64,
}

/// A minibatch's loss, its parts and its auxiliary losses' values.
#[derive(Debug)]
pub(crate) struct MinibatchLoss {
    /// `policy + value_coef · value − entropy_coef · entropy + Σ weight · aux`, `[1]`.
    pub total: Tensor<1>,
    /// The policy loss, the value loss and the entropy.
    pub scalars: [f32; 3],
    /// Each auxiliary loss before its weight.
    pub aux: Vec<f32>,
}

/// The loss of `model` (on `dev`, with autodiff) on the rows of environments `envs`.
///
/// # Errors
/// Rows that do not hold what the model reads; [`crate::Error::Diverged`] for a non-finite
/// loss.
#[allow(clippy::too_many_arguments)]
pub(crate) fn minibatch_loss<A: Policy>(
    model: &A,
    aux: &[WeightedAux<A>],
    cfg: &PpoConfig,
    dev: &Device,
    r: &Rollout,
    envs: &[usize],
    targets: Targets<'_>,
    rng: &mut SplitMixRng,
) -> Result<MinibatchLoss> {
    let (steps, n, m) = (r.steps, r.n_envs, envs.len());
    let rows = steps * m;
    let mut picked = Vec::with_capacity(rows);
    let (mut masks, mut acts, mut old_lp, mut old_v, mut a, mut ret) = (
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
    );
    for t in 0..steps {
        for &i in envs {
            let k = t * n + i;
            picked.push(k);
            masks.push(r.masks[k]);
            acts.push(r.actions[k]);
            old_lp.push(r.log_probs[k]);
            old_v.push(r.values[k]);
            a.push(targets.advantages[k]);
            ret.push(targets.returns[k]);
        }
    }
    let minibatch = r.obs.gather(&picked);
    let h = r.hidden_size;
    let h0: Vec<f32> = envs
        .iter()
        .flat_map(|&i| r.hidden0[i * h..(i + 1) * h].iter().copied())
        .collect();
    let col = |v: Vec<f32>| Tensor::<2>::from_data(TensorData::new(v, [rows, 1]), dev);
    let obs = model.take_inputs(r.layout.batch(minibatch.all(), dev))?;
    let eval = model.evaluate_actions(
        obs,
        Tensor::from_data(TensorData::new(h0, [m, h]), dev),
        col(masks),
        m,
        Tensor::from_data(TensorData::new(acts, [rows, 1]), dev),
    );
    let ppo = ppo_loss(
        PpoBatch {
            log_probs: eval.log_probs,
            values: eval.values,
            entropy: eval.entropy,
            old_log_probs: col(old_lp),
            old_values: col(old_v),
            advantages: col(a),
            returns: col(ret),
        },
        targets.clip,
        cfg.value_coef,
        cfg.entropy_coef,
    );
    let mut total = ppo.total;
    let mut aux_values = Vec::with_capacity(aux.len());
    if !aux.is_empty() {
        let [f, t] = r.layout.spectrogram;
        let extra_t = r.layout.extra_views.then(|| {
            let extra = minibatch.field(ObsField::ExtraView).to_vec();
            Tensor::<4>::from_data(TensorData::new(extra, [rows, 2, f, t]), dev)
        });
        let ctx = AuxContext {
            audio_features: &eval.audio_features,
            extra_views: extra_t.as_ref(),
        };
        for (w, loss) in aux {
            let l = loss.loss(model, ctx, rng);
            let value = l.clone().into_scalar::<f32>();
            ensure_finite(targets.update, &format!("the {} loss", loss.name()), value)?;
            aux_values.push(value);
            total = total + l.mul_scalar(*w);
        }
    }
    let scalars = [
        ppo.policy.into_scalar::<f32>(),
        ppo.value.into_scalar::<f32>(),
        ppo.entropy.into_scalar::<f32>(),
    ];
    for (name, &v) in ["the policy loss", "the value loss", "the entropy"]
        .iter()
        .zip(&scalars)
    {
        ensure_finite(targets.update, name, v)?;
    }
    Ok(MinibatchLoss {
        total,
        scalars,
        aux: aux_values,
    })
}
