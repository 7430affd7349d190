//! Navigation metrics as SoundSpaces reports them (`reference/soundspaces.md` §5): free
//! functions on plain numbers, a per-episode record and aggregates with bootstrap intervals.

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
        }
    }
}

/// A mean with its 95 % bootstrap interval (percentile method, 1 000 resamples).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanCi {
    /// The mean.
    pub mean: f64,
    /// 2.5th percentile of the bootstrap means.
    pub lo: f64,
    /// 97.5th percentile of the bootstrap means.
    pub hi: f64,
}

/// The mean of `values` and its 95 % bootstrap interval, resampled with a SplitMix64 stream from
/// `seed` (deterministic). An empty slice gives NaNs.
pub fn mean_ci(values: &[f64], seed: u64) -> MeanCi {
    let n = values.len();
    if n == 0 {
        return MeanCi {
            mean: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let mut state = seed;
    let mut means: Vec<f64> = (0..1_000)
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
    means.sort_by(f64::total_cmp);
    MeanCi {
        mean,
        lo: means[24],
        hi: means[974],
    }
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
        }
    }
}
