//! Loudness of a source sound: which part of it is active, how loud that part is, and the two
//! operations that make the catalog's sounds comparable (filling the second, normalising the
//! active level).
//!
//! SoundSpaces' 1-second clips are mostly continuous or repeating sounds; a sparse one-shot (a
//! single knock in a second of silence) gives steps whose spectrogram is mostly the room's
//! reverberation of one burst, and a peak-normalised catalog spreads its levels by ~25 dB, so
//! that an agent can tell sounds (and train from test sounds) apart by level alone. The catalog
//! applies [`fill_second`] and then [`normalise_active_rms`] to every sound.

/// Length of the frames the activity is measured on, seconds.
pub const FRAME_S: f64 = 0.02;
/// A frame is active when its RMS is at most this many dB below the loudest frame's.
pub const ACTIVE_BELOW_MAX_DB: f32 = 20.0;
/// The active-segment RMS every catalog sound is normalised to, dBFS (a full-scale sine is
/// −3 dBFS).
pub const TARGET_ACTIVE_RMS_DBFS: f32 = -20.0;
/// A sound active in less than this fraction of its frames is repeated within its second.
pub const MIN_ACTIVE_FRACTION: f64 = 0.5;
/// The most copies [`fill_second`] lays over one second.
pub const MAX_REPEATS: usize = 16;

/// Loudness figures of one sound.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Loudness {
    /// RMS over the active frames, dBFS (20·log10 of the RMS of full-scale-1 samples); −∞ for
    /// silence.
    pub active_rms_dbfs: f32,
    /// RMS over the whole signal, dBFS.
    pub rms_dbfs: f32,
    /// Fraction of the [`FRAME_S`] frames that are active (within [`ACTIVE_BELOW_MAX_DB`] of
    /// the loudest), in `[0, 1]`; 0 for silence.
    pub active_fraction: f64,
    /// Largest absolute sample.
    pub peak: f32,
}

fn dbfs(rms: f64) -> f32 {
    (20.0 * rms.log10()) as f32
}

/// Frame length in samples at `sample_rate_hz` (at least 1).
fn frame_len(sample_rate_hz: u32) -> usize {
    ((f64::from(sample_rate_hz) * FRAME_S).round() as usize).max(1)
}

/// The loudness of `x` sampled at `sample_rate_hz`. The last, partial frame counts as a frame
/// of its own length.
pub fn loudness(x: &[f32], sample_rate_hz: u32) -> Loudness {
    let frames: Vec<(f64, usize)> = x
        .chunks(frame_len(sample_rate_hz))
        .map(|c| {
            (
                c.iter().map(|&v| f64::from(v) * f64::from(v)).sum(),
                c.len(),
            )
        })
        .collect();
    let ms = |(e, n): (f64, usize)| e / n as f64;
    let loudest = frames.iter().copied().map(ms).fold(0.0, f64::max);
    let peak = x.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
    let total: f64 = frames.iter().map(|f| f.0).sum();
    let rms_dbfs = dbfs((total / x.len().max(1) as f64).sqrt());
    if loudest <= 0.0 {
        return Loudness {
            active_rms_dbfs: f32::NEG_INFINITY,
            rms_dbfs,
            active_fraction: 0.0,
            peak,
        };
    }
    let threshold = loudest * 10f64.powf(-f64::from(ACTIVE_BELOW_MAX_DB) / 10.0);
    let active: Vec<(f64, usize)> = frames
        .iter()
        .copied()
        .filter(|&f| ms(f) >= threshold)
        .collect();
    let (e, n) = active
        .iter()
        .fold((0.0, 0), |(e, n), &(fe, fnn)| (e + fe, n + fnn));
    Loudness {
        active_rms_dbfs: dbfs((e / n as f64).sqrt()),
        rms_dbfs,
        active_fraction: active.len() as f64 / frames.len() as f64,
        peak,
    }
}

