//! Seed helpers: one experiment seed, many independent and reproducible streams.
//!
//! avn never draws from a thread-local or OS random source. A run has one `u64` seed; each
//! component (an environment, a sampler, the trainer) gets its own stream through [`derive()`],
//! so adding a component does not shift the draws of the others.

/// The SplitMix64 finaliser (Steele, Lea and Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a bijective 64-bit mixer with good avalanche.
pub fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// Derives the seed of stream `stream` from a parent seed.
///
/// Deterministic; distinct `(parent, stream)` pairs give distinct seeds with overwhelming
/// probability, and `derive(s, 0) != s`.
pub fn derive(parent: u64, stream: u64) -> u64 {
    splitmix64(splitmix64(parent) ^ splitmix64(stream.wrapping_add(0xD1B5_4A32_D192_ED03)))
}

/// Derives a seed from a parent seed and a name (for example a sound or scene name), with the
/// FNV-1a hash of the name as the stream index.
pub fn derive_named(parent: u64, name: &str) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    derive(parent, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_values() {
        // Reference value of SplitMix64 from its published test vector (seed 0, first output).
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(derive(7, 3), derive(7, 3));
        assert_ne!(derive(7, 3), derive(7, 4));
        assert_ne!(derive(7, 0), 7);
        assert_ne!(derive_named(1, "telephone"), derive_named(1, "siren"));
    }
}
