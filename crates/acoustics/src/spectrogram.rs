//! The SoundSpaces spectrogram: |STFT|, block mean, log1p.

use crate::stft::{Stft, StftConfig, StftScratch};

use crate::{Error, Result};

/// Settings of a [`SpectrogramPlan`]; the default is the SoundSpaces 1.0 recipe.
///
/// SoundSpaces (`SpectrogramSensor.compute_spectrogram`, see `docs/reference/soundspaces.md` §2.4):
/// per channel `|librosa.stft(x, n_fft=512, hop_length=160, win_length=400)|`, then
/// `skimage.measure.block_reduce(S, (4, 4), np.mean)` (each axis zero-padded at its end to a
/// multiple of 4, the padded zeros counting in the mean), then `log1p`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SpectrogramConfig {
    /// The STFT (window, hop, centring, edge mode).
    pub stft: StftConfig,
    /// Block size of the mean pooling along frequency (bins). 1 disables it.
    pub pool_freq: usize,
    /// Block size of the mean pooling along time (frames). 1 disables it.
    pub pool_time: usize,
    /// Apply `ln(1 + x)` to the pooled magnitudes.
    pub log1p: bool,
}

impl Default for SpectrogramConfig {
    fn default() -> Self {
        Self {
            stft: StftConfig::default(),
            pool_freq: 4,
            pool_time: 4,
            log1p: true,
        }
    }
}

impl SpectrogramConfig {
    /// Plans the spectrogram of inputs that are `n_samples` long (per channel).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for invalid STFT settings (see [`StftConfig::build`]), a pool
    /// size of 0, or an input too short to give one frame.
    pub fn build(&self, n_samples: usize) -> Result<SpectrogramPlan> {
        let stft = self.stft.build()?;
        if self.pool_freq == 0 {
            return Err(Error::config(
                "pool_freq",
                self.pool_freq,
                "must be at least 1",
            ));
        }
        if self.pool_time == 0 {
            return Err(Error::config(
                "pool_time",
                self.pool_time,
                "must be at least 1",
            ));
        }
        let n_frames = stft.n_frames(n_samples);
        if n_frames == 0 || n_samples == 0 {
            return Err(Error::config(
                "n_samples",
                n_samples,
                "must be positive and give at least one STFT frame",
            ));
        }
        let n_freq = stft.n_bins().div_ceil(self.pool_freq);
        let n_time = n_frames.div_ceil(self.pool_time);
        Ok(SpectrogramPlan {
            config: *self,
            stft,
            n_samples,
            n_frames,
            n_freq,
            n_time,
        })
    }
}

/// A spectrogram: `n_channels × n_freq × n_time` values, `[channel][freq][time]` row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrogram {
    shape: [usize; 3],
    data: Vec<f32>,
}

impl Spectrogram {
    /// A zero spectrogram of the given `[channels, freq, time]` shape.
    pub fn zeros(shape: [usize; 3]) -> Self {
        Self {
            shape,
            data: vec![0.0; shape.iter().product()],
        }
    }

    /// A spectrogram from its values, `[channel][freq][time]` row-major (for tests and for
    /// spectrograms made elsewhere).
    ///
    /// # Panics
    /// If `data` does not hold `channels · freq · time` values.
    pub fn from_vec(shape: [usize; 3], data: Vec<f32>) -> Self {
        assert_eq!(
            data.len(),
            shape.iter().product::<usize>(),
            "{shape:?} needs as many values"
        );
        Self { shape, data }
    }

    /// `[channels, freq, time]`.
    pub fn shape(&self) -> [usize; 3] {
        self.shape
    }

    /// All values, `[channel][freq][time]` row-major.
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }

    /// Consumes the spectrogram and returns its values.
    pub fn into_vec(self) -> Vec<f32> {
        self.data
    }

    /// The values of one channel, `[freq][time]` row-major.
    ///
    /// # Panics
    /// If `c` is not a channel index.
    pub fn channel(&self, c: usize) -> &[f32] {
        let n = self.shape[1] * self.shape[2];
        &self.data[c * n..(c + 1) * n]
    }

    /// The value at `(channel, freq, time)`.
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn at(&self, c: usize, f: usize, t: usize) -> f32 {
        let [nc, nf, nt] = self.shape;
        assert!(
            c < nc && f < nf && t < nt,
            "index ({c}, {f}, {t}) outside {:?}",
            self.shape
        );
        self.data[(c * nf + f) * nt + t]
    }
}

