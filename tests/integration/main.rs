//! Cross-crate tests of the avn facade: the command-line tool and the repository's tidiness.

// Test code: a failed unwrap is a failed test, with its message.
#![allow(clippy::unwrap_used)]

mod afso;
mod av_wan;
mod cli;
mod cluster;
mod configs;
#[cfg(feature = "fault-injection")]
mod crash;
mod data_parallel;
mod goldens;
mod kernels;
mod pretrained;
mod probe;
mod report;
mod resume;
mod run_folder;
mod soundspaces;
mod tidy;
mod toy_agent;
mod train;
mod video;
#[cfg(feature = "wgpu")]
mod wgpu;
