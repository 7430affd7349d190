//! Metric formulas on hand-worked tables (rust-analyzer's `check` style).

use avn_env::metrics::{auroc, mean_ci, sna, soft_spl, spl};
use avn_env::{Aggregate, EpisodeMetrics};

fn check(got: f64, want: f64) {
    assert!((got - want).abs() < 1e-12, "got {got}, want {want}");
}

#[test]
fn spl_table() {
    // (success, shortest, path) → SPL
    for (s, d0, p, want) in [
        (true, 5.0, 5.0, 1.0),
        (true, 5.0, 10.0, 0.5),
        (true, 4.0, 3.0, 1.0),
        (false, 5.0, 5.0, 0.0),
        (true, 0.0, 0.0, 1.0),
    ] {
        check(spl(s, d0, p), want);
    }
}

#[test]
fn soft_spl_table() {
    // (shortest, final distance, path) → soft SPL
    for (d0, dt, p, want) in [
        (4.0, 0.0, 4.0, 1.0),
        (4.0, 1.0, 4.0, 0.75),
        (4.0, 1.0, 8.0, 0.375),
        (4.0, 6.0, 2.0, 0.0),
        (0.0, 0.0, 3.0, 1.0),
    ] {
        check(soft_spl(d0, dt, p), want);
    }
}

#[test]
fn sna_table() {
    for (s, n_opt, n, want) in [
        (true, 10, 10, 1.0),
        (true, 10, 20, 0.5),
        (true, 10, 5, 1.0),
        (false, 10, 10, 0.0),
    ] {
        check(sna(s, n_opt, n), want);
    }
}

#[test]
fn episode_record_and_aggregate() {
    let e = EpisodeMetrics::new(true, 6.0, 8.0, 0.0, 9, 12);
    check(e.spl, 0.75);
    check(e.sna, 0.75);
    check(e.soft_spl, 0.75);
    check(e.normalized_distance_to_goal, 0.0);
    let f = EpisodeMetrics::new(false, 6.0, 3.0, 3.0, 9, 500);
    check(f.spl, 0.0);
    check(f.soft_spl, 0.5);
    check(f.normalized_distance_to_goal, 0.5);
    let agg = Aggregate::new(&[e, f], 1);
    check(agg.success.mean, 0.5);
    check(agg.spl.mean, 0.375);
    assert!(agg.success.lo <= 0.5 && agg.success.hi >= 0.5);
    // A constant sample has a zero-width interval; a spread one a non-trivial one.
    let c = mean_ci(&[0.3; 50], 2);
    check(c.lo, 0.3);
    check(c.hi, 0.3);
    let v: Vec<f64> = (0..200).map(|i| f64::from(i % 2)).collect();
    let ci = mean_ci(&v, 3);
    assert!(ci.lo < 0.5 && ci.hi > 0.5 && ci.hi - ci.lo < 0.2, "{ci:?}");
    assert_eq!(mean_ci(&v, 3), ci, "seeded");
    // Far STOPs share the last bin; a record without the end fields (an older file) reads back
    // as "not stopped", and an aggregate without them as NaN.
    let far = EpisodeMetrics::new(false, 30.0, 3.0, 25.0, 30, 4).with_end(Some(25), false);
    let agg = Aggregate::new(&[far], 1);
    assert_eq!(agg.stop_hops[avn_env::metrics::STOP_HOPS_BINS - 1], 1);
    let mut old = serde_json::to_value(f).unwrap();
    old.as_object_mut().unwrap().remove("stop_hops");
    old.as_object_mut().unwrap().remove("goal_visited");
    let back: EpisodeMetrics = serde_json::from_value(old).unwrap();
    assert_eq!(back, f);
    let mut old = serde_json::to_value(agg).unwrap();
    old.as_object_mut().unwrap().remove("stopped");
    let back: Aggregate = serde_json::from_value(old).unwrap();
    assert!(back.stopped.mean.is_nan());
    // Waypoint rates: means over the episodes that have counts; NaN when none has.
    assert!(agg.stalled_waypoints.is_none() && agg.repeated_waypoints.is_none());
    // NaN (a statistic over no episodes) is written as null and read back as NaN.
    let nan = Aggregate::new(&[], 1);
    let back: Aggregate = serde_json::from_str(&serde_json::to_string(&nan).unwrap()).unwrap();
    assert!(back.success.mean.is_nan() && back.spl.hi.is_nan());
    let w = |decisions, stalled, repeated| {
        f.with_waypoints(avn_env::WaypointCounts {
            decisions,
            stalled,
            repeated,
            ..Default::default()
        })
    };
    let agg = Aggregate::new(&[w(10, 5, 2), w(4, 0, 0), w(0, 0, 0)], 1);
    check(agg.stalled_waypoints.unwrap().mean, 0.5 / 3.0);
    check(agg.repeated_waypoints.unwrap().mean, 0.2 / 3.0);
    let json = serde_json::to_string(&w(3, 1, 1)).unwrap();
    assert!(json.contains("\"stalled\":1"), "{json}");
    assert!(!serde_json::to_string(&f).unwrap().contains("waypoints"));
}

#[test]
fn auroc_counts_ordered_pairs_and_ties() {
    assert_eq!(auroc(&[3.0, 4.0], &[1.0, 2.0]), Some(1.0));
    assert_eq!(auroc(&[1.0, 2.0], &[3.0, 4.0]), Some(0.0));
    // 2 > 1 and 2 = 2: (1 + 0.5) of 2 pairs; 1 < 2 and 1 = 1: 0.5 of 2.
    assert_eq!(auroc(&[2.0, 1.0], &[1.0, 2.0]), Some(0.5));
    // Against a brute-force count on a spread sample.
    let p: Vec<f64> = (0..37).map(|i| f64::from((i * 7) % 13)).collect();
    let n: Vec<f64> = (0..23).map(|i| f64::from((i * 5) % 11) - 1.0).collect();
    let brute: f64 = p
        .iter()
        .flat_map(|a| {
            n.iter().map(move |b| {
                if a > b {
                    1.0
                } else if a == b {
                    0.5
                } else {
                    0.0
                }
            })
        })
        .sum::<f64>()
        / (37.0 * 23.0);
    assert!((auroc(&p, &n).unwrap() - brute).abs() < 1e-12);
    assert_eq!(auroc(&[], &[1.0]), None);
    assert_eq!(auroc(&[f64::NAN], &[1.0]), None);
}
