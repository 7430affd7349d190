//! The training goldens: the fingerprints of short fixed-seed training runs
//! ([`avn::train::fingerprints`]) at this process's SIMD level against
//! `tests/goldens/fingerprints.txt`. A change that moves a bit of training fails here; one that
//! means to (a new kernel, another order of summation) writes the goldens again with
//! `scripts/update_goldens.sh` and says why in its commit message. `.ci/run` runs this test at
//! every level the CPU has (its name holds `simd`).

use avn::core::simd::simd_level;
use avn::train::{FINGERPRINT_UPDATES, fingerprints};

const GOLDENS: &str = "tests/goldens/fingerprints.txt";

#[test]
fn simd_training_fingerprints_match_the_goldens() {
    let level = simd_level().as_str();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(GOLDENS);
    let text = std::fs::read_to_string(&path).unwrap();
    let want: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix(level)?.strip_prefix(' '))
        .collect();
    let got = fingerprints(FINGERPRINT_UPDATES).unwrap();
    if want.is_empty() {
        // Only a level no machine has recorded yet (v4 before an AVX-512 machine ran it).
        eprintln!(
            "note: {GOLDENS} has no lines for SIMD level {level}; scripts/update_goldens.sh \
             adds them. This machine's lines:\n{}",
            got.iter()
                .map(|l| format!("{level} {l}"))
                .collect::<Vec<_>>()
                .join("\n")
        );
        return;
    }
    assert_eq!(
        got, want,
        "training at SIMD level {level} moved from {GOLDENS}: a kernel's order of summation, the \
         initialisation or the data changed. If that was meant, run scripts/update_goldens.sh and \
         say why in the commit message."
    );
}
