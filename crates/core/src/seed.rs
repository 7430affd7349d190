//! Seed helpers: one experiment seed, many independent and reproducible streams.
//!
//! avn never draws from a thread-local or OS random source. A run has one `u64` seed; each
//! component (an environment, a sampler, the trainer) gets its own stream through [`derive()`],
//! so adding a component does not shift the draws of the others.

/// The SplitMix64 finaliser (Steele, Lea and Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a bijective 64-bit mixer with good avalanche.
#[inline]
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

/// A small RNG whose whole state is one `u64` (SplitMix64 as a generator, Steele et al. 2014):
/// the state can be written into a checkpoint and restored, which `rand`'s `StdRng` cannot.
///
/// Each draw advances the state by the golden-ratio increment and returns its SplitMix64 mix.
/// Not cryptographic; statistically strong enough for sampling actions, shuffles and
/// augmentation draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SplitMixRng {
    state: u64,
}

impl SplitMixRng {
    /// A generator started from `seed` (mixed first, so nearby seeds give unrelated streams).
    pub fn new(seed: u64) -> Self {
        Self {
            state: splitmix64(seed ^ 0x5EED_5EED_5EED_5EED),
        }
    }

    /// The whole state, for a checkpoint.
    pub fn state(&self) -> u64 {
        self.state
    }

    /// A generator at a saved `state` (the inverse of [`SplitMixRng::state`]).
    pub fn from_state(state: u64) -> Self {
        Self { state }
    }

    /// A uniform draw in `[0, 1)` with 24 random bits (an `f32`'s mantissa).
    pub fn uniform_f32(&mut self) -> f32 {
        (rand_core::Rng::next_u32(self) >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// A uniform index in `0..n` (Lemire's multiply-shift; the bias is below 2⁻³² for the
    /// sizes avn uses).
    ///
    /// # Panics
    /// If `n` is 0.
    pub fn below(&mut self, n: usize) -> usize {
        assert!(n > 0, "below(0) has no value");
        ((u128::from(rand_core::Rng::next_u64(self)) * n as u128) >> 64) as usize
    }
}

impl rand_core::TryRng for SplitMixRng {
    type Error = core::convert::Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        Ok((self.try_next_u64()? >> 32) as u32)
    }

    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        // `splitmix64` adds the increment itself; the state steps by the same increment.
        let out = splitmix64(self.state);
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        Ok(out)
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        for chunk in dst.chunks_mut(8) {
            let v = self.try_next_u64()?.to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
        Ok(())
    }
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

    #[test]
    fn split_mix_rng_restores_from_its_state() {
        let mut a = SplitMixRng::new(9);
        let _ = (a.below(10), a.uniform_f32());
        let mut b = SplitMixRng::from_state(a.state());
        let xs: Vec<usize> = (0..20).map(|_| a.below(1000)).collect();
        let ys: Vec<usize> = (0..20).map(|_| b.below(1000)).collect();
        assert_eq!(xs, ys);
        // SplitMix64's published first output for state 0 (the generator form).
        let mut z = SplitMixRng::from_state(0);
        assert_eq!(rand_core::Rng::next_u64(&mut z), 0xE220_A839_7B1D_CDAF);
        let u: Vec<f32> = (0..1000).map(|_| z.uniform_f32()).collect();
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mean = u.iter().sum::<f32>() / 1000.0;
        assert!((mean - 0.5).abs() < 0.05, "{mean}");
    }
}
