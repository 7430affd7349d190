//! Sample-rate conversion of whole clips (on `rubato`).

use avn_core::{AudioBuffer, SampleRate};
use rubato::audioadapter::Adapter;
use rubato::audioadapter_buffers::direct::SequentialSliceOfVecs;
use rubato::{
    Async, FixedAsync, Resampler, SincInterpolationParameters, SincInterpolationType,
    WindowFunction,
};

use crate::{Error, Result};

/// Settings of the band-limited (windowed-sinc) resampler; the defaults are pinned.
///
/// Defaults: a 256-tap sinc with a Blackman–Harris² window, cut-off at 0.95 of the lower
/// Nyquist frequency, 256× oversampled with cubic interpolation between the oversampled points
/// (rubato's `Async::new_sinc`). With these settings a 44.1 kHz clip resampled to 16 kHz stays
/// within about 6e-4 of librosa's `soxr_hq` in the SoundSpaces spectrogram; a cut-off of 0.90 does
/// not (`docs/reference/soundspaces.md` §2.2 and the SoundSpaces-data issue).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResamplerConfig {
    /// Length of the sinc filter in taps.
    pub sinc_len: usize,
    /// Cut-off relative to the lower of the two Nyquist frequencies, in `(0, 1)`.
    pub f_cutoff: f32,
    /// Oversampling factor of the tabulated sinc.
    pub oversampling_factor: usize,
}

impl Default for ResamplerConfig {
    fn default() -> Self {
        Self {
            sinc_len: 256,
            f_cutoff: 0.95,
            oversampling_factor: 256,
        }
    }
}

/// Resamples a clip to `to`, with the default [`ResamplerConfig`].
///
/// The output has `⌈n · to / from⌉` frames (librosa's length rule) and is aligned with the input
/// (the filter delay is removed). A clip already at `to` is returned unchanged (cloned).
///
/// # Errors
/// [`Error::Resample`] when the resampler rejects the ratio or input.
pub fn resample(audio: &AudioBuffer, to: SampleRate) -> Result<AudioBuffer> {
    resample_with(audio, to, &ResamplerConfig::default())
}

/// [`resample`] with explicit settings.
///
/// # Errors
/// [`Error::InvalidConfig`] for settings out of range, [`Error::Resample`] when the resampler
/// rejects the ratio or the input.
pub fn resample_with(
    audio: &AudioBuffer,
    to: SampleRate,
    config: &ResamplerConfig,
) -> Result<AudioBuffer> {
    let from = audio.sample_rate();
    if to.0 == 0 {
        return Err(Error::config(
            "target sample rate",
            to.0,
            "must be positive",
        ));
    }
    if from == to {
        return Ok(audio.clone());
    }
    if !(config.f_cutoff > 0.0 && config.f_cutoff < 1.0) {
        return Err(Error::config(
            "f_cutoff",
            config.f_cutoff,
            "must be in (0, 1)",
        ));
    }
    if config.sinc_len == 0 || config.oversampling_factor == 0 {
        return Err(Error::config(
            "sinc_len",
            config.sinc_len,
            "sinc_len and oversampling must be positive",
        ));
    }
    let fail = |reason: String| Error::Resample {
        from: from.0,
        to: to.0,
        reason,
    };
    let ratio = to.hz() / from.hz();
    let n_in = audio.n_frames();
    let n_ch = audio.n_channels();
    let n_out = (n_in as f64 * ratio).ceil() as usize;
    let params = SincInterpolationParameters {
        sinc_len: config.sinc_len,
        f_cutoff: Some(config.f_cutoff),
        oversampling_factor: config.oversampling_factor,
        interpolation: SincInterpolationType::Cubic,
        window: WindowFunction::BlackmanHarris2,
    };
    let mut resampler = Async::<f32>::new_sinc(ratio, 1.0, &params, 1024, n_ch, FixedAsync::Input)
        .map_err(|e| fail(e.to_string()))?;
    // rubato's `process_all` trims only the integer part of its filter delay, which leaves a
    // fractional shift, plus one output sample (measured on rubato 5.1.1 for up- and
    // down-sampling alike; the tone-alignment test pins it). Prepending `lead` zeros makes the
    // whole delay an integer number of output samples, which is then trimmed exactly.
    let n_points = config.sinc_len.div_ceil(8) * 8;
    let delay_in = n_points / 2;
    let denom = (from.0 / gcd(to.0, from.0)) as usize;
    let mut lead = (denom - delay_in % denom) % denom;
    let trimmed = resampler.output_delay() + 1;
    let exact = |lead: usize| ((lead + delay_in) as f64 * ratio).round() as usize;
    while exact(lead) < trimmed {
        lead += denom;
    }
    if lead > 4 * from.0 as usize {
        lead = 0; // An odd ratio: accept a shift of less than one output sample.
    }
    let skip = exact(lead).saturating_sub(trimmed);
    let padded: Vec<Vec<f32>> = audio
        .channels()
        .iter()
        .map(|c| {
            let mut v = vec![0.0; lead];
            v.extend_from_slice(c);
            v.resize(lead + n_in + n_points, 0.0);
            v
        })
        .collect();
    let n_pad = padded[0].len();
    let input =
        SequentialSliceOfVecs::new(&padded, n_ch, n_pad).map_err(|e| fail(e.to_string()))?;
    let output = resampler
        .process_all(&input, n_pad, None)
        .map_err(|e| fail(e.to_string()))?;
    let produced = output.frames();
    let channels = (0..n_ch)
        .map(|c| {
            (skip..skip + n_out)
                .map(|i| {
                    if i < produced {
                        output.read_sample(c, i).unwrap_or(0.0)
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    Ok(AudioBuffer::new(to, channels)?)
}

fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}
