//! The 9×9 waypoint action map: index ↔ (row, col) ↔ offset from the agent.

use crate::scene::Heading;
use crate::{Error, Result};

/// An egocentric `size × size` action map (size odd; 9 in AV-WaN): index `row · size + col`,
/// row 0 ahead of the agent, columns to its right; the centre cell means STOP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActionMap {
    size: usize,
}

/// Where a waypoint action leads, in grid steps from the agent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WaypointTarget {
    /// Steps ahead (negative: behind).
    pub forward: i32,
    /// Steps to the right (negative: left).
    pub right: i32,
}

impl ActionMap {
    /// A map of side `size`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for an even size or one below 3.
    pub fn new(size: usize) -> Result<Self> {
        if size < 3 || size.is_multiple_of(2) {
            return Err(Error::InvalidConfig {
                name: "action map size",
                value: size.to_string(),
                reason: "must be odd and at least 3 (the centre cell is STOP)",
            });
        }
        Ok(Self { size })
    }

    /// The side.
    pub fn size(&self) -> usize {
        self.size
    }

    /// The number of actions, `size²`.
    pub fn len(&self) -> usize {
        self.size * self.size
    }

    /// Never empty.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The STOP action: the centre cell.
    pub fn stop(&self) -> usize {
        self.len() / 2
    }

    /// `(row, col)` of an action.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for an index out of range.
    pub fn cell(&self, index: usize) -> Result<(usize, usize)> {
        if index >= self.len() {
            return Err(Error::InvalidConfig {
                name: "waypoint action",
                value: index.to_string(),
                reason: "must be below the action map's size² (81 for 9×9)",
            });
        }
        Ok((index / self.size, index % self.size))
    }

    /// The action of `(row, col)`.
    pub fn index(&self, row: usize, col: usize) -> usize {
        row * self.size + col
    }

    /// The offset an action asks for, in grid steps.
    ///
    /// # Errors
    /// As [`ActionMap::cell`].
    pub fn target(&self, index: usize) -> Result<WaypointTarget> {
        let (row, col) = self.cell(index)?;
        let c = (self.size / 2) as i32;
        Ok(WaypointTarget {
            forward: c - row as i32,
            right: col as i32 - c,
        })
    }

    /// The world offset `(east, north)` in metres of an action for an agent facing `heading` on
    /// a grid of `grid_m`.
    ///
    /// # Errors
    /// As [`ActionMap::cell`].
    pub fn world_offset_m(
        &self,
        index: usize,
        heading: Heading,
        grid_m: f64,
    ) -> Result<(f64, f64)> {
        let t = self.target(index)?;
        let (fx, fy) = heading.step();
        let (rx, ry) = heading.right().step();
        Ok((
            f64::from(t.forward * fx + t.right * rx) * grid_m,
            f64::from(t.forward * fy + t.right * ry) * grid_m,
        ))
    }
}
