//! FFT convolution: the full linear convolution, and the "first `n` samples" fast path.

use std::sync::Arc;

use realfft::RealToComplex;
use realfft::num_complex::Complex32;
use rustfft::Fft;

use crate::fft_len::next_fast_len;
use crate::fft_plans::FftPlans;
use crate::{Error, Result};

/// Plans FFT convolutions and keeps the FFT plans by length ([`FftPlans`]: a plan's bits
/// depend on its length only, not on the convolver's history).
///
/// Plans ([`FirstNPlan`]) are `Send + Sync` and cheap to clone; make them once, then process
/// on any thread with a per-thread [`ConvScratch`].
#[derive(Default)]
pub struct Convolver {
    plans: FftPlans,
}

impl std::fmt::Debug for Convolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Convolver").finish_non_exhaustive()
    }
}

impl Convolver {
    /// Plans the first `source_len` samples of the full convolution of a source of
    /// `source_len` samples with filters (RIR channels) of `rir_len` samples.
    ///
    /// Output sample `k < n` only sees RIR taps `≤ k`, so taps `≥ n` are cut and the FFT length
    /// is the next fast length `≥ n + min(rir_len, n) − 1`: a short RIR gets a short FFT, and the
    /// result equals the full convolution's first `n` samples exactly (no circular wrap).
    /// This is what SoundSpaces computes with `fftconvolve(source, rir)[:sr]`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when either length is 0.
    pub fn first_n_plan(&mut self, source_len: usize, rir_len: usize) -> Result<FirstNPlan> {
        if source_len == 0 {
            return Err(Error::config(
                "source_len",
                source_len,
                "must be at least 1",
            ));
        }
        if rir_len == 0 {
            return Err(Error::config("rir_len", rir_len, "must be at least 1"));
        }
        let taps = rir_len.min(source_len);
        let fft_len = next_fast_len(source_len + taps - 1);
        Ok(FirstNPlan {
            n: source_len,
            rir_len,
            taps,
            fft_len,
            forward: self.plans.real_forward(fft_len),
            inverse: self.plans.complex_inverse(fft_len),
        })
    }

    /// The full linear convolution of `a` and `b` (`a.len() + b.len() − 1` samples; empty if
    /// either is empty), by one FFT of the next fast length. Allocates.
    pub fn full(&mut self, a: &[f32], b: &[f32]) -> Vec<f32> {
        if a.is_empty() || b.is_empty() {
            return Vec::new();
        }
        let out_len = a.len() + b.len() - 1;
        let fft_len = next_fast_len(out_len);
        let forward = self.plans.real_forward(fft_len);
        let inverse = self.plans.real_inverse(fft_len);
        let spectrum = |x: &[f32]| {
            let mut time = forward.make_input_vec();
            time[..x.len()].copy_from_slice(x);
            let mut spec = forward.make_output_vec();
            forward
                .process(&mut time, &mut spec)
                .expect("buffer lengths come from this plan");
            spec
        };
        let mut sa = spectrum(a);
        let sb = spectrum(b);
        let scale = 1.0 / fft_len as f32;
        for (x, y) in sa.iter_mut().zip(&sb) {
            *x = *x * *y * scale;
        }
        clear_edge_imaginary(&mut sa);
        let mut time = inverse.make_output_vec();
        inverse
            .process(&mut sa, &mut time)
            .expect("buffer lengths come from this plan");
        time.truncate(out_len);
        time
    }
}

/// A planned "first `n` samples" convolution (see [`Convolver::first_n_plan`]).
///
/// # Shapes
/// Source: `n` samples. RIR: any number of channels of `rir_len` samples each. Output: the same
/// number of channels of `n` samples. One source spectrum serves every RIR channel.
///
/// # Design
/// The source goes through one real FFT. RIR channels are stored in pairs as the full complex
/// spectrum `G = H_a + i·H_b` of the real pair, so one complex inverse FFT returns both ears
/// (`y_a` in the real part, `y_b` in the imaginary part). That replaces two real inverse FFTs
/// and their post-processing, about 30 % less time than the plain real-FFT path.
///
/// # Panics
/// The methods panic (`assert!`) when a buffer has the wrong length or a spectrum was made by a
/// plan of another FFT length: programming errors, not data errors.
#[derive(Clone)]
pub struct FirstNPlan {
    n: usize,
    rir_len: usize,
    taps: usize,
    fft_len: usize,
    forward: Arc<dyn RealToComplex<f32>>,
    inverse: Arc<dyn Fft<f32>>,
}

