//! Mix-up of two sounds with `λ ~ Beta(α, α)` (Zhang et al., "mixup", ICLR 2018).

use rand::Rng;
use rand_distr::{Beta, Distribution};

use crate::{Error, Result};

/// Draws the weight `λ ~ Beta(α, α)` of a mix `λ·a + (1 − λ)·b` (AFSO's released code uses
/// `α = 1`, i.e. `λ` uniform on `[0, 1]`); the mix itself is a
/// [`avn_acoustics::sources::SoundId::Mix`], made when the id is rendered.
#[derive(Clone, Copy, Debug)]
pub struct MixUp {
    alpha: f32,
    beta: Beta<f32>,
}

impl MixUp {
    /// The largest `α`: Beta(1000, 1000) already draws λ within ±0.05 of 0.5 almost always, and
    /// far larger values overflowed the sampler into NaN (3e38 passed until 2026-12-22).
    pub const MAX_ALPHA: f32 = 1000.0;

    /// # Errors
    /// [`Error::Alpha`] unless `α` is in `(0, MAX_ALPHA]`.
    pub fn new(alpha: f32) -> Result<Self> {
        if !(alpha.is_finite() && alpha > 0.0 && alpha <= Self::MAX_ALPHA) {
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
}

impl PartialEq for MixUp {
    fn eq(&self, other: &Self) -> bool {
        self.alpha == other.alpha
    }
}

#[cfg(test)]
mod alpha_tests {
    use super::*;

    #[test]
    fn alpha_is_bounded_and_the_largest_draws_finite_lambdas() {
        for bad in [0.0, -1.0, f32::NAN, 1000.5, 3e38] {
            assert!(MixUp::new(bad).is_err(), "{bad}");
        }
        let m = MixUp::new(MixUp::MAX_ALPHA).unwrap();
        let mut rng = avn_core::seed::SplitMixRng::new(7);
        for _ in 0..1000 {
            let l = m.lambda(&mut rng);
            assert!(l.is_finite() && (l - 0.5).abs() < 0.1, "{l}");
        }
    }
}
