//! Host-side helpers of the flex kernels: contiguous `f32` views of flex tensors, matrices and
//! their products.

use burn::backend::flex::FlexTensor;
use burn::tensor::TensorData;
use rayon::prelude::*;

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
/// A large buffer is written by all of rayon's threads (a convolution's 33 MB output or input
/// gradient on 750 rows was ~3 ms on one core while the other waited).
pub(super) fn zeroed(n: usize) -> Vec<f32> {
    if n < PARALLEL_ZEROS {
        let mut v = Vec::with_capacity(n);
        v.resize(n, 0.0);
        return v;
    }
    // Blocks of 16 values, each one 64-byte store (rayon writes its items one at a time).
    let mut blocks: Vec<[f32; 16]> = Vec::with_capacity(n.div_ceil(16));
    blocks.par_extend(rayon::iter::repeat_n([0.0; 16], n.div_ceil(16)).with_min_len(1 << 13));
    let mut v: Vec<f32> = bytemuck::allocation::cast_vec(blocks);
    v.truncate(n);
    v
}

/// Values from which [`zeroed`] writes on all threads (1 MB).
const PARALLEL_ZEROS: usize = 1 << 18;

/// A flex tensor of `shape` owning `v`.
pub(super) fn tensor<const D: usize>(v: Vec<f32>, shape: [usize; D]) -> FlexTensor {
    FlexTensor::from_data(TensorData::new(v, shape))
}

/// `out[i, :] += Σ_k a[i, k] · m[k, :]` for `a` `[rows, kk]`, `m` `[kk, cols]` and `out`
/// `[rows, cols]`, all row-major: the product of a few rows (rollout inference's batch, the
/// GRU's sequences) with a large matrix, streamed once (a packing GEMM would copy all of `m` on
/// every call), compiled for the CPU's widest SIMD at run time (pulp).
///
/// A large `m` is cut into its first and second half of rows, one task each, so that each
/// core streams one contiguous block; the second half's sums go to a buffer that is then added
/// to `out`. The cut depends only on the sizes, and each output is the same sums in the same
/// order whatever the thread count and the SIMD width, so the bits do not depend on the
/// machine: the sums use fused multiply-adds on every instruction set (pulp's scalar
/// fallback and [`f32::mul_add`] fuse too, in software where the CPU has no FMA). Fused, the
/// paper network's batch-5 `2304 → 512` product is 10–25 % faster than with separate
/// multiplies and adds (3 alternated criterion pairs).
pub(super) fn rows_times_matrix(a: &[f32], kk: usize, m: &[f32], cols: usize, out: &mut [f32]) {
    let rows = out.len() / cols.max(1);
    assert_eq!(a.len(), rows * kk, "a is [rows, kk]");
    assert_eq!(m.len(), kk * cols, "m is [kk, cols]");
    let arch = pulp::Arch::new();
    let run = |k: std::ops::Range<usize>, out: &mut [f32]| {
        arch.dispatch(AxpyBlock {
            a,
            kk,
            k,
            m,
            cols,
            out,
        })
    };
    if kk * cols < SPLIT_MIN_WEIGHTS || kk < 2 * PASS {
        run(0..kk, out);
        return;
    }
    let half = kk / 2;
    let mut second = vec![0.0_f32; out.len()];
    rayon::join(|| run(0..half, out), || run(half..kk, &mut second));
    for (o, s) in out.iter_mut().zip(&second) {
        *o += s;
    }
}

/// `out[i, :] += Σ_{k ∈ k} a[i, k] · m[k, :]`: [`rows_times_matrix`] on the rows `k` of `m`.
///
/// A [`pulp::WithSimd`]: its body is inlined into pulp's function compiled for the detected
/// instruction set (a closure passed to `dispatch` is not, and its loops stay SSE2).
struct AxpyBlock<'a, 'b> {
    a: &'a [f32],
    kk: usize,
    k: std::ops::Range<usize>,
    m: &'a [f32],
    cols: usize,
    out: &'b mut [f32],
}

