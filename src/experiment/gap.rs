//! The heard − unheard gap: per run, the SPL difference between a heard and an unheard
//! evaluation on the same episodes (same scene, start, heading and goal slot by slot; only the
//! sound differs), so the gap has a paired interval; per arm, its mean over seeds; and between
//! arms, the difference of their gaps, paired by seed and episode. Each with the two-way
//! bootstrap and the seed-level t interval.

use avn_env::metrics::MeanCi;

use super::compare::CompareRow;
use super::paired::{check_same_episodes, two_way_bootstrap};
use super::seed_t::{per_seed_means, seed_t_interval};
use crate::train::Result;

/// An arm's gap, or the difference of two arms' gaps.
#[derive(Clone, Debug, PartialEq)]
pub struct GapStat {
    /// The arm (run label without `-seed<S>`).
    pub arm: String,
    /// For a difference, the arm it is taken against; `None` for an arm's own gap.
    pub baseline: Option<String>,
    /// The seeds in it.
    pub seeds: Vec<String>,
    /// Episodes per seed.
    pub episodes: usize,
    /// Heard − unheard SPL (or its difference), mean with the two-way bootstrap interval.
    pub spl: MeanCi,
    /// The same with the seed-level t interval.
    pub spl_seed_t: MeanCi,
}

/// The per-episode gaps of each run, `(arm, seed, heard − unheard SPL per episode)`, for the
/// runs that have both evaluations with per-episode metrics.
fn run_gaps<'a>(
    rows: &'a [CompareRow],
    heard: &str,
    unheard: &str,
) -> Result<Vec<(&'a CompareRow, Vec<f64>)>> {
    let mut out = Vec::new();
    for h in rows.iter().filter(|r| r.evaluation == heard) {
        let Some(u) = rows
            .iter()
            .find(|r| r.evaluation == unheard && r.run == h.run)
        else {
            continue;
        };
        let (x, y) = (&h.record.episodes, &u.record.episodes);
        if x.is_empty() || x.len() != y.len() {
            continue;
        }
        check_same_episodes(h, u, true)?;
        out.push((h, x.iter().zip(y).map(|(a, b)| a.spl - b.spl).collect()));
    }
    Ok(out)
}

fn stat(arm: &str, baseline: Option<&str>, per_seed: Vec<(String, Vec<f64>)>, tag: u64) -> GapStat {
    let episodes = per_seed.first().map_or(0, |p| p.1.len());
    let (seeds, d): (Vec<String>, Vec<Vec<f64>>) = per_seed
        .into_iter()
        .filter(|p| p.1.len() == episodes)
        .unzip();
    GapStat {
        arm: arm.to_owned(),
        baseline: baseline.map(str::to_owned),
        seeds,
        episodes,
        spl: two_way_bootstrap(&d, tag),
        spl_seed_t: seed_t_interval(&per_seed_means(&d)),
    }
}

/// Each arm's heard − unheard gap (evaluations `heard` and `unheard`), then each arm's gap
/// minus the baseline's (`baseline`: a group; `None`: the first arm met), paired by seed and
/// episode.
///
/// # Errors
/// A heard and an unheard record of one run whose episodes are not the same places, or two
/// arms' heard records whose episodes differ.
pub fn paired_gaps(
    rows: &[CompareRow],
    heard: &str,
    unheard: &str,
    baseline: Option<&str>,
) -> Result<Vec<GapStat>> {
    let gaps = run_gaps(rows, heard, unheard)?;
    let mut arms: Vec<&str> = Vec::new();
    for (r, _) in &gaps {
        if !arms.contains(&r.group()) {
            arms.push(r.group());
        }
    }
    let seeds_of = |arm: &str| -> Vec<(&CompareRow, &Vec<f64>)> {
        gaps.iter()
            .filter(|(r, _)| r.group() == arm)
            .map(|(r, g)| (*r, g))
            .collect()
    };
    let mut out: Vec<GapStat> = arms
        .iter()
        .map(|&arm| {
            let per_seed = seeds_of(arm)
                .into_iter()
                .map(|(r, g)| (r.seed().to_owned(), g.clone()))
                .collect();
            stat(arm, None, per_seed, 11)
        })
        .collect();
    let Some(base) = baseline.or_else(|| arms.first().copied()) else {
        return Ok(out);
    };
    let base_runs = seeds_of(base);
    for &arm in arms.iter().filter(|&&a| a != base) {
        let mut per_seed = Vec::new();
        for (r, g) in seeds_of(arm) {
            let Some((b, bg)) = base_runs.iter().find(|(b, _)| b.seed() == r.seed()) else {
                continue;
            };
            if g.len() != bg.len() {
                continue;
            }
            check_same_episodes(r, b, false)?;
            per_seed.push((
                r.seed().to_owned(),
                g.iter().zip(bg.iter()).map(|(a, b)| a - b).collect(),
            ));
        }
        if !per_seed.is_empty() {
            out.push(stat(arm, Some(base), per_seed, 12));
        }
    }
    Ok(out)
}
