//! The experiment file (TOML): which configurations, which seeds, which extra evaluations.

use std::path::{Path, PathBuf};

use super::slurm::SlurmSettings;
use crate::train::{ConfigError, Result, RunConfig};

/// An experiment: every configuration of `configs` trained with every seed of `seeds`, each
/// into `out/<config name>-seed<S>`. Paths are relative to the working directory (the
/// repository root for the shipped files).
///
/// ```toml
/// out = "runs/afso_pilot"
/// configs = ["configs/av_nav_unheard_cpu.toml", "configs/av_nav_afso_cpu.toml"]
/// seeds = [0]
///
/// [[evaluations]]
/// name = "heard"
/// scenes = "test"
/// sounds = "train"
/// episodes = 200
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// The folder of the runs (default `runs/<experiment file name>`).
    #[serde(default)]
    pub out: Option<PathBuf>,
    /// The run configurations.
    pub configs: Vec<PathBuf>,
    /// The seeds (each overrides `train.seed`).
    pub seeds: Vec<u64>,
    /// Overrides every configuration's `train.num_updates`, when set.
    #[serde(default)]
    pub updates: Option<u64>,
    /// Evaluations of each run's tested checkpoint beyond the run's own test.
    #[serde(default)]
    pub evaluations: Vec<Evaluation>,
    /// What each task asks a Slurm cluster for (`avn experiment --slurm`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm: Option<SlurmSettings>,
}

/// One extra evaluation, written as `eval-<name>.json` in each run directory.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evaluation {
    /// The label (a file-name part: letters, digits, `-`, `_`).
    pub name: String,
    /// The scene set.
    pub scenes: String,
    /// The sound set.
    pub sounds: String,
    /// Episodes.
    pub episodes: usize,
    /// The episodes' seed (0).
    #[serde(default)]
    pub seed: u64,
    /// Which checkpoint: `best` (best validation SPL, the run's own test's; the default) or
    /// `last` (the newest `ckpt-<update>`, the one to compare arms at equal frames).
    #[serde(default)]
    pub checkpoint: CheckpointPick,
}

/// Which checkpoint of a run an evaluation uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CheckpointPick {
    /// `best.avnckpt` (best validation SPL), or the newest checkpoint when there is none.
    #[default]
    Best,
    /// The newest `ckpt-<update>.avnckpt`: every run of a grid at its last update.
    Last,
}

impl ExperimentSpec {
    /// Reads and checks an experiment file.
    ///
    /// # Errors
    /// An unreadable or malformed file, an empty grid, a bad evaluation name, two configs with
    /// one name.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Reads and checks an experiment from its TOML `text`; `path` names it in errors and
    /// gives the default `out` (`runs/<file name>`).
    ///
    /// # Errors
    /// As [`ExperimentSpec::from_file`], but for reading the file.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        let mut spec: Self = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let bad = |message: String| ConfigError::Parse {
            path: path.display().to_string(),
            message,
        };
        if spec.configs.is_empty() || spec.seeds.is_empty() {
            return Err(bad("an experiment needs at least one config and one seed".into()).into());
        }
        let mut seeds = spec.seeds.clone();
        seeds.sort_unstable();
        if let Some(w) = seeds.windows(2).find(|w| w[0] == w[1]) {
            return Err(bad(format!(
                "seed {} is listed twice: each seed is one run, and a repeated one would count \
                 one run as two in the statistics",
                w[0]
            ))
            .into());
        }
        let mut names: Vec<String> = spec.configs.iter().map(|c| config_name(c)).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(bad(format!("two configs are named {:?}; rename one", w[0])).into());
        }
        for e in &spec.evaluations {
            let ok = !e.name.is_empty()
                && e.name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
            if !ok || e.name == "test" {
                return Err(bad(format!(
                    "evaluation name {:?}: use letters, digits, '-' or '_' (and not \"test\", \
                     the run's own test)",
                    e.name
                ))
                .into());
            }
            if e.episodes == 0 {
                return Err(bad(format!(
                    "evaluation {:?}: episodes must be at least 1",
                    e.name
                ))
                .into());
            }
        }
        if spec.out.is_none() {
            spec.out = Some(Path::new("runs").join(config_name(path)));
        }
        Ok(spec)
    }

    /// The runs: (configuration with seed and updates applied, run directory), seeds outer,
    /// configs inner, so that an experiment stopped part-way holds every arm of its first seeds
    /// (complete pairs) rather than every seed of its first arm.
    ///
    /// # Errors
    /// A configuration file that cannot be read.
    pub fn runs(&self) -> Result<Vec<(RunConfig, PathBuf)>> {
        let out = self.out.clone().unwrap_or_else(|| PathBuf::from("runs"));
        let bases = self
            .configs
            .iter()
            .map(|path| Ok((RunConfig::from_file(path)?, config_name(path))))
            .collect::<Result<Vec<_>>>()?;
        let mut runs = Vec::new();
        for &seed in &self.seeds {
            for (base, name) in &bases {
                let mut cfg = base.clone();
                cfg.train.seed = seed;
                if let Some(u) = self.updates {
                    cfg.train.num_updates = u;
                }
                runs.push((cfg, out.join(format!("{name}-seed{seed}"))));
            }
        }
        Ok(runs)
    }
}

/// A file's name without its extension.
fn config_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into())
}
