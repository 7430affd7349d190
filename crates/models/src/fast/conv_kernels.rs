//! The im2col + GEMM convolution, forward and backward, on burn-flex tensors (`f32`, NCHW,
//! square kernels, no padding; layouts in [`super::conv_geometry`]).
//!
//! The batch is cut into runs of whole images; each run is one task on rayon's pool with its
//! own patch matrix and single-threaded GEMMs (matrixmultiply through `ndarray`, which
//! accumulates in place and needs no `unsafe`), so the work is parallel across images and the
//! buffers are reused from run to run. Per run of `nb` images (`n = nb·P`):
//! - forward: `Y[o, n] = W[o, K] · cols[K, n]`, written to `[b, o, P]` with the bias added;
//! - weight gradient: `dW[o, K] = dY[o, n] · cols[K, n]ᵀ` (`cols` rebuilt from `x`, not kept);
//! - input gradient: `dcols[K, n] = W[o, K]ᵀ · dY[o, n]`, then `col2im` onto `dx`;
//! - bias gradient: `db[o] = Σ_n dY[o, n]`;
//!
//! the runs' weight and bias gradients are summed in run order. A run is one image where an
//! image has enough positions for a good GEMM (then `Y` and `dY` are the tensors' own rows, no
//! copy), several where it has few.
//!
//! This replaces burn's default backward (the weight gradient as a convolution with batch and
//! channels swapped, the input gradient as a transposed convolution), which flex does not
//! specialise (`reference/burn_0_22.md` §3).

use burn::backend::flex::FlexTensor;
use ndarray::linalg::general_mat_mul;
use rayon::prelude::*;

use super::conv_geometry::ConvGeometry;
use super::host::{contiguous, mat, mat_mut, tensor, values, zeroed};

/// Columns of patch matrix a run aims at: enough for GEMMs that amortise their packing.
const TARGET_COLUMNS: usize = 1024;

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

/// A run's scratch buffers: patch matrix, gathered rows, GEMM output.
type Scratch = (Vec<f32>, Vec<f32>, Vec<f32>);

/// The convolution of `x` (`[batch, c, h, w]`) with `weight` (`[o, c, k, k]`) and `bias`
/// (`[o]`): `[batch, o, ho, wo]`.
pub(crate) fn forward(
    x: &FlexTensor,
    weight: &FlexTensor,
    bias: &FlexTensor,
    g: ConvGeometry,
) -> FlexTensor {
    let batch = x.layout().shape()[0];
    let o = weight.layout().shape()[0];
    let (x, weight, bias) = (contiguous(x), contiguous(weight), contiguous(bias));
    let (xs, bias) = (values(&x), values(&bias));
    let (p, kl) = (g.positions(), g.patch_len());
    let w = mat(values(&weight), o, kl);
    let mut out = zeroed(batch * o * p);
    let per_run = images_per_run(batch, p);
    out.par_chunks_mut(per_run * o * p)
        .enumerate()
        .for_each_init(Scratch::default, |(cols, _, y), (run, out_run)| {
            let b0 = run * per_run;
            let nb = out_run.len() / (o * p);
            let n = nb * p;
            g.im2col(xs, b0..b0 + nb, cols);
            let cols = mat(cols, kl, n);
            if nb == 1 {
                general_mat_mul(1.0, &w, &cols, 0.0, &mut mat_mut(out_run, o, p));
                for (row, b) in out_run.chunks_exact_mut(p).zip(bias) {
                    row.iter_mut().for_each(|v| *v += b);
                }
                return;
            }
            y.resize(o * n, 0.0);
            general_mat_mul(1.0, &w, &cols, 0.0, &mut mat_mut(y, o, n));
            for (bi, out_img) in out_run.chunks_exact_mut(o * p).enumerate() {
                for ((dst, b), src) in out_img.chunks_exact_mut(p).zip(bias).zip(y.chunks_exact(n))
                {
                    for (d, v) in dst.iter_mut().zip(&src[bi * p..][..p]) {
                        *d = v + b;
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
    let o = weight.layout().shape()[0];
    let (x, weight, dy) = (contiguous(x), contiguous(weight), contiguous(dy));
    let (xs, dys) = (values(&x), values(&dy));
    let (p, kl) = (g.positions(), g.patch_len());
    let w = mat(values(&weight), o, kl);
    let per_run = images_per_run(batch, p);
    let run = |(cols, rows, dcols): &mut Scratch, r: usize, dx: Option<&mut [f32]>| -> Partial {
        let b0 = r * per_run;
        let nb = per_run.min(batch - b0);
        let n = nb * p;
        // dY of the run as [o, n]: the tensor's own rows for one image, else gathered.
        let dyr: &[f32] = if nb == 1 {
            &dys[b0 * o * p..][..o * p]
        } else {
            rows.clear();
            for oc in 0..o {
                for b in b0..b0 + nb {
                    rows.extend_from_slice(&dys[(b * o + oc) * p..][..p]);
                }
            }
            rows
        };
        let bias = dyr.chunks_exact(n).map(|row| row.iter().sum()).collect();
        let dyr = mat(dyr, o, n);
        g.im2col(xs, b0..b0 + nb, cols);
        let mut weight = vec![0.0_f32; o * kl];
        general_mat_mul(
            1.0,
            &dyr,
            &mat(cols, kl, n).t(),
            0.0,
            &mut mat_mut(&mut weight, o, kl),
        );
        if let Some(dx) = dx {
            dcols.resize(kl * n, 0.0);
            general_mat_mul(1.0, &w.t(), &dyr, 0.0, &mut mat_mut(dcols, kl, n));
            g.col2im_add(dcols, dx);
        }
        Partial { weight, bias }
    };
    let runs = batch.div_ceil(per_run);
    let (dx, partials): (Option<Vec<f32>>, Vec<Partial>) = if want_x {
        let mut dx = zeroed(batch * g.image_len());
        let partials = dx
            .par_chunks_mut(per_run * g.image_len())
            .enumerate()
            .map_init(Scratch::default, |s, (r, d)| run(s, r, Some(d)))
            .collect();
        (Some(dx), partials)
    } else {
        let partials = (0..runs)
            .into_par_iter()
            .map_init(Scratch::default, |s, r| run(s, r, None))
            .collect();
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
        x: dx.map(|v| tensor(v, [batch, g.c, g.h, g.w])),
        weight: tensor(dw, [o, g.c, g.k, g.k]),
        bias: tensor(db, [o]),
    }
}
