//! The bindings' errors, and the Python exception each becomes.

use pyo3::PyErr;
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};

/// What can go wrong between Python and the simulator.
#[derive(Debug, thiserror::Error)]
pub enum BindingError {
    /// An argument out of its range (a Python `ValueError`).
    #[error("invalid {name} = {value}: {reason}")]
    Invalid {
        /// The argument.
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// What it must be.
        reason: &'static str,
    },
    /// Calls in the wrong order, such as a step before the first reset (a `RuntimeError`).
    #[error("{0}")]
    Order(&'static str),
    /// The simulator refused a setting or failed (a `FileNotFoundError` when a file or folder
    /// is missing, else a `ValueError`).
    #[error(transparent)]
    Env(#[from] avn_env::Error),
    /// The sound layer (a missing `dir:` folder is a `FileNotFoundError`).
    #[error(transparent)]
    Acoustics(#[from] avn_acoustics::Error),
    /// The AFSO source sampler's settings.
    #[error(transparent)]
    Augment(#[from] avn_augment::Error),
}

impl BindingError {
    /// An [`BindingError::Invalid`] naming `name` and its `value`.
    pub fn invalid(
        name: &'static str,
        value: impl std::fmt::Display,
        reason: &'static str,
    ) -> Self {
        Self::Invalid {
            name,
            value: value.to_string(),
            reason,
        }
    }

    /// Whether a missing file or folder is behind the error.
    fn is_not_found(&self) -> bool {
        let mut source: Option<&(dyn std::error::Error + 'static)> = Some(self);
        while let Some(e) = source {
            if let Some(io) = e.downcast_ref::<std::io::Error>() {
                return io.kind() == std::io::ErrorKind::NotFound;
            }
            source = e.source();
        }
        false
    }
}

/// `Result` with [`BindingError`].
pub type Result<T, E = BindingError> = std::result::Result<T, E>;

impl From<BindingError> for PyErr {
    fn from(e: BindingError) -> Self {
        let message = e.to_string();
        if e.is_not_found() {
            return PyFileNotFoundError::new_err(message);
        }
        match e {
            BindingError::Order(_) => PyRuntimeError::new_err(message),
            _ => PyValueError::new_err(message),
        }
    }
}
