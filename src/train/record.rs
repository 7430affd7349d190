//! The record of an evaluation, as a run directory keeps it (`test.json`, an experiment's
//! `eval-<name>.json`): means with intervals, and every episode's metrics.

use std::path::Path;

use avn_env::EpisodeMetrics;
use avn_env::metrics::Aggregate;
use avn_env::task::EpisodeSpec;

use super::error::{Context, Result, io};

/// An evaluation of a run's checkpoint, as written to the run directory (`test.json`, and an
/// experiment's `eval-<name>.json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvalRecord {
    /// The checkpoint's file name in the run directory.
    pub checkpoint: Option<String>,
    /// The scene set.
    pub scenes: String,
    /// The sound set.
    pub sounds: String,
    /// Means with 95 % bootstrap intervals.
    pub results: Aggregate,
    /// The binary that made the record; `None` in records written before this field existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub build: Option<BuildInfo>,
    /// The evaluation's seed (the episode set's draw); `None` in older records.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Which episode each entry of `episodes` is, in the same order; empty in older records
    /// (which pair by position only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub episode_ids: Vec<EpisodeId>,
    /// Every episode's metrics, in the episode set's order (the same order for every agent
    /// evaluated on the same set and seed, so that two records pair episode by episode); empty
    /// in records written before this field existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub episodes: Vec<EpisodeMetrics>,
}

/// One evaluation episode: `(scene, start node, start heading in degrees, goal node, sound)`.
/// Two records pair episode by episode only where their ids are equal; a heard and an unheard
/// evaluation of one experiment share all but the sound ([`EpisodeId::same_place`]).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeId(pub String, pub u32, pub u32, pub u32, pub String);

impl EpisodeId {
    /// The id of an episode.
    pub fn of(e: &EpisodeSpec) -> Self {
        Self(
            e.scene_id.clone(),
            e.start.0,
            e.heading.degrees() as u32,
            e.goal.0,
            e.sound.clone(),
        )
    }

    /// The same scene, start, heading and goal (the sound may differ).
    pub fn same_place(&self, other: &Self) -> bool {
        (&self.0, self.1, self.2, self.3) == (&other.0, other.1, other.2, other.3)
    }
}

/// Which binary made a record: the commit it was built from and the SIMD level its kernels ran
/// at. Training gives the same bits on every machine at one level, so two runs with the same
/// build, config and seed are the same run.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BuildInfo {
    /// The commit (12 hex digits; `+dirty` when the tree differed from it, `unknown` outside a
    /// git checkout).
    pub commit: String,
    /// The SIMD level (`scalar`, `v3`, `v4`, `native`), as `AVN_SIMD` names it.
    pub simd: String,
}

impl BuildInfo {
    /// This binary, at this process's level.
    pub fn current() -> Self {
        Self {
            commit: env!("AVN_COMMIT").to_owned(),
            simd: avn_core::simd::simd_level().as_str().to_owned(),
        }
    }
}

impl EvalRecord {
    /// The record of evaluating `checkpoint` on `scenes` × `sounds`.
    pub fn new(checkpoint: &Path, scenes: &str, sounds: &str, results: Aggregate) -> Self {
        Self {
            checkpoint: checkpoint
                .file_name()
                .map(|n| n.to_string_lossy().into_owned()),
            scenes: scenes.to_owned(),
            sounds: sounds.to_owned(),
            results,
            build: Some(BuildInfo::current()),
            seed: None,
            episode_ids: Vec::new(),
            episodes: Vec::new(),
        }
    }

    /// The same record holding every episode's metrics.
    #[must_use]
    pub fn with_episodes(mut self, episodes: Vec<EpisodeMetrics>) -> Self {
        self.episodes = episodes;
        self
    }

    /// Reads a record.
    ///
    /// # Errors
    /// An unreadable or malformed file, naming it.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(io(path))?;
        serde_json::from_str(&text).context_with(|| format!("reading {}", path.display()))
    }

    /// The same record naming its episode set: the evaluation's seed and each episode's id, in
    /// the order of `episodes`.
    #[must_use]
    pub fn with_episode_set(mut self, seed: u64, ids: Vec<EpisodeId>) -> Self {
        self.seed = Some(seed);
        self.episode_ids = ids;
        self
    }

    /// Writes the record atomically: indented, except that each episode takes one line.
    ///
    /// # Errors
    /// A file error.
    pub fn write(&self, path: &Path) -> Result<()> {
        let head = Self {
            episodes: Vec::new(),
            episode_ids: Vec::new(),
            ..self.clone()
        };
        let mut text = serde_json::to_string_pretty(&head)?;
        // Each list after the head, one entry a line: drop the closing brace (and the newline
        // before it), append the list, close again.
        fn append<T: serde::Serialize>(text: &mut String, key: &str, items: &[T]) -> Result<()> {
            if items.is_empty() {
                return Ok(());
            }
            let body_end = text.trim_end().trim_end_matches('}').trim_end().len();
            text.truncate(body_end);
            text.push_str(&format!(",\n  \"{key}\": [\n"));
            let lines = items
                .iter()
                .map(|e| Ok(format!("    {}", serde_json::to_string(e)?)))
                .collect::<Result<Vec<_>>>()?;
            text.push_str(&lines.join(",\n"));
            text.push_str("\n  ]\n}");
            Ok(())
        }
        append(&mut text, "episode_ids", &self.episode_ids)?;
        append(&mut text, "episodes", &self.episodes)?;
        text.push('\n');
        avn_rl::write_atomic(path, text.as_bytes())?;
        Ok(())
    }
}
