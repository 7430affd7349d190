//! The im2col + GEMM convolution, forward and backward, on burn-flex tensors (`f32`, NCHW,
//! square kernels, no padding; layouts in [`super::geometry`]).
//!
//! The batch is cut into runs of whole images; each run is one task on rayon's pool and does
//! its own patch matrix and GEMMs (flex's `matmul`, the `gemm` crate), so the work is parallel
//! across images and the matrices stay a few megabytes. Per run of `nb` images (`n = nb·P`):
//! - forward: `Y[o, n] = W[o, K] · cols[K, n]`, scattered to `[b, o, P]` with the bias added;
//! - weight gradient: `dW[o, K] += dY[o, n] · cols[K, n]ᵀ` (`cols` rebuilt from `x`, not kept);
//! - input gradient: `dcols[K, n] = W[o, K]ᵀ · dY[o, n]`, then `col2im` onto `dx`;
//! - bias gradient: `db[o] += Σ_n dY[o, n]`.
//!
//! This replaces burn's default backward (the weight gradient as a convolution with batch and
//! channels swapped, the input gradient as a transposed convolution), which flex does not
//! specialise (`reference/burn_0_22.md` §3).

use burn::backend::flex::FlexTensor;
use burn::backend::flex::ops::matmul::matmul;
use burn::tensor::TensorData;
use rayon::prelude::*;

use super::geometry::ConvGeometry;

/// Columns of patch matrix a run aims at: enough for GEMMs that amortise their packing, few
/// enough that a run's matrices stay in the last-level cache.
const TARGET_COLUMNS: usize = 2048;

/// Runs a batch is cut into at least, when it has that many images: enough to keep a few
/// threads busy. A constant, not the thread count, so that the runs (and with them the order of
/// the weight gradient's sums) and thus the bits are the same on every machine.
const MIN_RUNS: usize = 8;

/// Images per run for `batch` images of `positions` outputs each: about [`TARGET_COLUMNS`]
/// columns, and at least [`MIN_RUNS`] runs when the batch allows.
fn images_per_run(batch: usize, positions: usize) -> usize {
    let by_size = TARGET_COLUMNS.div_ceil(positions.max(1));
    let by_runs = batch.div_ceil(MIN_RUNS).max(1);
    by_size.min(by_runs).max(1)
}

/// A contiguous copy of `t` when it is a strided view, else `t` itself (shared, no copy).
fn contiguous(t: &FlexTensor) -> FlexTensor {
    if t.as_slice::<f32>().is_some() {
        t.clone()
    } else {
        t.to_contiguous()
    }
}

/// The `f32` values of a contiguous tensor.
fn values(t: &FlexTensor) -> &[f32] {
    t.as_slice::<f32>().expect("a contiguous f32 tensor")
}

/// A `[rows, cols]` matrix owning `v`.
fn matrix(v: Vec<f32>, rows: usize, cols: usize) -> FlexTensor {
    FlexTensor::from_data(TensorData::new(v, [rows, cols]))
}

/// `a · b` as a row-major vector.
fn gemm(a: FlexTensor, b: FlexTensor) -> Vec<f32> {
    matmul(a, b)
        .into_data()
        .try_into_vec::<f32>()
        .expect("matmul of f32 matrices gives f32")
}

/// The weight `[o, c, k, k]` as the matrix `[o, K]`.
fn weight_matrix(weight: &FlexTensor, g: &ConvGeometry) -> (FlexTensor, usize) {
    let o = weight.layout().shape()[0];
    (contiguous(weight).reshape([o, g.patch_len()].into()), o)
}

