//! avn-models' integration tests (one binary: burn links once).
#![allow(clippy::unwrap_used)]

mod av_nav;
mod av_wan;
mod fast_kernels;
mod fixed_order;
mod gru;
