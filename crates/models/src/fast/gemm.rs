//! avn's matrix product for the learner, `C = A · B` on row-major `f32` matrices, with bits that
//! depend on nothing but the operands.
//!
//! Every output is one chain of fused multiply-adds in the order of the shared index,
//! `c ← a[i, t]·b[t, j] + c` for `t = 0, 1, …, k − 1` from `c = 0`. The work is cut into tiles
//! of rows and columns whose sizes follow from the matrix sizes alone; a tile's sums are held in
//! registers over a block of [`K_BLOCK`] values of `t` at a time ([`microkernel::accumulate`]),
//! stored and loaded again for the next block, which keeps each chain in its order. The SIMD
//! width only decides which columns are computed together, the tiles which thread computes
//! them, and neither the order of a chain; so the product is the same on every machine at every
//! `AVN_SIMD` level, whatever its caches and its core count.
//!
//! It replaces burn-flex's GEMM (the `gemm` crate) in the learner: that one cuts the shared
//! index into blocks sized from the L1 cache the CPU reports (512 values of `t` with a 32 KiB
//! 8-way L1, 1024 with a 48 KiB 12-way one) and sums the blocks, so a product with more than
//! 512 terms rounded differently on another machine (`docs/reliability.md`, "the same bits on
//! every machine").

use rayon::prelude::*;

use super::microkernel::{self, GROUP, with_group};

/// `A · B` for `a` `[m, k]` and `b` `[k, n]`, both row-major: `[m, n]`, row-major.
///
/// # Panics
/// If the lengths disagree with the sizes.
pub(super) fn gemm(a: &[f32], b: &[f32], m: usize, k: usize, n: usize) -> Vec<f32> {
    assert_eq!(a.len(), m * k, "a is [m, k]");
    assert_eq!(b.len(), k * n, "b is [k, n]");
    let mut c = vec![0.0_f32; m * n];
    if m == 0 || n == 0 {
        return c;
    }
    // At least two row blocks where there are two groups of rows, for the second core.
    let tile_rows = m
        .div_ceil(2)
        .next_multiple_of(GROUP)
        .clamp(GROUP, TILE_ROWS);
    // Row blocks of `c` (contiguous), each swept in column tiles; in parallel when the product
    // is worth a task per block.
    let block = |(r, c_rows): (usize, &mut [f32])| {
        let rows = r * tile_rows..(r * tile_rows + c_rows.len() / n);
        for j0 in (0..n).step_by(TILE_COLS) {
            avn_core::simd::arch().dispatch(Tile {
                a: &a[rows.start * k..rows.end * k],
                k,
                b,
                n,
                j0,
                cols: TILE_COLS.min(n - j0),
                out: &mut *c_rows,
            });
        }
    };
    if m * n * k >= PARALLEL_MIN_FLOPS {
        c.par_chunks_mut(tile_rows * n).enumerate().for_each(block);
    } else {
        c.chunks_mut(tile_rows * n).enumerate().for_each(block);
    }
    c
}

/// Rows of a tile: 8 groups of [`GROUP`] rows.
const TILE_ROWS: usize = 8 * GROUP;

/// Columns of a tile: 16 AVX-512 vectors (32 AVX2 ones). With [`K_BLOCK`] rows of `b` a
/// tile's block of `b` is 64 KiB, read from L2 by every group of the tile's rows.
const TILE_COLS: usize = 256;

/// Values of the shared index per register pass (as [`super::host::rows_times_matrix`]'s
/// blocks).
const K_BLOCK: usize = 128;

/// Multiply-adds from which [`gemm`] runs its row blocks in parallel (a task costs a few µs).
const PARALLEL_MIN_FLOPS: usize = 1 << 18;

/// One tile: `out[i, j0 + j] ← Σ_t a[i, t]·b[t, j0 + j] + out[i, j0 + j]` for the tile's rows
/// `a` (`[rows, k]`) and `cols` columns from `j0` of `b` (`[k, n]`) and of `out` (`[rows, n]`).
///
/// A [`pulp::WithSimd`], so that its loops are compiled for the level dispatched.
struct Tile<'a, 'b> {
    a: &'a [f32],
    k: usize,
    b: &'a [f32],
    n: usize,
    j0: usize,
    cols: usize,
    out: &'b mut [f32],
}

