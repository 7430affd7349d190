//! One inference step of a policy from host buffers to host results: what rollouts,
//! evaluation, single-environment agents and the inference benchmark all run.

use avn_models::Policy;
use burn::prelude::*;

use crate::Result;
use crate::input::PolicyInput;
use crate::obs::{HostRows, ObsLayout};
use crate::obs_rows::ObsRows;

impl ObsLayout {
    /// The rows of `observations`, one each, without extra views (what inference takes).
    ///
    /// # Errors
    /// An observation that does not fit the layout.
    pub fn host_batch<'a, O: PolicyInput + 'a>(
        &self,
        observations: impl ExactSizeIterator<Item = &'a O>,
    ) -> Result<ObsRows> {
        let layout = ObsLayout {
            extra_views: false,
            ..*self
        };
        ObsRows::from_observations(layout, observations)
    }
}

/// What one step computed, on the host.
#[derive(Clone, Debug)]
pub struct HostStep {
    /// Log-probabilities, `[rows, n_actions]` row-major.
    pub log_probs: Vec<f32>,
    /// State values, `[rows]`.
    pub values: Vec<f32>,
    /// The next GRU states, `[rows, hidden]` row-major.
    pub hidden: Vec<f32>,
}

/// Runs one step of `policy` (on `device`, normally plain) for `masks.len()` rows of host
/// buffers (as [`ObsLayout::batch`] takes them), with the GRU states `hidden`
/// (`[rows, hidden]`) and the masks (0 where a row starts an episode).
///
/// The step runs on a thread of rayon's pool (the caller waits): the kernels' parallel parts
/// then split work from inside the pool, where a caller outside it would hand each part over
/// to the pool and sleep until it is done (at batch 5 the paper network has about ten such
/// parts per step). Measured on the paper network at batch 5: faster in 5 of 5 alternated
/// criterion pairs (3.16–3.78 against 3.35–4.88 ms).
///
/// # Errors
/// [`crate::Error::Model`] when the rows do not hold what the policy reads
/// ([`Policy::take_inputs`]: a layout built for another network).
///
/// # Panics
/// If `host` does not hold `masks.len()` rows.
pub fn policy_step<A: Policy>(
    policy: &A,
    layout: &ObsLayout,
    host: HostRows<'_>,
    hidden: &[f32],
    masks: &[f32],
    device: &Device,
) -> Result<HostStep> {
    // burn's modules are `Send`, not `Sync`: the pool's thread gets a clone (shared weights).
    let policy = policy.clone();
    rayon::scope(move |_| step_in_pool(&policy, layout, host, hidden, masks, device))
}

/// [`policy_step`]'s body.
fn step_in_pool<A: Policy>(
    policy: &A,
    layout: &ObsLayout,
    host: HostRows<'_>,
    hidden: &[f32],
    masks: &[f32],
    device: &Device,
) -> Result<HostStep> {
    let (rows, h) = (masks.len(), policy.hidden_size());
    assert_eq!(host.rows(), rows, "one mask per row");
    let out = policy.forward(
        policy.take_inputs(layout.batch(host, device))?,
        Tensor::from_data(TensorData::new(hidden.to_vec(), [rows, h]), device),
        Tensor::from_data(TensorData::new(masks.to_vec(), [rows, 1]), device),
        rows,
    );
    let host = |x: Tensor<2>| -> Vec<f32> {
        x.into_data()
            .try_to_vec::<f32>()
            .expect("the model computes in f32")
    };
    Ok(HostStep {
        log_probs: host(avn_models::fast::log_softmax(out.logits)),
        values: host(out.values),
        hidden: host(out.hidden),
    })
}
