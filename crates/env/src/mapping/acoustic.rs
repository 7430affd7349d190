//! AV-WaN's acoustic memory: the onset intensity of each step's waveform on a grid-step map.

use super::{MapPose, ego_to_map};

/// SoundSpaces' `Intensity` sensor: from the first sample (over both channels) above 10 % of the
/// waveform's peak, the mean square of the next 150 samples of both channels (fewer at the end
/// of the signal); 0 for silence.
pub fn onset_intensity(waveform: &[Vec<f32>; 2]) -> f32 {
    const WINDOW: usize = 150;
    let peak = waveform
        .iter()
        .flatten()
        .fold(0.0_f32, |m, &x| m.max(x.abs()));
    if peak <= 0.0 {
        return 0.0;
    }
    let onset = waveform
        .iter()
        .filter_map(|ch| ch.iter().position(|&x| x.abs() > 0.1 * peak))
        .min()
        .unwrap_or(0);
    let mut sum = 0.0_f64;
    let mut count = 0_usize;
    for ch in waveform {
        for &x in ch.iter().skip(onset).take(WINDOW) {
            sum += f64::from(x) * f64::from(x);
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        (sum / count as f64) as f32
    }
}

/// One value per grid step over the internal map ("average_intensity" encoding): the cell the
/// agent stands on takes the intensity when empty, and `0.5·new + 0.5·old` after.
#[derive(Clone, Debug, PartialEq)]
pub struct AcousticMap {
    size: usize,
    stride: usize,
    values: Vec<f32>,
    filled: Vec<bool>,
}

impl AcousticMap {
    /// An empty `size × size` map of grid steps of `stride` map cells.
    pub fn new(size: usize, stride: usize) -> Self {
        Self {
            size,
            stride,
            values: vec![0.0; size * size],
            filled: vec![false; size * size],
        }
    }

    fn index(&self, row: i32, col: i32) -> Option<usize> {
        (row >= 0 && col >= 0 && (row as usize) < self.size && (col as usize) < self.size)
            .then(|| row as usize * self.size + col as usize)
    }

    /// The grid cell of a map pose.
    fn cell(&self, pose: MapPose) -> (i32, i32) {
        let s = self.stride as i32;
        (pose.row.div_euclid(s), pose.col.div_euclid(s))
    }

    /// Records `intensity` where `pose` stands.
    pub fn update(&mut self, pose: MapPose, intensity: f32) {
        let (r, c) = self.cell(pose);
        if let Some(k) = self.index(r, c) {
            self.values[k] = if self.filled[k] {
                0.5 * intensity + 0.5 * self.values[k]
            } else {
                intensity
            };
            self.filled[k] = true;
        }
    }

    /// The value at grid cell `(row, col)` (0 when empty or off the map).
    pub fn value(&self, row: i32, col: i32) -> f32 {
        self.index(row, col).map_or(0.0, |k| self.values[k])
    }

    /// The egocentric `size × size` crop around `pose`, agent at `(size / 2, size / 2)` facing up.
    pub fn crop(&self, pose: MapPose, size: usize) -> Vec<f32> {
        let (r0, c0) = self.cell(pose);
        let half = (size / 2) as i32;
        let mut out = vec![0.0; size * size];
        for i in 0..size as i32 {
            for j in 0..size as i32 {
                let (dr, dc) = ego_to_map(pose.heading, half - i, j - half);
                out[(i * size as i32 + j) as usize] = self.value(r0 + dr, c0 + dc);
            }
        }
        out
    }
}
