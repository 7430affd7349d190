//! The seed-level interval of a paired contrast: Student's t over the per-seed means, the
//! interval that treats the seed as the unit of replication (with 3 seeds a two-way bootstrap
//! has only 10 distinct seed multisets and is too narrow; `docs/results.md`).

use avn_env::metrics::MeanCi;

/// The 97.5 % quantile of Student's t with `df` degrees of freedom (tables for 1–30; 40, 60,
/// 120 and the normal beyond, the value of the next tabled `df` above, so never too narrow).
pub fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => TABLE[df - 1],
        31..=40 => 2.042,
        41..=60 => 2.021,
        61..=120 => 2.000,
        _ => 1.980,
    }
}

/// The mean of `per_seed` (one paired mean per seed) with its 95 % t interval,
/// `mean ± t(S−1) · sd / √S`; the bounds are NaN below two seeds.
pub fn seed_t_interval(per_seed: &[f64]) -> MeanCi {
    let s = per_seed.len();
    if s == 0 {
        return MeanCi::nan();
    }
    let mean = per_seed.iter().sum::<f64>() / s as f64;
    if s < 2 {
        return MeanCi {
            mean,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let var = per_seed.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (s - 1) as f64;
    let half = t_975(s - 1) * (var / s as f64).sqrt();
    MeanCi {
        mean,
        lo: mean - half,
        hi: mean + half,
    }
}

/// The per-seed means of `d[s][i]` (one row a seed).
pub fn per_seed_means(d: &[Vec<f64>]) -> Vec<f64> {
    d.iter()
        .map(|row| row.iter().sum::<f64>() / row.len().max(1) as f64)
        .collect()
}

/// The wider of two intervals of one estimate (the one a verdict may rest on): the lower of the
/// lows and the higher of the highs; NaN bounds where either is NaN.
pub fn wider(a: &MeanCi, b: &MeanCi) -> MeanCi {
    if a.lo.is_nan() || b.lo.is_nan() {
        return MeanCi {
            mean: a.mean,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    MeanCi {
        mean: a.mean,
        lo: a.lo.min(b.lo),
        hi: a.hi.max(b.hi),
    }
}

/// `established (+)`, `established (−)` when `ci` excludes 0, else `not established`
/// (`one seed: no verdict` with NaN bounds).
pub fn verdict(ci: &MeanCi) -> &'static str {
    if ci.lo.is_nan() || ci.hi.is_nan() {
        "one seed: no verdict"
    } else if ci.lo > 0.0 {
        "established (+)"
    } else if ci.hi < 0.0 {
        "established (−)"
    } else {
        "not established"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three seeds at 0.1, 0.2, 0.3: mean 0.2, sd 0.1, half-width 4.303 · 0.1/√3 = 0.2484.
    #[test]
    fn the_t_interval_of_three_seeds_is_the_textbook_one() {
        let ci = seed_t_interval(&[0.1, 0.2, 0.3]);
        assert!((ci.mean - 0.2).abs() < 1e-12);
        assert!(
            (ci.hi - ci.mean - 4.303 * 0.1 / 3f64.sqrt()).abs() < 1e-9,
            "{ci:?}"
        );
        assert_eq!(verdict(&ci), "not established");
        assert!(seed_t_interval(&[0.5]).lo.is_nan());
        assert_eq!(verdict(&seed_t_interval(&[0.5])), "one seed: no verdict");
        assert_eq!(
            verdict(&seed_t_interval(&[0.5, 0.52, 0.49])),
            "established (+)"
        );
    }

    #[test]
    fn the_wider_interval_takes_both_extremes() {
        let a = MeanCi {
            mean: 0.1,
            lo: 0.05,
            hi: 0.12,
        };
        let b = MeanCi {
            mean: 0.1,
            lo: -0.01,
            hi: 0.11,
        };
        let w = wider(&a, &b);
        assert_eq!((w.lo, w.hi), (-0.01, 0.12));
    }
}
