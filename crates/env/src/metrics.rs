//! Navigation metrics as SoundSpaces reports them (`docs/reference/soundspaces.md` §5): free
//! functions on plain numbers, a per-episode record and aggregates with bootstrap intervals.

/// The area under the ROC curve of a score that should be higher for `positives` than for
/// `negatives`: the probability that a random positive scores above a random negative, ties
/// counting one half (the Mann–Whitney U statistic over `|P|·|N|`). 0.5 is chance, 1 a perfect
/// threshold. `None` when either side is empty or a score is NaN.
pub fn auroc(positives: &[f64], negatives: &[f64]) -> Option<f64> {
    if positives.is_empty()
        || negatives.is_empty()
        || positives.iter().chain(negatives).any(|v| v.is_nan())
    {
        return None;
    }
    let mut neg = negatives.to_vec();
    neg.sort_by(f64::total_cmp);
    // For each positive: negatives strictly below it, and ties, by binary search.
    let wins: f64 = positives
        .iter()
        .map(|&p| {
            let below = neg.partition_point(|&n| n < p);
            let not_above = neg.partition_point(|&n| n <= p);
            below as f64 + 0.5 * (not_above - below) as f64
        })
        .sum();
    Some(wins / (positives.len() as f64 * neg.len() as f64))
}

/// Success weighted by path length (Anderson et al., "On evaluation of embodied navigation
/// agents", 2018): `S · d₀ / max(d₀, P)`, with `d₀` the shortest-path length and `P` the
/// length of the path taken (metres).
pub fn spl(success: bool, shortest_m: f64, path_m: f64) -> f64 {
    if !success {
        return 0.0;
    }
    let d = shortest_m.max(path_m);
    if d > 0.0 { shortest_m / d } else { 1.0 }
}

/// Soft SPL: `max(0, 1 − d_T / d₀) · d₀ / max(d₀, P)`, with `d_T` the final distance to the goal.
pub fn soft_spl(shortest_m: f64, final_distance_m: f64, path_m: f64) -> f64 {
    if shortest_m <= 0.0 {
        return if final_distance_m <= 0.0 { 1.0 } else { 0.0 };
    }
    let progress = (1.0 - final_distance_m / shortest_m).max(0.0);
    progress * shortest_m / shortest_m.max(path_m)
}

/// Success weighted by number of actions: `S · n* / max(n*, n)` (SoundSpaces' SNA).
pub fn sna(success: bool, optimal_actions: u32, actions: u32) -> f64 {
    if !success {
        return 0.0;
    }
    let d = optimal_actions.max(actions);
    if d > 0 {
        f64::from(optimal_actions) / f64::from(d)
    } else {
        1.0
    }
}

/// The metrics of one finished episode.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeMetrics {
    /// 1 if the agent called STOP on the goal, else 0.
    pub success: f64,
    /// [`spl`].
    pub spl: f64,
    /// [`soft_spl`].
    pub soft_spl: f64,
    /// [`sna`].
    pub sna: f64,
    /// Geodesic distance to the goal at the end, metres.
    pub distance_to_goal: f64,
    /// `distance_to_goal` over the episode's start geodesic.
    pub normalized_distance_to_goal: f64,
    /// Actions taken, STOP included.
    pub num_actions: u32,
    /// Graph hops from the goal node where STOP was called; `None` when the episode ended by
    /// the step limit (or in a record written before this field existed).
    #[serde(default)]
    pub stop_hops: Option<u32>,
    /// The agent stood on the goal node at some point of the episode (its last position
    /// included): a failed episode with this set passed over the goal without stopping on it.
    #[serde(default)]
    pub goal_visited: bool,
    /// An AV-WaN episode's waypoint decisions; `None` for agents that act by primitive steps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<WaypointCounts>,
}

