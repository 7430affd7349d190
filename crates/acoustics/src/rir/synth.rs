//! Turning arrivals and decay envelopes into a sampled, band-shaped impulse response.
//!
//! Each channel keeps one buffer per octave band. An arrival adds a windowed-sinc fractional
//! delay, scaled by its band gain, to every band; the diffuse tail adds noise under a per-band
//! exponential envelope. At the end each band is shaped by a zero-phase crossover mask and the
//! bands are summed in the frequency domain. The masks sum to one at every frequency, so a
//! frequency-flat arrival comes out exactly as its windowed-sinc delay.
//!
//! # Design
//! A band's mask is zero above the next band's centre, so band `b` is kept at a decimated rate
//! `f_s / D_b` (`D_b` a power of two, at most 16, with the Nyquist frequency at or above the
//! mask's upper edge). A band-limited impulse has the same spectrum at any rate that resolves
//! it, and white noise of variance `D` at rate `f_s / D` has the power density of unit-variance
//! noise at `f_s`, so the decimated bands' spectra drop straight into the low bins of the
//! full-rate spectrum. The low bands, whose long decays make most of the response, cost a
//! sixteenth of the full-rate work.

use std::f64::consts::PI;

use crate::fft_plans::FftPlans;
use avn_core::geometry::OCTAVE_BANDS_HZ;
use realfft::num_complex::Complex32;

/// Half the length of the fractional-delay kernel (16 taps).
const HALF_TAPS: usize = 8;
/// Fractional positions tabulated for the kernel.
const PHASES: usize = 512;
/// Largest decimation of a band.
pub(super) const MAX_DECIMATION: usize = 16;

/// How the bands of a buffer combine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Mix {
    /// Coherent content (arrivals): amplitude crossovers, `Σ M_b = 1`.
    Coherent,
    /// Independent noise per band (the diffuse tail): power crossovers, `Σ (√M_b)² = 1`.
    Diffuse,
}

/// A decaying diffuse field: `gain_b · level · exp(−6.91 (t − t_emit)/T60_b)` for `t ≥ start`.
#[derive(Clone, Copy, Debug)]
pub(super) struct TailSegment {
    pub(super) start_s: f64,
    pub(super) emit_s: f64,
    pub(super) gain: [f64; 6],
}

/// Tables that depend only on the sample rate and FFT length; the renderer keeps them.
pub(super) struct SynthTables {
    fs: f64,
    fft_len: usize,
    /// Hann-windowed sinc, `[phase][tap]`, for fractional delays `phase / PHASES`.
    kernels: Vec<[f32; 2 * HALF_TAPS]>,
    /// Per full-rate bin: the lower band with a non-zero mask and the weights of it and the next.
    masks: Vec<(usize, f32, f32)>,
    decimation: [usize; 6],
    /// The same crossovers for power: `√M_b`, so that independent noises per band sum to a
    /// flat power spectrum (`Σ_b (√M_b)² = 1`).
    power_masks: Vec<(usize, f32, f32)>,
}

impl SynthTables {
    pub(super) fn new(fs: f64, fft_len: usize) -> Self {
        let kernels = (0..PHASES)
            .map(|p| {
                let frac = p as f64 / PHASES as f64;
                std::array::from_fn(|k| {
                    let x = k as f64 - (HALF_TAPS - 1) as f64 - frac;
                    let sinc = if x.abs() < 1e-12 {
                        1.0
                    } else {
                        (PI * x).sin() / (PI * x)
                    };
                    (sinc * (0.5 + 0.5 * (PI * x / HALF_TAPS as f64).cos())) as f32
                })
            })
            .collect();
        let decimation = std::array::from_fn(|b| {
            let upper = OCTAVE_BANDS_HZ.get(b + 1).map_or(fs / 2.0, |&f| f);
            let mut d = 1;
            while d < MAX_DECIMATION && fs / (2.0 * (2 * d) as f64) >= upper {
                d *= 2;
            }
            d
        });
        let masks = crossover_masks(fft_len / 2 + 1, fft_len, fs);
        let power_masks = masks
            .iter()
            .map(|&(b, lo, hi)| (b, lo.sqrt(), hi.sqrt()))
            .collect();
        Self {
            fs,
            fft_len,
            kernels,
            masks,
            power_masks,
            decimation,
        }
    }

