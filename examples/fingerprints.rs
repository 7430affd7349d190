//! Prints a fingerprint of short fixed-seed training runs of each agent, with and without
//! AFSO ([`avn::train::fingerprints`]): the trainer's state digest and the bits of each
//! update's losses, each line led by the SIMD level it ran at. Two builds or two machines that
//! print the same lines train the same bits; `tests/goldens/fingerprints.txt` holds the lines
//! of each level, and `scripts/update_goldens.sh` writes them again.
//!
//! `cargo run --release --example fingerprints -- [UPDATES]` (default 2 updates per run);
//! `AVN_SIMD=scalar|v3|v4` picks the level.

use std::io::Write;

use avn::train::{FINGERPRINT_UPDATES, fingerprints};

fn main() -> anyhow::Result<()> {
    let updates = match std::env::args().nth(1) {
        Some(n) => n.parse()?,
        None => FINGERPRINT_UPDATES,
    };
    let level = avn::core::simd::simd_level().as_str();
    let mut out = std::io::stdout().lock();
    for line in fingerprints(updates)? {
        writeln!(out, "{level} {line}")?;
    }
    Ok(())
}
