//! The im2col formulation of the convolution, forward and backward, on burn-flex tensors
//! (`f32`, channels last, square kernels, no padding; layouts in [`super::conv_geometry`]).
//!
//! The work is cut into runs, each one task on rayon's pool. The forward's runs are ranges of
//! patch rows (positions of the whole batch, so a few images of rollout inference still make
//! several runs); the backward's are runs of whole images, so that each run's input gradient
//! is its own. With the weight `W` as `[o, K]` (taps last) and per run of `n` patch rows
//! (`cols[n, K]` the patch matrix):
//! - forward: `Y[n, o] = cols[n, K] · Wᵀ + b`: already the output's rows;
//! - weight gradient: `dW[o, K] = dY[n, o]ᵀ · cols[n, K]`;
//! - input gradient: `dcols[n, K] = dY[n, o] · W`, added onto `dx` as `col2im` does;
//! - bias gradient: `db[o] = Σ_n dY[n, o]`;
//!
//! the runs' weight and bias gradients are summed in run order. Patches of at least
//! [`DIRECT_MIN_PATCH`] values (every layer after the first) run the three products straight
//! from `x` ([`super::conv_direct`]: no patch matrix, no `dcols`); the first layers' short
//! patches run `im2col` and GEMMs ([`super::host::matmul`]: avn's GEMM). A backward run
//! is one image where an image has enough positions, several where it has few; its `dY` is a
//! view of the output gradient's own rows. With a ReLU fused in, the forward applies it to
//! the biased sums, and the backward zeroes `dY` where the output is 0. The runs depend only
//! on the sizes, never on the thread count.
//!
//! This replaces burn's default backward (the weight gradient as a convolution with batch and
//! channels swapped, the input gradient as a transposed convolution), which flex does not
//! specialise (`docs/reference/burn.md` §3).

use burn::backend::flex::FlexTensor;
use burn::tensor::Shape;
use rayon::prelude::*;

use super::Activation;
use super::conv_direct;
use super::conv_geometry::ConvGeometry;
use super::host::{contiguous, matmul, tensor, values, zeroed};

/// Patch-matrix rows (output positions) a run aims at: enough for GEMMs that amortise their
/// packing, and for the direct kernels' weight to be read from L2 by many rows.
const TARGET_ROWS: usize = 1024;

/// Runs a batch is cut into at least, when it has that many images (the forward: rows):
/// enough to keep a few threads busy. A constant, not the thread count, so that the runs (and
/// with them the order of the weight gradient's sums) and thus the bits are the same whatever
/// the thread count (and, the GEMM's sums running in one order, whatever the CPU).
const MIN_RUNS: usize = 8;

/// Images per backward run for `batch` images of `positions` outputs each: about
/// [`TARGET_ROWS`] rows, and at least [`MIN_RUNS`] runs when the batch allows.
fn images_per_run(batch: usize, positions: usize) -> usize {
    let by_size = TARGET_ROWS.div_ceil(positions.max(1));
    let by_runs = batch.div_ceil(MIN_RUNS).max(1);
    by_size.min(by_runs).max(1)
}

/// Patch rows per forward run for `rows` rows in all: [`TARGET_ROWS`], or fewer so that
/// there are at least [`MIN_RUNS`] runs (rollout inference's few images). A forward run may cut
/// an image: its rows only write their own outputs, so nothing is summed across runs.
fn rows_per_run(rows: usize) -> usize {
    TARGET_ROWS.min(rows.div_ceil(MIN_RUNS)).max(MIN_RUN_ROWS)
}

/// Rows below which a forward run is not cut further. Small: the layers with few rows at
/// rollout inference's batch (the paper network's third layers: 180 and 195 rows at batch 5)
/// run direct, with nothing to amortise; 16 against 64 on the paper network's batch-5
/// inference, 3 alternated criterion pairs: faster in 2, even in 1 (2.33–2.42 against
/// 2.34–2.59 ms).
const MIN_RUN_ROWS: usize = 16;

/// Patch lengths `K = k·k·c` from which a layer runs [`conv_direct`] rather than `im2col`
/// and GEMMs. Measured on one core for 1024 patch rows, the direct forward is 1.3–2× faster
/// for the second and third layers (`K` 288–576), but slower for the first layers' short
/// patch rows (`K` 50 and 64 from one or two channels: 8 or 10 values per kernel row). The
/// direct kernels as a 1×1 convolution over a zero-padded patch matrix were slower than the
/// GEMMs too on those layers (3 alternated pairs; the first layers' large outputs make them
/// memory-bound).
const DIRECT_MIN_PATCH: usize = 128;

/// The convolution of `x` (`[batch, h, w, c]`) with `weight` (`[o, c, k, k]`, PyTorch's order)
/// and `bias` (`[o]`): `[batch, ho, wo, o]`; with `relu`, `max(0, ·)` of it, applied as the
/// bias is added.
pub(crate) fn forward(
    x: &FlexTensor,
    weight: &FlexTensor,
    bias: &FlexTensor,
    g: ConvGeometry,
    act: Activation,
) -> FlexTensor {
    let batch = x.layout().shape()[0];
    let o = weight.layout().shape()[0];
    let (x, bias) = (contiguous(x), contiguous(bias));
    let (xs, bias) = (values(&x), values(&bias));
    let (p, kl) = (g.positions(), g.patch_len());
    let mut out = zeroed(batch * p * o);
    let per_run = rows_per_run(batch * p);
    let runs = out.par_chunks_mut(per_run * o).enumerate();
    if kl >= DIRECT_MIN_PATCH {
        let w_t = g.taps_last_transposed(values(&contiguous(weight)));
        runs.for_each(|(run, out_run)| {
            conv_direct::forward_rows(&g, xs, &w_t, bias, run * per_run, out_run, act);
        });
    } else {
        // Wᵀ `[K, o]`, a strided view of the taps-last weight.
        let w_t = tensor(g.taps_last(values(&contiguous(weight))), [o, kl]).transpose(0, 1);
        runs.for_each(|(run, out_run)| {
            let r0 = run * per_run;
            let n = out_run.len() / o;
            let y = matmul(&tensor(g.im2col(xs, r0..r0 + n), [n, kl]), &w_t);
            for (dst, src) in out_run.chunks_exact_mut(o).zip(values(&y).chunks_exact(o)) {
                for ((d, v), b) in dst.iter_mut().zip(src).zip(bias) {
                    let v = v + b;
                    *d = if act == Activation::Relu {
                        v.max(0.0)
                    } else {
                        v
                    };
                }
            }
        });
    }
    tensor(out, [batch, g.ho, g.wo, o])
}