impl std::fmt::Debug for FirstNPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FirstNPlan")
            .field("n", &self.n)
            .field("rir_len", &self.rir_len)
            .field("fft_len", &self.fft_len)
            .finish()
    }
}

/// The spectra of a multi-channel RIR, ready to convolve; cache these.
///
/// Holds, per pair of channels, the full complex spectrum `H_a + i·H_b` of the RIR's first
/// `min(rir_len, n)` taps (a last odd channel alone), with the inverse FFT's `1 / fft_len`
/// folded in. About `4 · fft_len` bytes per channel (256 KB for 2 channels at 16 kHz).
#[derive(Clone, Debug, PartialEq)]
pub struct RirSpectrum {
    fft_len: usize,
    n_channels: usize,
    pairs: Vec<Vec<Complex32>>,
}

impl RirSpectrum {
    /// The number of channels.
    pub fn n_channels(&self) -> usize {
        self.n_channels
    }

    /// The FFT length these spectra were made for.
    pub fn fft_len(&self) -> usize {
        self.fft_len
    }

    /// Heap bytes held.
    pub fn size_bytes(&self) -> usize {
        self.pairs
            .iter()
            .map(|c| c.len() * std::mem::size_of::<Complex32>())
            .sum()
    }
}

/// The spectrum of one source signal for a given FFT length (see [`FirstNPlan::source_spectrum`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SourceSpectrum {
    fft_len: usize,
    bins: Vec<Complex32>,
}

/// Reusable buffers of a [`FirstNPlan`]; one per thread.
#[derive(Clone, Debug)]
pub struct ConvScratch {
    time: Vec<f32>,
    product: Vec<Complex32>,
    fft: Vec<Complex32>,
}

impl FirstNPlan {
    /// The source (and output) length `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The RIR length the plan accepts.
    pub fn rir_len(&self) -> usize {
        self.rir_len
    }

    /// The FFT length used.
    pub fn fft_len(&self) -> usize {
        self.fft_len
    }

    /// Buffers for processing.
    pub fn make_scratch(&self) -> ConvScratch {
        let len = self
            .forward
            .get_scratch_len()
            .max(self.inverse.get_inplace_scratch_len());
        ConvScratch {
            time: self.forward.make_input_vec(),
            product: vec![Complex32::default(); self.fft_len],
            fft: vec![Complex32::default(); len],
        }
    }

    /// An empty source spectrum to fill with [`FirstNPlan::source_spectrum`].
    pub fn make_source_spectrum(&self) -> SourceSpectrum {
        SourceSpectrum {
            fft_len: self.fft_len,
            bins: self.forward.make_output_vec(),
        }
    }

    /// The spectra of the RIR channels (each `rir_len` samples; taps past `n` are cut).
    ///
    /// # Panics
    /// If a channel is not `rir_len` samples long.
    pub fn rir_spectrum<S: AsRef<[f32]>>(&self, rir: &[S]) -> RirSpectrum {
        let scale = 1.0 / self.fft_len as f32;
        let mut scratch = self.make_scratch();
        let mut half_spectrum = |h: &S| {
            let h = h.as_ref();
            assert_eq!(
                h.len(),
                self.rir_len,
                "RIR channel length vs the plan's rir_len"
            );
            let mut bins = self.forward.make_output_vec();
            self.forward_into(&h[..self.taps], &mut bins, &mut scratch);
            bins
        };
        let pairs = rir
            .chunks(2)
            .map(|pair| {
                let a = half_spectrum(&pair[0]);
                let b = pair.get(1).map(&mut half_spectrum);
                let zero = Complex32::default();
                let mut full = vec![zero; self.fft_len];
                // The spectrum of a real signal is Hermitian: X[N − k] = X[k]*.
                for (k, g) in full.iter_mut().enumerate() {
                    let (ha, hb) = if k < a.len() {
                        (a[k], b.as_ref().map_or(zero, |b| b[k]))
                    } else {
                        let m = self.fft_len - k;
                        (a[m].conj(), b.as_ref().map_or(zero, |b| b[m].conj()))
                    };
                    // ha + i·hb
                    *g = Complex32::new(ha.re - hb.im, ha.im + hb.re) * scale;
                }
                full
            })
            .collect();
        RirSpectrum {
            fft_len: self.fft_len,
            n_channels: rir.len(),
            pairs,
        }
    }

