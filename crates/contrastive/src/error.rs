//! Errors of `avn-contrastive`.

/// Invalid settings.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A setting out of range.
    #[error("{name} = {value}: {reason}")]
    InvalidConfig {
        /// The setting.
        name: &'static str,
        /// The rejected value.
        value: String,
        /// Why.
        reason: &'static str,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
