//! Banks of real clips on disk (SoundSpaces' `sounds/1s_all/{name}.wav` layout) and split files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use avn_core::{AudioBuffer, SampleRate};

use super::SoundSet;
use crate::{ChannelRule, Error, Result, read_wav, resample};

/// Loads folders of WAV clips into [`SoundSet`]s.
///
/// Each `{name}.wav` becomes the sound `name`: read (any bit depth), averaged to mono when it
/// has several channels (as `librosa.load` does by default), resampled to the requested rate
/// (see [`crate::resample`]), and cut or zero-padded to exactly one second, the clip length
/// SoundSpaces assumes (`docs/reference/soundspaces.md` §2.3).
#[derive(Clone, Copy, Debug, Default)]
pub struct SoundBank;

impl SoundBank {
    /// Every `*.wav` in `dir`, sorted by name.
    ///
    /// # Errors
    /// [`Error::Io`] when the folder cannot be listed, [`Error::EmptySoundSet`] when it holds no
    /// WAV file, and any error of reading a clip, naming its file.
    pub fn load_dir(&self, dir: impl AsRef<Path>, sample_rate: SampleRate) -> Result<SoundSet> {
        let dir = dir.as_ref();
        let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
            path: dir.into(),
            source,
        })?;
        // Each clip keeps its file's own name (`Ring.WAV` is read as `Ring.WAV`, not `Ring.wav`);
        // a name that is not UTF-8 cannot be a sound's name, and is an error rather than a
        // file silently left out of the set.
        let mut files: Vec<(String, std::path::PathBuf)> = Vec::new();
        for e in entries {
            let p = e
                .map_err(|source| Error::Io {
                    path: dir.into(),
                    source,
                })?
                .path();
            if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("wav")) {
                continue;
            }
            let Some(stem) = p.file_stem().and_then(|s| s.to_str()) else {
                return Err(Error::Io {
                    path: p.clone(),
                    source: std::io::Error::other(
                        "the file name is not UTF-8, so it cannot name a sound; rename the file",
                    ),
                });
            };
            files.push((stem.to_owned(), p));
        }
        files.sort();
        if files.is_empty() {
            return Err(Error::EmptySoundSet);
        }
        let sounds = files
            .into_iter()
            .map(|(name, path)| Ok((name, load_clip(&path, sample_rate)?)))
            .collect::<Result<Vec<_>>>()?;
        SoundSet::new(sample_rate, sounds)
    }

    /// The clips `dir/{name}.wav` for each of `names`, in that order.
    ///
    /// # Errors
    /// [`Error::Io`] naming the missing file, and any error of reading a clip.
    pub fn load_names<S: AsRef<str>>(
        &self,
        dir: impl AsRef<Path>,
        names: &[S],
        sample_rate: SampleRate,
    ) -> Result<SoundSet> {
        let dir = dir.as_ref();
        let sounds = names
            .iter()
            .map(|name| {
                let path = dir.join(format!("{}.wav", name.as_ref()));
                Ok((name.as_ref().to_owned(), load_clip(&path, sample_rate)?))
            })
            .collect::<Result<Vec<_>>>()?;
        SoundSet::new(sample_rate, sounds)
    }
}

fn load_clip(path: &Path, sample_rate: SampleRate) -> Result<Vec<f32>> {
    let audio = read_wav(path, ChannelRule::Any)?;
    let n = audio.n_frames();
    let inv = 1.0 / audio.n_channels() as f32;
    let mono: Vec<f32> = (0..n)
        .map(|i| audio.channels().iter().map(|c| c[i]).sum::<f32>() * inv)
        .collect();
    let mono = AudioBuffer::mono(audio.sample_rate(), mono)?;
    let mut x = resample(&mono, sample_rate)?.into_channels().swap_remove(0);
    x.resize(sample_rate.0 as usize, 0.0);
    Ok(x)
}

/// A split file: JSON mapping a split name to a list of sound names,
/// e.g. `{"train": ["telephone", …], "val": […], "test": […]}`.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(transparent)]
pub struct SoundSplits {
    splits: BTreeMap<String, Vec<String>>,
    #[serde(skip)]
    path: PathBuf,
}

impl SoundSplits {
    /// Reads a split file.
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Json`] naming the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.into(),
            source,
        })?;
        let splits = serde_json::from_str(&text).map_err(|source| Error::Json {
            path: path.into(),
            source,
        })?;
        Ok(Self {
            splits,
            path: path.into(),
        })
    }

    /// The split names, sorted.
    pub fn split_names(&self) -> Vec<&str> {
        self.splits.keys().map(String::as_str).collect()
    }

    /// The sound names of `split`.
    ///
    /// # Errors
    /// [`Error::UnknownSplit`] naming the split and the file.
    pub fn get(&self, split: &str) -> Result<&[String]> {
        self.splits
            .get(split)
            .map(Vec::as_slice)
            .ok_or_else(|| Error::UnknownSplit {
                split: split.into(),
                path: self.path.clone(),
            })
    }
}
