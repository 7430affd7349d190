//! What an agent says of its own steps when an episode is recorded ([`crate::train::trace`]):
//! where its observation was heard, a caption and target for each action, and its map.

use avn_env::sensors::Listening;
use avn_env::waypoint::WaypointObservation;
use avn_env::{Action, Observation};

/// An observation that says where it was heard: the agent's pose and the source's node.
pub trait Heard {
    /// The (source, receiver, heading) the observation's audio was rendered for.
    fn listening(&self) -> Listening;
}

impl Heard for Observation {
    fn listening(&self) -> Listening {
        self.audio_key.at
    }
}

impl Heard for WaypointObservation {
    fn listening(&self) -> Listening {
        self.audio_key.at
    }
}

/// An agent's allocentric occupancy map at one moment, in plan coordinates (metres).
#[derive(Clone, Debug, Default)]
pub struct OccupancyCells {
    /// Centres of its obstacle cells.
    pub obstacles: Vec<(f64, f64)>,
    /// Centres of its explored cells that are not obstacles.
    pub explored: Vec<(f64, f64)>,
    /// The cell side.
    pub cell_m: f64,
}

/// What an agent says of one of its actions ([`super::RunAgent::note_step`]).
#[derive(Clone, Debug, Default)]
pub struct StepNote {
    /// The action, for a caption (`FORWARD`, `waypoint (+1.0, −2.0) m`).
    pub action: String,
    /// The plan position (metres) the action aims at, for an agent that acts by waypoints.
    pub waypoint: Option<(f64, f64)>,
}

impl StepNote {
    /// The note of primitive action `index` (`STOP`, `FORWARD`, `LEFT`, `RIGHT`).
    pub fn primitive(index: usize) -> Self {
        let action = match Action::from_index(index) {
            Ok(Action::Stop) => "STOP".to_owned(),
            Ok(Action::Forward) => "FORWARD".to_owned(),
            Ok(Action::Left) => "LEFT".to_owned(),
            Ok(Action::Right) => "RIGHT".to_owned(),
            Err(_) => format!("action {index}"),
        };
        Self {
            action,
            waypoint: None,
        }
    }
}
