//! A linear probe: multinomial logistic regression on standardised features, class-balanced,
//! with an L2 penalty, fitted by full-batch Adam. Deterministic (no random initialisation:
//! the weights start at zero, where the loss is convex in them).

/// L2 penalty on the weights (not the biases), per feature.
const L2: f64 = 1e-3;
/// Adam steps.
const STEPS: usize = 400;
/// Adam's step size.
const LR: f64 = 0.05;

/// A fitted probe.
#[derive(Clone, Debug)]
pub(crate) struct LinearProbe {
    mean: Vec<f64>,
    scale: Vec<f64>,
    /// `[classes][features + 1]`, the bias last.
    weights: Vec<Vec<f64>>,
}

impl LinearProbe {
    fn standardise(&self, x: &[f32]) -> Vec<f64> {
        x.iter()
            .zip(self.mean.iter().zip(&self.scale))
            .map(|(&v, (m, s))| (f64::from(v) - m) / s)
            .collect()
    }

    fn logits(&self, z: &[f64]) -> Vec<f64> {
        self.weights
            .iter()
            .map(|w| w[..z.len()].iter().zip(z).map(|(a, b)| a * b).sum::<f64>() + w[z.len()])
            .collect()
    }

    /// The class probabilities of one feature row.
    pub(crate) fn probabilities(&self, x: &[f32]) -> Vec<f64> {
        softmax(&self.logits(&self.standardise(x)))
    }
}

fn softmax(l: &[f64]) -> Vec<f64> {
    let m = l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = l.iter().map(|v| (v - m).exp()).collect();
    let s: f64 = e.iter().sum();
    e.into_iter().map(|v| v / s).collect()
}

/// Fits a probe of `classes` classes to rows `x` (equal lengths) with labels `y < classes`.
/// Each class weighs as much as the others in the loss, whatever its count.
pub(crate) fn fit(x: &[&[f32]], y: &[usize], classes: usize) -> LinearProbe {
    let d = x.first().map_or(0, |r| r.len());
    let n = x.len().max(1) as f64;
    let mut mean = vec![0.0; d];
    for r in x {
        for (m, &v) in mean.iter_mut().zip(*r) {
            *m += f64::from(v) / n;
        }
    }
    let mut var = vec![0.0; d];
    for r in x {
        for ((s, &v), m) in var.iter_mut().zip(*r).zip(&mean) {
            *s += (f64::from(v) - m).powi(2) / n;
        }
    }
    let scale: Vec<f64> = var.iter().map(|v| v.sqrt().max(1e-6)).collect();
    let mut probe = LinearProbe {
        mean,
        scale,
        weights: vec![vec![0.0; d + 1]; classes],
    };
    let z: Vec<Vec<f64>> = x.iter().map(|r| probe.standardise(r)).collect();
    let mut counts = vec![0usize; classes];
    for &l in y {
        counts[l] += 1;
    }
    let class_w: Vec<f64> = counts
        .iter()
        .map(|&c| {
            if c == 0 {
                0.0
            } else {
                n / (classes as f64 * c as f64)
            }
        })
        .collect();
    let (mut m1, mut m2) = (
        vec![vec![0.0; d + 1]; classes],
        vec![vec![0.0; d + 1]; classes],
    );
    let (b1, b2) = (0.9_f64, 0.999_f64);
    for step in 1..=STEPS {
        let mut grad = vec![vec![0.0; d + 1]; classes];
        for (zi, &l) in z.iter().zip(y) {
            let p = softmax(&probe.logits(zi));
            let w = class_w[l] / n;
            for (c, g) in grad.iter_mut().enumerate() {
                let e = (p[c] - if c == l { 1.0 } else { 0.0 }) * w;
                for (gj, &v) in g[..d].iter_mut().zip(zi) {
                    *gj += e * v;
                }
                g[d] += e;
            }
        }
        for (c, g) in grad.iter_mut().enumerate() {
            for (gj, &wj) in g[..d].iter_mut().zip(&probe.weights[c][..d]) {
                *gj += 2.0 * L2 * wj;
            }
        }
        let (c1, c2) = (1.0 - b1.powi(step as i32), 1.0 - b2.powi(step as i32));
        for c in 0..classes {
            for j in 0..=d {
                let g = grad[c][j];
                m1[c][j] = b1 * m1[c][j] + (1.0 - b1) * g;
                m2[c][j] = b2 * m2[c][j] + (1.0 - b2) * g * g;
                probe.weights[c][j] -= LR * (m1[c][j] / c1) / ((m2[c][j] / c2).sqrt() + 1e-12);
            }
        }
    }
    probe
}

/// The mean recall over the classes present in `y` (chance: `1 / classes present`), predicting
/// each row's most probable class.
pub(crate) fn balanced_accuracy(probs: &[Vec<f64>], y: &[usize], classes: usize) -> f64 {
    let mut hit = vec![0usize; classes];
    let mut count = vec![0usize; classes];
    for (p, &l) in probs.iter().zip(y) {
        let best = p
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(i, _)| i);
        count[l] += 1;
        hit[l] += usize::from(best == l);
    }
    let present: Vec<f64> = (0..classes)
        .filter(|&c| count[c] > 0)
        .map(|c| hit[c] as f64 / count[c] as f64)
        .collect();
    present.iter().sum::<f64>() / present.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separable_classes_are_found_and_noise_is_at_chance() {
        // Class = which of 3 features is largest, plus 2 noise features; unbalanced counts.
        let mut x = Vec::new();
        let mut y = Vec::new();
        let mut noise_y = Vec::new();
        let mut s = 12345_u64;
        let mut r = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f32 / (1u64 << 31) as f32) - 0.5
        };
        for i in 0..600 {
            let c = if i % 10 == 0 { 0 } else { 1 + i % 2 };
            let mut row = vec![r(), r(), r(), r(), r()];
            row[c] += 2.0;
            x.push(row);
            y.push(c);
            noise_y.push(usize::from(r() > 0.0));
        }
        let rows: Vec<&[f32]> = x.iter().map(Vec::as_slice).collect();
        let p = fit(&rows, &y, 3);
        let probs: Vec<Vec<f64>> = rows.iter().map(|r| p.probabilities(r)).collect();
        assert!(balanced_accuracy(&probs, &y, 3) > 0.97);
        // Labels unrelated to the features: near chance on fresh rows.
        let q = fit(&rows[..300], &noise_y[..300], 2);
        let probs: Vec<Vec<f64>> = rows[300..].iter().map(|r| q.probabilities(r)).collect();
        let acc = balanced_accuracy(&probs, &noise_y[300..], 2);
        assert!((acc - 0.5).abs() < 0.1, "{acc}");
    }
}
