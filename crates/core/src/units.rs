//! Unit newtypes.

use std::fmt;

/// A sample rate in hertz (samples per second per channel).
///
/// A valid rate is non-zero; constructors that take one ([`crate::AudioBuffer::new`]) reject 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SampleRate(pub u32);

impl SampleRate {
    /// The rate in hertz as `f64`, for time arithmetic.
    pub fn hz(self) -> f64 {
        f64::from(self.0)
    }

    /// The number of samples in `seconds` at this rate, rounded to the nearest sample.
    pub fn samples_in(self, seconds: f64) -> usize {
        (seconds * self.hz()).round().max(0.0) as usize
    }
}

impl fmt::Display for SampleRate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} Hz", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_in_rounds() {
        assert_eq!(SampleRate(16_000).samples_in(1.0), 16_000);
        assert_eq!(SampleRate(44_100).samples_in(0.3), 13_230);
        assert_eq!(SampleRate(44_100).to_string(), "44100 Hz");
    }
}
