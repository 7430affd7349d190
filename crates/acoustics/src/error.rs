//! Errors of `avn-acoustics`.

use std::path::PathBuf;

/// Errors of the audio signal path.
///
/// Configuration problems are reported when a plan is built (`build()`); processing with a
/// built plan does not fail (see the crate's panic policy).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration value is out of range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidConfig {
        /// The parameter's name, e.g. `n_fft`.
        name: &'static str,
        /// The rejected value, printed.
        value: String,
        /// What a valid value looks like.
        reason: &'static str,
    },
    /// A file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A WAV file is malformed, truncated or of an unsupported encoding.
    #[error("{}: not a readable WAV file: {source}", path.display())]
    Wav {
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        source: hound::Error,
    },
    /// A WAV file could not be written (a full disk, `/dev/full`, a closed pipe).
    #[error("{}: cannot write the WAV file: {source}", path.display())]
    WavWrite {
        /// The file.
        path: PathBuf,
        /// The writer's error.
        source: hound::Error,
    },
    /// A WAV file declares a sample rate of 0 Hz.
    #[error("{}: sample rate is 0 Hz", path.display())]
    ZeroSampleRate {
        /// The file.
        path: PathBuf,
    },
    /// A WAV file declares a sample rate above [`avn_core::limits::MAX_SAMPLE_RATE_HZ`].
    #[error("{}: sample rate {hz} Hz is above the {max} Hz this tool accepts", path.display())]
    SampleRateTooHigh {
        /// The file.
        path: PathBuf,
        /// The declared rate.
        hz: u32,
        /// The limit.
        max: u32,
    },
    /// A WAV file holds a NaN or infinite sample (only float WAVs can).
    #[error("{}: sample {index} of channel {channel} is {value} (audio must be finite)", path.display())]
    NonFiniteSample {
        /// The file.
        path: PathBuf,
        /// The channel (from 0).
        channel: usize,
        /// The frame (from 0).
        index: usize,
        /// The value.
        value: f32,
    },
    /// A WAV file holds a sample beyond [`avn_core::limits::MAX_SAMPLE_MAGNITUDE`].
    #[error(
        "{}: sample {index} of channel {channel} is {value}, beyond ±{max} (60 dB above full \
         scale): not audio avn can convolve without overflowing",
        path.display()
    )]
    SampleTooLarge {
        /// The file.
        path: PathBuf,
        /// The channel (from 0).
        channel: usize,
        /// The frame (from 0).
        index: usize,
        /// The value.
        value: f32,
        /// The limit.
        max: f32,
    },
    /// A WAV file's header announces more samples than avn reads.
    #[error(
        "{}: {samples} samples (all channels) is more than the {max} one audio file may hold",
        path.display()
    )]
    TooManySamples {
        /// The file.
        path: PathBuf,
        /// Its samples, all channels.
        samples: u64,
        /// The limit.
        max: u64,
    },
    /// A WAV file holds no samples.
    #[error("{}: the file holds zero samples", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// A WAV file has a channel count the caller cannot use.
    #[error("{}: {got} channels, expected {expected}", path.display())]
    ChannelCount {
        /// The file.
        path: PathBuf,
        /// What the caller accepts, e.g. "1 or 2".
        expected: &'static str,
        /// The file's channel count.
        got: u16,
    },
    /// A sound name is not known to the catalog or set asked.
    #[error("unknown sound {name:?} (not in {source_desc})")]
    UnknownSound {
        /// The name asked for.
        name: String,
        /// Where it was looked up.
        source_desc: String,
    },
    /// A sound set would be empty.
    #[error("a sound set needs at least one sound")]
    EmptySoundSet,
    /// A sound name appears twice in one set.
    #[error("sound {name:?} appears twice")]
    DuplicateSound {
        /// The repeated name.
        name: String,
    },
    /// A sound's length differs from the others' in its set.
    #[error("sound {name:?} has {got} samples, the set's others have {expected}")]
    SoundLength {
        /// The sound.
        name: String,
        /// The set's length.
        expected: usize,
        /// This sound's length.
        got: usize,
    },
    /// A JSON file could not be parsed.
    #[error("{}: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's error.
        source: serde_json::Error,
    },
    /// A split file has no such split.
    #[error("{}: no split named {split:?}", path.display())]
    UnknownSplit {
        /// The split asked for.
        split: String,
        /// The split file.
        path: PathBuf,
    },
    /// An audio buffer could not be built.
    #[error(transparent)]
    Core(#[from] avn_core::Error),
    /// The resampler refused its input or settings.
    #[error("resampling from {from} Hz to {to} Hz failed: {reason}")]
    Resample {
        /// Source rate in hertz.
        from: u32,
        /// Target rate in hertz.
        to: u32,
        /// The resampler's message.
        reason: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn config(name: &'static str, value: impl ToString, reason: &'static str) -> Self {
        Self::InvalidConfig {
            name,
            value: value.to_string(),
            reason,
        }
    }
}
