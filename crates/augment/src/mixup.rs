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
}

impl PartialEq for MixUp {
    fn eq(&self, other: &Self) -> bool {
        self.alpha == other.alpha
    }
}
