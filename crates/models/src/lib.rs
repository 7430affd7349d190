#![doc = include_str!("../README.md")]

mod av_nav;
mod av_wan;
mod cnn;
mod error;
pub mod fast;
mod gru;
pub mod init;
pub mod inputs;
mod layers;
mod params;
mod policy;

pub use av_nav::{AvNav, AvNavConfig, AvNavInputs, Visual};
pub use av_wan::{AvWan, AvWanConfig, AvWanInputs, MASKED_LOGIT};
pub use cnn::{
    ConvEncoder, Stack, VISUAL_STACK, audio_cnn, audio_kernel_rule, map_cnn, map_kernel_rule,
    visual_cnn, wan_audio_cnn,
};
pub use error::{Error, Result};
pub use gru::MaskedGru;
pub use layers::{Conv, Dense, Kernels, ProjectionHead};
pub use params::parameter_bits;
pub use policy::{
    ActionEvaluation, AgentOutput, AudioEmbedder, AuxContext, AuxNeeds, AuxiliaryLoss, MapBatch,
    ObsBatch, Policy,
};
