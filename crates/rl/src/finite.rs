//! The divergence guard's checks: a non-finite loss, gradient norm, parameter or policy output
//! stops training with [`Error::Diverged`] before anything is saved from it.

use burn::module::{ModuleVisitor, Param};
use burn::prelude::*;

use crate::{Error, Result};

/// `Ok` when `value` is finite, else [`Error::Diverged`] naming `quantity` at `update`.
pub(crate) fn ensure_finite(update: u64, quantity: &str, value: f32) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::Diverged {
            update,
            quantity: quantity.to_owned(),
            value,
        })
    }
}

struct FirstNonFinite {
    /// The sum of the first parameter tensor whose sum is not finite (a NaN or ±∞ entry, or
    /// entries so large that they overflow).
    found: Option<f32>,
}

impl ModuleVisitor for FirstNonFinite {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        if self.found.is_none() {
            let s = p.val().sum().into_scalar::<f32>();
            if !s.is_finite() {
                self.found = Some(s);
            }
        }
    }
}

/// `Ok` when every parameter of `module` is finite (one sum per tensor), else
/// [`Error::Diverged`].
pub(crate) fn ensure_finite_parameters<M: Module>(update: u64, module: &M) -> Result<()> {
    let mut v = FirstNonFinite { found: None };
    module.visit(&mut v);
    match v.found {
        None => Ok(()),
        Some(s) => ensure_finite(update, "a parameter tensor's sum", s),
    }
}
