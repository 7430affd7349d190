#![doc = include_str!("../README.md")]

mod afso_sampler;
mod error;
mod mixup;
mod reverse;

pub use afso_sampler::{AfsoSampler, AfsoSamplerConfig};
pub use error::{Error, Result};
pub use mixup::MixUp;
pub use reverse::Reverse;
