//! SoundSpaces' binaural impulse responses, read lazily from the WAV tree.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Mutex;

use avn_acoustics::{ChannelRule, read_wav};
use avn_core::{AudioBuffer, SampleRate};

use super::dataset::Layout;
use crate::scene::Scene;
use crate::sensors::{Listening, RirSource};
use crate::{Error, Result};

/// Reads `binaural_rirs/{dataset}/{scene}/{azimuth}/{receiver}_{source}.wav` on demand
/// (`docs/reference/soundspaces.md` §2.1): azimuth = the heading clockwise from north, receiver and
/// source = the nodes' SoundSpaces ids. Files are float32 stereo at the dataset's rate; as in
/// SoundSpaces, the header's rate is not checked.
///
/// Nothing is cached here: the [`crate::sensors::AudioSensor`] that asks keeps the responses'
/// spectra in its LRU cache, bounded in bytes. A file that exists but cannot be decoded (or is
/// empty) gives a silent response of one second, as SoundSpaces does, and is remembered so it
/// can be reported ([`RirSource::unreadable`]); a missing file is an error naming it.
#[derive(Debug)]
pub struct SoundSpacesRirs {
    layout: Layout,
    unreadable: Mutex<BTreeSet<PathBuf>>,
}

impl SoundSpacesRirs {
    /// Responses of `layout`'s dataset.
    pub fn new(layout: Layout) -> Self {
        Self {
            layout,
            unreadable: Mutex::new(BTreeSet::new()),
        }
    }

    /// The file of one response.
    pub fn path(&self, scene: &Scene, at: Listening) -> PathBuf {
        let Listening {
            source,
            receiver,
            heading,
        } = at;
        let g = scene.graph();
        self.layout.rir_path(
            scene.id(),
            heading.degrees() as u32,
            g.node(receiver).id,
            g.node(source).id,
        )
    }
}

impl RirSource for SoundSpacesRirs {
    fn rir(&self, scene: &Scene, at: Listening) -> Result<AudioBuffer> {
        let path = self.path(scene, at);
        let rate = self.sample_rate();
        match read_wav(&path, ChannelRule::Stereo) {
            Ok(rir) => Ok(AudioBuffer::new(rate, rir.into_channels())?),
            Err(avn_acoustics::Error::Io { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                Err(Error::DataFile {
                    path,
                    reason: "the binaural RIR file is missing (SoundSpaces' partial RIRs cover \
                             only pairs within one navigable region)"
                        .into(),
                })
            }
            Err(avn_acoustics::Error::Wav { .. } | avn_acoustics::Error::Empty { .. }) => {
                self.unreadable
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner)
                    .insert(path);
                let n = rate.0 as usize;
                Ok(AudioBuffer::new(rate, vec![vec![0.0; n], vec![0.0; n]])?)
            }
            Err(e) => Err(e.into()),
        }
    }

    fn sample_rate(&self) -> SampleRate {
        self.layout.dataset().sample_rate()
    }

    /// The files that could not be decoded so far (heard as silence), sorted.
    fn unreadable(&self) -> Vec<PathBuf> {
        self.unreadable
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .iter()
            .cloned()
            .collect()
    }
}
