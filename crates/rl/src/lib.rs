#![doc = include_str!("../README.md")]

pub mod advantage;
mod agent;
mod checkpoint;
mod data_parallel;
mod error;
mod evaluate;
pub mod files;
mod finite;
mod grad_clip;
mod input;
mod minibatch;
mod obs;
mod obs_rows;
mod policy_step;
mod ppo;
mod ppo_loss;
mod rollout;
mod sample;
mod trainer;
mod window;

pub use agent::PolicyAgent;
pub use checkpoint::{StateDigest, checkpoint_update, frame_checkpoint, load_model, weights_only};
pub use error::{Error, Result};
pub use evaluate::{EvalConfig, evaluate_policy};
pub use files::{AppendFile, write_atomic};
pub use grad_clip::clip_global_norm;
pub use input::{MapInputs, PolicyAction, PolicyInput};
pub use obs::{HostRows, MapLayout, ObsField, ObsLayout};
pub use obs_rows::ObsRows;
pub use policy_step::{HostStep, policy_step};
pub use ppo::{AuxStat, Ppo, PpoConfig, UpdateStats, WeightedAux};
pub use ppo_loss::{PpoBatch, PpoLoss, ppo_loss};
pub use rollout::Rollout;
pub use sample::{ActionChoice, sample_actions};
pub use trainer::{Trainer, TrainerConfig, UpdateReport, UpdateSeconds};
pub use window::{EpisodeWindow, WindowMeans};
