//! The checks a [`crate::Policy::take_inputs`] makes: an input the network reads is present,
//! one it has no input for is absent. Both name the network in their error.

use crate::{Error, Result};

/// `input` out of `value`, or [`Error::Inputs`] naming `network` when the batch lacks it.
pub fn present<T>(network: &'static str, input: &'static str, value: Option<T>) -> Result<T> {
    value.ok_or(Error::Inputs {
        network,
        input,
        reason: "is missing: the network reads it (was the layout built for this network?)",
    })
}

/// Nothing, or [`Error::Inputs`] naming `network` when the batch holds `input`, which the
/// network does not read (a layout built for another network).
pub fn absent<T>(network: &'static str, input: &'static str, value: &Option<T>) -> Result<()> {
    match value {
        None => Ok(()),
        Some(_) => Err(Error::Inputs {
            network,
            input,
            reason: "is present, but the network has no input for it (was the layout built for \
                     this network?)",
        }),
    }
}
