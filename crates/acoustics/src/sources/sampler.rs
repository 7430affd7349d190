//! The `SourceSampler` seam: where the environment gets alternative source signals.

use rand_core::Rng;

use super::SoundId;

/// A drawn source: the signal and the id that re-makes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    /// Which sound this is.
    pub id: SoundId,
    /// The mono signal, at the sampler's sample rate.
    pub signal: Vec<f32>,
}

/// Draws source signals from an RNG.
///
/// The environment calls it (AFSO's per-step alternative source and per-episode sound swap);
/// `avn-augment` implements it, and the facade injects it, so that the two crates stay siblings.
/// All randomness comes from `rng`: the same RNG state gives the same source.
pub trait SourceSampler: Send + Sync {
    /// Draws one source.
    fn sample(&self, rng: &mut dyn Rng) -> Source;

    /// The length of every drawn signal, in samples.
    fn n_samples(&self) -> usize;
}