/// What a waypoint agent (AV-WaN) decided over one episode: how often, and how often to no
/// effect. A policy collapsed onto one bad argmax repeats a waypoint that leaves it where it
/// stands until the step limit, so both rates rise together.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct WaypointCounts {
    /// Waypoint actions taken, STOP included.
    pub decisions: u32,
    /// Waypoints other than STOP after which the agent stood on the map cell it started from.
    pub stalled: u32,
    /// Waypoints other than STOP equal to the decision just before (the same cell of the
    /// egocentric action map).
    pub repeated: u32,
    /// Waypoints other than STOP whose target cell was not mapped free space when chosen
    /// (unexplored, or an obstacle): the action map reaches ±4 cells, often past the home.
    #[serde(default)]
    pub outside: u32,
    /// STOP decisions (0 or 1 an episode).
    #[serde(default)]
    pub stops: u32,
    /// The sum over waypoints other than STOP of the angle between the waypoint's direction
    /// and the straight line to the goal, in hundredths of a degree (0 = towards the goal, 18 000
    /// = away from it); with [`Self::goal_angles`], the mean of "where to go".
    #[serde(default)]
    pub goal_angle_centideg: u64,
    /// The waypoints in `goal_angle_centideg` (those not chosen on the goal's node).
    #[serde(default)]
    pub goal_angles: u32,
}

impl WaypointCounts {
    /// `stalled / decisions` (0 for an episode without decisions).
    pub fn stalled_rate(&self) -> f64 {
        ratio(self.stalled, self.decisions)
    }

    /// `repeated / decisions` (0 for an episode without decisions).
    pub fn repeated_rate(&self) -> f64 {
        ratio(self.repeated, self.decisions)
    }

    /// `outside / decisions` (0 for an episode without decisions).
    pub fn outside_rate(&self) -> f64 {
        ratio(self.outside, self.decisions)
    }

    /// `stops / decisions` (0 for an episode without decisions).
    pub fn stop_rate(&self) -> f64 {
        ratio(self.stops, self.decisions)
    }

    /// The mean angle between a waypoint and the goal's direction, degrees (`None` without
    /// such waypoints).
    pub fn mean_goal_angle_deg(&self) -> Option<f64> {
        (self.goal_angles > 0)
            .then(|| self.goal_angle_centideg as f64 / 100.0 / f64::from(self.goal_angles))
    }

    /// The counts of two episodes together (for means over a window of episodes).
    #[must_use]
    pub fn plus(self, o: Self) -> Self {
        Self {
            decisions: self.decisions + o.decisions,
            stalled: self.stalled + o.stalled,
            repeated: self.repeated + o.repeated,
            outside: self.outside + o.outside,
            stops: self.stops + o.stops,
            goal_angle_centideg: self.goal_angle_centideg + o.goal_angle_centideg,
            goal_angles: self.goal_angles + o.goal_angles,
        }
    }
}

fn ratio(k: u32, n: u32) -> f64 {
    if n == 0 {
        0.0
    } else {
        f64::from(k) / f64::from(n)
    }
}

impl EpisodeMetrics {
    /// Computes every metric from the episode's plain numbers.
    pub fn new(
        success: bool,
        shortest_m: f64,
        path_m: f64,
        final_distance_m: f64,
        optimal_actions: u32,
        actions: u32,
    ) -> Self {
        Self {
            success: f64::from(u8::from(success)),
            spl: spl(success, shortest_m, path_m),
            soft_spl: soft_spl(shortest_m, final_distance_m, path_m),
            sna: sna(success, optimal_actions, actions),
            distance_to_goal: final_distance_m,
            normalized_distance_to_goal: if shortest_m > 0.0 {
                final_distance_m / shortest_m
            } else {
                0.0
            },
            num_actions: actions,
            stop_hops: None,
            goal_visited: false,
            waypoints: None,
        }
    }

    /// The same record with how the episode ended: `stop_hops` as the field (`None` for the
    /// step limit) and whether the goal node was ever visited.
    #[must_use]
    pub fn with_end(mut self, stop_hops: Option<u32>, goal_visited: bool) -> Self {
        self.stop_hops = stop_hops;
        self.goal_visited = goal_visited;
        self
    }