/// A planned spectrogram for inputs of a fixed length. Cheap to clone and `Send + Sync`.
///
/// # Shapes
/// Input: `n_channels` slices of `n_samples` each. Output: `[n_channels, n_freq, n_time]` with
/// `n_freq = ⌈(n_fft/2 + 1) / pool_freq⌉` and `n_time = ⌈n_frames / pool_time⌉`; 65 × 26 at
/// 16 kHz and 65 × 69 at 44.1 kHz for one second with the default settings.
///
/// # Panics
/// The `process*` methods panic when an input channel is not `n_samples` long or the output has
/// another shape: these are programming errors, checked with `assert!`.
#[derive(Clone, Debug)]
pub struct SpectrogramPlan {
    config: SpectrogramConfig,
    stft: Stft,
    n_samples: usize,
    n_frames: usize,
    n_freq: usize,
    n_time: usize,
}

/// Reusable buffers for [`SpectrogramPlan`]; one per thread.
#[derive(Clone, Debug)]
pub struct SpectrogramScratch {
    stft: StftScratch,
    /// Per-channel sums of the magnitudes of the current time block, one value per bin.
    acc: [Vec<f32>; 2],
}

impl SpectrogramPlan {
    /// The settings this plan was built from.
    pub fn config(&self) -> &SpectrogramConfig {
        &self.config
    }

    /// The input length per channel, in samples.
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The number of STFT frames before pooling.
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// The output shape for `n_channels` input channels: `[n_channels, n_freq, n_time]`.
    pub fn shape(&self, n_channels: usize) -> [usize; 3] {
        [n_channels, self.n_freq, self.n_time]
    }

    /// A zeroed output of the right shape.
    pub fn make_output(&self, n_channels: usize) -> Spectrogram {
        Spectrogram::zeros(self.shape(n_channels))
    }

    /// Buffers for the `process*` methods.
    pub fn make_scratch(&self) -> SpectrogramScratch {
        let bins = self.stft.n_bins();
        SpectrogramScratch {
            stft: self.stft.make_scratch(),
            acc: [vec![0.0; bins], vec![0.0; bins]],
        }
    }

    /// Computes one channel into `out` (`n_freq × n_time` values, `[freq][time]`).
    ///
    /// # Panics
    /// If `input.len() != n_samples` or `out.len() != n_freq · n_time`.
    pub fn process_channel_into(
        &self,
        input: &[f32],
        out: &mut [f32],
        scratch: &mut SpectrogramScratch,
    ) {
        self.check_lengths(input, out);
        let (input, k) = scaled_down(input);
        let SpectrogramScratch {
            stft,
            acc: [acc, _],
        } = scratch;
        acc.fill(0.0);
        self.stft.for_each_magnitude_frame(&input, stft, |t, mags| {
            self.pool_frame(out, acc, t, mags);
        });
        self.finish(out, k);
    }

    /// Computes two channels at once (one complex FFT per frame pair; see [`Stft`]'s design
    /// note) into `out_a` and `out_b`.
    ///
    /// # Panics
    /// As [`SpectrogramPlan::process_channel_into`], for either channel.
    pub fn process_pair_into(
        &self,
        a: &[f32],
        b: &[f32],
        out_a: &mut [f32],
        out_b: &mut [f32],
        scratch: &mut SpectrogramScratch,
    ) {
        self.check_lengths(a, out_a);
        self.check_lengths(b, out_b);
        let ((a, ka), (b, kb)) = (scaled_down(a), scaled_down(b));
        let SpectrogramScratch {
            stft,
            acc: [acc_a, acc_b],
        } = scratch;
        acc_a.fill(0.0);
        acc_b.fill(0.0);
        self.stft
            .for_each_magnitude_frame_pair(&a, &b, stft, |t, ma, mb| {
                self.pool_frame(out_a, acc_a, t, ma);
                self.pool_frame(out_b, acc_b, t, mb);
            });
        self.finish(out_a, ka);
        self.finish(out_b, kb);
    }

