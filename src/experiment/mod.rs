//! Experiments: a grid of run configurations × seeds trained as resumable runs, extra
//! evaluations of each run's tested checkpoint, and the comparison of run directories (a table
//! with intervals and the training curves in one picture). The CLI's `avn experiment` and
//! `avn compare` are thin callers.

mod compare;
mod grid;
mod paired;
mod spec;

pub use compare::{
    CompareRow, RunResults, SeedSummary, compare_rows, draw_comparison, seed_summaries,
};
pub use grid::{RunEvent, RunStatus, run_experiment};
pub use paired::{PairedDiff, paired_differences, two_way_bootstrap};
pub use spec::{CheckpointPick, Evaluation, ExperimentSpec};
