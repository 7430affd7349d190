//! Short-time Fourier transform magnitudes, librosa-compatible.

use std::sync::Arc;

use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};

use crate::{Error, Result};

/// How the signal is extended at its edges when frames are centred (`center = true`).
///
/// `Reflect` mirrors the signal without repeating the edge sample (NumPy's `"reflect"`), the
/// default of librosa < 0.10 and therefore what SoundSpaces (2020) computed. `Constant` pads with
/// zeros, the default of librosa ≥ 0.10.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PadMode {
    /// Mirror at the edges: `x[1], x[0] | x[0], x[1], …` becomes `x[2], x[1] | x[0], x[1], …`.
    #[default]
    Reflect,
    /// Zeros outside the signal.
    Constant,
}

/// Settings of an [`Stft`]; the default is the SoundSpaces recipe.
///
/// The default is `n_fft = 512`, `hop_len = 160`, `win_len = 400`, centred frames with
/// [`PadMode::Reflect`]. Note that this is **not** PyTorch's default hop of `n_fft / 4`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StftConfig {
    /// FFT length in samples; frames are this long. Must be even and ≥ `win_len`.
    pub n_fft: usize,
    /// Hop between frame starts, in samples. Must be ≥ 1.
    pub hop_len: usize,
    /// Length of the periodic Hann window, in samples; it sits in the middle of the
    /// `n_fft`-sample frame with zeros on both sides. Must be in `1..=n_fft`.
    pub win_len: usize,
    /// Centre frame `t` on sample `t·hop_len` by padding `n_fft / 2` samples on both ends.
    pub center: bool,
    /// Edge extension used when `center` is on.
    pub pad_mode: PadMode,
}

impl Default for StftConfig {
    fn default() -> Self {
        Self {
            n_fft: 512,
            hop_len: 160,
            win_len: 400,
            center: true,
            pad_mode: PadMode::Reflect,
        }
    }
}

impl StftConfig {
    /// Validates the settings and plans the FFT.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first offending parameter.
    pub fn build(&self) -> Result<Stft> {
        if self.n_fft < 2 || !self.n_fft.is_multiple_of(2) {
            return Err(Error::config(
                "n_fft",
                self.n_fft,
                "must be even and at least 2",
            ));
        }
        if self.win_len == 0 || self.win_len > self.n_fft {
            return Err(Error::config(
                "win_len",
                format!("{} (n_fft = {})", self.win_len, self.n_fft),
                "must be in 1..=n_fft (an n_fft smaller than the window is not allowed)",
            ));
        }
        if self.hop_len == 0 {
            return Err(Error::config("hop_len", self.hop_len, "must be at least 1"));
        }
        let fft = FftPlanner::<f32>::new().plan_fft_forward(self.n_fft);
        Ok(Stft {
            config: *self,
            window: hann_centred(self.win_len, self.n_fft),
            fft,
        })
    }
}

/// A planned STFT: window, FFT plan and framing rules. Cheap to clone and `Send + Sync`.
///
/// # Conventions
/// - Window: periodic Hann `w[k] = 0.5 − 0.5·cos(2πk / win_len)`, zero-padded to `n_fft` with
///   `(n_fft − win_len) / 2` zeros in front (librosa's `pad_center`).
/// - Frames: with `center`, frame `t` covers padded samples `t·hop .. t·hop + n_fft`, where the
///   signal is padded by `n_fft / 2` on both sides, so there are `1 + ⌊n / hop⌋` frames; without
///   it, `1 + ⌊(n − n_fft) / hop⌋` frames (0 when `n < n_fft`).
/// - Output: the one-sided spectrum, `n_fft / 2 + 1` bins, unnormalised (a full-scale sine of
///   amplitude A gives a peak near `A · Σw / 2`), as magnitudes `|X|`, not power.
///
/// # Design
/// Two real frames are transformed with one complex FFT of length `n_fft` (the first frame in
/// the real part, the second in the imaginary part) and separated with the conjugate symmetry
/// `X_a[k] = (Z[k] + Z*[n−k]) / 2`, `X_b[k] = (Z[k] − Z*[n−k]) / 2i`. For 512-point frames this
/// is about twice as fast as two real FFTs, whose post-processing costs more than the FFT itself.
/// Stereo input pairs the two channels' frames; mono input pairs consecutive frames.
#[derive(Clone)]
pub struct Stft {
    config: StftConfig,
    window: Vec<f32>,
    fft: Arc<dyn Fft<f32>>,
}

