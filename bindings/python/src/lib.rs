//! `avn._native`: avn's simulator for Python. The Python package `avn` (`python/avn/`) wraps
//! [`core::Core`] into Gymnasium environments; the pure-Rust parts (options, the environments'
//! construction, the parallel stepping and the batching) are usable without Python, as the
//! throughput example does.

pub mod batch;
pub mod core;
pub mod error;
pub mod fields;
pub mod options;
pub mod slots;
pub mod world;

use pyo3::prelude::*;

/// The compiled module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<core::Core>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
