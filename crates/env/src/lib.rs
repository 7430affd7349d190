#![doc = include_str!("../README.md")]

mod error;
pub mod metrics;
pub mod scene;
pub mod task;

pub use error::{Error, Result};
pub use metrics::{Aggregate, EpisodeMetrics, MeanCi};
pub use scene::{Heading, NavGraph, NodeHandle, Preset, Scene, SceneSet};
pub use task::{Action, AudioGoal, AudioGoalConfig, EpisodeSampling, EpisodeSpec, Transition};