impl std::fmt::Debug for Stft {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stft")
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

/// Reusable buffers for [`Stft`] processing; make one per thread with [`Stft::make_scratch`].
#[derive(Clone, Debug)]
pub struct StftScratch {
    padded: [Vec<f32>; 2],
    buf: Vec<Complex32>,
    fft: Vec<Complex32>,
    mags: [Vec<f32>; 2],
}

impl Stft {
    /// The settings this STFT was built from.
    pub fn config(&self) -> &StftConfig {
        &self.config
    }

    /// The number of one-sided frequency bins, `n_fft / 2 + 1`.
    pub fn n_bins(&self) -> usize {
        self.config.n_fft / 2 + 1
    }

    /// The number of frames for an input of `n_samples` samples (see the type's conventions).
    pub fn n_frames(&self, n_samples: usize) -> usize {
        let c = &self.config;
        if c.center {
            1 + n_samples / c.hop_len
        } else if n_samples < c.n_fft {
            0
        } else {
            1 + (n_samples - c.n_fft) / c.hop_len
        }
    }

    /// The `n_fft`-long window actually applied to each frame.
    pub fn window(&self) -> &[f32] {
        &self.window
    }

    /// Allocates the buffers processing needs.
    pub fn make_scratch(&self) -> StftScratch {
        let n_fft = self.config.n_fft;
        StftScratch {
            padded: [Vec::new(), Vec::new()],
            buf: vec![Complex32::default(); n_fft],
            fft: vec![Complex32::default(); self.fft.get_inplace_scratch_len()],
            mags: [vec![0.0; self.n_bins()], vec![0.0; self.n_bins()]],
        }
    }

    /// Calls `sink(frame_idx, magnitudes)` for every frame of `input`, in order, where
    /// `magnitudes` holds the `n_bins()` values `|X[k]|`.
    ///
    /// Allocation-free after the first call: the padded copy of the input lives in `scratch`.
    pub fn for_each_magnitude_frame(
        &self,
        input: &[f32],
        scratch: &mut StftScratch,
        mut sink: impl FnMut(usize, &[f32]),
    ) {
        let n_frames = self.n_frames(input.len());
        let StftScratch {
            padded,
            buf,
            fft,
            mags,
        } = scratch;
        let signal = self.framed_signal(input, &mut padded[0]);
        let [ma, mb] = mags;
        let mut t = 0;
        while t < n_frames {
            let b = (t + 1 < n_frames).then(|| self.frame(signal, t + 1));
            self.magnitude_pair(self.frame(signal, t), b, buf, fft, ma, mb);
            sink(t, ma);
            if t + 1 < n_frames {
                sink(t + 1, mb);
            }
            t += 2;
        }
    }

    /// Like [`Stft::for_each_magnitude_frame`] for two channels of equal length at once:
    /// calls `sink(frame_idx, magnitudes_a, magnitudes_b)` for every frame.
    ///
    /// # Panics
    /// If `a.len() != b.len()`.
    pub fn for_each_magnitude_frame_pair(
        &self,
        a: &[f32],
        b: &[f32],
        scratch: &mut StftScratch,
        mut sink: impl FnMut(usize, &[f32], &[f32]),
    ) {
        assert_eq!(a.len(), b.len(), "both channels must have the same length");
        let n_frames = self.n_frames(a.len());
        let StftScratch {
            padded,
            buf,
            fft,
            mags,
        } = scratch;
        let [pa, pb] = padded;
        let sa = self.framed_signal(a, pa);
        let sb = self.framed_signal(b, pb);
        let [ma, mb] = mags;
        for t in 0..n_frames {
            self.magnitude_pair(self.frame(sa, t), Some(self.frame(sb, t)), buf, fft, ma, mb);
            sink(t, ma, mb);
        }
    }

