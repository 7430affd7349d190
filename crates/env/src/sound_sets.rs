//! Sound sets chosen by name, as configs and the command line name them.

use std::path::Path;

use avn_acoustics::sources::{Catalog, SoundBank, SoundSet, Split};
use avn_core::SampleRate;

use crate::{Error, Result};

/// The sounds of a named set at `rate`: `heard` (telephone only, SoundSpaces' heard setting),
/// `train`, `val`, `test` (the catalog's splits; test families never appear in train), or
/// `dir:PATH` (every WAV in a folder, resampled, e.g. real recordings as an unheard set).
///
/// # Errors
/// [`Error::InvalidConfig`] for an unknown name; [`SoundBank`] errors (naming the file) for
/// `dir:PATH`.
pub fn sound_set_by_name(name: &str, rate: SampleRate) -> Result<SoundSet> {
    Ok(match name {
        "heard" => Catalog.sound_set(&["telephone"], rate)?,
        "train" | "val" | "test" => Catalog.split_set(name.parse::<Split>()?, rate)?,
        other => match other.strip_prefix("dir:") {
            Some(dir) => SoundBank.load_dir(Path::new(dir), rate)?,
            None => {
                return Err(Error::InvalidConfig {
                    name: "sound set",
                    value: other.into(),
                    reason: "must be heard, train, val, test or dir:PATH",
                });
            }
        },
    })
}
