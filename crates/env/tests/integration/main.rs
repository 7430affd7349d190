//! Integration tests of `avn-env`: hand-made scenes, the generator, metrics.

// Test code: a failed unwrap is a failed test, with its message.
#![allow(clippy::unwrap_used)]

mod audio_env;
mod fuzz_regressions;
mod mapping;
mod metrics_tables;
mod nav_graph;
mod scenes;
mod soundspaces;
mod task;
mod waypoint;
