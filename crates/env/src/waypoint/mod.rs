//! AV-WaN's waypoint environment (`docs/reference/av_wan_and_afso.md` §1.1): each action is a cell of an
//! egocentric 9×9 map around the agent, reached by the planner in up to 10 primitive steps.

mod action_map;
mod env;

pub use action_map::{ActionMap, WaypointTarget};
pub use env::{WaypointConfig, WaypointEnv, WaypointObservation, WaypointSnapshot, WaypointStats};
