#![doc = include_str!("../README.md")]

mod audio;
mod error;
pub mod geometry;
pub mod limits;
pub mod seed;
pub mod simd;
#[cfg(feature = "testing")]
pub mod testing;
mod units;

pub use audio::AudioBuffer;
pub use error::{Error, Result};
pub use geometry::{FloorPlan, Vec3};
pub use units::SampleRate;