/// The gradients of [`forward`] for the output gradient `dy` (`[batch, ho, wo, o]`).
#[derive(Debug)]
pub(crate) struct ConvGrads {
    /// `[batch, h, w, c]`, when asked for.
    pub(crate) x: Option<FlexTensor>,
    /// `[o, c, k, k]`.
    pub(crate) weight: FlexTensor,
    /// `[o]`.
    pub(crate) bias: FlexTensor,
}

/// One run's partial weight (`[o, K]`, taps last) and bias gradients.
struct Partial {
    weight: Vec<f32>,
    bias: Vec<f32>,
}

/// The gradients of the convolution at `x`, `weight` for the output gradient `dy`
/// (`[batch, ho, wo, o]`); the input gradient only when `want_x`. `relu_out` is the output of a
/// forward with `relu` (the gradient passes where it is positive), `None` for one without.
pub(crate) fn backward(
    x: &FlexTensor,
    weight: &FlexTensor,
    dy: &FlexTensor,
    relu_out: Option<&FlexTensor>,
    g: ConvGeometry,
    want_x: bool,
) -> ConvGrads {
    let batch = x.layout().shape()[0];
    let o = weight.layout().shape()[0];
    let (x, dy) = (contiguous(x), contiguous(dy));
    let y = relu_out.map(contiguous);
    let ys = y.as_ref().map(values);
    let xs = values(&x);
    let (p, kl) = (g.positions(), g.patch_len());
    let w_taps = g.taps_last(values(&contiguous(weight)));
    // The GEMM's operand, for short patches only (`None`: the layer runs direct).
    let w = (kl < DIRECT_MIN_PATCH).then(|| tensor(w_taps.clone(), [o, kl]));
    // dY as `[batch·P, o]`: image b's rows are `b·P..(b+1)·P`.
    let dy_rows = dy.reshape(Shape::from([batch * p, o]));
    let dys = values(&dy);
    let per_run = images_per_run(batch, p);
    let run = |r: usize, dx: Option<&mut [f32]>| -> Partial {
        let b0 = r * per_run;
        let n = per_run.min(batch - b0) * p;
        let rows = b0 * p..b0 * p + n;
        // dY of the run as [n, o]: a view of the tensor's own rows, or through the ReLU's mask.
        let at = rows.start * o..rows.end * o;
        let masked: Option<Vec<f32>> = ys.map(|y| {
            dys[at.clone()]
                .iter()
                .zip(&y[at.clone()])
                .map(|(&d, &y)| if y > 0.0 { d } else { 0.0 })
                .collect()
        });
        let dyr = match masked {
            Some(m) => tensor(m, [n, o]),
            None => contiguous(&dy_rows.narrow(0, rows.start, n)),
        };
        let dyv = values(&dyr);
        let mut bias = vec![0.0_f32; o];
        for row in dyv.chunks_exact(o) {
            for (a, v) in bias.iter_mut().zip(row) {
                *a += v;
            }
        }
        let Some(w) = &w else {
            let weight = conv_direct::weight_grad_rows(&g, xs, dyv, rows.start, o);
            if let Some(dx) = dx {
                conv_direct::input_grad_rows(&g, dyv, &w_taps, o, dx);
            }
            return Partial { weight, bias };
        };
        let cols = tensor(g.im2col(xs, rows), [n, kl]);
        let weight = values(&matmul(&dyr.transpose(0, 1), &cols)).to_vec();
        if let Some(dx) = dx {
            g.col2im_add(values(&matmul(&dyr, w)), dx);
        }
        Partial { weight, bias }
    };
    let runs = batch.div_ceil(per_run);
    let (dx, partials): (Option<Vec<f32>>, Vec<Partial>) = if want_x {
        let mut dx = zeroed(batch * g.image_len());
        let partials = dx
            .par_chunks_mut(per_run * g.image_len())
            .enumerate()
            .map(|(r, d)| run(r, Some(d)))
            .collect();
        (Some(dx), partials)
    } else {
        let partials = (0..runs).into_par_iter().map(|r| run(r, None)).collect();
        (None, partials)
    };
    let mut dw = vec![0.0_f32; o * kl];
    let mut db = vec![0.0_f32; o];
    for part in partials {
        for (a, b) in dw.iter_mut().zip(&part.weight) {
            *a += b;
        }
        for (a, b) in db.iter_mut().zip(&part.bias) {
            *a += b;
        }
    }
    ConvGrads {
        x: dx.map(|v| tensor(v, [batch, g.h, g.w, g.c])),
        weight: tensor(g.channels_first(&dw), [o, g.c, g.k, g.k]),
        bias: tensor(db, [o]),
    }
}