impl pulp::WithSimd for AxpyBlock<'_, '_> {
    type Output = ();

    /// [`PASS`] rows of `m` at a time: `out[i, j] += Σ_p a[i, k + p]·m[k + p, j]`, the `PASS`
    /// products summed in order first (the first a product, the others fused
    /// multiply-adds onto it).
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Self {
            a,
            kk,
            k,
            m,
            cols,
            out,
        } = self;
        let m_row = |k: usize| &m[k * cols..][..cols];
        let passes = k.start + k.len() / PASS * PASS;
        for k in (k.start..passes).step_by(PASS) {
            let rows: [&[f32]; PASS] = std::array::from_fn(|p| m_row(k + p));
            let vecs: [&[S::f32s]; PASS] = rows.map(|r| S::as_simd_f32s(r).0);
            let whole = vecs[0].len() * S::F32_LANES;
            for (i, o) in out.chunks_exact_mut(cols).enumerate() {
                let s: [f32; PASS] = std::array::from_fn(|p| a[i * kk + k + p]);
                let sv: [S::f32s; PASS] = s.map(|v| simd.splat_f32s(v));
                let (head, tail) = S::as_mut_simd_f32s(o);
                for (j, d) in head.iter_mut().enumerate() {
                    let mut t = simd.mul_f32s(sv[0], vecs[0][j]);
                    for p in 1..PASS {
                        t = simd.mul_add_f32s(sv[p], vecs[p][j], t);
                    }
                    *d = simd.add_f32s(*d, t);
                }
                for (j, d) in tail.iter_mut().enumerate() {
                    let mut t = s[0] * rows[0][whole + j];
                    for p in 1..PASS {
                        t = s[p].mul_add(rows[p][whole + j], t);
                    }
                    *d += t;
                }
            }
        }
        for k in passes..k.end {
            let mk = m_row(k);
            for (i, o) in out.chunks_exact_mut(cols).enumerate() {
                let s = a[i * kk + k];
                for (d, v) in o.iter_mut().zip(mk) {
                    *d += s * v;
                }
            }
        }
    }
}

/// Rows of `m` per pass over the outputs: each output is read and written once per pass.
const PASS: usize = 8;

/// Weights (`kk·cols`) below which [`rows_times_matrix`] runs on one task: under 256 KB the
/// second task's start and the extra sum cost more than they save.
const SPLIT_MIN_WEIGHTS: usize = 1 << 16;

#[cfg(test)]
mod tests {
    use super::*;
    use pulp::Simd;

    #[test]
    fn zeroed_gives_zeros_on_one_thread_and_on_all() {
        for n in [0, 1000, PARALLEL_ZEROS, 3 * PARALLEL_ZEROS + 5] {
            let z = zeroed(n);
            assert_eq!(z.len(), n);
            assert!(z.iter().all(|v| v.to_bits() == 0));
        }
    }

    /// The small-batch product gives the same bits on the CPU's widest instruction set as in
    /// plain scalar code (what a machine without AVX2 runs), remainders included.
    #[test]
    fn product_bits_do_not_depend_on_the_instruction_set() {
        let (rows, kk, cols) = (5, 37, 45);
        let ramp = |n: usize, f: f32| (0..n).map(|i| (i as f32 * f).sin()).collect::<Vec<_>>();
        let (a, m) = (ramp(rows * kk, 0.37), ramp(kk * cols, 0.11));
        let run = |simd: Option<pulp::Scalar>| {
            let mut out = ramp(rows * cols, 0.05);
            let block = AxpyBlock {
                a: &a,
                kk,
                k: 0..kk,
                m: &m,
                cols,
                out: &mut out,
            };
            match simd {
                Some(s) => s.vectorize(block),
                None => pulp::Arch::new().dispatch(block),
            }
            out
        };
        let (wide, scalar) = (run(None), run(Some(pulp::Scalar)));
        assert!(
            wide.iter()
                .zip(&scalar)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
}