impl pulp::WithSimd for Tile<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Self {
            a,
            k,
            b,
            n,
            j0,
            cols,
            out,
        } = self;
        let lanes = S::F32_LANES;
        let vectors = cols / lanes;
        let rows = out.len() / n;
        for k0 in (0..k).step_by(K_BLOCK) {
            let ks = k0..(k0 + K_BLOCK).min(k);
            let bb = &b[ks.start * n..ks.end * n];
            let a_row = |i: usize| &a[i * k..][ks.clone()];
            for i0 in (0..rows).step_by(GROUP) {
                with_group!((rows - i0).min(GROUP), G => {
                    // The group's block of `a` interleaved, `[t][g]`: one contiguous stream.
                    let mut packed = [0.0_f32; K_BLOCK * GROUP];
                    for g in 0..G {
                        for (t, &v) in a_row(i0 + g).iter().enumerate() {
                            packed[t * G + g] = v;
                        }
                    }
                    let packed = &packed[..ks.len() * G];
                    let mut v = 0;
                    while v < vectors {
                        // 6 × 4 accumulators fill AVX-512's 32 registers; AVX2 has 16: 6 × 2.
                        let width = match lanes {
                            16.. => microkernel::strip_width(vectors - v),
                            _ => (vectors - v).min(2),
                        };
                        let j = j0 + v * lanes;
                        let out = &mut out[i0 * n + j..];
                        match width {
                            4 => strip::<S, 4, G>(simd, packed, bb, n, j, out),
                            2 => strip::<S, 2, G>(simd, packed, bb, n, j, out),
                            _ => strip::<S, 1, G>(simd, packed, bb, n, j, out),
                        }
                        v += width;
                    }
                });
            }
            for (i, row) in out.chunks_exact_mut(n).enumerate() {
                let tail = j0 + vectors * lanes..j0 + cols;
                for (o, j) in row[tail.clone()].iter_mut().zip(tail) {
                    *o = microkernel::accumulate_column(*o, a_row(i), bb, n, j);
                }
            }
        }
    }
}

/// The sums of `G` rows of a tile (`out` from the strip's first column, row stride `n`), `J`
/// vectors of the columns of `b` (row stride `n`) from `j`, over a block of the shared index
/// whose values of `a` are `packed` (`[t][g]`): loaded, accumulated and stored.
#[inline(always)]
fn strip<S: pulp::Simd, const J: usize, const G: usize>(
    simd: S,
    packed: &[f32],
    b: &[f32],
    n: usize,
    j: usize,
    out: &mut [f32],
) {
    let mut acc: [[S::f32s; J]; G] =
        std::array::from_fn(|g| microkernel::load(simd, &out[g * n..]));
    let len = packed.len() / G;
    microkernel::accumulate_by(
        simd,
        &mut acc,
        len,
        |t, g| packed[t * G + g],
        |t| &b[t * n + j..],
    );
    for (g, acc) in acc.into_iter().enumerate() {
        microkernel::store(simd, acc, &mut out[g * n..]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulp::Simd;

    fn ramp(n: usize, f: f32) -> Vec<f32> {
        (0..n).map(|i| (i as f32 * f).sin()).collect()
    }

    /// Every output is the documented chain, bit for bit: one fused multiply-add per term in
    /// the order of `t`, from 0. Shapes with remainders of every kind: rows outside whole
    /// groups and tiles, columns outside whole vectors and tiles, `k` outside whole blocks and
    /// above the 512 terms at which the `gemm` crate starts cutting it by the cache size.
    #[test]
    fn every_output_is_one_fused_chain_in_the_order_of_k() {
        for (m, k, n) in [
            (1, 1, 1),
            (7, 3, 5),
            (13, 75, 181),
            (50, 1030, 33),
            (97, 130, 300),
            (32, 1100, 64),
        ] {
            let (a, b) = (ramp(m * k, 0.37), ramp(k * n, 0.11));
            let c = gemm(&a, &b, m, k, n);
            for i in 0..m {
                for j in 0..n {
                    let want = (0..k).fold(0.0_f32, |o, t| a[i * k + t].mul_add(b[t * n + j], o));
                    assert_eq!(
                        c[i * n + j].to_bits(),
                        want.to_bits(),
                        "{m}×{k}·{k}×{n} at ({i}, {j})"
                    );
                }
            }
        }
    }

    /// The same bits in pulp's scalar code (a CPU without AVX2) as at the CPU's widest level.
    #[test]
    fn a_tile_gives_the_same_bits_at_every_simd_width() {
        let (rows, k, n, j0, cols) = (13, 150, 200, 7, 181);
        let (a, b) = (ramp(rows * k, 0.21), ramp(k * n, 0.013));
        let run = |scalar: bool| {
            let mut out = vec![0.0_f32; rows * n];
            let t = Tile {
                a: &a,
                k,
                b: &b,
                n,
                j0,
                cols,
                out: &mut out,
            };
            if scalar {
                pulp::Scalar.vectorize(t);
            } else {
                avn_core::simd::arch().dispatch(t);
            }
            out
        };
        let (wide, scalar) = (run(false), run(true));
        assert!(
            wide.iter()
                .zip(&scalar)
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
    }
}
