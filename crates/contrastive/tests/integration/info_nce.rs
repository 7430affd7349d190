//! InfoNCE against a hand-computed case, a brute-force loop, and its invariances.

use avn_contrastive::info_nce;
use avn_core::seed::SplitMixRng;
use burn::prelude::*;

fn tensor(rows: &[Vec<f32>]) -> Tensor<2> {
    let d = rows[0].len();
    let flat: Vec<f32> = rows.iter().flatten().copied().collect();
    Tensor::from_data(TensorData::new(flat, [rows.len(), d]), &Device::flex())
}

fn loss(a: &[Vec<f32>], p: &[Vec<f32>], tau: f32) -> f64 {
    f64::from(info_nce(tensor(a), tensor(p), tau).into_scalar::<f32>())
}

/// The definition, written as loops in f64: every row of `[a; p]` against all others.
fn brute_force(a: &[Vec<f32>], p: &[Vec<f32>], tau: f64) -> f64 {
    let n = a.len();
    let z: Vec<Vec<f64>> = a
        .iter()
        .chain(p)
        .map(|r| {
            let norm = r.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>().sqrt();
            r.iter().map(|&x| f64::from(x) / norm).collect()
        })
        .collect();
    let sim = |i: usize, j: usize| -> f64 {
        z[i].iter().zip(&z[j]).map(|(x, y)| x * y).sum::<f64>() / tau
    };
    let mut total = 0.0;
    for k in 0..2 * n {
        let pos = (k + n) % (2 * n);
        let mut denom = 0.0;
        for j in 0..2 * n {
            if j != k {
                denom += sim(k, j).exp();
            }
        }
        total += -sim(k, pos) + denom.ln();
    }
    total / (2 * n) as f64
}

fn random_rows(n: usize, d: usize, rng: &mut SplitMixRng) -> Vec<Vec<f32>> {
    (0..n)
        .map(|_| (0..d).map(|_| rng.uniform_f32() * 2.0 - 1.0).collect())
        .collect()
}

#[test]
fn two_pairs_in_the_plane_match_the_hand_computation() {
    // a0 = (1, 0), a1 = (0, 1); p0 = (1, 1) (normalised to (c, c), c = 1/√2), p1 = (−1, 0);
    // τ = 0.5, so every logit is 2·cos. Rows (positive first, then the two negatives):
    //   a0: cos(a0,p0) = c; a1: 0, p1: −1   → −2c + ln(e^{2c} + 1 + e^{−2})
    //   a1: cos(a1,p1) = 0; a0: 0, p0: c    → ln(2 + e^{2c})
    //   p0: cos(p0,a0) = c; a1: c, p1: −c   → −2c + ln(2e^{2c} + e^{−2c})
    //   p1: cos(p1,a1) = 0; a0: −1, p0: −c  → ln(e^{−2} + 1 + e^{−2c})
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let e = f64::exp;
    let expected = (-2.0 * c
        + (e(2.0 * c) + 1.0 + e(-2.0)).ln()
        + (2.0 + e(2.0 * c)).ln()
        + (-2.0 * c + (2.0 * e(2.0 * c) + e(-2.0 * c)).ln())
        + (e(-2.0) + 1.0 + e(-2.0 * c)).ln())
        / 4.0;
    assert!((expected - 0.774_359).abs() < 1e-6, "{expected}");
    let a = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
    let p = vec![vec![1.0, 1.0], vec![-1.0, 0.0]];
    let got = loss(&a, &p, 0.5);
    assert!((got - expected).abs() < 1e-5, "{got} vs {expected}");
}

#[test]
fn random_inputs_match_a_brute_force_loop() {
    let mut rng = SplitMixRng::new(11);
    for (n, d, tau) in [(2, 3, 0.07), (5, 8, 0.07), (16, 32, 0.2), (33, 7, 1.0)] {
        let a = random_rows(n, d, &mut rng);
        let p = random_rows(n, d, &mut rng);
        let got = loss(&a, &p, tau);
        let want = brute_force(&a, &p, f64::from(tau));
        assert!(
            (got - want).abs() < 1e-4 * want.abs().max(1.0),
            "n {n} d {d} τ {tau}: {got} vs {want}"
        );
    }
}

#[test]
fn permuting_the_pairs_leaves_the_loss_unchanged() {
    let mut rng = SplitMixRng::new(5);
    let (a, p) = (random_rows(9, 6, &mut rng), random_rows(9, 6, &mut rng));
    let perm = [4, 0, 8, 2, 7, 1, 3, 6, 5];
    let pa: Vec<_> = perm.iter().map(|&i| a[i].clone()).collect();
    let pp: Vec<_> = perm.iter().map(|&i| p[i].clone()).collect();
    let (x, y) = (loss(&a, &p, 0.1), loss(&pa, &pp, 0.1));
    assert!((x - y).abs() < 1e-5, "{x} vs {y}");
    // Swapping the roles of anchors and positives is a permutation of the 2N rows too.
    let z = loss(&p, &a, 0.1);
    assert!((x - z).abs() < 1e-5, "{x} vs {z}");
    // Not every change is invisible: breaking the pairing changes the loss.
    let broken: Vec<_> = perm.iter().map(|&i| p[i].clone()).collect();
    assert!((loss(&a, &broken, 0.1) - x).abs() > 1e-2);
}

#[test]
fn identical_pairs_with_orthogonal_negatives_give_the_minimum() {
    // AFSO's features come after a ReLU, so cosines are ≥ 0: every positive term is at most
    // 1/τ and every negative at least e^0, and identical pairs with orthogonal negatives reach
    // the bound ln(1 + (2N − 2)·e^{−1/τ}) exactly.
    let (n, tau) = (4usize, 0.5f32);
    // The basis vectors of R^n, scaled differently (the loss sees only directions).
    let a: Vec<Vec<f32>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| if i == j { 1.0 + i as f32 } else { 0.0 })
                .collect()
        })
        .collect();
    let at_min = loss(&a, &a, tau);
    let bound = (1.0 + (2 * n - 2) as f64 * (-1.0 / f64::from(tau)).exp()).ln();
    assert!((at_min - bound).abs() < 1e-5, "{at_min} vs {bound}");
    // Any other non-negative features cost more.
    let mut rng = SplitMixRng::new(3);
    for scale in [0.05f32, 0.3, 1.0, 5.0] {
        let mut moved = || -> Vec<Vec<f32>> {
            a.iter()
                .map(|r| {
                    r.iter()
                        .map(|&x| (x + scale * (rng.uniform_f32() - 0.5)).max(0.0) + 1e-3)
                        .collect()
                })
                .collect()
        };
        let (ma, mp) = (moved(), moved());
        for (x, y) in [(&a, &mp), (&ma, &mp)] {
            let l = loss(x, y, tau);
            assert!(l > at_min + 1e-6, "scale {scale}: {l} ≤ {at_min}");
        }
    }
}

#[test]
fn a_zero_feature_gives_a_finite_loss_and_gradient() {
    // ReLU features can be all zero; the normalisation must not divide by zero.
    let dev = Device::flex().autodiff();
    let a = Tensor::<2>::from_data(TensorData::new(vec![0.0f32, 0.0, 1.0, 2.0], [2, 2]), &dev)
        .require_grad();
    let p = Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 0.0, 0.0, 1.0], [2, 2]), &dev);
    let l = info_nce(a.clone(), p, 0.07);
    assert!(l.clone().into_scalar::<f32>().is_finite());
    let grads = l.backward();
    let g = a
        .grad(&grads)
        .unwrap()
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    assert!(g.iter().all(|x| x.is_finite()), "{g:?}");
}
