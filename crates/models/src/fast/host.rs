//! Host-side helpers of the flex kernels: contiguous `f32` views of flex tensors and matrix
//! views of slices for matrixmultiply's GEMM.

use burn::backend::flex::FlexTensor;
use burn::tensor::TensorData;
use ndarray::{ArrayView2, ArrayViewMut2};

/// A contiguous copy of `t` when it is a strided view, else `t` itself (shared, no copy).
pub(super) fn contiguous(t: &FlexTensor) -> FlexTensor {
    if t.as_slice::<f32>().is_some() {
        t.clone()
    } else {
        t.to_contiguous()
    }
}

/// The `f32` values of a contiguous tensor.
pub(super) fn values(t: &FlexTensor) -> &[f32] {
    t.as_slice::<f32>().expect("a contiguous f32 tensor")
}

/// `v` as a row-major `[rows, cols]` matrix.
pub(super) fn mat(v: &[f32], rows: usize, cols: usize) -> ArrayView2<'_, f32> {
    ArrayView2::from_shape((rows, cols), v).expect("matrix size")
}

/// `v` as a mutable row-major `[rows, cols]` matrix.
pub(super) fn mat_mut(v: &mut [f32], rows: usize, cols: usize) -> ArrayViewMut2<'_, f32> {
    ArrayViewMut2::from_shape((rows, cols), v).expect("matrix size")
}

/// `n` zeros, written rather than `calloc`ed: `col2im` reads before it writes, and a read of a
/// fresh `calloc` page maps the shared zero page, whose first write then costs a copy-on-write
/// fault with a TLB shootdown on every core (18 % of a first profile of the paper network).
pub(super) fn zeroed(n: usize) -> Vec<f32> {
    let mut v = Vec::with_capacity(n);
    v.resize(n, 0.0);
    v
}

/// A flex tensor of `shape` owning `v`.
pub(super) fn tensor<const D: usize>(v: Vec<f32>, shape: [usize; D]) -> FlexTensor {
    FlexTensor::from_data(TensorData::new(v, shape))
}

/// Columns below which [`split_matmul`] does not split.
const SPLIT_MIN_COLS: usize = 1024;

/// `a · m` (`[rows, kk]` · `[kk, cols]`, `m` may be a strided view) as a row-major vector, the
/// columns of `m` in two halves on two tasks. For few rows, where flex's `matmul` runs on one
/// thread and is bound by reading `m`: each core then reads half of it (and keeps that half in
/// its own cache when `m` is reused, as the GRU's recurrent weight is from step to step). Two
/// halves always, whatever the thread count, so the bits do not depend on it.
pub(super) fn split_matmul(a: FlexTensor, m: &FlexTensor) -> Vec<f32> {
    let rows = a.layout().shape()[0];
    let cols = m.layout().shape()[1];
    if cols < SPLIT_MIN_COLS {
        return values(&contiguous(&burn::backend::flex::ops::matmul::matmul(
            a,
            m.clone(),
        )))
        .to_vec();
    }
    let half = cols / 2;
    let (left, right) = rayon::join(
        || burn::backend::flex::ops::matmul::matmul(a.clone(), m.narrow(1, 0, half)),
        || burn::backend::flex::ops::matmul::matmul(a.clone(), m.narrow(1, half, cols - half)),
    );
    let (left, right) = (contiguous(&left), contiguous(&right));
    let (l, r) = (values(&left), values(&right));
    let mut out = Vec::with_capacity(rows * cols);
    for (lr, rr) in l.chunks_exact(half).zip(r.chunks_exact(cols - half)) {
        out.extend_from_slice(lr);
        out.extend_from_slice(rr);
    }
    out
}
