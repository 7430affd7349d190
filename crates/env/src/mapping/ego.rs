//! The egocentric occupancy patch of one depth image (SoundSpaces' `EgoMap` sensor).

use crate::sensors::DepthConfig;

use super::MapConfig;

/// An `n × n` egocentric patch (n = [`MapConfig::ego_size`]): the agent stands just below the
/// bottom row's centre cell, facing up; row `n − f` holds the points `f` cells ahead
/// (`f = 1..=n`), column `n / 2 + s` those `s` cells to the right. Values are 0 or 1.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EgoMap {
    /// Side, cells.
    pub size: usize,
    /// Channel 0: points between the obstacle heights.
    pub obstacle: Vec<u8>,
    /// Channel 1: points below the upper height (floor included), or obstacles.
    pub explored: Vec<u8>,
}

/// Projects a depth image (values in `[0, 1]` of `camera.max_depth_m`, planar depth, row 0 at the
/// top) into an [`EgoMap`]: each pixel's point by the pinhole model (camera.hfov_deg both ways),
/// its height = camera height + its vertical offset; points at zero depth, at the clipping range
/// or beyond the patch are dropped; obstacle = height in `[obstacle_min_m, obstacle_max_m]`,
/// explored = height below `obstacle_max_m`; both channels closed with a 3×3 square (dilation,
/// then erosion), then explored ∪= obstacle.
///
/// # Panics
/// If `depth` is not `camera.size²` long.
pub fn ego_map(depth: &[f32], camera: &DepthConfig, config: &MapConfig) -> EgoMap {
    let n_px = camera.size;
    assert_eq!(depth.len(), n_px * n_px, "depth image of the wrong size");
    let n = config.ego_size;
    let half = (n / 2) as i32;
    let cell = config.cell_m;
    let tan = (camera.hfov_deg.to_radians() / 2.0).tan();
    let mut obstacle = vec![0_u8; n * n];
    let mut explored = vec![0_u8; n * n];
    for row in 0..n_px {
        let v = (1.0 - 2.0 * (row as f64 + 0.5) / n_px as f64) * tan;
        for col in 0..n_px {
            let raw = f64::from(depth[row * n_px + col]);
            if raw <= 0.0 || raw >= 1.0 {
                continue;
            }
            let d = raw * camera.max_depth_m;
            let u = (2.0 * (col as f64 + 0.5) / n_px as f64 - 1.0) * tan;
            let (x, z, height) = (u * d, d, camera.camera_height_m + v * d);
            // Cells are centred on the agent's: forward f and right s in whole cells.
            let f = (z / cell + 0.5).floor() as i32;
            let s = (x / cell + 0.5).floor() as i32;
            if f < 1 || f > n as i32 || s.abs() > half {
                continue;
            }
            let k = (n as i32 - f) as usize * n + (s + half) as usize;
            if height < config.obstacle_max_m {
                explored[k] = 1;
                if height >= config.obstacle_min_m {
                    obstacle[k] = 1;
                }
            }
        }
    }
    let obstacle = close3(&obstacle, n);
    let explored = close3(&explored, n)
        .iter()
        .zip(&obstacle)
        .map(|(&e, &o)| e | o)
        .collect();
    EgoMap {
        size: n,
        obstacle,
        explored,
    }
}

/// Morphological closing with a 3×3 square; cells outside the patch are ignored.
fn close3(x: &[u8], n: usize) -> Vec<u8> {
    let pass = |x: &[u8], dilate: bool| {
        let mut out = vec![0_u8; n * n];
        for r in 0..n {
            for c in 0..n {
                let mut v = if dilate { 0 } else { 1 };
                for rr in r.saturating_sub(1)..(r + 2).min(n) {
                    for cc in c.saturating_sub(1)..(c + 2).min(n) {
                        v = if dilate {
                            v.max(x[rr * n + cc])
                        } else {
                            v.min(x[rr * n + cc])
                        };
                    }
                }
                out[r * n + c] = v;
            }
        }
        out
    };
    pass(&pass(x, true), false)
}
