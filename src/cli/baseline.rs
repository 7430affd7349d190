//! The agents without learning, by the names `avn eval --agent` and `avn render-episode
//! --agent` take.

use avn::env::agents::{NavAgent, OracleAgent, RandomAgent};
use avn::env::listening::DirectionFollower;

/// An agent without learning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Baseline {
    /// Uniformly random actions, STOP included (seeded).
    Random,
    /// A shortest path on the graph: it knows the goal (the upper bound).
    Oracle,
    /// Turns toward the louder ear, walks, stops where the level stops rising (it listens).
    DirectionFollower,
}

impl Baseline {
    /// The agent, its draws seeded by `seed` where it has any.
    pub(crate) fn agent(self, seed: u64) -> Box<dyn NavAgent> {
        match self {
            Self::Random => Box::new(RandomAgent::new(seed)),
            Self::Oracle => Box::new(OracleAgent::default()),
            Self::DirectionFollower => Box::new(DirectionFollower::default()),
        }
    }

    /// The name on the command line (and in reports).
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::Oracle => "oracle",
            Self::DirectionFollower => "direction-follower",
        }
    }
}
