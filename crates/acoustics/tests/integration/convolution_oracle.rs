//! FFT convolution against a direct O(n·m) convolution.

use avn_acoustics::Convolver;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn direct(a: &[f32], b: &[f32]) -> Vec<f64> {
    let mut y = vec![0.0_f64; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &h) in b.iter().enumerate() {
            y[i + j] += f64::from(x) * f64::from(h);
        }
    }
    y
}

fn random(rng: &mut StdRng, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-1.0_f32..1.0)).collect()
}

/// Relative error in the max norm: max |got − want| / max |want|.
fn rel_err(got: &[f32], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    got.iter()
        .zip(want)
        .map(|(&g, &w)| (f64::from(g) - w).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn full_convolution_matches_direct() {
    let mut rng = StdRng::seed_from_u64(11);
    let mut conv = Convolver::default();
    for (n, m) in [
        (1, 1),
        (1, 7),
        (7, 1),
        (13, 5),
        (100, 101),
        (999, 33),
        (1_000, 2_500),
    ] {
        let (a, b) = (random(&mut rng, n), random(&mut rng, m));
        let err = rel_err(&conv.full(&a, &b), &direct(&a, &b));
        assert!(err <= 1e-5, "full {n}×{m}: relative error {err}");
    }
    assert!(conv.full(&[], &[1.0]).is_empty());
}

#[test]
fn first_n_matches_direct_prefix() {
    let mut rng = StdRng::seed_from_u64(12);
    let mut conv = Convolver::default();
    // (source n, RIR length): odd lengths, an RIR longer than the source, a 1-sample RIR,
    // and the SoundSpaces shape at a small rate.
    for (n, m) in [
        (1, 1),
        (16, 1),
        (101, 37),
        (333, 333),
        (250, 1_001),
        (1_601, 480),
        (2_000, 2_000),
    ] {
        let plan = conv.first_n_plan(n, m).unwrap();
        assert!(
            plan.fft_len() >= n + m.min(n) - 1,
            "{n}×{m}: fft_len {}",
            plan.fft_len()
        );
        let source = random(&mut rng, n);
        let rir = [random(&mut rng, m), random(&mut rng, m)];
        let spec = plan.rir_spectrum(&rir);
        let mut out = [vec![0.0; n], vec![0.0; n]];
        let (mut buf, mut scratch) = (plan.make_source_spectrum(), plan.make_scratch());
        plan.process(&source, &spec, &mut out, &mut buf, &mut scratch);
        for (c, h) in rir.iter().enumerate() {
            let want = &direct(&source, h)[..n];
            let err = rel_err(&out[c], want);
            assert!(
                err <= 1e-5,
                "first-n {n}×{m} channel {c}: relative error {err}"
            );
        }
    }
}

#[test]
fn short_rirs_get_short_ffts() {
    let mut conv = Convolver::default();
    assert_eq!(conv.first_n_plan(16_000, 16_000).unwrap().fft_len(), 32_000);
    assert_eq!(conv.first_n_plan(16_000, 4_800).unwrap().fft_len(), 21_000);
    assert_eq!(conv.first_n_plan(16_000, 1).unwrap().fft_len(), 16_000);
    // An RIR longer than the source is cut to the source length.
    assert_eq!(conv.first_n_plan(16_000, 40_000).unwrap().fft_len(), 32_000);
    assert!(conv.first_n_plan(0, 10).is_err());
    assert!(conv.first_n_plan(10, 0).is_err());
}
