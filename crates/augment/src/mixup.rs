//! Mix-up of two sounds with `λ ~ Beta(α, α)` (Zhang et al., "mixup", ICLR 2018).

use avn_acoustics::sources::SoundSet;
use avn_core::{AudioBuffer, AudioTransform};
use rand::{Rng, RngExt};
use rand_distr::{Beta, Distribution};

use crate::{Error, Result};

/// Mixes two sounds as `λ·a + (1 − λ)·b` with `λ ~ Beta(α, α)` (AFSO's released code uses
/// `α = 1`, i.e. `λ` uniform on `[0, 1]`).
#[derive(Clone, Copy, Debug)]
pub struct MixUp {
    alpha: f32,
    beta: Beta<f32>,
}

impl MixUp {
    /// # Errors
    /// [`Error::Alpha`] unless `α` is positive and finite.
    pub fn new(alpha: f32) -> Result<Self> {
        if !(alpha.is_finite() && alpha > 0.0) {
            return Err(Error::Alpha { alpha });
        }
        let beta = Beta::new(alpha, alpha).map_err(|_| Error::Alpha { alpha })?;
        Ok(Self { alpha, beta })
    }

    /// The Beta parameter `α`.
    pub fn alpha(&self) -> f32 {
        self.alpha
    }

    /// Draws `λ ~ Beta(α, α)`, in `[0, 1]`.
    pub fn lambda(&self, rng: &mut dyn Rng) -> f32 {
        self.beta.sample(rng).clamp(0.0, 1.0)
    }

    /// `λ·a + (1 − λ)·b`.
    ///
    /// # Panics
    /// If `a` and `b` differ in length.
    pub fn mix(a: &[f32], b: &[f32], lambda: f32) -> Vec<f32> {
        assert_eq!(a.len(), b.len(), "mixed sounds must have the same length");
        a.iter()
            .zip(b)
            .map(|(&x, &y)| lambda * x + (1.0 - lambda) * y)
            .collect()
    }
}

impl MixUp {
    /// A transform that mixes whatever it is applied to with a random sound of `pool`, so that
    /// mix-up composes with other transforms in an [`avn_core::Chain`].
    pub fn with_pool(self, pool: SoundSet) -> MixWithPool {
        MixWithPool { mixup: self, pool }
    }
}

/// [`MixUp`] with a pool of partner sounds: `x ← λ·x + (1 − λ)·s` for a pool sound `s` drawn
/// uniformly and `λ ~ Beta(α, α)`, the same `s` and `λ` for every channel.
#[derive(Clone, Debug)]
pub struct MixWithPool {
    mixup: MixUp,
    pool: SoundSet,
}

impl AudioTransform for MixWithPool {
    /// # Panics
    /// If the audio's length differs from the pool's clip length.
    fn apply(&self, audio: &mut AudioBuffer, rng: &mut dyn Rng) {
        let (_, partner) = self.pool.at(rng.random_range(0..self.pool.len()));
        let lambda = self.mixup.lambda(rng);
        for ch in audio.channels_mut() {
            assert_eq!(
                ch.len(),
                partner.len(),
                "audio length vs the pool's clip length"
            );
            for (x, &y) in ch.iter_mut().zip(partner.iter()) {
                *x = lambda * *x + (1.0 - lambda) * y;
            }
        }
    }
}

impl PartialEq for MixUp {
    fn eq(&self, other: &Self) -> bool {
        self.alpha == other.alpha
    }
}
