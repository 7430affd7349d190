//! Planar audio buffers.

use crate::{Error, Result, SampleRate};

/// Planar `f32` audio: one `Vec` per channel, all of the same length, at one sample rate.
///
/// Channel 0 is the left ear for binaural audio. The buffer may hold zero frames (a reader decides
/// whether empty audio is acceptable); it always holds at least one channel.
#[derive(Clone, Debug, PartialEq)]
pub struct AudioBuffer {
    sample_rate: SampleRate,
    channels: Vec<Vec<f32>>,
}

impl AudioBuffer {
    /// Makes a buffer from planar channels.
    ///
    /// # Errors
    /// [`Error::ZeroSampleRate`] for a rate of 0, [`Error::NoChannels`] for an empty channel list,
    /// [`Error::RaggedChannels`] when the channels differ in length.
    pub fn new(sample_rate: SampleRate, channels: Vec<Vec<f32>>) -> Result<Self> {
        if sample_rate.0 == 0 {
            return Err(Error::ZeroSampleRate { got: 0 });
        }
        let first = channels.first().ok_or(Error::NoChannels)?.len();
        if let Some((channel, c)) = channels.iter().enumerate().find(|(_, c)| c.len() != first) {
            return Err(Error::RaggedChannels {
                channel,
                expected: first,
                got: c.len(),
            });
        }
        Ok(Self {
            sample_rate,
            channels,
        })
    }

    /// A single-channel buffer.
    ///
    /// # Errors
    /// [`Error::ZeroSampleRate`] for a rate of 0.
    pub fn mono(sample_rate: SampleRate, samples: Vec<f32>) -> Result<Self> {
        Self::new(sample_rate, vec![samples])
    }

    /// The sample rate.
    pub fn sample_rate(&self) -> SampleRate {
        self.sample_rate
    }

    /// The number of channels (at least 1).
    pub fn n_channels(&self) -> usize {
        self.channels.len()
    }

    /// The number of samples per channel.
    pub fn n_frames(&self) -> usize {
        self.channels[0].len()
    }

    /// The duration in seconds.
    pub fn duration_s(&self) -> f64 {
        self.n_frames() as f64 / self.sample_rate.hz()
    }

    /// One channel's samples.
    ///
    /// # Panics
    /// If `idx >= self.n_channels()`.
    pub fn channel(&self, idx: usize) -> &[f32] {
        &self.channels[idx]
    }

    /// All channels, planar.
    pub fn channels(&self) -> &[Vec<f32>] {
        &self.channels
    }

    /// Mutable access to the samples of every channel (lengths cannot change through it).
    pub fn channels_mut(&mut self) -> impl Iterator<Item = &mut [f32]> {
        self.channels.iter_mut().map(Vec::as_mut_slice)
    }

    /// Consumes the buffer and returns its planar channels.
    pub fn into_channels(self) -> Vec<Vec<f32>> {
        self.channels
    }

    /// The largest absolute sample value over all channels (0 for an empty buffer).
    pub fn peak(&self) -> f32 {
        self.channels
            .iter()
            .flatten()
            .fold(0.0_f32, |m, &x| m.max(x.abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_buffers() {
        assert!(matches!(
            AudioBuffer::new(SampleRate(0), vec![vec![0.0]]),
            Err(Error::ZeroSampleRate { got: 0 })
        ));
        assert!(matches!(
            AudioBuffer::new(SampleRate(8), vec![]),
            Err(Error::NoChannels)
        ));
        let err = AudioBuffer::new(SampleRate(8), vec![vec![0.0; 3], vec![0.0; 2]]).unwrap_err();
        assert!(matches!(
            err,
            Error::RaggedChannels {
                channel: 1,
                expected: 3,
                got: 2
            }
        ));
        assert_eq!(err.to_string(), "channel 1 has 2 samples, channel 0 has 3");
    }

    #[test]
    fn peak_and_shape() {
        let b = AudioBuffer::new(SampleRate(4), vec![vec![0.5, -0.75], vec![0.1, 0.2]]).unwrap();
        assert_eq!(b.peak(), 0.75);
        assert_eq!((b.n_channels(), b.n_frames()), (2, 2));
        assert_eq!(b.duration_s(), 0.5);
    }
}
