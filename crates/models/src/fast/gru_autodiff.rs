//! The fused GRU recurrence as one node of burn's autodiff graph on flex:
//! [`super::gru_kernels::forward`], whose backward is [`super::gru_kernels::backward`].

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::NoCheckpointing;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Flex};

use super::gru_kernels::{self, GruSaved};
use super::host::{contiguous, tensor, values};

/// The backward step of the recurrence.
#[derive(Debug)]
struct GruBackward;

/// What the backward step needs from the forward.
#[derive(Clone, Debug)]
struct GruState {
    saved: GruSaved,
    masks: Vec<f32>,
    /// Contiguous (made so in the forward).
    w_hh: FlexTensor,
    hidden: usize,
    n: usize,
}

impl Backward<Flex, 4> for GruBackward {
    type State = GruState;

    fn backward(self, ops: Ops<GruState, 4>, grads: &mut Gradients, _: &mut Checkpointer) {
        let [node_gi, node_h0, node_w, node_b] = ops.parents;
        let d_out = contiguous(&grads.consume::<Flex>(&ops.node));
        let s = ops.state;
        let g = gru_kernels::backward(
            values(&d_out),
            s.saved,
            &s.masks,
            values(&s.w_hh),
            s.hidden,
            s.n,
        );
        let (h, rows) = (s.hidden, s.masks.len());
        if let Some(node) = node_gi {
            grads.register::<Flex>(node.id, tensor(g.gi, [rows, 3 * h]));
        }
        if let Some(node) = node_h0 {
            grads.register::<Flex>(node.id, tensor(g.h0, [s.n, h]));
        }
        if let Some(node) = node_w {
            grads.register::<Flex>(node.id, g.w_hh);
        }
        if let Some(node) = node_b {
            grads.register::<Flex>(node.id, tensor(g.b_hh, [3 * h]));
        }
    }
}

/// The recurrence on autodiff-flex tensors (`masks` as plain values), recorded for backward
/// when any input is tracked. Shapes as [`super::gru_kernels`].
pub(super) fn gru(
    gi: FloatTensor<Autodiff<Flex>>,
    h0: FloatTensor<Autodiff<Flex>>,
    masks: Vec<f32>,
    w_hh: FloatTensor<Autodiff<Flex>>,
    b_hh: FloatTensor<Autodiff<Flex>>,
) -> FloatTensor<Autodiff<Flex>> {
    let [n, hidden] = h0.primitive().layout().shape().dims::<2>();
    let (gi_c, h0_c, w_c, b_c) = (
        contiguous(gi.primitive()),
        contiguous(h0.primitive()),
        contiguous(w_hh.primitive()),
        contiguous(b_hh.primitive()),
    );
    let run = |save: bool| {
        gru_kernels::forward(
            values(&gi_c),
            values(&h0_c),
            &masks,
            values(&w_c),
            values(&b_c),
            hidden,
            save,
        )
    };
    let rows = masks.len();
    match GruBackward
        .prepare::<NoCheckpointing>([gi.node(), h0.node(), w_hh.node(), b_hh.node()])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => {
            let (out, saved) = run(true);
            let state = GruState {
                saved: saved.expect("the forward saves when asked to"),
                masks,
                w_hh: w_c,
                hidden,
                n,
            };
            prep.finish(state, tensor(out, [rows, hidden]))
        }
        OpsKind::UnTracked(prep) => prep.finish(tensor(run(false).0, [rows, hidden])),
    }
}