    /// Computes every channel of `channels` into `out`, two channels at a time.
    ///
    /// # Panics
    /// If a channel is not `n_samples` long or `out.shape() != self.shape(channels.len())`.
    pub fn process_into<S: AsRef<[f32]>>(
        &self,
        channels: &[S],
        out: &mut Spectrogram,
        scratch: &mut SpectrogramScratch,
    ) {
        assert_eq!(out.shape(), self.shape(channels.len()), "output shape");
        let per = self.n_freq * self.n_time;
        let mut outs = out.data.chunks_exact_mut(2 * per);
        let mut ins = channels.chunks_exact(2);
        for (pair, out_pair) in ins.by_ref().zip(outs.by_ref()) {
            let (oa, ob) = out_pair.split_at_mut(per);
            self.process_pair_into(pair[0].as_ref(), pair[1].as_ref(), oa, ob, scratch);
        }
        if let Some(last) = ins.remainder().first() {
            self.process_channel_into(last.as_ref(), outs.into_remainder(), scratch);
        }
    }

    fn check_lengths(&self, input: &[f32], out: &[f32]) {
        assert_eq!(
            input.len(),
            self.n_samples,
            "input length vs the plan's n_samples"
        );
        assert_eq!(
            out.len(),
            self.n_freq * self.n_time,
            "output length vs n_freq · n_time"
        );
    }

    /// Adds frame `t`'s magnitudes to the time-block accumulator `acc` (a vectorisable add of
    /// whole frames), and at the block's last frame writes its frequency-block sums to `out`,
    /// `[freq block][time block]`.
    fn pool_frame(&self, out: &mut [f32], acc: &mut [f32], t: usize, mags: &[f32]) {
        for (a, &m) in acc.iter_mut().zip(mags) {
            *a += m;
        }
        let pt = self.config.pool_time;
        if t % pt == pt - 1 || t + 1 == self.n_frames {
            let col = t / pt;
            for (fb, block) in acc.chunks(self.config.pool_freq).enumerate() {
                out[fb * self.n_time + col] = block.iter().sum::<f32>();
            }
            acc.fill(0.0);
        }
    }

    /// Turns pooled sums into means (then `log1p`). Zero padding at the end of each axis counts
    /// in the mean, so every block divides by the full block size (skimage's `block_reduce`
    /// with `cval = 0`).
    ///
    /// `k > 0` when the input was scaled by `2^−k` ([`scaled_down`]): the means are `2^−k`
    /// times the true ones, and `log1p(m) = ln(m·2^−k + 2^−k) + k·ln 2` gives the true value
    /// without forming `m` (which need not fit an f32); without `log1p` the means are scaled
    /// back and may be infinite.
    fn finish(&self, out: &mut [f32], k: i32) {
        let scale = 1.0 / (self.config.pool_freq * self.config.pool_time) as f32;
        for v in out.iter_mut() {
            *v *= scale;
        }
        match (k, self.config.log1p) {
            (0, true) => crate::fast_log::ln_1p_in_place(out),
            (0, false) => {}
            (k, true) => {
                let (step, offset) = (2.0_f32.powi(-k), k as f32 * std::f32::consts::LN_2);
                for v in out.iter_mut() {
                    *v = (*v + step).ln() + offset;
                }
            }
            (k, false) => {
                let up = 2.0_f32.powi(k);
                for v in out.iter_mut() {
                    *v *= up;
                }
            }
        }
    }

    /// Allocating form of [`SpectrogramPlan::process_into`].
    ///
    /// # Panics
    /// If a channel is not `n_samples` long.
    pub fn process<S: AsRef<[f32]>>(&self, channels: &[S]) -> Spectrogram {
        let mut out = self.make_output(channels.len());
        self.process_into(channels, &mut out, &mut self.make_scratch());
        out
    }
}