    /// The same record with a waypoint agent's decision counts.
    #[must_use]
    pub fn with_waypoints(mut self, counts: WaypointCounts) -> Self {
        self.waypoints = Some(counts);
        self
    }

    /// Whether the episode ended by STOP (rather than by the step limit).
    pub fn stopped(&self) -> bool {
        self.stop_hops.is_some()
    }
}

/// Bins of [`Aggregate::stop_hops`]: 0, 1, …, `STOP_HOPS_BINS − 2` hops, and a last bin for
/// `STOP_HOPS_BINS − 1` or more.
pub const STOP_HOPS_BINS: usize = 11;

/// A mean with its 95 % bootstrap interval (percentile method, 1 000 resamples).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanCi {
    /// The mean.
    #[serde(deserialize_with = "nan_if_null")]
    pub mean: f64,
    /// 2.5th percentile of the bootstrap means.
    #[serde(deserialize_with = "nan_if_null")]
    pub lo: f64,
    /// 97.5th percentile of the bootstrap means.
    #[serde(deserialize_with = "nan_if_null")]
    pub hi: f64,
}

/// A number, or NaN where JSON holds `null` (serde_json writes NaN as `null`, so a statistic
/// over no episodes reads back as what it was).
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v: Option<f64> = serde::Deserialize::deserialize(d)?;
    Ok(v.unwrap_or(f64::NAN))
}

impl MeanCi {
    /// `mean` with the 95 % percentile interval of `resamples`, the means of 1 000 bootstrap
    /// resamples (the 25th and 975th in order).
    ///
    /// # Panics
    /// If there are not 1 000 resamples.
    pub fn from_resamples(mean: f64, mut resamples: Vec<f64>) -> Self {
        assert_eq!(
            resamples.len(),
            1_000,
            "a percentile interval of 1 000 resamples"
        );
        resamples.sort_by(f64::total_cmp);
        Self {
            mean,
            lo: resamples[24],
            hi: resamples[974],
        }
    }

    /// All three NaN: a statistic that a record does not hold (written by an older avn).
    pub fn nan() -> Self {
        Self {
            mean: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        }
    }
}

/// The mean of `values` and its 95 % bootstrap interval, resampled with a SplitMix64 stream from
/// `seed` (deterministic). An empty slice gives NaNs.
pub fn mean_ci(values: &[f64], seed: u64) -> MeanCi {
    let n = values.len();
    if n == 0 {
        return MeanCi::nan();
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let mut state = seed;
    let means: Vec<f64> = (0..1_000)
        .map(|_| {
            (0..n)
                .map(|_| {
                    state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
                    values[(avn_core::seed::splitmix64(state) % n as u64) as usize]
                })
                .sum::<f64>()
                / n as f64
        })
        .collect();
    MeanCi::from_resamples(mean, means)
}

/// Aggregates of a set of episodes.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aggregate {
    /// The number of episodes.
    pub episodes: usize,
    /// Success rate.
    pub success: MeanCi,
    /// SPL.
    pub spl: MeanCi,
    /// Soft SPL.
    pub soft_spl: MeanCi,
    /// SNA.
    pub sna: MeanCi,
    /// Final distance to the goal, metres.
    pub distance_to_goal: MeanCi,
    /// Fraction of episodes ended by STOP (the rest hit the step limit).
    #[serde(default = "MeanCi::nan")]
    pub stopped: MeanCi,
    /// Fraction of episodes in which the agent stood on the goal node at some point.
    #[serde(default = "MeanCi::nan")]
    pub goal_visited: MeanCi,
    /// Fraction of episodes that visited the goal node and did not succeed (walked past it, or
    /// stopped elsewhere later).
    #[serde(default = "MeanCi::nan")]
    pub missed_goal: MeanCi,
    /// Histogram of the hops from the goal at STOP: `stop_hops[h]` episodes stopped `h` hops
    /// away, the last bin `STOP_HOPS_BINS − 1` or more; episodes ended by the step limit are
    /// not counted.
    #[serde(default)]
    pub stop_hops: [usize; STOP_HOPS_BINS],
    /// Mean over waypoint episodes of [`WaypointCounts::stalled_rate`]; `None` for agents
    /// without waypoints (and in records written before this field existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stalled_waypoints: Option<MeanCi>,
    /// Mean over waypoint episodes of [`WaypointCounts::repeated_rate`]; `None` as above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repeated_waypoints: Option<MeanCi>,
    /// Mean over waypoint episodes of [`WaypointCounts::outside_rate`]; `None` as above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outside_waypoints: Option<MeanCi>,
    /// Mean over waypoint episodes of [`WaypointCounts::stop_rate`]; `None` as above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_waypoints: Option<MeanCi>,
    /// Mean over waypoint episodes of [`WaypointCounts::mean_goal_angle_deg`] (episodes
    /// without such waypoints left out); `None` as above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_angle_deg: Option<MeanCi>,
}

