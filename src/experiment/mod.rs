//! Experiments: a grid of run configurations × seeds trained as resumable runs, extra
//! evaluations of each run's tested checkpoint, the comparison of run directories (a table
//! with intervals and the training curves in one picture), and linear probes of a run's audio
//! features. The CLI's `avn experiment` and
//! `avn compare` are thin callers.

mod compare;
mod gap;
mod grid;
mod linear_probe;
mod paired;
mod probe;
mod seed_t;
mod slurm;
mod spec;
mod status;

pub use compare::{
    CompareRow, RunResults, SeedSummary, build_warnings, compare_rows, draw_comparison,
    seed_summaries,
};
pub use gap::{GapStat, paired_gaps};
pub use grid::{GridOptions, GridPart, RunEvent, RunStatus, run_experiment};
pub use paired::{PairedDiff, check_same_episodes, paired_differences, two_way_bootstrap};
pub use probe::{ProbeReport, ProbeScore, ProbeSpec, probe_checkpoint};
pub use seed_t::{per_seed_means, seed_t_interval, t_975, verdict, wider};
pub use slurm::{SlurmJobs, SlurmPaths, SlurmSettings, write_slurm_jobs};
pub use spec::{CheckpointPick, Evaluation, ExperimentSpec};
pub use status::{RunState, RunStatusLine, grid_status};
