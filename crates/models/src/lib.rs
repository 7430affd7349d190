#![doc = include_str!("../README.md")]

mod av_nav;
mod cnn;
mod error;
mod gru;
pub mod init;
mod layers;
mod params;
mod policy;

pub use av_nav::{AvNav, AvNavConfig, Visual};
pub use cnn::{ConvEncoder, audio_cnn, audio_kernel_rule, visual_cnn};
pub use error::{Error, Result};
pub use gru::MaskedGru;
pub use layers::{Conv, Dense, ProjectionHead};
pub use params::parameter_bits;
pub use policy::{
    ActionEvaluation, AgentOutput, AudioEmbedder, AuxContext, AuxiliaryLoss, MapBatch, ObsBatch,
    Policy,
};
