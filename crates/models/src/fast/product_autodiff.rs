//! Products through avn's GEMM ([`super::gemm`]), forward and backward, each one node of burn's
//! autodiff graph on flex: a linear layer `y = x·W + b` ([`dense`]) and a plain product
//! `C = A·B` ([`matmul`], `dA = dC·Bᵀ`, `dB = Aᵀ·dC`); and their plain forwards.
//!
//! With `x` `[rows, in]`, `W` `[in, out]`, `b` `[out]` and the output gradient `dY`
//! `[rows, out]`: `dx = dY·Wᵀ`, `dW = xᵀ·dY`, `db[j] = Σ_rows dY[r, j]` summed in row order.
//! Every sum runs in one fixed order, so the layer gives the same bits on every machine (burn's
//! `matmul` runs the `gemm` crate, whose blocking follows the CPU's caches).

use burn::backend::autodiff::NodeId;
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::NoCheckpointing;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Flex};

use super::gemm::gemm;
use super::host::{contiguous, tensor, values};
use crate::init::transpose;

/// `x·W + b` on contiguous flex tensors: `[rows, out]`.
pub(super) fn dense_forward(x: &FlexTensor, w: &FlexTensor, b: &FlexTensor) -> FlexTensor {
    let [rows, d_in] = x.layout().shape().dims::<2>();
    let [wi, d_out] = w.layout().shape().dims::<2>();
    assert_eq!(wi, d_in, "dense of [{rows}, {d_in}] by [{wi}, {d_out}]");
    let (x, w, b) = (contiguous(x), contiguous(w), contiguous(b));
    let mut y = gemm(values(&x), values(&w), rows, d_in, d_out);
    for row in y.chunks_exact_mut(d_out.max(1)) {
        for (v, bias) in row.iter_mut().zip(values(&b)) {
            *v += bias;
        }
    }
    tensor(y, [rows, d_out])
}

/// The gradients of `C = A·B` (`a` `[m, k]`, `b` `[k, n]`, both contiguous) for `dC` (`dc`,
/// `[m, n]`), registered for the tracked operands: `dA = dC·Bᵀ`, `dB = Aᵀ·dC`.
fn register_product_grads(
    grads: &mut Gradients,
    [id_a, id_b]: [Option<NodeId>; 2],
    a: &FlexTensor,
    b: &FlexTensor,
    dc: &[f32],
) {
    let [m, k] = a.layout().shape().dims::<2>();
    let n = b.layout().shape().dims::<2>()[1];
    if let Some(id) = id_a {
        let b_t = transpose(values(b), k, n);
        grads.register::<Flex>(id, tensor(gemm(dc, &b_t, m, n, k), [m, k]));
    }
    if let Some(id) = id_b {
        let a_t = transpose(values(a), m, k);
        grads.register::<Flex>(id, tensor(gemm(&a_t, dc, k, m, n), [k, n]));
    }
}

/// The backward step; its state is the forward's input and weight (contiguous, shared).
#[derive(Debug)]
struct DenseBackward;

impl Backward<Flex, 3> for DenseBackward {
    type State = (FlexTensor, FlexTensor);

    fn backward(
        self,
        ops: Ops<(FlexTensor, FlexTensor), 3>,
        grads: &mut Gradients,
        _: &mut Checkpointer,
    ) {
        let [node_x, node_w, node_b] = ops.parents;
        let dy = contiguous(&grads.consume::<Flex>(&ops.node));
        let (x, w) = ops.state;
        let d_out = w.layout().shape().dims::<2>()[1];
        let dys = values(&dy);
        let ids = [node_x.map(|n| n.id), node_w.map(|n| n.id)];
        register_product_grads(grads, ids, &x, &w, dys);
        if let Some(node) = node_b {
            let mut db = vec![0.0_f32; d_out];
            for row in dys.chunks_exact(d_out.max(1)) {
                for (a, v) in db.iter_mut().zip(row) {
                    *a += v;
                }
            }
            grads.register::<Flex>(node.id, tensor(db, [d_out]));
        }
    }
}

/// `x·W + b` on autodiff-flex tensors, recorded for backward when any input is tracked.
pub(super) fn dense(
    x: FloatTensor<Autodiff<Flex>>,
    w: FloatTensor<Autodiff<Flex>>,
    b: FloatTensor<Autodiff<Flex>>,
) -> FloatTensor<Autodiff<Flex>> {
    let (xc, wc) = (contiguous(x.primitive()), contiguous(w.primitive()));
    let y = dense_forward(&xc, &wc, b.primitive());
    match DenseBackward
        .prepare::<NoCheckpointing>([x.node(), w.node(), b.node()])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => prep.finish((xc, wc), y),
        OpsKind::UnTracked(prep) => prep.finish(y),
    }
}

/// `a·b` on flex tensors (`[m, k]` by `[k, n]`): `[m, n]`.
pub(super) fn matmul_forward(a: &FlexTensor, b: &FlexTensor) -> FlexTensor {
    super::host::matmul(a, b)
}

/// The backward step of [`matmul`]; its state is the forward's operands (contiguous, shared).
#[derive(Debug)]
struct MatmulBackward;

impl Backward<Flex, 2> for MatmulBackward {
    type State = (FlexTensor, FlexTensor);

    fn backward(
        self,
        ops: Ops<(FlexTensor, FlexTensor), 2>,
        grads: &mut Gradients,
        _: &mut Checkpointer,
    ) {
        let dc = contiguous(&grads.consume::<Flex>(&ops.node));
        let (a, b) = ops.state;
        let ids = ops.parents.map(|p| p.map(|n| n.id));
        register_product_grads(grads, ids, &a, &b, values(&dc));
    }
}

/// `a·b` on autodiff-flex tensors, recorded for backward when either operand is tracked.
pub(super) fn matmul(
    a: FloatTensor<Autodiff<Flex>>,
    b: FloatTensor<Autodiff<Flex>>,
) -> FloatTensor<Autodiff<Flex>> {
    let (ac, bc) = (contiguous(a.primitive()), contiguous(b.primitive()));
    let c = matmul_forward(&ac, &bc);
    match MatmulBackward
        .prepare::<NoCheckpointing>([a.node(), b.node()])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => prep.finish((ac, bc), c),
        OpsKind::UnTracked(prep) => prep.finish(c),
    }
}
