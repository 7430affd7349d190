//! Paired differences between arms of an experiment: each arm against a baseline, on the same
//! evaluation episodes and the same seeds, with a bootstrap interval over both episodes and
//! seeds.
//!
//! Runs pair by seed (`<arm>-seed<S>` with `<baseline>-seed<S>`) and episodes by position: an
//! experiment evaluates every run on one episode set per evaluation (same scenes, sounds,
//! count and seed), so episode `i` is the same start, goal and sound in every record. The
//! difference of a metric is `d[s][i] = arm[s][i] − baseline[s][i]`; its mean over the grid is
//! the estimate, and the interval resamples seeds and episodes independently (a two-way
//! bootstrap: S seeds and N episodes drawn with replacement per resample, 1 000 resamples,
//! percentile 95 %), so that it is as wide as the spread between seeds makes it, not only the
//! spread between episodes.

use avn_env::EpisodeMetrics;
use avn_env::metrics::MeanCi;

use super::compare::CompareRow;
use super::seed_t::{per_seed_means, seed_t_interval};
use crate::train::{Result, invalid};

/// One arm's paired difference to the baseline on one evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct PairedDiff {
    /// The evaluation's name.
    pub evaluation: String,
    /// The arm (run label without `-seed<S>`).
    pub arm: String,
    /// The baseline arm.
    pub baseline: String,
    /// The seeds both arms have, with per-episode records of equal length.
    pub seeds: Vec<String>,
    /// Episodes per seed.
    pub episodes: usize,
    /// Arm − baseline in SPL, success and SNA, with 95 % intervals.
    pub spl: MeanCi,
    /// Success difference.
    pub success: MeanCi,
    /// SNA difference.
    pub sna: MeanCi,
    /// The SPL difference's seed-level interval (t over the per-seed paired means).
    pub spl_seed_t: MeanCi,
    /// The success difference's seed-level interval.
    pub success_seed_t: MeanCi,
    /// The SNA difference's seed-level interval.
    pub sna_seed_t: MeanCi,
}

/// The mean of `d[s][i]` over the grid and its two-way bootstrap interval (seeded; every row
/// of `d` has the same length).
pub fn two_way_bootstrap(d: &[Vec<f64>], seed: u64) -> MeanCi {
    let s_n = d.len();
    let e_n = d.first().map_or(0, Vec::len);
    if s_n == 0 || e_n == 0 {
        return MeanCi::nan();
    }
    let mean = d.iter().flatten().sum::<f64>() / (s_n * e_n) as f64;
    let mut state = seed;
    let mut draw = |n: usize| {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        (avn_core::seed::splitmix64(state) % n as u64) as usize
    };
    let means: Vec<f64> = (0..1_000)
        .map(|_| {
            let seeds: Vec<usize> = (0..s_n).map(|_| draw(s_n)).collect();
            let eps: Vec<usize> = (0..e_n).map(|_| draw(e_n)).collect();
            let total: f64 = seeds
                .iter()
                .map(|&s| eps.iter().map(|&i| d[s][i]).sum::<f64>())
                .sum();
            total / (s_n * e_n) as f64
        })
        .collect();
    MeanCi::from_resamples(mean, means)
}

/// Checks that two records pair episode by episode: where both name their episodes, the ids
/// must be equal (`place_only`: all but the sound, as a heard and an unheard evaluation share).
/// Records that do not name them (written before 2026-12-22) pair by position.
///
/// # Errors
/// The first episode that differs, naming both runs and the evaluations.
pub fn check_same_episodes(a: &CompareRow, b: &CompareRow, place_only: bool) -> Result<()> {
    let (x, y) = (&a.record.episode_ids, &b.record.episode_ids);
    if x.is_empty() || y.is_empty() {
        return Ok(());
    }
    let differs = x.len() != y.len()
        || x.iter()
            .zip(y)
            .any(|(p, q)| if place_only { !p.same_place(q) } else { p != q });
    if differs {
        let at = x
            .iter()
            .zip(y)
            .position(|(p, q)| if place_only { !p.same_place(q) } else { p != q })
            .unwrap_or(x.len().min(y.len()));
        return Err(invalid(
            "paired records",
            format!("{}/{} and {}/{}", a.run, a.evaluation, b.run, b.evaluation),
            format!(
                "do not hold the same episodes (first difference at episode {at}: {:?} against \
                 {:?}); they cannot be paired",
                x.get(at),
                y.get(at)
            ),
        ));
    }
    Ok(())
}