    pub(super) fn matches(&self, fs: f64, fft_len: usize) -> bool {
        self.fs == fs && self.fft_len == fft_len
    }
}

pub(super) struct BandBuffers<'t> {
    tables: &'t SynthTables,
    /// Output length at the full rate.
    n: usize,
    /// `[channel][band]`, band `b` at rate `fs / D_b`, `fft_len / D_b` samples.
    data: Vec<[Vec<f32>; 6]>,
}

impl<'t> BandBuffers<'t> {
    pub(super) fn new(tables: &'t SynthTables, n_channels: usize, n: usize) -> Self {
        let data = (0..n_channels)
            .map(|_| std::array::from_fn(|b| vec![0.0_f32; tables.fft_len / tables.decimation[b]]))
            .collect();
        Self { tables, n, data }
    }

    /// Adds an arrival at `delay_s` with per-band amplitudes `gain` to channel `ch`.
    pub(super) fn add_arrival(&mut self, ch: usize, delay_s: f64, gain: &[f64; 6]) {
        let t = self.tables;
        for (b, buf) in self.data[ch].iter_mut().enumerate() {
            let d = delay_s * t.fs / t.decimation[b] as f64;
            let i0 = d.floor();
            let phase = (((d - i0) * PHASES as f64).round() as usize).min(PHASES);
            // A rounded-up phase is the next sample's phase 0.
            let (i0, phase) = if phase == PHASES {
                (i0 as i64 + 1, 0)
            } else {
                (i0 as i64, phase)
            };
            let g = gain[b] as f32;
            let start = i0 - (HALF_TAPS as i64 - 1);
            for (k, &h) in t.kernels[phase].iter().enumerate() {
                let idx = start + k as i64;
                if idx >= 0 && (idx as usize) < buf.len() {
                    buf[idx as usize] += g * h;
                }
            }
        }
    }

    /// Adds a diffuse tail to channel `ch`: noise from `seed` under the envelope
    /// `level · gain_b · exp(−6.91 (t − emit)/T60_b)`, from `start_s` on, faded in over 1 ms.
    pub(super) fn add_tail(
        &mut self,
        ch: usize,
        seed: u64,
        seg: &TailSegment,
        t60_s: &[f64; 6],
        level: f64,
    ) {
        const BLOCK: usize = 64;
        let t = self.tables;
        for (b, buf) in self.data[ch].iter_mut().enumerate() {
            let d = t.decimation[b];
            let fs_b = t.fs / d as f64;
            let n_b = self.n.div_ceil(d).min(buf.len());
            let start = (seg.start_s * fs_b).ceil().max(0.0) as usize;
            if start >= n_b {
                continue;
            }
            // Variance D at rate fs / D has the power density of unit variance at fs.
            let amp = level * seg.gain[b] * (d as f64).sqrt() * 1.732_050_8;
            let decay = (-6.907_755 / (t60_s[b] * fs_b)).exp();
            let mut env = amp * (-6.907_755 * (start as f64 / fs_b - seg.emit_s) / t60_s[b]).exp();
            let steps: [f32; BLOCK] = std::array::from_fn(|j| decay.powi(j as i32) as f32);
            let block_decay = decay.powi(BLOCK as i32);
            let fade = (0.001 * fs_b).max(1.0);
            let band_seed = avn_core::seed::derive(seed, b as u64);
            let arch = avn_core::simd::arch();
            let mut i = start;
            while i < n_b {
                let len = BLOCK.min(n_b - i);
                arch.dispatch(TailBlock {
                    out: &mut buf[i..i + len],
                    first: i,
                    start,
                    fade: fade as usize,
                    fade_f: fade as f32,
                    env: env as f32,
                    steps: &steps,
                    seed: band_seed,
                });
                env *= block_decay;
                i += len;
            }
        }
    }

