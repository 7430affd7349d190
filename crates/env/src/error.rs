//! Errors of `avn-env`.

use std::path::PathBuf;

/// Errors of scenes, graphs and episodes.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scene has no navigable node.
    #[error("scene {scene:?} has no navigable node")]
    NoNavigableNode {
        /// The scene's id.
        scene: String,
    },
    /// A scene could not be generated with the asked parameters.
    #[error("scene seed {seed}: {reason}")]
    Generation {
        /// The seed.
        seed: u64,
        /// What failed.
        reason: &'static str,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A scene file is malformed.
    #[error("{}: {reason}", path.display())]
    SceneFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Something needs a scene's geometry, and the scene (read from data) has none.
    #[error(
        "scene {scene:?} has no floor plan (it was read from data without meshes), so {what} \
         is not available: use an audio-only (blind) agent"
    )]
    NoGeometry {
        /// The scene's id.
        scene: String,
        /// What needed it.
        what: &'static str,
    },
    /// A SoundSpaces data file is malformed or disagrees with another.
    #[error("{}: {reason}", path.display())]
    DataFile {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the offending value.
        reason: String,
    },
    /// A value is out of range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidConfig {
        /// The parameter.
        name: &'static str,
        /// The value, printed.
        value: String,
        /// What a valid value looks like.
        reason: &'static str,
    },
    /// An agent could not act (a learned policy whose inputs do not fit the observation, or
    /// whose action is not one of the task's); the agent's own error.
    #[error("the agent could not act: {0}")]
    Agent(Box<dyn std::error::Error + Send + Sync>),
    /// An error of the geometry layer.
    #[error(transparent)]
    Core(#[from] avn_core::Error),
    /// An error of the acoustics layer.
    #[error(transparent)]
    Acoustics(#[from] avn_acoustics::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
