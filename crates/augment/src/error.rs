//! Errors of `avn-augment`.

/// Invalid augmentation settings.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A probability outside `[0, 1]`.
    #[error("reversal probability must be in [0, 1], got {p}")]
    Probability {
        /// The rejected value.
        p: f32,
    },
    /// A Beta parameter outside `(0, MixUp::MAX_ALPHA]`.
    #[error("mix-up alpha must be positive and at most 1000, got {alpha}")]
    Alpha {
        /// The rejected value.
        alpha: f32,
    },
    /// An error from the sound layer.
    #[error(transparent)]
    Acoustics(#[from] avn_acoustics::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
