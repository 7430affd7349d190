//! Errors of model construction and of a model's inputs.

/// What can go wrong when building a model from its configuration or handing it a batch.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration value out of range.
    #[error("invalid model config: {name} = {value}: {reason}")]
    InvalidConfig {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A batch of observations that does not hold what the network reads (see
    /// [`crate::Policy::take_inputs`]): an input it reads is missing, or one it has no encoder
    /// for is present.
    #[error("observation batch for {network}: {input} {reason}")]
    Inputs {
        /// The network.
        network: &'static str,
        /// The input.
        input: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
}

/// A `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
