//! Which SoundSpaces dataset, and where its files lie under the data root.

use std::path::{Path, PathBuf};

use avn_core::SampleRate;

use crate::scene::Preset;
use crate::{Error, Result};

/// One of the two SoundSpaces 1.0 datasets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dataset {
    /// Matterport3D: 1 m grid, 16 kHz impulse responses.
    Mp3d,
    /// Replica: 0.5 m grid, 44.1 kHz impulse responses.
    Replica,
}

impl Dataset {
    /// The folder name, `mp3d` or `replica`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Mp3d => "mp3d",
            Self::Replica => "replica",
        }
    }

    /// The height `points.txt` adds above the floor, metres (`load_metadata`: 1.5 for MP3D,
    /// 1.5528907 for Replica; `docs/reference/soundspaces.md` §1.3).
    pub fn points_height_m(self) -> f64 {
        match self {
            Self::Mp3d => 1.5,
            Self::Replica => 1.552_890_7,
        }
    }

    /// The world preset with the dataset's grid and audio rate.
    pub fn preset(self) -> Preset {
        match self {
            Self::Mp3d => Preset::MpLike,
            Self::Replica => Preset::ReplicaLike,
        }
    }

    /// The grid spacing and forward step, metres.
    pub fn grid_m(self) -> f64 {
        self.preset().params().grid_m
    }

    /// The impulse responses' sample rate (`AUDIO.RIR_SAMPLING_RATE`).
    pub fn sample_rate(self) -> SampleRate {
        self.preset().params().sample_rate
    }

    /// The longest 3-D distance at which the metadata scripts join two points, metres
    /// ((0.1, 1.01) m for MP3D, (0.1, 0.51) m for Replica); used only when edges are rebuilt.
    pub fn edge_max_m(self) -> f64 {
        self.grid_m() + 0.01
    }
}

impl std::str::FromStr for Dataset {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "mp3d" => Ok(Self::Mp3d),
            "replica" => Ok(Self::Replica),
            _ => Err(Error::InvalidConfig {
                name: "dataset",
                value: s.into(),
                reason: "must be mp3d or replica",
            }),
        }
    }
}

impl std::fmt::Display for Dataset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The paths of one dataset under a SoundSpaces data root (SoundSpaces' `data/` folder).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    root: PathBuf,
    dataset: Dataset,
}

impl Layout {
    /// The layout of `dataset` under `root`.
    ///
    /// # Errors
    /// [`Error::Io`] when `root` is not a readable folder.
    pub fn new(root: impl Into<PathBuf>, dataset: Dataset) -> Result<Self> {
        let root = root.into();
        std::fs::read_dir(&root).map_err(|source| Error::Io {
            path: root.clone(),
            source,
        })?;
        Ok(Self { root, dataset })
    }

    /// The data root.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The dataset.
    pub fn dataset(&self) -> Dataset {
        self.dataset
    }

    /// `ROOT/metadata/{dataset}/{scene}`.
    pub fn metadata_dir(&self, scene: &str) -> PathBuf {
        self.root
            .join("metadata")
            .join(self.dataset.as_str())
            .join(scene)
    }

    /// `ROOT/binaural_rirs/{dataset}/{scene}/{azimuth}/{receiver}_{source}.wav`.
    pub fn rir_path(&self, scene: &str, azimuth: u32, receiver: u32, source: u32) -> PathBuf {
        self.root
            .join("binaural_rirs")
            .join(self.dataset.as_str())
            .join(scene)
            .join(azimuth.to_string())
            .join(format!("{receiver}_{source}.wav"))
    }

    /// `ROOT/datasets/audionav/{dataset}/v1`: one folder per split.
    pub fn splits_dir(&self) -> PathBuf {
        self.root
            .join("datasets")
            .join("audionav")
            .join(self.dataset.as_str())
            .join("v1")
    }

    /// `…/v1/{split}/{split}.json.gz`.
    pub fn split_file(&self, split: &str) -> PathBuf {
        self.splits_dir()
            .join(split)
            .join(format!("{split}.json.gz"))
    }

    /// `…/v1/{split}/content`: one `{scene}.json.gz` per scene of the split.
    pub fn content_dir(&self, split: &str) -> PathBuf {
        self.splits_dir().join(split).join("content")
    }

    /// `ROOT/sounds/1s_all`.
    pub fn sounds_dir(&self) -> PathBuf {
        self.root.join("sounds").join("1s_all")
    }

    /// The splits present: folders of [`Layout::splits_dir`] that hold their split file, sorted.
    ///
    /// # Errors
    /// [`Error::Io`] when the folder cannot be listed.
    pub fn splits(&self) -> Result<Vec<String>> {
        let dir = self.splits_dir();
        let mut out: Vec<String> = list_dir(&dir)?
            .into_iter()
            .filter(|name| self.split_file(name).is_file())
            .collect();
        out.sort();
        Ok(out)
    }

    /// Folders of [`Layout::splits_dir`] without their split file (`{split}/{split}.json.gz`),
    /// sorted: a split that is not one, which [`Layout::splits`] leaves out.
    ///
    /// # Errors
    /// [`Error::Io`] when the folder cannot be listed.
    pub fn split_folders_without_file(&self) -> Result<Vec<String>> {
        let dir = self.splits_dir();
        let mut out: Vec<String> = list_dir(&dir)?
            .into_iter()
            .filter(|name| dir.join(name).is_dir() && !self.split_file(name).is_file())
            .collect();
        out.sort();
        Ok(out)
    }

    /// The scenes with metadata: folders of `ROOT/metadata/{dataset}`, sorted.
    ///
    /// # Errors
    /// [`Error::Io`] when the folder cannot be listed.
    pub fn scenes(&self) -> Result<Vec<String>> {
        let dir = self.root.join("metadata").join(self.dataset.as_str());
        let mut out: Vec<String> = list_dir(&dir)?
            .into_iter()
            .filter(|name| dir.join(name).is_dir())
            .collect();
        out.sort();
        Ok(out)
    }
}

/// The entry names of a folder (those that are valid UTF-8).
pub(super) fn list_dir(dir: &Path) -> Result<Vec<String>> {
    let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
        path: dir.into(),
        source,
    })?;
    Ok(entries
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().to_str().map(str::to_owned))
        .collect())
}
