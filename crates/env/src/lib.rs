#![doc = include_str!("../README.md")]

pub mod agents;
mod env;
mod error;
pub mod listening;
pub mod mapping;
pub mod metrics;
mod multi_scene;
pub mod scene;
pub mod sensors;
mod sound_sets;
pub mod soundspaces;
pub mod task;
mod vec_env;
pub mod waypoint;

pub use env::{
    AudioGoalEnv, AudioGoalSnapshot, Environment, Observation, Resumable, SamplerHooks, Step,
};
pub use error::{Error, Result};
pub use metrics::{Aggregate, EpisodeMetrics, MeanCi, WaypointCounts};
pub use multi_scene::{MultiSceneEnv, MultiSceneSnapshot, SceneEnvironment};
pub use scene::{EdgeReport, Heading, NavGraph, NodeHandle, Preset, Scene, SceneSet};
pub use sound_sets::sound_set_by_name;
pub use task::{Action, AudioGoal, AudioGoalConfig, EpisodeSampling, EpisodeSpec, Transition};
pub use vec_env::{EpisodeIter, EpisodeIterState, VecEnv, VecEnvSlot};
