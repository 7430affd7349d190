//! Host-side helpers of the flex kernels: contiguous `f32` views of flex tensors, matrices and
//! their products.

use burn::backend::flex::FlexTensor;
use burn::tensor::TensorData;
use rayon::prelude::*;

use super::microkernel::{self, GROUP, with_group};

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
/// view (a [`FlexTensor::transpose`], a [`FlexTensor::narrow`]; copied to row-major first):
/// avn's GEMM ([`super::gemm`]), whose bits depend on the operands alone, not on the CPU's
/// caches, its core count or its SIMD width.
pub(super) fn matmul(a: &FlexTensor, b: &FlexTensor) -> FlexTensor {
    let [m, k] = a.layout().shape().dims::<2>();
    let [kb, n] = b.layout().shape().dims::<2>();
    assert_eq!(k, kb, "matmul of [{m}, {k}] by [{kb}, {n}]");
    let (a, b) = (contiguous(a), contiguous(b));
    tensor(super::gemm::gemm(values(&a), values(&b), m, k, n), [m, n])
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
/// Each output is a chain of fused multiply-adds in the order of `k`,
/// `o ← a[i, k]·m[k, j] + o`. A large `m` is cut into its first and second half of rows, one
/// task each, so that each core streams one contiguous block; the second half's chains start
/// from 0 in a buffer that is then added to `out`. The cut depends only on the sizes, and the
/// SIMD width, the blocking of [`AxpyBlock`] and the thread count only decide which outputs
/// are computed together, never the order of an output's sums, so the bits are the same on
/// every machine (pulp's scalar fallback and [`f32::mul_add`] fuse too, in software where the
/// CPU has no FMA).
pub(super) fn rows_times_matrix(a: &[f32], kk: usize, m: &[f32], cols: usize, out: &mut [f32]) {
    let rows = out.len() / cols.max(1);
    assert_eq!(a.len(), rows * kk, "a is [rows, kk]");
    assert_eq!(m.len(), kk * cols, "m is [kk, cols]");
    let arch = avn_core::simd::arch();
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
    if kk * cols < SPLIT_MIN_WEIGHTS || kk < 2 * K_BLOCK {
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
/// Blocks of [`K_BLOCK`] rows of `m`, each swept in strips of 4, 2 or 1 SIMD vectors of columns
/// (then scalar columns) for groups of up to [`GROUP`] output rows, whose sums are held in
/// registers through the block ([`microkernel::accumulate`]: per `k`, one load of each vector
/// of `m` for all rows of the group). A block keeps the reads of `m` within a few pages at a
/// time, where the hardware prefetcher follows them. (The first version loaded each vector of
/// `m` once per output row, and its sums through memory; it reached 15–21 GB/s on one core
/// even from L2.)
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
        let lanes = S::F32_LANES;
        let vectors = cols / lanes;
        let rows = out.len() / cols.max(1);
        for k0 in k.clone().step_by(K_BLOCK) {
            let ks = k0..(k0 + K_BLOCK).min(k.end);
            let mb = &m[ks.start * cols..ks.end * cols];
            let a_row = |i: usize| &a[i * kk..][ks.clone()];
            let mut v = 0;
            while v < vectors {
                let (j0, width) = (v * lanes, microkernel::strip_width(vectors - v));
                for i0 in (0..rows).step_by(GROUP) {
                    with_group!((rows - i0).min(GROUP), G => {
                        let a: [&[f32]; G] = std::array::from_fn(|g| a_row(i0 + g));
                        let out = &mut out[i0 * cols..];
                        match width {
                            4 => strip::<S, 4, G>(simd, a, mb, cols, j0, out),
                            2 => strip::<S, 2, G>(simd, a, mb, cols, j0, out),
                            _ => strip::<S, 1, G>(simd, a, mb, cols, j0, out),
                        }
                    });
                }
                v += width;
            }
            for (i, row) in out.chunks_exact_mut(cols).enumerate() {
                for (j, o) in row.iter_mut().enumerate().skip(vectors * lanes) {
                    *o = microkernel::accumulate_column(*o, a_row(i), mb, cols, j);
                }
            }
        }
    }
}

/// One strip of [`AxpyBlock`]: the sums of the first `G` rows of `out` (row stride `cols`),
/// `J` vectors from column `j0`, loaded, accumulated over the block `m` and stored.
#[inline(always)]
fn strip<S: pulp::Simd, const J: usize, const G: usize>(
    simd: S,
    a: [&[f32]; G],
    m: &[f32],
    cols: usize,
    j0: usize,
    out: &mut [f32],
) {
    let at = |g: usize| g * cols + j0;
    let mut acc: [[S::f32s; J]; G] =
        std::array::from_fn(|g| microkernel::load(simd, &out[at(g)..]));
    microkernel::accumulate(simd, &mut acc, a, m, cols, j0);
    for (g, acc) in acc.into_iter().enumerate() {
        microkernel::store(simd, acc, &mut out[at(g)..]);
    }
}

/// Rows of `m` per block of [`AxpyBlock`] (32 alternated against 16 and 64 on the paper
/// network's products at batch 5: faster or even).
const K_BLOCK: usize = 32;

/// Weights (`kk·cols`) below which [`rows_times_matrix`] runs on one task: under 256 KB the
/// second task's start and the extra sum cost more than they save.
const SPLIT_MIN_WEIGHTS: usize = 1 << 16;

#[cfg(test)]
mod tests {
    use super::*;
    use pulp::Simd;

    /// A range of rows of a contiguous tensor is read in place (the convolutions' backward
    /// takes each run's output gradient so), not copied.
    #[test]
    fn a_row_range_is_contiguous_in_place() {
        let t = tensor((0..12).map(|i| i as f32).collect(), [4, 3]);
        let rows = t.narrow(0, 1, 2);
        assert_eq!(
            rows.as_slice::<f32>(),
            Some(&[3.0, 4.0, 5.0, 6.0, 7.0, 8.0][..])
        );
    }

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
        // 13 rows: groups of 6, 6, 1; 75 rows of m: blocks of 32, 32, 11; 181 columns: strips
        // of 4 vectors, single vectors and scalar columns on every SIMD width.
        let (rows, kk, cols) = (13, 75, 181);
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
                None => avn_core::simd::arch().dispatch(block),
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

    /// The product is the documented sums: per output one fused chain in the order of `k`
    /// over each half of `m`'s rows (one chain when `m` is small), the second added at the end.
    #[test]
    fn product_is_one_fused_chain_per_half() {
        let ramp = |n: usize, f: f32| (0..n).map(|i| (i as f32 * f).cos()).collect::<Vec<_>>();
        for (rows, kk, cols) in [(5, 100, 64), (5, 300, 512), (16, 1024, 96), (1, 7, 3)] {
            let (a, m) = (ramp(rows * kk, 0.21), ramp(kk * cols, 0.013));
            let init = ramp(rows * cols, 0.3);
            let mut out = init.clone();
            rows_times_matrix(&a, kk, &m, cols, &mut out);
            let split = kk * cols >= SPLIT_MIN_WEIGHTS && kk >= 2 * K_BLOCK;
            let half = if split { kk / 2 } else { kk };
            let chain = |i: usize, j: usize, k: std::ops::Range<usize>, o: f32| {
                k.fold(o, |o, k| a[i * kk + k].mul_add(m[k * cols + j], o))
            };
            for i in 0..rows {
                for j in 0..cols {
                    let mut want = chain(i, j, 0..half, init[i * cols + j]);
                    if split {
                        want += chain(i, j, half..kk, 0.0);
                    }
                    assert_eq!(
                        out[i * cols + j].to_bits(),
                        want.to_bits(),
                        "{rows}×{kk}·{kk}×{cols} at ({i}, {j})"
                    );
                }
            }
        }
    }
}
