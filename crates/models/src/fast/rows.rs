//! Row sums and their adjoint, the expansion of a column, on flex with autodiff: the two
//! reductions the losses are built from ([`crate::fast::sum_rows`], [`crate::fast::expand_cols`]),
//! each summing in one fixed order.
//!
//! burn-flex's `sum`, `sum_dim` and `mean` sum in SIMD lanes as wide as the CPU has (8 values
//! with AVX2, 16 with AVX-512), whatever `AVN_SIMD` says, and burn's autodiff sums a broadcast
//! operand's gradient with `sum_dim`; so a loss written with them rounds differently on another
//! CPU. `sum_rows` sums each row left to right; `expand_cols` repeats a column, and the
//! gradient of each is the other.

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::NoCheckpointing;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Flex};

use super::host::{contiguous, tensor, values};

/// `[rows, cols]` → `[rows, 1]`: each row's values summed left to right.
pub(super) fn sum_rows_forward(x: &FlexTensor) -> FlexTensor {
    let [rows, cols] = x.layout().shape().dims::<2>();
    let x = contiguous(x);
    let sums: Vec<f32> = if cols == 0 {
        vec![0.0; rows]
    } else {
        values(&x)
            .chunks_exact(cols)
            .map(|r| r.iter().fold(0.0_f32, |s, &v| s + v))
            .collect()
    };
    tensor(sums, [rows, 1])
}

/// `[rows, 1]` → `[rows, cols]`: each row's value repeated.
pub(super) fn expand_cols_forward(v: &FlexTensor, cols: usize) -> FlexTensor {
    let rows = v.layout().shape().dims::<2>()[0];
    let v = contiguous(v);
    let out: Vec<f32> = values(&v)
        .iter()
        .flat_map(|&x| std::iter::repeat_n(x, cols))
        .collect();
    tensor(out, [rows, cols])
}

/// The backward of [`sum_rows`]: the gradient of each sum expanded over its row.
#[derive(Debug)]
struct SumRowsBackward;

impl Backward<Flex, 1> for SumRowsBackward {
    type State = usize;

    fn backward(self, ops: Ops<usize, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let [node] = ops.parents;
        let dy = grads.consume::<Flex>(&ops.node);
        if let Some(node) = node {
            grads.register::<Flex>(node.id, expand_cols_forward(&dy, ops.state));
        }
    }
}

/// The backward of [`expand_cols`]: each row's gradient summed left to right.
#[derive(Debug)]
struct ExpandColsBackward;

impl Backward<Flex, 1> for ExpandColsBackward {
    type State = ();

    fn backward(self, ops: Ops<(), 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let [node] = ops.parents;
        let dy = grads.consume::<Flex>(&ops.node);
        if let Some(node) = node {
            grads.register::<Flex>(node.id, sum_rows_forward(&dy));
        }
    }
}

/// [`sum_rows_forward`] recorded for backward.
pub(super) fn sum_rows(x: FloatTensor<Autodiff<Flex>>) -> FloatTensor<Autodiff<Flex>> {
    let cols = x.primitive().layout().shape().dims::<2>()[1];
    let y = sum_rows_forward(x.primitive());
    match SumRowsBackward
        .prepare::<NoCheckpointing>([x.node()])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => prep.finish(cols, y),
        OpsKind::UnTracked(prep) => prep.finish(y),
    }
}

/// [`expand_cols_forward`] recorded for backward.
pub(super) fn expand_cols(
    v: FloatTensor<Autodiff<Flex>>,
    cols: usize,
) -> FloatTensor<Autodiff<Flex>> {
    let y = expand_cols_forward(v.primitive(), cols);
    match ExpandColsBackward
        .prepare::<NoCheckpointing>([v.node()])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => prep.finish((), y),
        OpsKind::UnTracked(prep) => prep.finish(y),
    }
}
