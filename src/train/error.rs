//! Errors of composing and running a training run.

use std::path::PathBuf;

use super::config::ConfigError;
use crate::plot::PlotError;

/// What can go wrong in a run, with the crate errors wrapped and the file or setting named.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// The configuration file.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The environment.
    #[error(transparent)]
    Env(#[from] avn_env::Error),
    /// Training, evaluation or a checkpoint.
    #[error(transparent)]
    Rl(#[from] avn_rl::Error),
    /// Building the model.
    #[error(transparent)]
    Model(#[from] avn_models::Error),
    /// The audio front end.
    #[error(transparent)]
    Acoustics(#[from] avn_acoustics::Error),
    /// The augmentation settings.
    #[error(transparent)]
    Augment(#[from] avn_augment::Error),
    /// The AFSO settings.
    #[error(transparent)]
    Contrastive(#[from] avn_contrastive::Error),
    /// Drawing the curves.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A JSON value of the run directory.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A setting that cannot be used.
    #[error("{name} = {value}: {reason}")]
    Invalid {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: String,
        /// Why.
        reason: String,
    },
    /// The run's TensorBoard event file.
    #[error("{path}: TensorBoard event file: {message}")]
    TensorBoard {
        /// The run directory.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A file or folder of the run.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A run folder (or an experiment's grid folder) another process is using.
    #[error(
        "{dir} is in use by {holder} (it holds the folder's lock, .avn.lock): wait for it to \
         finish or stop it; two processes writing one run would mix their checkpoints and metrics"
    )]
    Locked {
        /// The folder.
        dir: PathBuf,
        /// Who holds it: `process <pid>`.
        holder: String,
    },
    /// The run was stopped on request (a signal) after an update, with a checkpoint there.
    #[error(
        "{dir}: stopped by {signal} after update {update}, with a checkpoint there; \
         `avn train --resume {dir}` continues it bit for bit"
    )]
    Stopped {
        /// The run folder.
        dir: PathBuf,
        /// Updates done.
        update: u64,
        /// The signal's name.
        signal: String,
    },
    /// An error with what was being done.
    #[error("{context}: {source}")]
    Context {
        /// What was being done.
        context: String,
        /// The error.
        source: Box<TrainError>,
    },
}

impl TrainError {
    /// The stop inside this error (through its contexts), when it is one.
    pub fn stopped(&self) -> Option<&TrainError> {
        match self {
            Self::Stopped { .. } => Some(self),
            Self::Context { source, .. } => source.stopped(),
            _ => None,
        }
    }
}

/// A `Result` with [`TrainError`].
pub type Result<T, E = TrainError> = std::result::Result<T, E>;

/// Adds what was being done to an error.
pub(crate) trait Context<T> {
    /// Wraps the error with `f()`.
    fn context_with(self, f: impl FnOnce() -> String) -> Result<T>;
}

impl<T, E: Into<TrainError>> Context<T> for std::result::Result<T, E> {
    fn context_with(self, f: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|e| TrainError::Context {
            context: f(),
            source: Box::new(e.into()),
        })
    }
}

/// An I/O error naming `path`.
pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> TrainError {
    let path = path.into();
    move |source| TrainError::Io { path, source }
}

/// A refused setting.
pub(crate) fn invalid(
    name: &'static str,
    value: impl ToString,
    reason: impl Into<String>,
) -> TrainError {
    TrainError::Invalid {
        name,
        value: value.to_string(),
        reason: reason.into(),
    }
}
