//! A moving window over the last episodes of training, for logging (SoundSpaces'
//! `reward_window_size` of 50).

use std::collections::VecDeque;

use avn_env::EpisodeMetrics;

/// The last `capacity` episodes' return, success and SPL.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeWindow {
    capacity: usize,
    episodes: VecDeque<(f32, f64, f64)>,
    total: u64,
}

impl EpisodeWindow {
    /// An empty window of `capacity` episodes.
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(1),
            episodes: VecDeque::new(),
            total: 0,
        }
    }

    /// Adds an ended episode.
    pub fn push(&mut self, episode_return: f32, m: &EpisodeMetrics) {
        if self.episodes.len() == self.capacity {
            self.episodes.pop_front();
        }
        self.episodes.push_back((episode_return, m.success, m.spl));
        self.total += 1;
    }

    /// Episodes ended so far (all time).
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Mean return, success and SPL over the window (`None` before the first episode ends).
    pub fn means(&self) -> Option<(f32, f64, f64)> {
        let n = self.episodes.len();
        (n > 0).then(|| {
            let (r, s, p) = self.episodes.iter().fold((0.0, 0.0, 0.0), |acc, e| {
                (acc.0 + e.0, acc.1 + e.1, acc.2 + e.2)
            });
            (r / n as f32, s / n as f64, p / n as f64)
        })
    }
}
