//! Sensors: the binaural audio observation and where its impulse responses come from.

mod audio;
mod rir_source;

pub use audio::{AudioKey, AudioSensor};
pub use rir_source::{EAR_HEIGHT_M, RenderedRirs, RirSource, SOURCE_HEIGHT_M};
