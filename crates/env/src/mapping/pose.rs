//! The agent's pose on the maps, by dead reckoning.

use crate::scene::Heading;
use crate::task::Action;

use super::map_step;

/// Where the agent is on the internal map: a cell and a heading, dead-reckoned from the actions
/// as SoundSpaces' mapper does (exact on the grid: FORWARD moves one stride unless it collided,
/// turns are ±90°).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapPose {
    /// Row on the internal map (north is up).
    pub row: i32,
    /// Column on the internal map (east is right).
    pub col: i32,
    /// The heading (the same as the agent's: the allocentric frame is north-up).
    pub heading: Heading,
}

impl MapPose {
    /// The pose after `action` (FORWARD moves `stride` cells unless `collided`).
    pub fn after(self, action: Action, collided: bool, stride: usize) -> Self {
        match action {
            Action::Forward if !collided => {
                let (dr, dc) = map_step(self.heading);
                let s = stride as i32;
                Self {
                    row: self.row + dr * s,
                    col: self.col + dc * s,
                    ..self
                }
            }
            Action::Left => Self {
                heading: self.heading.left(),
                ..self
            },
            Action::Right => Self {
                heading: self.heading.right(),
                ..self
            },
            _ => self,
        }
    }
}