impl Aggregate {
    /// Means and 95 % bootstrap intervals over `episodes` (resampling seeded by `seed`).
    pub fn new(episodes: &[EpisodeMetrics], seed: u64) -> Self {
        let pick = |f: fn(&EpisodeMetrics) -> f64| {
            mean_ci(&episodes.iter().map(f).collect::<Vec<_>>(), seed)
        };
        Self {
            episodes: episodes.len(),
            success: pick(|e| e.success),
            spl: pick(|e| e.spl),
            soft_spl: pick(|e| e.soft_spl),
            sna: pick(|e| e.sna),
            distance_to_goal: pick(|e| e.distance_to_goal),
            stopped: pick(|e| f64::from(u8::from(e.stopped()))),
            goal_visited: pick(|e| f64::from(u8::from(e.goal_visited))),
            missed_goal: pick(|e| f64::from(u8::from(e.goal_visited && e.success < 0.5))),
            stop_hops: stop_hops_histogram(episodes),
            stalled_waypoints: waypoint_rate(episodes, WaypointCounts::stalled_rate, seed),
            repeated_waypoints: waypoint_rate(episodes, WaypointCounts::repeated_rate, seed),
            outside_waypoints: waypoint_rate(episodes, WaypointCounts::outside_rate, seed),
            stop_waypoints: waypoint_rate(episodes, WaypointCounts::stop_rate, seed),
            goal_angle_deg: {
                let v: Vec<f64> = episodes
                    .iter()
                    .filter_map(|e| e.waypoints.as_ref()?.mean_goal_angle_deg())
                    .collect();
                (!v.is_empty()).then(|| mean_ci(&v, seed))
            },
        }
    }

    /// Mean hops from the goal at STOP over the episodes that stopped, from the histogram
    /// (the last bin counted as its lower edge); `None` when no episode stopped.
    pub fn mean_stop_hops(&self) -> Option<f64> {
        let n: usize = self.stop_hops.iter().sum();
        (n > 0).then(|| {
            let total: usize = self.stop_hops.iter().enumerate().map(|(h, c)| h * c).sum();
            total as f64 / n as f64
        })
    }
}

/// The mean and interval of `rate` over the episodes that have waypoint counts (`None` if none
/// has).
fn waypoint_rate(
    episodes: &[EpisodeMetrics],
    rate: fn(&WaypointCounts) -> f64,
    seed: u64,
) -> Option<MeanCi> {
    let values: Vec<f64> = episodes
        .iter()
        .filter_map(|e| e.waypoints.as_ref().map(rate))
        .collect();
    (!values.is_empty()).then(|| mean_ci(&values, seed))
}

/// The histogram of [`Aggregate::stop_hops`].
pub fn stop_hops_histogram(episodes: &[EpisodeMetrics]) -> [usize; STOP_HOPS_BINS] {
    let mut bins = [0; STOP_HOPS_BINS];
    for h in episodes.iter().filter_map(|e| e.stop_hops) {
        bins[(h as usize).min(STOP_HOPS_BINS - 1)] += 1;
    }
    bins
}
