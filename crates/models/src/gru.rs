//! A single-layer GRU with per-step episode masks, as SoundSpaces' `RNNStateEncoder`
//! (`docs/reference/soundspaces.md` §6). burn's `nn::Gru` has no masks.

use avn_core::seed::SplitMixRng;
use burn::prelude::*;
use burn::tensor::activation::sigmoid;

use crate::init::orthogonal;
use crate::layers::{Dense, Kernels};

/// The GRU of PyTorch's semantics (gates r, z, n in that order; the reset gate multiplies
/// `W_hn·h + b_hn`), with both bias vectors as PyTorch has them. Before every step the hidden
/// state is multiplied by that step's mask, which is 0 at the first step of an episode.
///
/// Initialisation as SoundSpaces: orthogonal (gain 1) on the whole `weight_ih` (`3H × in`) and
/// `weight_hh` (`3H × H`) matrices, biases 0.
#[derive(Module, Debug)]
pub struct MaskedGru {
    ih: Dense,
    hh: Dense,
    hidden: usize,
    /// Whether avn's fused recurrence ([`crate::fast::try_gru`]) runs where it can, else
    /// burn's tensor operations step by step. Not stored in records.
    fast: bool,
}

impl MaskedGru {
    /// A GRU from `d_in` to `hidden`.
    pub fn new(d_in: usize, hidden: usize, rng: &mut SplitMixRng, device: &Device) -> Self {
        let ih = orthogonal(3 * hidden, d_in, 1.0, rng);
        let hh = orthogonal(3 * hidden, hidden, 1.0, rng);
        Self {
            ih: Dense::from_torch(&ih, vec![0.0; 3 * hidden], d_in, device),
            hh: Dense::from_torch(&hh, vec![0.0; 3 * hidden], hidden, device),
            hidden,
            fast: true,
        }
    }

    /// The GRU with its recurrence run by `kernels` (built with [`Kernels::Avn`]).
    pub fn with_kernels(mut self, kernels: Kernels) -> Self {
        self.fast = kernels == Kernels::Avn;
        self
    }

    /// The hidden size.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// Runs `steps` steps of `n` sequences.
    ///
    /// One input projection serves all steps; each step masks the state, adds the recurrent
    /// projection and applies the gates (in one fused pass on flex with [`Kernels::Avn`]).
    ///
    /// # Shapes
    /// - `x`: `[steps · n, d_in]`, time-major (row `t·n + i` is sequence `i` at step `t`);
    /// - `h0`: `[n, hidden]`;
    /// - `masks`: `[steps · n, 1]`, time-major, 0 or 1;
    /// - returns the outputs `[steps · n, hidden]` (time-major) and the last state `[n, hidden]`.
    ///
    /// # Panics
    /// If the shapes disagree.
    pub fn forward(
        &self,
        x: Tensor<2>,
        h0: Tensor<2>,
        masks: Tensor<2>,
        n: usize,
    ) -> (Tensor<2>, Tensor<2>) {
        let [rows, _] = x.dims();
        let h = self.hidden;
        assert!(
            n > 0 && rows.is_multiple_of(n),
            "x has {rows} rows, not a multiple of n = {n}"
        );
        assert_eq!(h0.dims(), [n, h], "h0 must be [n, hidden]");
        assert_eq!(masks.dims(), [rows, 1], "masks must be [steps · n, 1]");
        let steps = rows / n;
        let gi = self.ih.forward(x);
        if self.fast
            && let Some(out) =
                crate::fast::try_gru(&gi, &h0, &masks, &self.hh.weight.val(), &self.hh.bias.val())
        {
            let last = out.clone().narrow(0, rows - n, n);
            return (out, last);
        }
        let mut state = h0;
        let mut outs = Vec::with_capacity(steps);
        for t in 0..steps {
            let m = masks.clone().narrow(0, t * n, n);
            state = state * m;
            let gi_t = gi.clone().narrow(0, t * n, n);
            let gh = self.hh.forward(state.clone());
            let r = sigmoid(gi_t.clone().narrow(1, 0, h) + gh.clone().narrow(1, 0, h));
            let z = sigmoid(gi_t.clone().narrow(1, h, h) + gh.clone().narrow(1, h, h));
            let cand = (gi_t.narrow(1, 2 * h, h) + r * gh.narrow(1, 2 * h, h)).tanh();
            state = cand.clone() + z * (state - cand);
            outs.push(state.clone());
        }
        let out = if steps == 1 {
            outs.pop().expect("one step")
        } else {
            Tensor::cat(outs, 0)
        };
        (out, state)
    }
}
