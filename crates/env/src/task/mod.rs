//! The AudioGoal task: episodes and the task's transitions, reward and metrics.

mod audio_goal;
mod episode;

pub use audio_goal::{Action, AudioGoal, AudioGoalConfig, Transition};
pub use episode::{EpisodeSampling, EpisodeSpec};
