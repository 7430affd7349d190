//! Errors of training, evaluation and checkpoints.

use std::path::PathBuf;

/// What can go wrong in `avn-rl`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The environment failed.
    #[error(transparent)]
    Env(#[from] avn_env::Error),
    /// The model could not be built.
    #[error(transparent)]
    Model(#[from] avn_models::Error),
    /// A configuration value out of range.
    #[error("invalid training config: {name} = {value}: {reason}")]
    InvalidConfig {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Training produced a non-finite number; nothing was saved from that update.
    #[error(
        "training diverged at update {update}: {quantity} is {value}; no checkpoint was written \
         from this update (--resume continues from the last one). Lower ppo.lr, raise \
         ppo.adam_eps or check the inputs"
    )]
    Diverged {
        /// The update (0-based).
        update: u64,
        /// What was not finite.
        quantity: String,
        /// Its value.
        value: f32,
    },
    /// A checkpoint that cannot be used.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A file that cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io { path, source }
    }
}

/// A `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
