//! Same input, same bits; and a golden checksum of the signal path.

use avn_acoustics::{Convolver, SpectrogramConfig};

/// A deterministic test signal: a linear-congruential noise burst plus a tone.
fn signal(n: usize, seed: u32) -> Vec<f32> {
    let mut s = seed;
    (0..n)
        .map(|i| {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let noise = (s >> 8) as f32 / (1 << 24) as f32 - 0.5;
            noise * 0.3 + (i as f32 * 0.05).sin() * 0.5
        })
        .collect()
}

fn audio_step() -> Vec<f32> {
    let n = 16_000;
    let source = signal(n, 1);
    let rir: Vec<Vec<f32>> = (0..2)
        .map(|c| {
            signal(4_000, 10 + c)
                .iter()
                .enumerate()
                .map(|(i, v)| v * (-(i as f32) / 800.0).exp())
                .collect()
        })
        .collect();
    let plan = Convolver::default().first_n_plan(n, 4_000).unwrap();
    let spec = plan.rir_spectrum(&rir);
    let mut out = [vec![0.0; n], vec![0.0; n]];
    plan.process(
        &source,
        &spec,
        &mut out,
        &mut plan.make_source_spectrum(),
        &mut plan.make_scratch(),
    );
    SpectrogramConfig::default()
        .build(n)
        .unwrap()
        .process(&out)
        .into_vec()
}

#[test]
fn same_input_same_bits() {
    let a: Vec<u32> = audio_step().iter().map(|v| v.to_bits()).collect();
    let b: Vec<u32> = audio_step().iter().map(|v| v.to_bits()).collect();
    assert_eq!(a, b);
}

#[test]
fn golden_fingerprint() {
    // Two weighted sums of the whole spectrogram, pinned to their values when the recipe was
    // checked against librosa. A tolerance of 1e-4 relative absorbs FFT-kernel rounding (SSE or
    // AVX paths), while any change of the recipe (window, padding, pooling, log) moves them more.
    let s = audio_step();
    let sum: f64 = s.iter().map(|&v| f64::from(v)).sum();
    let ramp: f64 = s
        .iter()
        .enumerate()
        .map(|(i, &v)| f64::from(v) * (i % 97) as f64)
        .sum();
    eprintln!("fingerprint: sum {sum:.6} ramp {ramp:.6}");
    assert!((sum - GOLDEN_SUM).abs() <= 1e-4 * GOLDEN_SUM, "sum {sum}");
    assert!(
        (ramp - GOLDEN_RAMP).abs() <= 1e-4 * GOLDEN_RAMP,
        "ramp {ramp}"
    );
}

const GOLDEN_SUM: f64 = 4067.206569;
const GOLDEN_RAMP: f64 = 194888.143860;