    /// The magnitude spectrogram of `input` as `[freq][frame]`, row-major
    /// (`n_bins() × n_frames(input.len())` values). Allocates; see
    /// [`Stft::for_each_magnitude_frame`] for the buffer-reusing form.
    pub fn magnitude(&self, input: &[f32]) -> Vec<f32> {
        let n_frames = self.n_frames(input.len());
        let mut out = vec![0.0; self.n_bins() * n_frames];
        let mut scratch = self.make_scratch();
        self.for_each_magnitude_frame(input, &mut scratch, |t, mags| {
            for (k, &m) in mags.iter().enumerate() {
                out[k * n_frames + t] = m;
            }
        });
        out
    }

    /// The signal frames are cut from: the padded copy when centring, else the input itself.
    fn framed_signal<'a>(&self, input: &'a [f32], padded: &'a mut Vec<f32>) -> &'a [f32] {
        let c = &self.config;
        if c.center {
            pad_centred(input, c.n_fft / 2, c.pad_mode, padded);
            padded
        } else {
            input
        }
    }

    fn frame<'a>(&self, signal: &'a [f32], t: usize) -> &'a [f32] {
        let start = t * self.config.hop_len;
        &signal[start..start + self.config.n_fft]
    }

    /// `|X_a|` and `|X_b|` of two windowed real frames from one complex FFT; with `b = None`
    /// the second frame is zero and `mb` is left meaningless.
    fn magnitude_pair(
        &self,
        a: &[f32],
        b: Option<&[f32]>,
        buf: &mut [Complex32],
        fft: &mut [Complex32],
        ma: &mut [f32],
        mb: &mut [f32],
    ) {
        match b {
            Some(b) => {
                for (((z, &x), &y), &w) in buf.iter_mut().zip(a).zip(b).zip(&self.window) {
                    *z = Complex32::new(x * w, y * w);
                }
            }
            None => {
                for ((z, &x), &w) in buf.iter_mut().zip(a).zip(&self.window) {
                    *z = Complex32::new(x * w, 0.0);
                }
            }
        }
        self.fft.process_with_scratch(buf, fft);
        let n = buf.len();
        let half = n / 2;
        // k = 0 and k = n/2 pair with themselves.
        for k in [0, half] {
            let z = buf[k];
            ma[k] = z.re.abs();
            mb[k] = z.im.abs();
        }
        let (lo, hi) = buf.split_at(half + 1);
        // hi[j] = Z[half + 1 + j]; its mirror partner of k is Z[n − k] = hi[half − 1 − k].
        for ((zk, zm), (a_out, b_out)) in lo[1..half]
            .iter()
            .zip(hi.iter().rev())
            .zip(ma[1..half].iter_mut().zip(mb[1..half].iter_mut()))
        {
            let (sr, di) = (zk.re + zm.re, zk.im - zm.im);
            let (dr, si) = (zk.re - zm.re, zk.im + zm.im);
            *a_out = 0.5 * (sr * sr + di * di).sqrt();
            *b_out = 0.5 * (dr * dr + si * si).sqrt();
        }
    }
}

/// A periodic Hann window of `win_len` samples centred in `n_fft` samples.
fn hann_centred(win_len: usize, n_fft: usize) -> Vec<f32> {
    let lpad = (n_fft - win_len) / 2;
    let mut w = vec![0.0_f32; n_fft];
    for k in 0..win_len {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / win_len as f64;
        w[lpad + k] = (0.5 - 0.5 * phase.cos()) as f32;
    }
    w
}