/// Makes a sparse sound fill its second: when fewer than [`MIN_ACTIVE_FRACTION`] of its frames
/// are active, lays `m` copies of it over the second, each shifted circularly by `len/m` more
/// samples, with the smallest `m ≤` [`MAX_REPEATS`] that reaches the fraction (or
/// [`MAX_REPEATS`]). A knock becomes a knocking, a drip a dripping; a sound already active
/// enough is returned unchanged. The result is not level-normalised.
pub fn fill_second(x: &[f32], sample_rate_hz: u32) -> Vec<f32> {
    if x.is_empty() || loudness(x, sample_rate_hz).active_fraction >= MIN_ACTIVE_FRACTION {
        return x.to_vec();
    }
    let n = x.len();
    let mut y = x.to_vec();
    for m in 2..=MAX_REPEATS {
        y.fill(0.0);
        for k in 0..m {
            let shift = k * n / m;
            for (i, &v) in x.iter().enumerate() {
                y[(i + shift) % n] += v;
            }
        }
        if loudness(&y, sample_rate_hz).active_fraction >= MIN_ACTIVE_FRACTION {
            break;
        }
    }
    y
}

/// Scales `x` so that its active-segment RMS is [`TARGET_ACTIVE_RMS_DBFS`] with no sample
/// above 1 in magnitude: a sound whose peaks would exceed full scale at that level has them
/// clipped, and the gain is re-fitted to the clipped signal (a few rounds; the clipped samples
/// are the rare transients of very peaky sounds). Silence stays silence.
pub fn normalise_active_rms(x: &mut [f32], sample_rate_hz: u32) {
    for _ in 0..8 {
        let l = loudness(x, sample_rate_hz);
        if !l.active_rms_dbfs.is_finite() {
            return;
        }
        let gain = 10f32.powf((TARGET_ACTIVE_RMS_DBFS - l.active_rms_dbfs) / 20.0);
        let mut clipped = false;
        for v in x.iter_mut() {
            *v *= gain;
            if v.abs() > 1.0 {
                *v = v.clamp(-1.0, 1.0);
                clipped = true;
            }
        }
        if !clipped {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_is_active_throughout_at_minus_3_dbfs() {
        let x: Vec<f32> = (0..16_000).map(|i| (i as f32 * 0.1).sin()).collect();
        let l = loudness(&x, 16_000);
        assert!((l.active_rms_dbfs + 3.01).abs() < 0.05, "{l:?}");
        assert_eq!(l.active_fraction, 1.0);
    }

    #[test]
    fn a_click_is_sparse_and_filling_repeats_it() {
        // 0.1 s of a tone in one second of silence: 6 of the 50 frames are active.
        let mut x = vec![0.0_f32; 16_000];
        for (i, v) in x[100..1_700].iter_mut().enumerate() {
            *v = 0.5 * (i as f32 * 0.3).sin();
        }
        let l = loudness(&x, 16_000);
        assert_eq!(l.active_fraction, 6.0 / 50.0, "{l:?}");
        let y = fill_second(&x, 16_000);
        let ly = loudness(&y, 16_000);
        assert!(ly.active_fraction >= MIN_ACTIVE_FRACTION, "{ly:?}");
        // Five copies, 0.2 s apart, are the first to fill half the second.
        assert!(y[100] == x[100] && (y[100 + 3_200] - x[100]).abs() < 1e-6);
        assert_eq!(ly.active_fraction, 30.0 / 50.0, "{ly:?}");
        // A dense sound is left as it is.
        let dense: Vec<f32> = (0..16_000).map(|i| (i as f32 * 0.3).sin()).collect();
        assert_eq!(fill_second(&dense, 16_000), dense);
    }

    #[test]
    fn normalising_hits_the_target_and_never_exceeds_full_scale() {
        let mut x: Vec<f32> = (0..16_000).map(|i| 0.01 * (i as f32 * 0.2).sin()).collect();
        x[5_000] = 0.9; // one transient far above the rest
        normalise_active_rms(&mut x, 16_000);
        let l = loudness(&x, 16_000);
        assert!(
            (l.active_rms_dbfs - TARGET_ACTIVE_RMS_DBFS).abs() < 0.1,
            "{l:?}"
        );
        assert!(l.peak <= 1.0);
        let mut silent = vec![0.0_f32; 100];
        normalise_active_rms(&mut silent, 16_000);
        assert!(silent.iter().all(|&v| v == 0.0));
    }
}
