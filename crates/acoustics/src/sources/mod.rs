//! Source sounds: the procedural catalog, banks of real clips, sound identities and the
//! `SourceSampler` seam.

mod bank;
mod catalog;
mod dsp;
pub mod loudness;
mod sampler;
mod set;
mod sound_id;
mod synth;

pub use bank::{SoundBank, SoundSplits};
pub use catalog::{Catalog, CatalogEntry};
pub use loudness::{Loudness, loudness};
pub use sampler::{Source, SourceSampler};
pub use set::SoundSet;
pub use sound_id::{ClipRef, SoundId};

/// The split a sound belongs to, as in SoundSpaces' unheard-sound protocol.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Sounds agents train on (73 in the catalog).
    Train,
    /// Sounds for model selection (11).
    Val,
    /// Unheard sounds for the final test (18).
    Test,
}

impl Split {
    /// `"train"`, `"val"` or `"test"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Train => "train",
            Self::Val => "val",
            Self::Test => "test",
        }
    }
}

impl std::str::FromStr for Split {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "train" => Ok(Self::Train),
            "val" => Ok(Self::Val),
            "test" => Ok(Self::Test),
            _ => Err(crate::Error::config(
                "split",
                s,
                "must be train, val or test",
            )),
        }
    }
}
