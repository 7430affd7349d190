//! A moving window over the last episodes of training, for logging (SoundSpaces'
//! `reward_window_size` of 50).

use std::collections::VecDeque;

use avn_env::{EpisodeMetrics, WaypointCounts};

/// One ended episode as the window keeps it. Written as a JSON object; checkpoints written
/// before the end fields existed hold `[return, success, spl]` arrays, which serde reads into
/// the first three fields, the rest taking their defaults.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Entry {
    ret: f32,
    success: f64,
    spl: f64,
    /// Hops from the goal at STOP; `None` for the step limit (and for entries of checkpoints
    /// written before the field existed).
    #[serde(default)]
    stop_hops: Option<u32>,
    #[serde(default)]
    goal_visited: bool,
    /// Actions taken.
    #[serde(default)]
    length: u32,
    /// A waypoint agent's decisions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    waypoints: Option<WaypointCounts>,
}

/// The window's means, over the episodes it holds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WindowMeans {
    /// Mean return.
    pub reward: f32,
    /// Success rate.
    pub success: f64,
    /// Mean SPL.
    pub spl: f64,
    /// Fraction of episodes ended by STOP (the rest by the step limit).
    pub stopped: f64,
    /// Mean hops from the goal at STOP, over the episodes that stopped (`None` if none did).
    pub stop_hops: Option<f64>,
    /// Fraction of episodes that stood on the goal node at some point.
    pub goal_visited: f64,
    /// Mean episode length, actions.
    pub length: f64,
    /// A waypoint agent's decisions summed over the window (`None` for other agents), whose
    /// rates are over all its decisions.
    pub waypoints: Option<WaypointCounts>,
}

/// The last `capacity` episodes' return, success, SPL and how they ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeWindow {
    capacity: usize,
    episodes: VecDeque<Entry>,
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
        let entry = Entry {
            ret: episode_return,
            success: m.success,
            spl: m.spl,
            stop_hops: m.stop_hops,
            goal_visited: m.goal_visited,
            length: m.num_actions,
            waypoints: m.waypoints,
        };
        self.episodes.push_back(entry);
        self.total += 1;
    }

    /// Episodes ended so far (all time).
    pub fn total(&self) -> u64 {
        self.total
    }

    /// The means over the window (`None` before the first episode ends).
    pub fn means(&self) -> Option<WindowMeans> {
        let n = self.episodes.len();
        if n == 0 {
            return None;
        }
        let mean = |f: fn(&Entry) -> f64| self.episodes.iter().map(f).sum::<f64>() / n as f64;
        let stops: Vec<f64> = self
            .episodes
            .iter()
            .filter_map(|e| e.stop_hops.map(f64::from))
            .collect();
        Some(WindowMeans {
            reward: self.episodes.iter().map(|e| e.ret).sum::<f32>() / n as f32,
            success: mean(|e| e.success),
            spl: mean(|e| e.spl),
            stopped: stops.len() as f64 / n as f64,
            stop_hops: (!stops.is_empty()).then(|| stops.iter().sum::<f64>() / stops.len() as f64),
            goal_visited: mean(|e| f64::from(u8::from(e.goal_visited))),
            length: mean(|e| f64::from(e.length)),
            waypoints: self
                .episodes
                .iter()
                .filter_map(|e| e.waypoints)
                .reduce(WaypointCounts::plus),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_count_stops_and_visits_and_old_checkpoints_read() {
        let mut w = EpisodeWindow::new(3);
        let m = |s: bool, hops: Option<u32>, visited: bool, n: u32| {
            EpisodeMetrics::new(s, 4.0, 4.0, 0.0, 5, n).with_end(hops, visited)
        };
        w.push(9.0, &m(true, Some(0), true, 6));
        w.push(1.0, &m(false, Some(2), false, 10));
        w.push(-5.0, &m(false, None, true, 500));
        let got = w.means().unwrap();
        assert_eq!(got.reward, 5.0 / 3.0);
        assert_eq!(got.stopped, 2.0 / 3.0);
        assert_eq!(got.stop_hops, Some(1.0));
        assert_eq!(got.goal_visited, 2.0 / 3.0);
        assert_eq!(got.length, 172.0);
        // Round trip, and a window as older checkpoints wrote it (return, success, spl only).
        let back: EpisodeWindow =
            serde_json::from_str(&serde_json::to_string(&w).unwrap()).unwrap();
        assert_eq!(back, w);
        let old: EpisodeWindow = serde_json::from_str(
            r#"{"capacity":50,"episodes":[[1.5,1.0,0.5],[0.5,0.0,0.0]],"total":7}"#,
        )
        .unwrap();
        let means = old.means().unwrap();
        assert_eq!(
            (means.reward, means.success, means.stopped),
            (1.0, 0.5, 0.0)
        );
    }
}
