#![doc = include_str!("../README.md")]

mod afso;
mod error;
mod info_nce;

pub use afso::{Afso, AfsoConfig, sample_indices};
pub use error::{Error, Result};
pub use info_nce::info_nce;
