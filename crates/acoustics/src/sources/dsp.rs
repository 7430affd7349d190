//! Small synthesis building blocks: a stable noise stream, biquad filters, oscillators.

use std::f32::consts::TAU;

/// White noise from a SplitMix64 stream: stable across versions of any RNG crate, so a sound is
/// the same function of its name forever.
pub(super) struct Noise(u64);

impl Noise {
    pub(super) fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        avn_core::seed::splitmix64(self.0)
    }

    /// Uniform in `[0, 1)`.
    pub(super) fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1_u64 << 24) as f32
    }

    /// Uniform in `[-1, 1)`.
    pub(super) fn white(&mut self) -> f32 {
        2.0 * self.unit() - 1.0
    }

    /// Uniform in `[lo, hi)`.
    pub(super) fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
}

/// A biquad section (RBJ audio-EQ cookbook, Direct Form I).
#[derive(Clone, Copy)]
pub(super) struct Biquad {
    b: [f32; 3],
    a: [f32; 2],
    x: [f32; 2],
    y: [f32; 2],
}

impl Biquad {
    fn from_coefficients(b: [f32; 3], a0: f32, a: [f32; 2]) -> Self {
        Self {
            b: b.map(|v| v / a0),
            a: a.map(|v| v / a0),
            x: [0.0; 2],
            y: [0.0; 2],
        }
    }

    fn omega(f: f32, sr: f32) -> f32 {
        TAU * f.clamp(1.0, 0.48 * sr) / sr
    }

    /// Low-pass at `f` Hz with quality `q`.
    pub(super) fn lowpass(f: f32, q: f32, sr: f32) -> Self {
        let w = Self::omega(f, sr);
        let (c, alpha) = (w.cos(), w.sin() / (2.0 * q));
        Self::from_coefficients(
            [(1.0 - c) / 2.0, 1.0 - c, (1.0 - c) / 2.0],
            1.0 + alpha,
            [-2.0 * c, 1.0 - alpha],
        )
    }

    /// High-pass at `f` Hz with quality `q`.
    pub(super) fn highpass(f: f32, q: f32, sr: f32) -> Self {
        let w = Self::omega(f, sr);
        let (c, alpha) = (w.cos(), w.sin() / (2.0 * q));
        Self::from_coefficients(
            [(1.0 + c) / 2.0, -(1.0 + c), (1.0 + c) / 2.0],
            1.0 + alpha,
            [-2.0 * c, 1.0 - alpha],
        )
    }

    /// Band-pass centred at `f` Hz with quality `q`, 0 dB at the centre.
    pub(super) fn bandpass(f: f32, q: f32, sr: f32) -> Self {
        let w = Self::omega(f, sr);
        let (c, alpha) = (w.cos(), w.sin() / (2.0 * q));
        Self::from_coefficients([alpha, 0.0, -alpha], 1.0 + alpha, [-2.0 * c, 1.0 - alpha])
    }

    pub(super) fn process(&mut self, x: f32) -> f32 {
        let y = self.b[0] * x + self.b[1] * self.x[0] + self.b[2] * self.x[1]
            - self.a[0] * self.y[0]
            - self.a[1] * self.y[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }

    /// Filters a whole signal in place.
    pub(super) fn run(mut self, signal: &mut [f32]) {
        for v in signal {
            *v = self.process(*v);
        }
    }
}

/// A band-limited sum of harmonics: `Σ_k amp(k) · sin(k·φ)` for harmonics below 0.45·sr,
/// with the phase `φ` following the instantaneous frequency `freq(t)` (Hz).
pub(super) fn harmonics(
    n: usize,
    sr: f32,
    freq: impl Fn(f32) -> f32,
    n_harmonics: usize,
    amp: impl Fn(usize) -> f32,
) -> Vec<f32> {
    let mut phase = 0.0_f32;
    let amps: Vec<f32> = (1..=n_harmonics).map(&amp).collect();
    (0..n)
        .map(|i| {
            let f = freq(i as f32 / sr);
            phase = (phase + TAU * f / sr) % TAU;
            let mut s = 0.0;
            for (k, &a) in amps.iter().enumerate() {
                let kf = (k + 1) as f32;
                if kf * f < 0.45 * sr {
                    s += a * (kf * phase).sin();
                }
            }
            s
        })
        .collect()
}

/// A sine with instantaneous frequency `freq(t)` (Hz).
pub(super) fn sweep(n: usize, sr: f32, freq: impl Fn(f32) -> f32) -> Vec<f32> {
    harmonics(n, sr, freq, 1, |_| 1.0)
}

/// Adds a decaying resonance (`Σ` of damped sines) starting at `t0` seconds.
pub(super) fn add_strike(out: &mut [f32], sr: f32, t0: f32, partials: &[(f32, f32, f32)]) {
    // partials: (frequency Hz, amplitude, decay time constant s)
    let start = (t0 * sr) as usize;
    for (i, v) in out.iter_mut().enumerate().skip(start) {
        let t = (i - start) as f32 / sr;
        for &(f, a, tau) in partials {
            if f < 0.45 * sr {
                *v += a * (-t / tau).exp() * (TAU * f * t).sin();
            }
        }
    }
}

/// An on/off gate with 5 ms ramps: 1 inside any `(start, end)` interval (seconds).
pub(super) fn gate(t: f32, on: &[(f32, f32)]) -> f32 {
    let ramp = 0.005;
    on.iter()
        .map(|&(a, b)| ((t - a) / ramp).clamp(0.0, 1.0) * ((b - t) / ramp).clamp(0.0, 1.0))
        .fold(0.0, f32::max)
}

impl Biquad {
    /// Keeps the signal history of `other`, so that a filter can be re-tuned mid-signal without
    /// a click.
    pub(super) fn carry_state_from(&mut self, other: &Biquad) {
        self.x = other.x;
        self.y = other.y;
    }
}

/// `input` through a band-pass of quality `q` whose centre is re-tuned every 5 ms (keeping the
/// filter's state, so without clicks): `centre(start)` gives the centre in hertz for the block
/// that starts at sample `start`, and `gain(start)` the gain applied to that block's output.
pub(super) fn swept_bandpass(
    input: &[f32],
    sr: f32,
    q: f32,
    centre: impl Fn(usize) -> f32,
    gain: impl Fn(usize) -> f32,
) -> Vec<f32> {
    let block = ((sr / 200.0) as usize).max(1);
    let mut out = Vec::with_capacity(input.len());
    let mut filt = Biquad::bandpass(centre(0), q, sr);
    for (b, chunk) in input.chunks(block).enumerate() {
        let start = b * block;
        let state = filt;
        filt = Biquad::bandpass(centre(start), q, sr);
        filt.carry_state_from(&state);
        let g = gain(start);
        out.extend(chunk.iter().map(|&s| filt.process(s) * g));
    }
    out
}
