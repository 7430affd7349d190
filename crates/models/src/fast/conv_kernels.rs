//! The im2col + GEMM convolution, forward and backward, on burn-flex tensors (`f32`, NCHW,
//! square kernels, no padding; layouts in [`super::conv_geometry`]).
//!
//! The batch is cut into runs of whole images; each run is one task on rayon's pool with its
//! own patch matrix and GEMMs ([`super::host::matmul`]: the `gemm` crate, AVX-512 where the CPU
//! has it), so the work is parallel across images. Per run of `nb` images (`n = nb·P`):
//! - forward: `Y[o, n] = W[o, K] · cols[K, n]`, written to `[b, o, P]` with the bias added;
//! - weight gradient: `dW[o, K] = dY[o, n] · cols[K, n]ᵀ` (`cols` rebuilt from `x`, not kept);
//! - input gradient: `dcols[K, n] = W[o, K]ᵀ · dY[o, n]`, then `col2im` onto `dx`;
//! - bias gradient: `db[o] = Σ_n dY[o, n]`;
//!
//! the runs' weight and bias gradients are summed in run order. A run is one image where an
//! image has enough positions for a good GEMM (then `dY` is a view of the tensor's own rows, no
//! copy), several where it has few. With a ReLU fused in, the forward applies it as it adds
//! the bias, and the backward zeroes `dY` where the output is 0 as it gathers the run's rows.
//!
//! This replaces burn's default backward (the weight gradient as a convolution with batch and
//! channels swapped, the input gradient as a transposed convolution), which flex does not
//! specialise (`reference/burn_0_22.md` §3).

use burn::backend::flex::FlexTensor;
use burn::tensor::Shape;
use rayon::prelude::*;

use super::conv_geometry::ConvGeometry;
use super::host::{contiguous, matmul, tensor, values, zeroed};

/// Columns of patch matrix a run aims at: enough for GEMMs that amortise their packing.
const TARGET_COLUMNS: usize = 1024;

/// Runs a batch is cut into at least, when it has that many images: enough to keep a few
/// threads busy. A constant, not the thread count, so that the runs (and with them the order of
/// the weight gradient's sums) and thus the bits are the same whatever the thread count. (A CPU
/// with another instruction set runs other GEMM kernels, whose sums can differ in the last bits.)
const MIN_RUNS: usize = 8;

/// Images per run for `batch` images of `positions` outputs each: about [`TARGET_COLUMNS`]
/// columns, and at least [`MIN_RUNS`] runs when the batch allows.
fn images_per_run(batch: usize, positions: usize) -> usize {
    let by_size = TARGET_COLUMNS.div_ceil(positions.max(1));
    let by_runs = batch.div_ceil(MIN_RUNS).max(1);
    by_size.min(by_runs).max(1)
}

/// The convolution of `x` (`[batch, c, h, w]`) with `weight` (`[o, c, k, k]`) and `bias`
/// (`[o]`): `[batch, o, ho, wo]`; with `relu`, `max(0, ·)` of it, applied as the bias is added.
pub(crate) fn forward(
    x: &FlexTensor,
    weight: &FlexTensor,
    bias: &FlexTensor,
    g: ConvGeometry,
    relu: bool,
) -> FlexTensor {
    let batch = x.layout().shape()[0];
    let o = weight.layout().shape()[0];
    let (x, bias) = (contiguous(x), contiguous(bias));
    let (xs, bias) = (values(&x), values(&bias));
    let (p, kl) = (g.positions(), g.patch_len());
    let w = contiguous(weight).reshape(Shape::from([o, kl]));
    let mut out = zeroed(batch * o * p);
    let per_run = images_per_run(batch, p);
    out.par_chunks_mut(per_run * o * p)
        .enumerate()
        .for_each(|(run, out_run)| {
            let b0 = run * per_run;
            let nb = out_run.len() / (o * p);
            let n = nb * p;
            let y = matmul(&w, &tensor(g.im2col(xs, b0..b0 + nb), [kl, n]));
            let y = values(&y);
            for (bi, out_img) in out_run.chunks_exact_mut(o * p).enumerate() {
                for ((dst, b), src) in out_img.chunks_exact_mut(p).zip(bias).zip(y.chunks_exact(n))
                {
                    for (d, v) in dst.iter_mut().zip(&src[bi * p..][..p]) {
                        let v = v + b;
                        *d = if relu { v.max(0.0) } else { v };
                    }
                }
            }
        });
    tensor(out, [batch, o, g.ho, g.wo])
}

/// The gradients of [`forward`] for the output gradient `dy` (`[batch, o, ho, wo]`).
#[derive(Debug)]
pub(crate) struct ConvGrads {
    /// `[batch, c, h, w]`, when asked for.
    pub(crate) x: Option<FlexTensor>,
    /// `[o, c, k, k]`.
    pub(crate) weight: FlexTensor,
    /// `[o]`.
    pub(crate) bias: FlexTensor,
}

/// One run's partial weight (`[o, K]`) and bias gradients.
struct Partial {
    weight: FlexTensor,
    bias: Vec<f32>,
}

/// The gradients of the convolution at `x`, `weight` for the output gradient `dy`; the input
/// gradient only when `want_x`. `relu_out` is the output of a forward with `relu` (the
/// gradient passes where it is positive), `None` for one without.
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
    // Wᵀ `[K, o]`, a strided view.
    let w_t = contiguous(weight)
        .reshape(Shape::from([o, kl]))
        .transpose(0, 1);
    // dY as `[batch·o, P]`: image b's `[o, P]` are rows `b·o..(b+1)·o`.
    let dy_rows = dy.reshape(Shape::from([batch * o, p]));
    let dys = values(&dy);
    let per_run = images_per_run(batch, p);
    let run = |r: usize, dx: Option<&mut [f32]>| -> Partial {
        let b0 = r * per_run;
        let nb = per_run.min(batch - b0);
        let n = nb * p;
        // dY of the run as [o, n] (through the ReLU's mask): a view of the tensor's own rows
        // for one image without ReLU, else gathered.
        let dyr = if nb == 1 && ys.is_none() {
            dy_rows.narrow(0, b0 * o, o)
        } else {
            let mut rows = Vec::with_capacity(o * n);
            for oc in 0..o {
                for b in b0..b0 + nb {
                    let at = (b * o + oc) * p;
                    let d = &dys[at..][..p];
                    match ys {
                        Some(y) => rows.extend(
                            d.iter()
                                .zip(&y[at..][..p])
                                .map(|(&d, &y)| if y > 0.0 { d } else { 0.0 }),
                        ),
                        None => rows.extend_from_slice(d),
                    }
                }
            }
            tensor(rows, [o, n])
        };
        let bias = contiguous(&dyr);
        let bias = values(&bias)
            .chunks_exact(n)
            .map(|row| row.iter().sum())
            .collect();
        let cols = tensor(g.im2col(xs, b0..b0 + nb), [kl, n]);
        let weight = matmul(&dyr, &cols.transpose(0, 1));
        if let Some(dx) = dx {
            g.col2im_add(values(&matmul(&w_t, &dyr)), dx);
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
        for (a, b) in dw.iter_mut().zip(values(&part.weight)) {
            *a += b;
        }
        for (a, b) in db.iter_mut().zip(&part.bias) {
            *a += b;
        }
    }
    ConvGrads {
        x: dx.map(|v| tensor(v, [batch, g.c, g.h, g.w])),
        weight: tensor(dw, [o, g.c, g.k, g.k]),
        bias: tensor(db, [o]),
    }
}
