//! Turning arrivals and decay envelopes into a sampled, band-shaped impulse response.
//!
//! Each channel keeps six band buffers (one per octave band). An arrival adds a windowed-sinc
//! fractional delay, scaled by its band gain, to every band; the diffuse tail adds one noise
//! sequence per channel under a per-band exponential envelope. At the end each band buffer is
//! shaped by a zero-phase crossover mask and the bands are summed in the frequency domain. The
//! masks sum to one at every frequency, so a frequency-flat arrival comes out exactly as its
//! windowed-sinc delay.

use std::f64::consts::PI;

use avn_core::geometry::OCTAVE_BANDS_HZ;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex32;

/// Half the length of the fractional-delay kernel (16 taps).
const HALF_TAPS: i64 = 8;

/// A decaying diffuse field: `gain_b · level · exp(−6.91 (t − t_emit)/T60_b)` for `t ≥ start`.
#[derive(Clone, Copy, Debug)]
pub(super) struct TailSegment {
    pub(super) start_s: f64,
    pub(super) emit_s: f64,
    pub(super) gain: [f64; 6],
}

pub(super) struct BandBuffers {
    fs: f64,
    n: usize,
    fft_len: usize,
    channels: Vec<[Vec<f32>; 6]>,
    window: [(f64, f64); 16],
}

impl BandBuffers {
    pub(super) fn new(n_channels: usize, n: usize, fft_len: usize, fs: f64) -> Self {
        let mut window = [(0.0, 0.0); 16];
        for (i, w) in window.iter_mut().enumerate() {
            let m = i as f64 - (HALF_TAPS - 1) as f64;
            *w = (
                (PI * m / HALF_TAPS as f64).cos(),
                (PI * m / HALF_TAPS as f64).sin(),
            );
        }
        let zero = || std::array::from_fn(|_| vec![0.0_f32; fft_len]);
        Self {
            fs,
            n,
            fft_len,
            channels: (0..n_channels).map(|_| zero()).collect(),
            window,
        }
    }

    /// Adds an arrival at `delay_s` with per-band amplitudes `gain` to channel `ch`.
    pub(super) fn add_arrival(&mut self, ch: usize, delay_s: f64, gain: &[f64; 6]) {
        let d = delay_s * self.fs;
        let i0 = d.floor() as i64;
        let frac = d - i0 as f64;
        let (s, cf, sf) = (
            (PI * frac).sin(),
            (PI * frac / HALF_TAPS as f64).cos(),
            (PI * frac / HALF_TAPS as f64).sin(),
        );
        let bands = &mut self.channels[ch];
        for (k, &(cm, sm)) in self.window.iter().enumerate() {
            let m = k as i64 - (HALF_TAPS - 1);
            let idx = i0 + m;
            if idx < 0 || idx as usize >= self.fft_len {
                continue;
            }
            let x = m as f64 - frac;
            // sin(π(m − f)) = −(−1)^m sin(π f); cos(π(m − f)/8) by the angle-difference rule.
            let sinc = if x.abs() < 1e-12 {
                1.0
            } else {
                -(if m % 2 == 0 { 1.0 } else { -1.0 }) * s / (PI * x)
            };
            let w = 0.5 + 0.5 * (cm * cf + sm * sf);
            let h = sinc * w;
            for (b, g) in bands.iter_mut().zip(gain) {
                b[idx as usize] += (h * g) as f32;
            }
        }
    }