/// Writes `input` padded by `pad` samples on both sides into `out`.
fn pad_centred(input: &[f32], pad: usize, mode: PadMode, out: &mut Vec<f32>) {
    let n = input.len();
    out.clear();
    out.resize(n + 2 * pad, 0.0);
    out[pad..pad + n].copy_from_slice(input);
    if mode == PadMode::Constant || n == 0 {
        return;
    }
    // NumPy's "reflect": the signal is mirrored about its end samples, repeatedly if the pad is
    // longer than the signal, which is folding the index with period 2·(n − 1).
    let period = 2 * (n.max(2) - 1);
    let fold = |i: isize| -> usize {
        if n == 1 {
            return 0;
        }
        let r = i.rem_euclid(period as isize) as usize;
        if r < n { r } else { period - r }
    };
    for j in 0..pad {
        out[j] = input[fold(j as isize - pad as isize)];
        out[pad + n + j] = input[fold((n + j) as isize)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect_padding_matches_numpy() {
        let mut out = Vec::new();
        pad_centred(&[1.0, 2.0, 3.0], 2, PadMode::Reflect, &mut out);
        assert_eq!(out, [3.0, 2.0, 1.0, 2.0, 3.0, 2.0, 1.0]);
        // Longer than the signal: np.pad([1, 2, 3], 5, 'reflect').
        pad_centred(&[1.0, 2.0, 3.0], 5, PadMode::Reflect, &mut out);
        assert_eq!(
            out,
            [
                2.0, 1.0, 2.0, 3.0, 2.0, 1.0, 2.0, 3.0, 2.0, 1.0, 2.0, 3.0, 2.0
            ]
        );
        pad_centred(&[1.0, 2.0], 1, PadMode::Constant, &mut out);
        assert_eq!(out, [0.0, 1.0, 2.0, 0.0]);
    }

    #[test]
    fn window_is_periodic_hann_centred() {
        let w = hann_centred(400, 512);
        assert_eq!(w[55], 0.0);
        assert_eq!(w[56], 0.0); // k = 0 of the periodic Hann is 0
        assert!((w[56 + 200] - 1.0).abs() < 1e-7); // peak at k = win_len / 2
        assert_eq!(w[456], 0.0);
        assert!((w[57] - w[455]).abs() < 1e-7); // symmetric about the peak
    }

    #[test]
    fn frame_counts() {
        let stft = StftConfig::default().build().unwrap();
        assert_eq!(stft.n_frames(16_000), 101);
        assert_eq!(stft.n_frames(44_100), 276);
        let valid = StftConfig {
            center: false,
            ..StftConfig::default()
        }
        .build()
        .unwrap();
        assert_eq!(valid.n_frames(511), 0);
        assert_eq!(valid.n_frames(512 + 160), 2);
    }

    #[test]
    fn matches_a_naive_dft_per_frame() {
        let cfg = StftConfig {
            n_fft: 64,
            hop_len: 16,
            win_len: 48,
            ..StftConfig::default()
        };
        let stft = cfg.build().unwrap();
        let x: Vec<f32> = (0..200)
            .map(|i| ((i * 37 % 17) as f32 - 8.0) / 8.0)
            .collect();
        let got = stft.magnitude(&x);
        let n_frames = stft.n_frames(x.len());
        let mut padded = Vec::new();
        pad_centred(&x, 32, PadMode::Reflect, &mut padded);
        for t in 0..n_frames {
            for k in 0..stft.n_bins() {
                let (mut re, mut im) = (0.0_f64, 0.0_f64);
                for j in 0..64 {
                    let v = f64::from(padded[t * 16 + j] * stft.window()[j]);
                    let ph = -2.0 * std::f64::consts::PI * (k * j) as f64 / 64.0;
                    re += v * ph.cos();
                    im += v * ph.sin();
                }
                let want = (re * re + im * im).sqrt();
                let g = f64::from(got[k * n_frames + t]);
                assert!(
                    (g - want).abs() < 1e-4 * want.max(1.0),
                    "t {t} k {k}: {g} vs {want}"
                );
            }
        }
    }

    #[test]
    fn rejects_bad_settings() {
        let too_small = StftConfig {
            n_fft: 256,
            ..StftConfig::default()
        }
        .build()
        .unwrap_err();
        assert!(
            too_small
                .to_string()
                .contains("win_len = 400 (n_fft = 256)"),
            "{too_small}"
        );
        assert!(
            StftConfig {
                n_fft: 511,
                ..StftConfig::default()
            }
            .build()
            .is_err()
        );
        assert!(
            StftConfig {
                hop_len: 0,
                ..StftConfig::default()
            }
            .build()
            .is_err()
        );
        assert!(
            StftConfig {
                win_len: 0,
                ..StftConfig::default()
            }
            .build()
            .is_err()
        );
    }
}
