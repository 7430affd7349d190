//! Generalised advantage estimation (Schulman et al., "High-Dimensional Continuous Control Using
//! Generalized Advantage Estimation", 2015) as SoundSpaces' rollout storage computes it
//! (`docs/reference/soundspaces.md` §7), on plain slices.

/// Advantages and returns for a rollout of `steps × n_envs` (time-major: index `t·n + i`).
///
/// - `rewards`, `values`: `steps · n`;
/// - `bootstrap`: `V(s_steps)` per environment, `n`;
/// - `masks_next`: `steps · n`, `masks_next[t·n + i]` = 0 if the episode ended at step `t`
///   (no bootstrapping through an ending, time limits included, as SoundSpaces).
///
/// `δ_t = r_t + γ·V_{t+1}·m_{t+1} − V_t`, `A_t = δ_t + γλ·m_{t+1}·A_{t+1}`, returns `A_t + V_t`.
///
/// # Panics
/// If the lengths disagree.
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    bootstrap: &[f32],
    masks_next: &[f32],
    gamma: f32,
    lambda: f32,
) -> (Vec<f32>, Vec<f32>) {
    let n = bootstrap.len();
    assert!(
        n > 0 && rewards.len().is_multiple_of(n),
        "rewards must be steps × n_envs"
    );
    assert_eq!(values.len(), rewards.len(), "values must match rewards");
    assert_eq!(masks_next.len(), rewards.len(), "masks must match rewards");
    let steps = rewards.len() / n;
    let mut adv = vec![0f32; rewards.len()];
    let mut next_adv = vec![0f32; n];
    for t in (0..steps).rev() {
        for i in 0..n {
            let k = t * n + i;
            let v_next = if t + 1 == steps {
                bootstrap[i]
            } else {
                values[k + n]
            };
            let m = masks_next[k];
            let delta = rewards[k] + gamma * v_next * m - values[k];
            next_adv[i] = delta + gamma * lambda * m * next_adv[i];
            adv[k] = next_adv[i];
        }
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}

/// `(A − mean) / (std + 1e-5)` with the unbiased standard deviation, as SoundSpaces' PPO.
pub fn normalise(adv: &[f32]) -> Vec<f32> {
    let n = adv.len() as f64;
    let mean = adv.iter().map(|&a| f64::from(a)).sum::<f64>() / n;
    let var = adv
        .iter()
        .map(|&a| (f64::from(a) - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0).max(1.0);
    let std = var.sqrt();
    adv.iter()
        .map(|&a| ((f64::from(a) - mean) / (std + 1e-5)) as f32)
        .collect()
}

/// How much of the returns' variance the value estimates explain, `1 − Var(R − V) / Var(R)`
/// over a rollout (1: perfect, 0: no better than the mean, negative: worse); NaN when the
/// returns do not vary. A critic that explains nothing gives the policy noisy advantages.
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f32 {
    let var = |x: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = x.collect();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n
    };
    let var_r = var(&mut returns.iter().map(|&r| f64::from(r)));
    let var_res = var(&mut returns
        .iter()
        .zip(values)
        .map(|(&r, &v)| f64::from(r) - f64::from(v)));
    if var_r > 0.0 {
        (1.0 - var_res / var_r) as f32
    } else {
        f32::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explained_variance_is_one_for_a_perfect_critic_and_zero_for_the_mean() {
        let r = [1.0, 2.0, 3.0, 6.0];
        assert_eq!(explained_variance(&r, &r), 1.0);
        assert!(explained_variance(&[3.0; 4], &r).abs() < 1e-6);
        assert!(explained_variance(&[0.0; 4], &[2.0; 4]).is_nan());
    }

    #[test]
    fn three_steps_with_a_done_in_the_middle_by_hand() {
        // One environment; the episode ends at step 1, so step 2 starts a new one.
        let (g, l) = (0.9f32, 0.5f32);
        let r = [1.0, 2.0, 3.0];
        let v = [0.5, 1.0, 1.5];
        let m = [1.0, 0.0, 1.0];
        let boot = [2.0];
        let (adv, ret) = gae(&r, &v, &boot, &m, g, l);
        // By hand:
        // δ2 = 3 + 0.9·2·1 − 1.5 = 3.3;             A2 = 3.3
        // δ1 = 2 + 0.9·1.5·0 − 1 = 1.0;             A1 = 1.0 + 0.45·0·A2 = 1.0
        // δ0 = 1 + 0.9·1.0·1 − 0.5 = 1.4;           A0 = 1.4 + 0.45·1·1.0 = 1.85
        let want = [1.85, 1.0, 3.3];
        for (a, w) in adv.iter().zip(want) {
            assert!((a - w).abs() < 1e-6, "{adv:?}");
        }
        for ((r, a), v) in ret.iter().zip(adv).zip(v) {
            assert!((r - (a + v)).abs() < 1e-7);
        }
    }

    #[test]
    fn environments_are_independent_and_normalise_is_unbiased() {
        // Two environments interleaved time-major give each one's single-env result.
        let (a2, _) = gae(
            &[1.0, 5.0, 2.0, 6.0],
            &[0.1, 0.2, 0.3, 0.4],
            &[1.0, -1.0],
            &[1.0, 1.0, 0.0, 1.0],
            0.99,
            0.95,
        );
        let (a0, _) = gae(&[1.0, 2.0], &[0.1, 0.3], &[1.0], &[1.0, 0.0], 0.99, 0.95);
        let (a1, _) = gae(&[5.0, 6.0], &[0.2, 0.4], &[-1.0], &[1.0, 1.0], 0.99, 0.95);
        assert_eq!([a2[0], a2[2]], [a0[0], a0[1]]);
        assert_eq!([a2[1], a2[3]], [a1[0], a1[1]]);
        let z = normalise(&[1.0, 2.0, 3.0]);
        // mean 2, unbiased std 1.
        assert!(
            (z[0] + 1.0 / (1.0 + 1e-5)).abs() < 1e-6 && z[1].abs() < 1e-7,
            "{z:?}"
        );
    }
}
