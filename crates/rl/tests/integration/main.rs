//! avn-rl's integration tests (one binary: burn links once).
#![allow(clippy::unwrap_used)]

mod cue_env;
mod trainer;
