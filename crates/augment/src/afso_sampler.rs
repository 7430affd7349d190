//! The alternative-source sampler of the released AFSO code.

use avn_acoustics::SourceSampler;
use avn_acoustics::sources::{ClipRef, SoundId, SoundSet, Source};
use rand::{Rng, RngExt};

use crate::{MixUp, Result, Reverse};

/// Settings of an [`AfsoSampler`]; the default is the released AFSO code (`MIX: True`,
/// reversal `p = 0.5`, `λ ~ Beta(1, 1)`; `docs/reference/av_wan_and_afso.md` §2.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AfsoSamplerConfig {
    /// Probability of reversing each drawn clip (0 turns reversal off).
    pub reverse_p: f32,
    /// `Some(α)`: mix two clips with `λ ~ Beta(α, α)`; `None`: draw a single clip.
    pub mixup_alpha: Option<f32>,
}

impl Default for AfsoSamplerConfig {
    fn default() -> Self {
        Self {
            reverse_p: 0.5,
            mixup_alpha: Some(1.0),
        }
    }
}

impl AfsoSamplerConfig {
    /// Validates the settings and binds them to the training sounds.
    ///
    /// # Errors
    /// [`crate::Error::Probability`] or [`crate::Error::Alpha`] for values out of range.
    pub fn build(&self, sounds: SoundSet) -> Result<AfsoSampler> {
        Ok(AfsoSampler {
            sounds,
            reverse: Reverse::new(self.reverse_p)?,
            mixup: self.mixup_alpha.map(MixUp::new).transpose()?,
        })
    }
}

/// Draws AFSO's alternative sources: a fresh mix of two training sounds per call, each reversed
/// with probability `p`. The same sampler serves both hooks of the released code: the per-step
/// positive view (the same RIR with another source) and the per-episode swap of the agent's own
/// sound at training resets.
#[derive(Clone, Debug)]
pub struct AfsoSampler {
    sounds: SoundSet,
    reverse: Reverse,
    mixup: Option<MixUp>,
}

impl AfsoSampler {
    /// The sounds it draws from.
    pub fn sounds(&self) -> &SoundSet {
        &self.sounds
    }

    fn clip(&self, idx: usize, rng: &mut dyn Rng) -> ClipRef {
        ClipRef {
            name: self.sounds.at(idx).0.to_owned(),
            reversed: self.reverse.draw(rng),
        }
    }
}

impl SourceSampler for AfsoSampler {
    fn sample(&self, rng: &mut dyn Rng) -> Source {
        let n = self.sounds.len();
        let first = rng.random_range(0..n);
        let a = self.clip(first, rng);
        let id = match &self.mixup {
            None => SoundId::Clip(a),
            Some(mixup) => {
                // Two different sounds when there are two (the released code samples without
                // replacement).
                let second = if n > 1 {
                    (first + 1 + rng.random_range(0..n - 1)) % n
                } else {
                    first
                };
                let b = self.clip(second, rng);
                SoundId::Mix {
                    a,
                    b,
                    lambda: mixup.lambda(rng),
                }
            }
        };
        let signal = id
            .render(&self.sounds)
            .expect("the id names sounds of this set");
        Source { id, signal }
    }

    fn n_samples(&self) -> usize {
        self.sounds.n_samples()
    }
}