    /// Shapes every band by its crossover mask, sums the bands and returns `n` samples per
    /// channel.
    pub(super) fn finish(self, mix: Mix, plans: &mut FftPlans) -> Vec<Vec<f32>> {
        let t = self.tables;
        let masks = match mix {
            Mix::Coherent => &t.masks,
            Mix::Diffuse => &t.power_masks,
        };
        let n_bins = t.fft_len / 2 + 1;
        let inverse = plans.real_inverse(t.fft_len);
        let forwards: Vec<_> = t
            .decimation
            .iter()
            .map(|&d| plans.real_forward(t.fft_len / d))
            .collect();
        let mut out = Vec::with_capacity(self.data.len());
        for mut bands in self.data {
            let mut sum = vec![Complex32::default(); n_bins];
            for (b, buf) in bands.iter_mut().enumerate() {
                let fwd = &forwards[b];
                let mut spectrum = fwd.make_output_vec();
                fwd.process(buf, &mut spectrum)
                    .expect("lengths come from the plan");
                for ((s, x), &(lo_band, w_lo, w_hi)) in sum.iter_mut().zip(&spectrum).zip(masks) {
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
            let scale = 1.0 / t.fft_len as f32;
            for s in &mut sum {
                *s *= scale;
            }
            sum[0].im = 0.0;
            sum[n_bins - 1].im = 0.0;
            let mut time = inverse.make_output_vec();
            inverse
                .process(&mut sum, &mut time)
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

/// One block of [`BandBuffers::add_tail`]: `out[j] += (2u − 1)·env·steps[j]·ramp` for samples
/// `k = first + j`, `u` uniform in [0, 1) from a hash of `(seed, k)` and `ramp` the linear
/// fade-in over `fade` samples from `start`. A [`pulp::WithSimd`]: inlined into pulp's function
/// for the CPU's instruction set, so that the 64-bit hash runs in vector lanes (AVX-512 has the
/// 64-bit multiply); the same integer and float operations in the same order on every
/// instruction set, so the same bits.
struct TailBlock<'a> {
    out: &'a mut [f32],
    first: usize,
    start: usize,
    fade: usize,
    fade_f: f32,
    env: f32,
    steps: &'a [f32],
    seed: u64,
}

impl pulp::WithSimd for TailBlock<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        let Self {
            out,
            first,
            start,
            fade,
            fade_f,
            env,
            steps,
            seed,
        } = self;
        for (j, (o, &step)) in out.iter_mut().zip(steps).enumerate() {
            let k = first + j;
            let u = (avn_core::seed::splitmix64(seed.wrapping_add(k as u64)) >> 40) as f32
                / (1_u32 << 24) as f32;
            let ramp = if k - start < fade {
                (k - start) as f32 / fade_f
            } else {
                1.0
            };
            *o += (2.0 * u - 1.0) * env * step * ramp;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulp::Simd;

    /// The tail block gives the same bits on the CPU's widest instruction set as in plain
    /// scalar code (what a machine without AVX2 runs).
    #[test]
    fn tail_block_bits_do_not_depend_on_the_instruction_set() {
        let steps: Vec<f32> = (0..64).map(|j| 0.999_f32.powi(j)).collect();
        let run = |simd: Option<pulp::Scalar>| {
            let mut out: Vec<f32> = (0..64).map(|j| j as f32 * 1e-3).collect();
            let block = TailBlock {
                out: &mut out,
                first: 1000,
                start: 990,
                fade: 16,
                fade_f: 16.0,
                env: 0.25,
                steps: &steps,
                seed: 0xABCD,
            };
            match simd {
                Some(s) => s.vectorize(block),
                None => avn_core::simd::arch().dispatch(block),
            }
            out
        };
        let (wide, scalar) = (run(None), run(Some(pulp::Scalar)));
        assert!(
            wide.iter()
                .zip(&scalar)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        assert!(wide.iter().any(|&v| v != 0.0));
    }
}
