//! The committed results reproduce from the committed checkpoints on a fresh clone: a
//! checkpoint of `pretrained/unheard/`, evaluated again on the experiment's 1 000 unheard
//! episodes, gives the episodes recorded in `docs/experiments/unheard/`.

use std::path::Path;

use avn::train::{EvalRecord, evaluate_checkpoint};

/// The experiment's primary evaluation (test scenes × unheard test sounds, 1 000 episodes,
/// seed 0) of AV-NAV + AFSO seed 2's last checkpoint, a weights-only file (`avn weights`),
/// against the record the experiment wrote from the full checkpoint.
///
/// The record was made on an AVX2 machine; another instruction-set level may round a logit
/// differently and, rarely, flip one sampled action, which changes that episode from there on.
/// So the test asks for nearly every episode to be equal bit for bit and for the mean SPL to
/// lie within the record's 95 % interval, not for every bit: on the machine that made the
/// record all 1 000 were equal.
#[test]
fn a_pretrained_checkpoint_repeats_its_recorded_unheard_evaluation() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = "av_nav_afso_cpu-seed2";
    let ckpt = root.join(format!("pretrained/unheard/{run}/ckpt-1550.avnckpt"));
    let record =
        EvalRecord::read(&root.join(format!("docs/experiments/unheard/{run}/eval-unheard.json")))
            .unwrap();
    assert_eq!(record.episodes.len(), 1000);
    let got = evaluate_checkpoint(
        &ckpt,
        None,
        &record.scenes,
        &record.sounds,
        record.episodes.len(),
        0,
        Default::default(),
    )
    .unwrap();
    assert_eq!(got.len(), record.episodes.len());
    let equal = got
        .iter()
        .zip(&record.episodes)
        .filter(|(a, b)| a == b)
        .count();
    let spl = got.iter().map(|m| m.spl).sum::<f64>() / got.len() as f64;
    let r = &record.results.spl;
    eprintln!(
        "{run}: {equal} of 1000 episodes equal; SPL {spl:.4}, recorded {:.4} [{:.4}, {:.4}]",
        r.mean, r.lo, r.hi
    );
    assert!(equal >= 950, "only {equal} of 1000 episodes repeat");
    assert!(
        (r.lo..=r.hi).contains(&spl),
        "SPL {spl} outside the record's interval"
    );
}
