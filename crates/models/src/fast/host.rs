//! Host-side helpers of the flex kernels: contiguous `f32` views of flex tensors, matrices and
//! their products.

use burn::backend::flex::FlexTensor;
use burn::tensor::TensorData;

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

/// `a · b` for the matrices `a` `[m, k]` and `b` `[k, n]`, either of which may be a strided
/// view (a [`FlexTensor::transpose`], a [`FlexTensor::narrow`]): burn-flex's GEMM, the `gemm`
/// crate, whose AVX-512 kernels the workspace turns on (burn's `x86-v4` feature; the crate picks
/// the kernel for the CPU at run time, AVX2 where there is no AVX-512). It splits only the
/// output's rows and columns across threads, never the sum, so the bits do not depend on the
/// thread count.
pub(super) fn matmul(a: &FlexTensor, b: &FlexTensor) -> FlexTensor {
    burn::backend::flex::ops::matmul::matmul(a.clone(), b.clone())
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

/// `out[i, :] += Σ_k a[i, k] · m[k, :]` for `a` `[rows, kk]`, `m` `[kk, cols]` and `out`
/// `[rows, cols]`, all row-major: the product of a few rows (rollout inference's batch, the
/// GRU's sequences) with a large matrix, streamed once (a packing GEMM would copy all of `m` on
/// every call), the columns in two halves on two tasks, the loop compiled for the CPU's widest
/// SIMD at run time (pulp). Each output is the same sum in the same order whatever the split
/// and the SIMD width (no fused multiply-add), so the bits do not depend on the machine.
pub(super) fn rows_times_matrix(a: &[f32], kk: usize, m: &[f32], cols: usize, out: &mut [f32]) {
    let rows = out.len() / cols.max(1);
    assert_eq!(a.len(), rows * kk, "a is [rows, kk]");
    assert_eq!(m.len(), kk * cols, "m is [kk, cols]");
    let half = if cols >= SPLIT_MIN_COLS {
        cols / 2
    } else {
        cols
    };
    let (mut left, mut right): (Vec<&mut [f32]>, Vec<&mut [f32]>) = (Vec::new(), Vec::new());
    for row in out.chunks_exact_mut(cols) {
        let (l, r) = row.split_at_mut(half);
        left.push(l);
        right.push(r);
    }
    let arch = pulp::Arch::new();
    let run =
        |parts: Vec<&mut [f32]>, c0: usize| arch.dispatch(|| axpy_block(a, kk, m, cols, c0, parts));
    if half == cols {
        run(left, 0);
    } else {
        rayon::join(|| run(left, 0), || run(right, half));
    }
}

/// [`rows_times_matrix`] on the columns `c0..c0 + parts[i].len()` of every row `i`.
#[inline(always)]
fn axpy_block(a: &[f32], kk: usize, m: &[f32], cols: usize, c0: usize, mut parts: Vec<&mut [f32]>) {
    let len = parts.first().map_or(0, |p| p.len());
    let m_row = |k: usize| &m[k * cols + c0..][..len];
    // Four rows of `m` per pass over the outputs: a quarter of the output traffic.
    let quads = kk / 4 * 4;
    for k in (0..quads).step_by(4) {
        let (m0, m1, m2, m3) = (m_row(k), m_row(k + 1), m_row(k + 2), m_row(k + 3));
        for (i, o) in parts.iter_mut().enumerate() {
            let s = &a[i * kk + k..][..4];
            for ((((d, v0), v1), v2), v3) in o.iter_mut().zip(m0).zip(m1).zip(m2).zip(m3) {
                *d += s[0] * v0 + s[1] * v1 + s[2] * v2 + s[3] * v3;
            }
        }
    }
    for k in quads..kk {
        let mk = m_row(k);
        for (i, o) in parts.iter_mut().enumerate() {
            let s = a[i * kk + k];
            for (d, v) in o.iter_mut().zip(mk) {
                *d += s * v;
            }
        }
    }
}

/// Columns below which [`rows_times_matrix`] runs on one task.
const SPLIT_MIN_COLS: usize = 256;
