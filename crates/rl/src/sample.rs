//! Drawing actions on the host from log-probabilities with avn's seeded RNG (burn-flex's device
//! RNG is one process-wide state that cannot be saved in a checkpoint).

use avn_core::seed::SplitMixRng;

/// How a policy's action is picked from its distribution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionChoice {
    /// Draw it (SoundSpaces' training, and its AV-NAV evaluation).
    Sample,
    /// Take the most likely action (AV-WaN's released evaluation); no draw.
    Argmax,
}

impl ActionChoice {
    /// `Sample` when `sample`, else `Argmax` (the config's `eval.sample`).
    pub fn sampled(sample: bool) -> Self {
        if sample { Self::Sample } else { Self::Argmax }
    }
}

/// One index per row of `log_probs` (`rows × n_actions`, row-major). `Sample`: inverse-CDF on
/// `exp(log p)` with one uniform per row; `Argmax`: the first largest (no draw).
pub fn sample_actions(
    log_probs: &[f32],
    n_actions: usize,
    choice: ActionChoice,
    rng: &mut SplitMixRng,
) -> Vec<usize> {
    log_probs
        .chunks_exact(n_actions)
        .map(|row| {
            if choice == ActionChoice::Argmax {
                return row
                    .iter()
                    .enumerate()
                    .fold(
                        (0, f32::NEG_INFINITY),
                        |b, (i, &v)| if v > b.1 { (i, v) } else { b },
                    )
                    .0;
            }
            let u = rng.uniform_f32();
            let total: f32 = row.iter().map(|l| l.exp()).sum();
            let mut acc = 0.0;
            for (i, l) in row.iter().enumerate() {
                acc += l.exp() / total;
                if u < acc {
                    return i;
                }
            }
            n_actions - 1
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequencies_follow_the_probabilities_and_are_seeded() {
        let lp: Vec<f32> = [0.1f32, 0.2, 0.3, 0.4].iter().map(|p| p.ln()).collect();
        let rows: Vec<f32> = lp.iter().cycle().take(4 * 20_000).copied().collect();
        let a = sample_actions(&rows, 4, ActionChoice::Sample, &mut SplitMixRng::new(1));
        let b = sample_actions(&rows, 4, ActionChoice::Sample, &mut SplitMixRng::new(1));
        assert_eq!(a, b);
        for (k, p) in [0.1, 0.2, 0.3, 0.4].iter().enumerate() {
            let f = a.iter().filter(|&&x| x == k).count() as f64 / 20_000.0;
            assert!((f - p).abs() < 0.015, "action {k}: {f}");
        }
        assert_eq!(
            sample_actions(&lp, 4, ActionChoice::Argmax, &mut SplitMixRng::new(0)),
            vec![3]
        );
    }
}
