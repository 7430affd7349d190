//! The AudioGoal task: episodes and the task's transitions, reward and metrics.

mod agents;
mod audio_goal;
mod episode;
mod episode_file;

pub use agents::{AgentView, NavAgent, OracleAgent, RandomAgent, evaluate, run_episode};
pub use audio_goal::{Action, AudioGoal, AudioGoalConfig, Transition};
pub use episode::{EpisodeSampling, EpisodeSpec};
pub use episode_file::{read_episodes, write_episodes};
