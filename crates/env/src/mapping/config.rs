//! Sizes and resolutions of AV-WaN's maps.

use crate::{Error, Result};

/// Sizes and resolutions of the maps, SoundSpaces' AV-WaN values by preset
/// (`docs/reference/av_wan_and_afso.md` §1.3–1.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapConfig {
    /// Side of a geometric-map cell, metres (0.1 in SoundSpaces).
    pub cell_m: f64,
    /// Navigation grid and action-map step, metres (1.0 MP3D, 0.5 Replica).
    pub grid_m: f64,
    /// Side of the egocentric patch made from one depth image, cells (31: 3.1 m ahead).
    pub ego_size: usize,
    /// Points from this height above the floor up to `obstacle_max_m` are obstacles, metres (0.5).
    pub obstacle_min_m: f64,
    /// Points below this height are explored; from `obstacle_min_m` up to it, obstacles (2.0).
    pub obstacle_max_m: f64,
    /// Side of the internal allocentric map, cells (1200 MP3D, 500 Replica).
    pub internal_size: usize,
    /// Side of the egocentric geometric crop the policy sees, cells (400 MP3D, 200 Replica).
    pub crop_size: usize,
    /// Side of the egocentric acoustic crop the policy sees, grid steps (20).
    pub acoustic_crop: usize,
    /// Side of the waypoint action map, grid steps (9: 81 actions).
    pub action_size: usize,
}

impl MapConfig {
    /// SoundSpaces' MP3D values: 0.1 m cells, 1 m grid, 1200² internal, 400² crop.
    pub fn mp3d() -> Self {
        Self {
            cell_m: 0.1,
            grid_m: 1.0,
            ego_size: 31,
            obstacle_min_m: 0.5,
            obstacle_max_m: 2.0,
            internal_size: 1200,
            crop_size: 400,
            acoustic_crop: 20,
            action_size: 9,
        }
    }

    /// SoundSpaces' Replica values: 0.1 m cells, 0.5 m grid, 500² internal, 200² crop.
    pub fn replica() -> Self {
        Self {
            grid_m: 0.5,
            internal_size: 500,
            crop_size: 200,
            ..Self::mp3d()
        }
    }

    /// A laptop-sized map for the 1 m grid: 0.2 m cells, a 15-cell (3 m) patch, 300² internal
    /// (60 m) and a 100² crop (20 m).
    pub fn cpu() -> Self {
        Self {
            cell_m: 0.2,
            ego_size: 15,
            internal_size: 300,
            crop_size: 100,
            ..Self::mp3d()
        }
    }

    /// Map cells per grid step.
    pub fn stride(&self) -> usize {
        (self.grid_m / self.cell_m).round() as usize
    }

    /// Side of the acoustic map and of the planner's grid, grid steps.
    pub fn grid_cells(&self) -> usize {
        self.internal_size / self.stride()
    }

    /// The map cell where an episode starts: the centre, on a grid point.
    pub fn origin(&self) -> (i32, i32) {
        let s = self.stride();
        let c = (self.internal_size / 2 / s * s) as i32;
        (c, c)
    }

    /// Checks the numbers fit together.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first value that does not: a grid that is not a whole
    /// number of cells, crops larger than the internal map, thresholds out of order (the action
    /// map's size is checked by [`crate::waypoint::ActionMap::new`]).
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value: String, reason| {
            Err(Error::InvalidConfig {
                name,
                value,
                reason,
            })
        };
        if !(self.cell_m > 0.0 && self.grid_m >= self.cell_m) {
            return bad(
                "map cell_m",
                self.cell_m.to_string(),
                "must be positive and at most grid_m",
            );
        }
        if ((self.grid_m / self.cell_m) - self.stride() as f64).abs() > 1e-6 {
            return bad(
                "map grid_m",
                self.grid_m.to_string(),
                "must be a whole number of map cells",
            );
        }
        if self.ego_size == 0 || self.crop_size == 0 || self.acoustic_crop == 0 {
            return bad("map sizes", "0".into(), "must be positive");
        }
        if self.crop_size > self.internal_size || self.acoustic_crop > self.grid_cells() {
            return bad(
                "map crop size",
                self.crop_size.to_string(),
                "must fit in the internal map",
            );
        }
        if self.obstacle_min_m.partial_cmp(&self.obstacle_max_m) != Some(std::cmp::Ordering::Less) {
            return bad(
                "obstacle heights",
                format!("{} / {}", self.obstacle_min_m, self.obstacle_max_m),
                "the lower bound must be below the upper",
            );
        }
        Ok(())
    }
}