/// Every arm's paired difference to `baseline` (a group name; `None`: the first group met in
/// `rows`), per evaluation, for the evaluations whose records hold per-episode metrics. Seeds
/// that only one side has, or whose records differ in length, are left out.
///
/// # Errors
/// Two records to pair whose episode ids differ ([`check_same_episodes`]).
pub fn paired_differences(rows: &[CompareRow], baseline: Option<&str>) -> Result<Vec<PairedDiff>> {
    let Some(base) = baseline.or_else(|| rows.first().map(CompareRow::group)) else {
        return Ok(Vec::new());
    };
    let mut evaluations: Vec<&str> = Vec::new();
    let mut arms: Vec<&str> = Vec::new();
    for r in rows {
        if !evaluations.contains(&r.evaluation.as_str()) {
            evaluations.push(&r.evaluation);
        }
        if r.group() != base && !arms.contains(&r.group()) {
            arms.push(r.group());
        }
    }
    let mut out = Vec::new();
    for ev in evaluations {
        let find = |group: &str, seed: &str| {
            rows.iter()
                .find(|r| r.evaluation == ev && r.group() == group && r.seed() == seed)
        };
        for &arm in &arms {
            let mut seeds = Vec::new();
            let mut pairs: Vec<(&[EpisodeMetrics], &[EpisodeMetrics])> = Vec::new();
            for r in rows
                .iter()
                .filter(|r| r.evaluation == ev && r.group() == arm)
            {
                let Some(b) = find(base, r.seed()) else {
                    continue;
                };
                let (x, y) = (&r.record.episodes, &b.record.episodes);
                if x.is_empty() || x.len() != y.len() {
                    continue;
                }
                check_same_episodes(r, b, false)?;
                if pairs.first().is_some_and(|p| p.0.len() != x.len()) {
                    continue;
                }
                seeds.push(r.seed().to_owned());
                pairs.push((x, y));
            }
            if pairs.is_empty() {
                continue;
            }
            let diff = |f: fn(&EpisodeMetrics) -> f64, tag: u64| {
                let d: Vec<Vec<f64>> = pairs
                    .iter()
                    .map(|(x, y)| x.iter().zip(*y).map(|(a, b)| f(a) - f(b)).collect())
                    .collect();
                (
                    two_way_bootstrap(&d, tag),
                    seed_t_interval(&per_seed_means(&d)),
                )
            };
            let (spl, spl_seed_t) = diff(|e| e.spl, 1);
            let (success, success_seed_t) = diff(|e| e.success, 2);
            let (sna, sna_seed_t) = diff(|e| e.sna, 3);
            out.push(PairedDiff {
                evaluation: ev.to_owned(),
                arm: arm.to_owned(),
                baseline: base.to_owned(),
                episodes: pairs[0].0.len(),
                seeds,
                spl,
                success,
                sna,
                spl_seed_t,
                success_seed_t,
                sna_seed_t,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_difference_has_a_zero_width_interval_and_seed_spread_widens_it() {
        let same = vec![vec![0.25; 40]; 3];
        let ci = two_way_bootstrap(&same, 7);
        assert_eq!((ci.mean, ci.lo, ci.hi), (0.25, 0.25, 0.25));
        // Seeds that disagree (−0.2, 0, +0.2, every episode alike): the mean is 0 and the
        // interval spans the seeds, where a pooled-episode bootstrap would be far narrower.
        let spread: Vec<Vec<f64>> = [-0.2, 0.0, 0.2].iter().map(|&v| vec![v; 40]).collect();
        let ci = two_way_bootstrap(&spread, 7);
        assert!(ci.mean.abs() < 1e-12);
        assert!(ci.lo < -0.05 && ci.hi > 0.05, "{ci:?}");
        assert_eq!(two_way_bootstrap(&spread, 7), ci, "seeded");
        assert!(two_way_bootstrap(&[], 1).mean.is_nan());
    }
}
