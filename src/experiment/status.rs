//! Where each run of an experiment's grid stands, read from the run folders alone (so that it
//! works on a cluster's shared file system, from any node): `avn experiment SPEC --status`.

use std::path::PathBuf;

use super::grid::finished;
use super::spec::ExperimentSpec;
use crate::train::{FolderLock, LAST_ERROR_FILE, Result, TrainError, checkpoints};

/// A run's state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunState {
    /// No run folder yet.
    NotStarted,
    /// A process holds the run's lock.
    Running {
        /// Who: `process <pid>`.
        holder: String,
    },
    /// All updates and the test are done.
    Finished,
    /// Not running and not finished: interrupted, stopped or failed.
    Unfinished {
        /// The last checkpoint's update (0: none yet).
        update: u64,
        /// The run's [`LAST_ERROR_FILE`] line, when it ended with one (a stop says so).
        last_error: Option<String>,
    },
}

/// One run of the grid and its state.
#[derive(Clone, Debug)]
pub struct RunStatusLine {
    /// Its index in the grid (`avn experiment --run N`).
    pub index: usize,
    /// Its folder.
    pub dir: PathBuf,
    /// Its length in updates.
    pub updates: u64,
    /// Where it stands.
    pub state: RunState,
}

/// The state of every run of `spec`, in grid order. Probing a run's lock takes it for an
/// instant (a run folder's `.avn.lock` is made if missing); nothing else is written.
///
/// # Errors
/// A configuration that cannot be read, an unreadable run folder.
pub fn grid_status(spec: &ExperimentSpec) -> Result<Vec<RunStatusLine>> {
    let mut out = Vec::new();
    for (index, (cfg, dir)) in spec.runs()?.into_iter().enumerate() {
        let state = if !dir.join("config.toml").exists() {
            RunState::NotStarted
        } else {
            match FolderLock::acquire(&dir) {
                Err(TrainError::Locked { holder, .. }) => RunState::Running { holder },
                Err(e) => return Err(e),
                Ok(lock) => {
                    let state = if finished(&cfg, &dir)? {
                        RunState::Finished
                    } else {
                        let update = checkpoints(&dir)?.first().map_or(0, |c| c.0);
                        let last_error = std::fs::read_to_string(dir.join(LAST_ERROR_FILE))
                            .ok()
                            .and_then(|t| t.lines().last().map(str::to_owned));
                        RunState::Unfinished { update, last_error }
                    };
                    drop(lock);
                    state
                }
            }
        };
        out.push(RunStatusLine {
            index,
            dir,
            updates: cfg.train.num_updates,
            state,
        });
    }
    Ok(out)
}

impl std::fmt::Display for RunStatusLine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let state = match &self.state {
            RunState::NotStarted => "not started".to_owned(),
            RunState::Running { holder } => format!("running ({holder})"),
            RunState::Finished => format!("finished ({} updates)", self.updates),
            RunState::Unfinished { update, last_error } => {
                let at = format!("at update {update} of {}", self.updates);
                match last_error {
                    Some(e) => format!("ended {at}: {e}"),
                    None => format!("interrupted {at} (no error recorded: killed?)"),
                }
            }
        };
        write!(f, "{:>3}  {}  {state}", self.index, self.dir.display())
    }
}
