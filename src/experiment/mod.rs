//! Experiments: a grid of run configurations × seeds trained as resumable runs, extra
//! evaluations of each run's tested checkpoint, the comparison of run directories (a table
//! with intervals and the training curves in one picture), and linear probes of a run's audio
//! features. The CLI's `avn experiment` and
//! `avn compare` are thin callers.

mod compare;
mod grid;
mod linear_probe;
mod paired;
mod probe;
mod spec;

pub use compare::{
    CompareRow, RunResults, SeedSummary, build_warnings, compare_rows, draw_comparison,
    seed_summaries,
};
pub use grid::{RunEvent, RunStatus, run_experiment};
pub use paired::{PairedDiff, paired_differences, two_way_bootstrap};
pub use probe::{ProbeReport, ProbeScore, ProbeSpec, probe_checkpoint};
pub use spec::{CheckpointPick, Evaluation, ExperimentSpec};