    /// Fills `out` with the spectrum of `source` (`n` samples).
    ///
    /// # Panics
    /// If `source.len() != n` or `out` was made for another FFT length.
    pub fn source_spectrum(
        &self,
        source: &[f32],
        out: &mut SourceSpectrum,
        scratch: &mut ConvScratch,
    ) {
        assert_eq!(source.len(), self.n, "source length vs the plan's n");
        assert_eq!(
            out.fft_len, self.fft_len,
            "source spectrum made for another FFT length"
        );
        self.forward_into(source, &mut out.bins, scratch);
    }

    /// Convolves a source spectrum with every RIR channel; `out[c]` receives the first `n`
    /// samples of channel `c`.
    ///
    /// # Panics
    /// If the spectra were made for another FFT length, `out.len()` differs from the RIR's
    /// channel count, or an output channel is not `n` samples long.
    pub fn apply<O: AsMut<[f32]>>(
        &self,
        source: &SourceSpectrum,
        rir: &RirSpectrum,
        out: &mut [O],
        scratch: &mut ConvScratch,
    ) {
        assert_eq!(
            source.fft_len, self.fft_len,
            "source spectrum made for another FFT length"
        );
        assert_eq!(
            rir.fft_len, self.fft_len,
            "RIR spectrum made for another FFT length"
        );
        assert_eq!(out.len(), rir.n_channels, "output channels vs RIR channels");
        let half = self.fft_len / 2;
        for (g, outs) in rir.pairs.iter().zip(out.chunks_mut(2)) {
            let w = &mut scratch.product;
            let s = &source.bins;
            // W[k] = S[k]·G[k], with S[k] = S[N − k]* above the Nyquist bin.
            for ((w, s), g) in w[..=half].iter_mut().zip(s.iter()).zip(&g[..=half]) {
                *w = *s * *g;
            }
            for ((w, s), g) in w[half + 1..]
                .iter_mut()
                .zip(s[1..half].iter().rev())
                .zip(&g[half + 1..])
            {
                *w = s.conj() * *g;
            }
            self.inverse.process_with_scratch(w, &mut scratch.fft);
            let (first, rest) = outs.split_at_mut(1);
            let oa = first[0].as_mut();
            assert_eq!(oa.len(), self.n, "output channel length vs the plan's n");
            for (o, z) in oa.iter_mut().zip(w.iter()) {
                *o = z.re;
            }
            if let Some(ob) = rest.first_mut() {
                let ob = ob.as_mut();
                assert_eq!(ob.len(), self.n, "output channel length vs the plan's n");
                for (o, z) in ob.iter_mut().zip(w.iter()) {
                    *o = z.im;
                }
            }
        }
    }

    /// [`FirstNPlan::source_spectrum`] then [`FirstNPlan::apply`], with the source spectrum held
    /// in `source_buf`.
    ///
    /// # Panics
    /// As the two methods it calls.
    pub fn process<O: AsMut<[f32]>>(
        &self,
        source: &[f32],
        rir: &RirSpectrum,
        out: &mut [O],
        source_buf: &mut SourceSpectrum,
        scratch: &mut ConvScratch,
    ) {
        self.source_spectrum(source, source_buf, scratch);
        self.apply(source_buf, rir, out, scratch);
    }

    fn forward_into(&self, x: &[f32], bins: &mut [Complex32], scratch: &mut ConvScratch) {
        scratch.time[..x.len()].copy_from_slice(x);
        scratch.time[x.len()..].fill(0.0);
        self.forward
            .process_with_scratch(&mut scratch.time, bins, &mut scratch.fft)
            .expect("buffer lengths come from this plan");
    }
}

/// A product of spectra of real signals is real at DC and Nyquist up to rounding; the inverse
/// real FFT requires those imaginary parts to be exactly zero.
fn clear_edge_imaginary(spec: &mut [Complex32]) {
    if let Some(first) = spec.first_mut() {
        first.im = 0.0;
    }
    if let Some(last) = spec.last_mut() {
        last.im = 0.0;
    }
}
