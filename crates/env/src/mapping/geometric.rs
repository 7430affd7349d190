//! The allocentric geometric map: obstacle and explored channels, egocentric crops.

use super::{EgoMap, MapConfig, MapPose, ego_to_map};

/// Two channels (obstacle, explored) over the internal map, 0 or 1 per cell.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeometricMap {
    size: usize,
    obstacle: Vec<u8>,
    explored: Vec<u8>,
}

impl GeometricMap {
    /// An empty (unexplored) `size × size` map.
    pub fn new(size: usize) -> Self {
        Self {
            size,
            obstacle: vec![0; size * size],
            explored: vec![0; size * size],
        }
    }

    /// Side, cells.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Whether `(row, col)` is on the map.
    pub fn contains(&self, row: i32, col: i32) -> bool {
        row >= 0 && col >= 0 && (row as usize) < self.size && (col as usize) < self.size
    }

    /// The obstacle channel at a cell (false off the map).
    pub fn is_obstacle(&self, row: i32, col: i32) -> bool {
        self.contains(row, col) && self.obstacle[row as usize * self.size + col as usize] != 0
    }

    /// The explored channel at a cell (false off the map).
    pub fn is_explored(&self, row: i32, col: i32) -> bool {
        self.contains(row, col) && self.explored[row as usize * self.size + col as usize] != 0
    }

    /// ORs an egocentric patch, seen from `pose`, into the map; returns the map-cell bounding box
    /// `(row_min, col_min, row_max, col_max)` of what it covered (clipped to the map).
    pub fn update(&mut self, ego: &EgoMap, pose: MapPose) -> (i32, i32, i32, i32) {
        let n = ego.size as i32;
        let half = n / 2;
        let mut bbox = (i32::MAX, i32::MAX, i32::MIN, i32::MIN);
        for p in 0..n {
            for q in 0..n {
                let (f, s) = (n - p, q - half);
                let (dr, dc) = ego_to_map(pose.heading, f, s);
                let (r, c) = (pose.row + dr, pose.col + dc);
                if !self.contains(r, c) {
                    continue;
                }
                bbox = (bbox.0.min(r), bbox.1.min(c), bbox.2.max(r), bbox.3.max(c));
                let k = (p * n + q) as usize;
                let m = r as usize * self.size + c as usize;
                self.obstacle[m] |= ego.obstacle[k];
                self.explored[m] |= ego.explored[k];
            }
        }
        bbox
    }

    /// The egocentric crop around `pose`, agent at cell `(size / 2, size / 2)` facing up:
    /// `[2][size][size]` (obstacle, then explored) as 0.0 / 1.0, zero off the map.
    pub fn crop(&self, pose: MapPose, size: usize) -> Vec<f32> {
        let mut out = vec![0.0; 2 * size * size];
        let half = (size / 2) as i32;
        for i in 0..size as i32 {
            for j in 0..size as i32 {
                let (dr, dc) = ego_to_map(pose.heading, half - i, j - half);
                let (r, c) = (pose.row + dr, pose.col + dc);
                let k = (i * size as i32 + j) as usize;
                out[k] = f32::from(u8::from(self.is_obstacle(r, c)));
                out[size * size + k] = f32::from(u8::from(self.is_explored(r, c)));
            }
        }
        out
    }

    /// A default-sized empty map for `config`.
    pub fn for_config(config: &MapConfig) -> Self {
        Self::new(config.internal_size)
    }
}
