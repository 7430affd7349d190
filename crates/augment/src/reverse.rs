//! Time reversal with probability `p`.

use rand::{Rng, RngExt};

use crate::{Error, Result};

/// Reverses a sound in time with probability `p` (AFSO's reversal augmentation, `p = 0.5`):
/// it draws whether to, and the [`avn_acoustics::sources::SoundId`] it is part of records the
/// draw and reverses the clip when it is rendered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reverse {
    p: f32,
}

impl Reverse {
    /// # Errors
    /// [`Error::Probability`] unless `0 ≤ p ≤ 1`.
    pub fn new(p: f32) -> Result<Self> {
        if (0.0..=1.0).contains(&p) {
            Ok(Self { p })
        } else {
            Err(Error::Probability { p })
        }
    }

    /// The probability of reversing.
    pub fn p(&self) -> f32 {
        self.p
    }

    /// Draws whether to reverse. Consumes one draw from `rng` even when `p` is 0 or 1, so that
    /// switching an ablation does not shift the RNG stream of what follows.
    pub fn draw(&self, rng: &mut dyn Rng) -> bool {
        rng.random::<f32>() < self.p
    }
}