    /// Adds a diffuse tail to channel `ch`: unit-variance noise from `seed` under the envelope
    /// `level · gain_b · exp(−6.91 (t − emit)/T60_b)`, from `start_s` on, faded in over 1 ms.
    pub(super) fn add_tail(
        &mut self,
        ch: usize,
        seed: u64,
        seg: &TailSegment,
        t60_s: &[f64; 6],
        level: f64,
    ) {
        let start = (seg.start_s * self.fs).ceil().max(0.0) as usize;
        if start >= self.n {
            return;
        }
        let t0 = start as f64 / self.fs - seg.emit_s;
        let mut env = [0.0_f64; 6];
        let mut decay = [0.0_f64; 6];
        for b in 0..6 {
            env[b] = level * seg.gain[b] * (-6.907_755 * t0 / t60_s[b]).exp();
            decay[b] = (-6.907_755 / (t60_s[b] * self.fs)).exp();
        }
        let fade = (0.001 * self.fs).max(1.0);
        let mut state = seed;
        let bands = &mut self.channels[ch];
        for i in start..self.n {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let u = (avn_core::seed::splitmix64(state) >> 40) as f64 / (1_u64 << 24) as f64;
            // Uniform on [−√3, √3): unit variance.
            let x = (2.0 * u - 1.0) * 1.732_050_8;
            let ramp = ((i - start) as f64 / fade).min(1.0);
            for b in 0..6 {
                bands[b][i] += (x * env[b] * ramp) as f32;
                env[b] *= decay[b];
            }
        }
    }

    /// Shapes every band by its crossover mask, sums the bands and returns `n` samples per
    /// channel.
    pub(super) fn finish(self, planner: &mut RealFftPlanner<f32>) -> Vec<Vec<f32>> {
        let forward = planner.plan_fft_forward(self.fft_len);
        let inverse = planner.plan_fft_inverse(self.fft_len);
        let n_bins = self.fft_len / 2 + 1;
        let masks = crossover_masks(n_bins, self.fft_len, self.fs);
        let mut spectrum = forward.make_output_vec();
        let mut scratch = forward.make_scratch_vec();
        let mut out = Vec::with_capacity(self.channels.len());
        for mut bands in self.channels {
            let mut sum = vec![Complex32::default(); n_bins];
            for (b, buf) in bands.iter_mut().enumerate() {
                forward
                    .process_with_scratch(buf, &mut spectrum, &mut scratch)
                    .expect("lengths come from the plan");
                for ((s, x), &(lo_band, w_lo, w_hi)) in sum.iter_mut().zip(&spectrum).zip(&masks) {
                    let w = if b == lo_band {
                        w_lo
                    } else if b == lo_band + 1 {
                        w_hi
                    } else {
                        0.0
                    };
                    *s += *x * w;
                }
            }
            let scale = 1.0 / self.fft_len as f32;
            for s in &mut sum {
                *s *= scale;
            }
            sum[0].im = 0.0;
            sum[n_bins - 1].im = 0.0;
            let mut time = inverse.make_output_vec();
            let mut iscratch = inverse.make_scratch_vec();
            inverse
                .process_with_scratch(&mut sum, &mut time, &mut iscratch)
                .expect("lengths come from the plan");
            time.truncate(self.n);
            out.push(time);
        }
        out
    }
}

/// Per bin: the lower band `b` whose mask is non-zero there and the weights of bands `b` and
/// `b + 1`: raised-cosine crossovers in log frequency between neighbouring band centres
/// (weights `cos²` and `sin²`, which sum to one); band 0 extends to DC and band 5 to Nyquist.
fn crossover_masks(n_bins: usize, fft_len: usize, fs: f64) -> Vec<(usize, f32, f32)> {
    (0..n_bins)
        .map(|k| {
            let f = k as f64 * fs / fft_len as f64;
            let lf = if f > 0.0 {
                (f / OCTAVE_BANDS_HZ[0]).log2()
            } else {
                f64::NEG_INFINITY
            };
            if lf <= 0.0 {
                (0, 1.0, 0.0)
            } else if lf >= 5.0 {
                (5, 1.0, 0.0)
            } else {
                let b = lf.floor() as usize;
                let x = lf - b as f64;
                let c = (PI * x / 2.0).cos();
                (b, (c * c) as f32, (1.0 - c * c) as f32)
            }
        })
        .collect()
}
