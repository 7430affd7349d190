//! Property tests (proptest) of the signal path's invariants, over random lengths and values:
//! the convolution's linearity and shift invariance, the spectrogram's shape and finiteness for
//! any finite input, and the resampler's output length.
//!
//! The cases are drawn from a fixed seed, so a run is the same on every machine (no flaky CI);
//! the first run of the spectrogram property found that one sample of 1.8e36 made NaN
//! (`re² + im²` overflowed), fixed by `SpectrogramPlan`'s power-of-two pre-scaling and kept as
//! `spectrogram::tests::huge_inputs_give_the_scaled_spectrogram_not_nan`.

use avn_acoustics::{Convolver, ResamplerConfig, SpectrogramConfig, resample_with};
use avn_core::{AudioBuffer, SampleRate};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// 256 cases per property from a fixed seed, with no regression files written.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x00a7_5eed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Max |x|, at least the smallest positive float (a scale for relative errors).
fn max_abs(x: &[f32]) -> f32 {
    x.iter().fold(f32::MIN_POSITIVE, |m, v| m.max(v.abs()))
}

/// Max |a − b| over equal-length slices.
fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// A signal of 1–`max` samples in [−1, 1].
fn signal(max: usize) -> impl Strategy<Value = Vec<f32>> {
    prop::collection::vec(-1.0_f32..1.0, 1..=max)
}

/// Any finite f32: ordinary audio, tiny, huge and exact zeros alike.
fn any_finite() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -1.0_f32..1.0,
        1 => prop::num::f32::NORMAL | prop::num::f32::SUBNORMAL | prop::num::f32::ZERO,
    ]
}

proptest! {
    #![proptest_config(config())]

    /// `(αa + βb) ∗ h = α(a ∗ h) + β(b ∗ h)`, to float rounding of the FFT (relative 1e-4 of
    /// the terms' scale), and the output is `n + m − 1` long.
    #[test]
    fn convolution_is_linear(
        (a, b) in (1_usize..400).prop_flat_map(|n| (
            prop::collection::vec(-1.0_f32..1.0, n),
            prop::collection::vec(-1.0_f32..1.0, n),
        )),
        h in signal(300),
        alpha in -4.0_f32..4.0,
        beta in -4.0_f32..4.0,
    ) {
        let mut conv = Convolver::default();
        let mix: Vec<f32> = a.iter().zip(&b).map(|(x, y)| alpha * x + beta * y).collect();
        let lhs = conv.full(&mix, &h);
        let (ca, cb) = (conv.full(&a, &h), conv.full(&b, &h));
        prop_assert_eq!(lhs.len(), a.len() + h.len() - 1);
        let rhs: Vec<f32> = ca.iter().zip(&cb).map(|(x, y)| alpha * x + beta * y).collect();
        let scale = alpha.abs() * max_abs(&ca) + beta.abs() * max_abs(&cb) + max_abs(&lhs);
        prop_assert!(max_diff(&lhs, &rhs) <= 1e-4 * scale, "{} vs scale {scale}", max_diff(&lhs, &rhs));
    }

    /// Delaying the input by `k` samples delays the output by `k` samples.
    #[test]
    fn convolution_commutes_with_a_delay(a in signal(400), h in signal(300), k in 0_usize..200) {
        let mut conv = Convolver::default();
        let y = conv.full(&a, &h);
        let mut delayed = vec![0.0_f32; k];
        delayed.extend_from_slice(&a);
        let yd = conv.full(&delayed, &h);
        prop_assert_eq!(yd.len(), y.len() + k);
        let scale = max_abs(&y);
        prop_assert!(max_abs(&yd[..k]) <= 1e-5 * scale + 1e-6);
        prop_assert!(max_diff(&yd[k..], &y) <= 1e-4 * scale);
    }

    /// The first-`n` plan gives the full convolution's first `n` samples, for any lengths.
    #[test]
    fn first_n_is_a_prefix_of_the_full_convolution(a in signal(600), h in signal(700)) {
        let mut conv = Convolver::default();
        let full = conv.full(&a, &h);
        let plan = conv.first_n_plan(a.len(), h.len()).unwrap();
        let rir = plan.rir_spectrum(&[h.as_slice()]);
        let mut src = plan.make_source_spectrum();
        let mut scratch = plan.make_scratch();
        plan.source_spectrum(&a, &mut src, &mut scratch);
        let mut out = [vec![0.0_f32; a.len()]];
        plan.apply(&src, &rir, &mut out, &mut scratch);
        prop_assert!(max_diff(&out[0], &full[..a.len()]) <= 1e-4 * max_abs(&full));
    }

    /// For any length and any finite samples, the spectrogram has the documented shape
    /// `[channels, ⌈257 / 4⌉, ⌈(1 + n / 160) / 4⌉]` and only finite, non-negative values.
    #[test]
    fn the_spectrogram_of_finite_audio_is_finite_and_shaped(
        n in 1_usize..6000,
        seed_values in prop::collection::vec(any_finite(), 1..64),
        channels in 1_usize..=2,
    ) {
        let x: Vec<Vec<f32>> = (0..channels)
            .map(|c| (0..n).map(|i| seed_values[(i * 7 + c) % seed_values.len()]).collect())
            .collect();
        let plan = SpectrogramConfig::default().build(n).unwrap();
        let s = plan.process(&x);
        prop_assert_eq!(s.shape(), [channels, 65, (1 + n / 160).div_ceil(4)]);
        let bad = s.as_slice().iter().find(|v| !v.is_finite() || **v < 0.0);
        prop_assert!(bad.is_none(), "value {:?}", bad);
    }

    /// Resampling `n` frames from `from` to `to` gives `⌈n · to / from⌉` frames (librosa's rule)
    /// on every channel, all finite.
    #[test]
    fn resampling_gives_the_documented_length(
        x in signal(3000),
        from in prop::sample::select(vec![8_000_u32, 16_000, 22_050, 44_100, 48_000]),
        to in prop::sample::select(vec![8_000_u32, 16_000, 22_050, 44_100, 48_000]),
    ) {
        let audio = AudioBuffer::new(SampleRate(from), vec![x.clone(), x.clone()]).unwrap();
        let config = ResamplerConfig { sinc_len: 32, oversampling_factor: 32, ..ResamplerConfig::default() };
        let out = resample_with(&audio, SampleRate(to), &config).unwrap();
        let want = (x.len() as u64 * u64::from(to)).div_ceil(u64::from(from)) as usize;
        prop_assert_eq!(out.n_channels(), 2);
        prop_assert_eq!(out.n_frames(), want);
        prop_assert!(out.channels().iter().flatten().all(|v| v.is_finite()));
    }
}