/// The largest input magnitude the STFT takes as it is: its frame sums stay below
/// `512 · 2^50 = 2^59`, so their squares (`re² + im²`, about `2^118`) stay finite in f32.
const SAFE_INPUT_MAX: f32 = (1_u64 << 50) as f32;

/// `input` as it is (`k = 0`, no copy), or, when a sample exceeds [`SAFE_INPUT_MAX`] in
/// magnitude (no real recording does: full scale is 1), a copy scaled by `2^−k` to within it,
/// so that any finite input gives a finite spectrogram.
fn scaled_down(input: &[f32]) -> (std::borrow::Cow<'_, [f32]>, i32) {
    let peak = input.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
    if peak <= SAFE_INPUT_MAX {
        return (std::borrow::Cow::Borrowed(input), 0);
    }
    let k = (peak / SAFE_INPUT_MAX).log2().ceil() as i32;
    let down = 2.0_f32.powi(-k);
    (
        std::borrow::Cow::Owned(input.iter().map(|v| v * down).collect()),
        k,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_inputs_give_the_scaled_spectrogram_not_nan() {
        let plan = SpectrogramConfig::default().build(1_600).unwrap();
        let x: Vec<f32> = (0..1_600).map(|i| (i as f32 * 0.3).sin()).collect();
        let base = plan.process(&[&x]);
        // log1p(c·m) ≈ ln c + ln m where c·m ≫ 1: a 2^100 gain shifts every loud cell by
        // 100·ln 2.
        let huge: Vec<f32> = x.iter().map(|v| v * 2.0_f32.powi(100)).collect();
        let s = plan.process(&[&huge, &huge]);
        assert!(s.as_slice().iter().all(|v| v.is_finite()));
        for (h, b) in s.channel(0).iter().zip(base.as_slice()) {
            let raw = b.exp_m1();
            if raw > 1e-3 {
                let want = raw.ln() + 100.0 * std::f32::consts::LN_2;
                assert!((h - want).abs() < 1e-3 * want, "{h} vs {want}");
            }
        }
        // The pair's two channels (one complex FFT) agree to rounding.
        for (a, b) in s.channel(0).iter().zip(s.channel(1)) {
            assert!((a - b).abs() < 1e-3 * a.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn soundspaces_shapes() {
        let cfg = SpectrogramConfig::default();
        assert_eq!(cfg.build(16_000).unwrap().shape(2), [2, 65, 26]);
        assert_eq!(cfg.build(44_100).unwrap().shape(2), [2, 65, 69]);
    }

    #[test]
    fn silence_gives_zeros_and_pooling_counts_padding() {
        let plan = SpectrogramConfig::default().build(16_000).unwrap();
        let s = plan.process(&[vec![0.0_f32; 16_000]]);
        assert!(s.as_slice().iter().all(|&v| v == 0.0));

        // Without log1p or pooling the value is the raw |STFT|; with pooling, the last freq
        // block has 1 real bin (256) and 3 padded zeros, so it is that bin's mean over 16 cells.
        let raw_cfg = SpectrogramConfig {
            pool_freq: 1,
            pool_time: 1,
            log1p: false,
            ..cfg()
        };
        let raw = raw_cfg.build(1_000).unwrap();
        let pooled = SpectrogramConfig {
            log1p: false,
            ..cfg()
        }
        .build(1_000)
        .unwrap();
        let x: Vec<f32> = (0..1_000)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let r = raw.process(&[&x]);
        let p = pooled.process(&[&x]);
        let [_, _, nt] = r.shape();
        let want: f32 = (0..4.min(nt)).map(|t| r.at(0, 256, t)).sum::<f32>() / 16.0;
        assert!((p.at(0, 64, 0) - want).abs() < 1e-4 * want.max(1.0));
    }

    fn cfg() -> SpectrogramConfig {
        SpectrogramConfig::default()
    }

    #[test]
    fn rejects_bad_settings() {
        assert!(
            SpectrogramConfig {
                pool_freq: 0,
                ..cfg()
            }
            .build(16_000)
            .is_err()
        );
        assert!(
            SpectrogramConfig {
                pool_time: 0,
                ..cfg()
            }
            .build(16_000)
            .is_err()
        );
        assert!(cfg().build(0).is_err());
    }
}
