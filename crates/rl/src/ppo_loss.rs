//! The clipped PPO objective (Schulman et al., "Proximal Policy Optimization Algorithms", 2017)
//! with SoundSpaces' clipped value loss (`docs/reference/soundspaces.md` §7). Its means sum in
//! one order on every machine ([`avn_models::fast::mean`]).

use avn_models::fast::mean;
use burn::prelude::*;

/// The inputs of one minibatch's loss, all `[batch, 1]`.
#[derive(Clone, Debug)]
pub struct PpoBatch {
    /// `log π(a|s)` under the current parameters (in the graph).
    pub log_probs: Tensor<2>,
    /// `V(s)` under the current parameters (in the graph).
    pub values: Tensor<2>,
    /// The policy's entropy (in the graph).
    pub entropy: Tensor<2>,
    /// `log π_old(a|s)` from the rollout.
    pub old_log_probs: Tensor<2>,
    /// `V_old(s)` from the rollout.
    pub old_values: Tensor<2>,
    /// Normalised advantages.
    pub advantages: Tensor<2>,
    /// GAE returns.
    pub returns: Tensor<2>,
}

/// The parts of the PPO loss, each a scalar `[1]`.
#[derive(Clone, Debug)]
pub struct PpoLoss {
    /// `value_coef · value − policy... `: the total to minimise,
    /// `value_coef·L_V + L_π − entropy_coef·H`.
    pub total: Tensor<1>,
    /// `L_π = −mean(min(ρA, clip(ρ, 1 ± ε)A))`.
    pub policy: Tensor<1>,
    /// `L_V = ½·mean(max((V − R)², (V_old + clip(V − V_old, ±ε) − R)²))`.
    pub value: Tensor<1>,
    /// `mean(H)`.
    pub entropy: Tensor<1>,
}

/// The PPO loss with clip `epsilon` (the same ε clips the value, as SoundSpaces).
pub fn ppo_loss(b: PpoBatch, epsilon: f32, value_coef: f32, entropy_coef: f32) -> PpoLoss {
    let ratio = (b.log_probs - b.old_log_probs).exp();
    let surr1 = ratio.clone() * b.advantages.clone();
    let surr2 = ratio.clamp(1.0 - epsilon, 1.0 + epsilon) * b.advantages;
    let policy = mean(surr1.min_pair(surr2)).neg();
    let clipped = b.old_values.clone() + (b.values.clone() - b.old_values).clamp(-epsilon, epsilon);
    let v_loss = (b.values - b.returns.clone()).powi_scalar(2);
    let v_clipped = (clipped - b.returns).powi_scalar(2);
    let value = mean(v_loss.max_pair(v_clipped)).mul_scalar(0.5);
    let entropy = mean(b.entropy);
    let total = value.clone().mul_scalar(value_coef) + policy.clone()
        - entropy.clone().mul_scalar(entropy_coef);
    PpoLoss {
        total,
        policy,
        value,
        entropy,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn col(v: &[f32], dev: &Device) -> Tensor<2> {
        Tensor::from_data(TensorData::new(v.to_vec(), [v.len(), 1]), dev)
    }

    #[test]
    fn clipped_losses_follow_their_formulas() {
        let dev = Device::flex();
        let eps = 0.2f32;
        let logp = [-0.1f32, -2.0, -1.0, -0.5];
        let old = [-0.5f32, -1.0, -1.0, -0.4];
        let adv = [1.0f32, -2.0, 0.5, 3.0];
        let v = [0.3f32, 2.0, -1.0, 0.0];
        let v_old = [0.0f32, 1.0, -0.5, 0.1];
        let ret = [1.0f32, 0.0, -1.2, 0.5];
        let ent = [1.2f32, 1.0, 0.8, 1.3];
        let out = ppo_loss(
            PpoBatch {
                log_probs: col(&logp, &dev),
                values: col(&v, &dev),
                entropy: col(&ent, &dev),
                old_log_probs: col(&old, &dev),
                old_values: col(&v_old, &dev),
                advantages: col(&adv, &dev),
                returns: col(&ret, &dev),
            },
            eps,
            0.5,
            0.01,
        );
        let mut pol = 0.0f32;
        let mut val = 0.0f32;
        for k in 0..4 {
            let rho = (logp[k] - old[k]).exp();
            pol += (rho * adv[k]).min(rho.clamp(1.0 - eps, 1.0 + eps) * adv[k]);
            let vc = v_old[k] + (v[k] - v_old[k]).clamp(-eps, eps);
            val += (v[k] - ret[k]).powi(2).max((vc - ret[k]).powi(2));
        }
        let (pol, val) = (-pol / 4.0, 0.5 * val / 4.0);
        let h = ent.iter().sum::<f32>() / 4.0;
        let s = |t: Tensor<1>| t.into_scalar::<f32>();
        assert!((s(out.policy) - pol).abs() < 1e-6);
        assert!((s(out.value) - val).abs() < 1e-6);
        assert!((s(out.entropy) - h).abs() < 1e-6);
        assert!((s(out.total) - (0.5 * val + pol - 0.01 * h)).abs() < 1e-6);
    }
}
