//! What a Python user chooses when making an environment, checked before anything is built.

use avn_env::{Preset, SceneSet};

use crate::error::{BindingError, Result};

/// Which task the environment steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    /// SoundSpaces' AudioGoal task with its four primitive actions (AV-NAV's environment).
    AudioGoal,
    /// AV-WaN's waypoint task: 81 waypoints on a 9×9 action map, walked by the planner.
    Waypoint,
}

impl std::str::FromStr for TaskKind {
    type Err = BindingError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "audio-goal" => Ok(Self::AudioGoal),
            "waypoint" => Ok(Self::Waypoint),
            _ => Err(BindingError::invalid(
                "kind",
                s,
                "must be audio-goal or waypoint",
            )),
        }
    }
}

/// The most environments one vector environment may step (each holds its own scenes).
pub const MAX_ENVS: usize = 256;

/// The most episodes drawn per scene for an environment's episode pool.
pub const MAX_EPISODES_PER_SCENE: usize = 100_000;

/// The settings of one environment (a vector environment's sub-environments share them; only
/// their seeds differ).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvOptions {
    /// The task.
    pub kind: TaskKind,
    /// The world preset (home sizes, grid, sample rate).
    pub preset: Preset,
    /// The scene set the episodes are drawn on.
    pub scenes: SceneSet,
    /// The sound set the episodes play: `train`, `val`, `test`, `heard` or `dir:PATH`.
    pub sounds: String,
    /// A depth camera (AudioGoal: the observation's `depth`; the waypoint task always maps with
    /// one).
    pub depth: bool,
    /// The depth image's side, pixels (the avn cpu preset's 64; SoundSpaces' 128).
    pub depth_size: usize,
    /// AFSO's positive view (the same impulse response with a fresh source) in every
    /// observation.
    pub extra_view: bool,
    /// The goal relative to the agent (habitat's `PointGoalSensor`) in the AudioGoal
    /// observation: off in SoundSpaces' AudioGoal task, for point-goal ablations.
    pub pointgoal: bool,
    /// The episode's step limit (SoundSpaces: 500).
    pub max_steps: u32,
    /// Episodes drawn per scene for the environment's pool (cycled in a seeded shuffled order,
    /// as avn's training environments do).
    pub episodes_per_scene: usize,
    /// Impulse-response spectra an environment may cache over all its scenes, bytes.
    pub rir_cache_bytes: usize,
}

impl EnvOptions {
    /// Checks the values no constructor below checks.
    ///
    /// # Errors
    /// A depth size of 0 or above 1024, a step limit of 0, no episodes per scene or more than
    /// [`MAX_EPISODES_PER_SCENE`], a cache under 1 MiB.
    pub fn check(&self) -> Result<()> {
        if self.depth_size == 0 || self.depth_size > 1024 {
            return Err(BindingError::invalid(
                "depth_size",
                self.depth_size,
                "must be 1 to 1024 pixels",
            ));
        }
        if self.max_steps == 0 {
            return Err(BindingError::invalid(
                "max_steps",
                0,
                "must be at least 1 (SoundSpaces: 500)",
            ));
        }
        if self.episodes_per_scene == 0 || self.episodes_per_scene > MAX_EPISODES_PER_SCENE {
            return Err(BindingError::invalid(
                "episodes_per_scene",
                self.episodes_per_scene,
                "must be 1 to 100 000",
            ));
        }
        if self.rir_cache_bytes < 1 << 20 {
            return Err(BindingError::invalid(
                "rir_cache_mb",
                self.rir_cache_bytes >> 20,
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// `Ok` for 1 to [`MAX_ENVS`] environments.
///
/// # Errors
/// Any other count.
pub fn check_env_count(n: usize) -> Result<()> {
    if n == 0 || n > MAX_ENVS {
        return Err(BindingError::invalid("num_envs", n, "must be 1 to 256"));
    }
    Ok(())
}
