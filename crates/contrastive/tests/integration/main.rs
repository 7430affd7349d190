//! Integration tests of `avn-contrastive`.
#![allow(clippy::unwrap_used, missing_docs)]

mod afso;
mod info_nce;
