//! `avn probe` on a tiny run's checkpoint: three probes per model, scores in [0, 1], the same
//! numbers twice (every draw is seeded), and clear errors.

use crate::train::{TINY, avn, ok, train_run};

#[test]
fn probes_a_checkpoint_deterministically_with_references() {
    let tmp = tempfile::tempdir().unwrap();
    let run = train_run(
        tmp.path(),
        "run",
        &TINY.replace("num_updates = 3", "num_updates = 1"),
    );
    let ckpt = run.join("ckpt-1.avnckpt");
    let probe = || {
        ok(&avn(&[
            "probe",
            ckpt.to_str().unwrap(),
            "--goals",
            "1",
            "--ring",
            "2",
            "--max-hops",
            "2",
            "--untrained",
            "--json",
        ]))
    };
    let first = probe();
    assert_eq!(first, probe(), "the probe is not deterministic");
    let reports: serde_json::Value = serde_json::from_str(&first).unwrap();
    let reports = reports.as_array().unwrap();
    assert_eq!(reports.len(), 3, "checkpoint, untrained, spectrogram");
    assert_eq!(reports[1]["model"], "untrained");
    for r in reports {
        let scores = r["scores"].as_array().unwrap();
        let tasks: Vec<&str> = scores.iter().map(|s| s["task"].as_str().unwrap()).collect();
        assert_eq!(tasks, ["on_goal", "quadrant", "hops"]);
        for s in scores {
            for k in ["fit", "heard", "unheard"] {
                let v = s[k].as_f64().unwrap();
                assert!((0.0..=1.0).contains(&v), "{k} = {v}");
            }
        }
        // 10 val scenes × 1 goal × (goal + 2 rings of 2) × 4 headings.
        assert_eq!(r["views"], 200);
    }
    let bad = avn(&["probe", ckpt.to_str().unwrap(), "--goals", "0"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("at least 1"));
}
