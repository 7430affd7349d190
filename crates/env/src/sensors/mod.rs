//! Sensors: the binaural audio observation and where its impulse responses come from, and
//! depth images by ray casting.

mod audio;
mod depth;
mod rir_source;

pub use audio::{AudioKey, AudioSensor};
pub use depth::{DepthCamera, DepthConfig, material_colour};
pub use rir_source::{EAR_HEIGHT_M, Listening, RenderedRirs, RirSource, SOURCE_HEIGHT_M};
