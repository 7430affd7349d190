//! The `AudioTransform` seam: a seeded, in-place change to an audio buffer.
//!
//! It lives in core so that the environment (which applies transforms) and `avn-augment` (which
//! implements them) stay siblings.

use rand_core::Rng;

use crate::AudioBuffer;

/// A stochastic, in-place transformation of audio (time reversal, mixing, gain, …).
///
/// Implementations draw all their randomness from `rng`, so the same RNG state gives the same
/// bits. Closures `Fn(&mut AudioBuffer, &mut dyn Rng)` implement it too, for quick experiments.
pub trait AudioTransform: Send + Sync {
    /// Transforms `audio` in place.
    fn apply(&self, audio: &mut AudioBuffer, rng: &mut dyn Rng);
}

impl<F> AudioTransform for F
where
    F: Fn(&mut AudioBuffer, &mut dyn Rng) + Send + Sync,
{
    fn apply(&self, audio: &mut AudioBuffer, rng: &mut dyn Rng) {
        self(audio, rng);
    }
}

/// Transforms applied one after the other, in order.
#[derive(Default)]
pub struct Chain(pub Vec<Box<dyn AudioTransform>>);

impl AudioTransform for Chain {
    fn apply(&self, audio: &mut AudioBuffer, rng: &mut dyn Rng) {
        for t in &self.0 {
            t.apply(audio, rng);
        }
    }
}

impl std::fmt::Debug for Chain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Chain({} transforms)", self.0.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SampleRate;

    struct Counter(u64);
    impl rand_core::TryRng for Counter {
        type Error = core::convert::Infallible;
        fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
            Ok(self.try_next_u64()? as u32)
        }
        fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
            self.0 += 1;
            Ok(self.0)
        }
        fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
            dst.fill(0);
            Ok(())
        }
    }

    #[test]
    fn closures_chain_in_order() {
        let double = |a: &mut AudioBuffer, _: &mut dyn Rng| {
            a.channels_mut().flatten().for_each(|x| *x *= 2.0)
        };
        let add_draw = |a: &mut AudioBuffer, r: &mut dyn Rng| {
            let d = r.next_u64() as f32;
            a.channels_mut().flatten().for_each(|x| *x += d);
        };
        let chain = Chain(vec![Box::new(double), Box::new(add_draw)]);
        let mut a = AudioBuffer::mono(SampleRate(8), vec![1.0, 2.0]).unwrap();
        chain.apply(&mut a, &mut Counter(0));
        assert_eq!(a.channel(0), [3.0, 5.0]);
    }
}