/// The convolution of `x` (`[batch, c, h, w]`) with `weight` (`[o, c, k, k]`) and `bias`
/// (`[o]`): `[batch, o, ho, wo]`.
pub(crate) fn forward(
    x: &FlexTensor,
    weight: &FlexTensor,
    bias: &FlexTensor,
    g: ConvGeometry,
) -> FlexTensor {
    let batch = x.layout().shape()[0];
    let (w, o) = weight_matrix(weight, &g);
    let (x, bias) = (contiguous(x), contiguous(bias));
    let (xs, bias) = (values(&x), values(&bias));
    let p = g.positions();
    let mut out = vec![0.0_f32; batch * o * p];
    let per_run = images_per_run(batch, p);
    out.par_chunks_mut(per_run * o * p)
        .enumerate()
        .for_each(|(run, out_run)| {
            let b0 = run * per_run;
            let nb = out_run.len() / (o * p);
            let n = nb * p;
            let mut cols = vec![0.0_f32; g.patch_len() * n];
            g.im2col(xs, b0..b0 + nb, &mut cols);
            let y = gemm(w.clone(), matrix(cols, g.patch_len(), n));
            for (bi, out_img) in out_run.chunks_exact_mut(o * p).enumerate() {
                for (oc, dst) in out_img.chunks_exact_mut(p).enumerate() {
                    let src = &y[oc * n + bi * p..][..p];
                    let b = bias[oc];
                    for (d, v) in dst.iter_mut().zip(src) {
                        *d = v + b;
                    }
                }
            }
        });
    FlexTensor::from_data(TensorData::new(out, [batch, o, g.ho, g.wo]))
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

/// One run's partial weight and bias gradients.
struct Partial {
    weight: Vec<f32>,
    bias: Vec<f32>,
}

/// The gradients of the convolution at `x`, `weight` for the output gradient `dy`; the input
/// gradient only when `want_x`.
pub(crate) fn backward(
    x: &FlexTensor,
    weight: &FlexTensor,
    dy: &FlexTensor,
    g: ConvGeometry,
    want_x: bool,
) -> ConvGrads {
    let batch = x.layout().shape()[0];
    let (w, o) = weight_matrix(weight, &g);
    let wt = w.clone().transpose(0, 1);
    let (x, dy) = (contiguous(x), contiguous(dy));
    let (xs, dys) = (values(&x), values(&dy));
    let (p, kl) = (g.positions(), g.patch_len());
    let per_run = images_per_run(batch, p);
    let run = |r: usize, dx: Option<&mut [f32]>| -> Partial {
        let b0 = r * per_run;
        let nb = per_run.min(batch - b0);
        let n = nb * p;
        // dY of the run as [o, n].
        let mut dyr = vec![0.0_f32; o * n];
        for bi in 0..nb {
            for oc in 0..o {
                dyr[oc * n + bi * p..][..p].copy_from_slice(&dys[((b0 + bi) * o + oc) * p..][..p]);
            }
        }
        let bias: Vec<f32> = dyr.chunks_exact(n).map(|row| row.iter().sum()).collect();
        let dyr = matrix(dyr, o, n);
        let mut cols = vec![0.0_f32; kl * n];
        g.im2col(xs, b0..b0 + nb, &mut cols);
        let cols_t = matrix(cols, kl, n).transpose(0, 1);
        let weight = gemm(dyr.clone(), cols_t);
        if let Some(dx) = dx {
            let dcols = gemm(wt.clone(), dyr);
            g.col2im_add(&dcols, dx);
        }
        Partial { weight, bias }
    };
    let runs = batch.div_ceil(per_run);
    let (dx, partials): (Option<Vec<f32>>, Vec<Partial>) = if want_x {
        let mut dx = vec![0.0_f32; batch * g.image_len()];
        let partials = dx
            .par_chunks_mut(per_run * g.image_len())
            .enumerate()
            .map(|(r, d)| run(r, Some(d)))
            .collect();
        (Some(dx), partials)
    } else {
        (
            None,
            (0..runs).into_par_iter().map(|r| run(r, None)).collect(),
        )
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
        x: dx.map(|v| FlexTensor::from_data(TensorData::new(v, [batch, g.c, g.h, g.w]))),
        weight: FlexTensor::from_data(TensorData::new(dw, [o, g.c, g.k, g.k])),
        bias: FlexTensor::from_data(TensorData::new(db, [o])),
    }
}
