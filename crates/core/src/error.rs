//! Errors of `avn-core`.

/// Errors from constructing core data types.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A sample rate of 0 Hz was given.
    #[error("sample rate must be positive, got {got} Hz")]
    ZeroSampleRate {
        /// The rejected rate.
        got: u32,
    },
    /// An audio buffer had no channels.
    #[error("an audio buffer needs at least one channel")]
    NoChannels,
    /// The channels of an audio buffer had different lengths.
    #[error("channel {channel} has {got} samples, channel 0 has {expected}")]
    RaggedChannels {
        /// Index of the first channel whose length differs.
        channel: usize,
        /// Length of channel 0.
        expected: usize,
        /// Length of the offending channel.
        got: usize,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
