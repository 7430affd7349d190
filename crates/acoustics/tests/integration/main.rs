//! Integration tests of `avn-acoustics`: oracle, parity and bad-input checks.

// Test code: a failed unwrap is a failed test, with its message.
#![allow(clippy::unwrap_used)]

mod convolution_oracle;
mod determinism;
mod properties;
mod rir;
mod sounds;
mod spectrogram_parity;
mod wav_files;
