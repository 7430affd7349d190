//! AV-WaN's memory (Chen et al., ICLR 2021, as SoundSpaces implements it;
//! `docs/reference/av_wan_and_afso.md` §1.2–1.4): an egocentric occupancy patch from depth, an allocentric
//! geometric map with rotated crops, the acoustic intensity map, dead-reckoned pose, and the
//! shortest-path planner over the mapped grid.
//!
//! # Conventions
//! Maps are row-major, `[row][col]`; in the allocentric frame row 0 is north and columns grow
//! east, cell (r, c) of an `n × n` map has index `r · n + c`. Egocentric patches and crops have
//! the agent facing up (row 0 is ahead), columns growing to its right. A map cell is
//! [`MapConfig::cell_m`] metres; grid points (graph nodes, waypoints, the acoustic map) lie every
//! [`MapConfig::stride`] cells, one navigation-grid step.

mod acoustic;
mod config;
mod ego;
mod geometric;
mod planner;
mod pose;

pub use acoustic::{AcousticMap, onset_intensity};
pub use config::MapConfig;
pub use ego::{EgoMap, ego_map};
pub use geometric::GeometricMap;
pub use planner::{Planner, PlannerStep};
pub use pose::MapPose;

use crate::scene::Heading;

/// The unit step of `heading` in map cells, `(Δrow, Δcol)`: north is −row, east is +col.
pub fn map_step(heading: Heading) -> (i32, i32) {
    let (dx, dy) = heading.step();
    (-dy, dx)
}

/// The map offset `(Δrow, Δcol)` of a point `forward` cells ahead of an agent facing `heading`
/// and `right` cells to its right.
pub fn ego_to_map(heading: Heading, forward: i32, right: i32) -> (i32, i32) {
    let (fr, fc) = map_step(heading);
    let (rr, rc) = map_step(heading.right());
    (forward * fr + right * rr, forward * fc + right * rc)
}
