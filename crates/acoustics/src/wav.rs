//! WAV reading and writing (on `hound`).

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::Path;

use avn_core::limits::{MAX_AUDIO_SAMPLES, MAX_SAMPLE_MAGNITUDE, MAX_SAMPLE_RATE_HZ};
use avn_core::{AudioBuffer, SampleRate};

use crate::{Error, Result};

/// Which channel counts a reader accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChannelRule {
    /// Any count ≥ 1.
    Any,
    /// Exactly one channel (a source sound).
    Mono,
    /// Exactly two channels (a binaural RIR or recording).
    Stereo,
    /// One or two channels.
    MonoOrStereo,
}

impl ChannelRule {
    fn accepts(self, n: u16) -> bool {
        match self {
            Self::Any => n >= 1,
            Self::Mono => n == 1,
            Self::Stereo => n == 2,
            Self::MonoOrStereo => n == 1 || n == 2,
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Any => "at least 1",
            Self::Mono => "1",
            Self::Stereo => "2",
            Self::MonoOrStereo => "1 or 2",
        }
    }
}

/// Reads a WAV file into planar `f32`.
///
/// Accepts 8-, 16-, 24- and 32-bit integer PCM (scaled by `1 / 2^(bits−1)`, so full scale is
/// `[-1, 1)`) and 32-bit float. The file's own sample rate is kept; see [`crate::resample`].
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened, [`Error::Wav`] when it is not a WAV, is
/// truncated or uses an unsupported encoding, [`Error::ZeroSampleRate`],
/// [`Error::SampleRateTooHigh`] above [`MAX_SAMPLE_RATE_HZ`], [`Error::Empty`] for a file with
/// zero samples, [`Error::NonFiniteSample`] for a NaN or infinite sample,
/// [`Error::SampleTooLarge`] beyond [`MAX_SAMPLE_MAGNITUDE`], [`Error::TooManySamples`] beyond
/// [`MAX_AUDIO_SAMPLES`] (from the header, before decoding), and
/// [`Error::ChannelCount`] when `channels` rejects its channel count. Every error names the file.
pub fn read_wav(path: impl AsRef<Path>, channels: ChannelRule) -> Result<AudioBuffer> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let wav_err = |source| Error::Wav {
        path: path.into(),
        source,
    };
    let mut reader = hound::WavReader::new(BufReader::new(file)).map_err(wav_err)?;
    let spec = reader.spec();
    if spec.sample_rate == 0 {
        return Err(Error::ZeroSampleRate { path: path.into() });
    }
    if spec.sample_rate > MAX_SAMPLE_RATE_HZ {
        return Err(Error::SampleRateTooHigh {
            path: path.into(),
            hz: spec.sample_rate,
            max: MAX_SAMPLE_RATE_HZ,
        });
    }
    if !channels.accepts(spec.channels) {
        return Err(Error::ChannelCount {
            path: path.into(),
            expected: channels.describe(),
            got: spec.channels,
        });
    }
    if u64::from(reader.len()) > MAX_AUDIO_SAMPLES {
        return Err(Error::TooManySamples {
            path: path.into(),
            samples: u64::from(reader.len()),
            max: MAX_AUDIO_SAMPLES,
        });
    }
    let interleaved: Vec<f32> = match spec.sample_format {
        hound::SampleFormat::Float => reader.samples::<f32>().collect::<Result<_, _>>(),
        hound::SampleFormat::Int => {
            let scale = 1.0 / (1_u64 << (spec.bits_per_sample.clamp(1, 32) - 1)) as f32;
            reader
                .samples::<i32>()
                .map(|s| s.map(|v| v as f32 * scale))
                .collect()
        }
    }
    .map_err(wav_err)?;
    let n_ch = usize::from(spec.channels);
    if interleaved.is_empty() {
        return Err(Error::Empty { path: path.into() });
    }
    if !interleaved.len().is_multiple_of(n_ch) {
        return Err(wav_err(hound::Error::FormatError(
            "sample count is not a multiple of the channel count",
        )));
    }
    if let Some(k) = interleaved.iter().position(|x| !x.is_finite()) {
        return Err(Error::NonFiniteSample {
            path: path.into(),
            channel: k % n_ch,
            index: k / n_ch,
            value: interleaved[k],
        });
    }
    if let Some(k) = interleaved
        .iter()
        .position(|x| x.abs() > MAX_SAMPLE_MAGNITUDE)
    {
        return Err(Error::SampleTooLarge {
            path: path.into(),
            channel: k % n_ch,
            index: k / n_ch,
            value: interleaved[k],
            max: MAX_SAMPLE_MAGNITUDE,
        });
    }
    let n_frames = interleaved.len() / n_ch;
    let mut planar = vec![Vec::with_capacity(n_frames); n_ch];
    for frame in interleaved.chunks_exact(n_ch) {
        for (ch, &v) in planar.iter_mut().zip(frame) {
            ch.push(v);
        }
    }
    Ok(AudioBuffer::new(SampleRate(spec.sample_rate), planar)?)
}

/// Writes `audio` as a 32-bit float WAV (interleaved, at the buffer's sample rate).
///
/// # Errors
/// [`Error::Wav`] or [`Error::Io`] naming the file, and [`Error::InvalidConfig`] for more than
/// 65 535 channels.
pub fn write_wav(path: impl AsRef<Path>, audio: &AudioBuffer) -> Result<()> {
    let path = path.as_ref();
    let channels = u16::try_from(audio.n_channels())
        .map_err(|_| Error::config("channels", audio.n_channels(), "at most 65535 in a WAV"))?;
    let spec = hound::WavSpec {
        channels,
        sample_rate: audio.sample_rate().0,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let wav_err = |source| match source {
        hound::Error::IoError(source) => Error::Io {
            path: path.into(),
            source,
        },
        source => Error::WavWrite {
            path: path.into(),
            source,
        },
    };
    let file = File::create(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let mut writer = hound::WavWriter::new(BufWriter::new(file), spec).map_err(wav_err)?;
    for i in 0..audio.n_frames() {
        for ch in audio.channels() {
            writer.write_sample(ch[i]).map_err(wav_err)?;
        }
    }
    writer.finalize().map_err(wav_err)
}
