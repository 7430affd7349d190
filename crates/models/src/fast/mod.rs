//! avn's kernels for the SoundSpaces networks on burn-flex (issue 10): the encoders'
//! convolutions (channels last; direct from the input, or im2col + GEMM for short patches)
//! and the masked GRU's recurrence (fused, one backward pass
//! through time), forward and backward, each a custom autodiff operation; linear layers
//! ([`try_dense`], forward and backward) and, on a few rows for rollout inference, their
//! streamed forward ([`try_linear`]). Their products run avn's GEMM, whose bits depend only on
//! the operands (not on the CPU's caches, core count or SIMD width).
//!
//! [`conv2d`], [`try_gru`] and [`try_linear`] run them when their tensors live on burn-flex
//! (`f32`; plain, or with autodiff without gradient checkpointing, [`try_linear`] plain only);
//! elsewhere [`conv2d`] runs burn's `conv2d` and the others return `None` for the caller's burn
//! version, so the models work on every backend. [`crate::Kernels`] chooses between avn's
//! convolutions and GRU and burn's; the tests hold the two equal (forward and every gradient)
//! on every shape the networks use.

mod conv_autodiff;
mod conv_direct;
mod conv_geometry;
mod conv_kernels;
mod gemm;
mod gru_autodiff;
mod gru_kernels;
mod host;
mod microkernel;
mod product_autodiff;
mod rows;

use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Flex};
use burn::prelude::*;
use burn::tensor::DType;
use burn::tensor::activation::relu;
use burn::tensor::module::conv2d as burn_conv2d;
use burn::tensor::ops::ConvOptions;

use conv_geometry::ConvGeometry;

/// What follows a convolution: nothing, or a ReLU fused into avn's kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activation {
    /// The convolution's output as it is.
    Identity,
    /// `max(·, 0)` of it.
    Relu,
}

/// A "valid" convolution (no padding, dilation 1, one group) with a square kernel and the
/// same `stride` on both axes, through avn's kernels where the backend allows.
///
/// avn's kernels work channels last ([`conv2d_nhwc`]); this channels-first form permutes its
/// input and output around them. A stack of convolutions is faster in [`conv2d_nhwc`]
/// throughout.
///
/// # Shapes
/// `x`: `[batch, c, h, w]`, `weight`: `[o, c, k, k]`, `bias`: `[o]` →
/// `[batch, o, (h − k)/stride + 1, (w − k)/stride + 1]`.
///
/// # Panics
/// As burn's `conv2d`, if the shapes disagree or the kernel does not fit.
pub fn conv2d(x: Tensor<4>, weight: Tensor<4>, bias: Tensor<1>, stride: usize) -> Tensor<4> {
    match try_im2col(&x, &weight, &bias, stride) {
        Some(y) => y,
        None => burn_conv(x, weight, bias, stride),
    }
}

/// `max(0, conv2d(x, weight, bias, stride))`, with the ReLU fused into avn's kernels where
/// they run (applied as the bias is added; its gradient mask applied to the output gradient
/// in the backward), saving two passes over the activations and burn's ReLU nodes.
///
/// # Shapes
/// As [`conv2d`].
///
/// # Panics
/// As [`conv2d`].
pub fn conv2d_relu(x: Tensor<4>, weight: Tensor<4>, bias: Tensor<1>, stride: usize) -> Tensor<4> {
    match try_im2col_relu(&x, &weight, &bias, stride) {
        Some(y) => y,
        None => burn_conv_relu(x, weight, bias, stride),
    }
}

/// [`conv2d`] (`relu` false) or [`conv2d_relu`] (`relu` true) on channels-last tensors, the
/// layout of avn's kernels: no permutation where they run; burn's convolution between two
/// permutations elsewhere.
///
/// # Shapes
/// `x`: `[batch, h, w, c]`, `weight`: `[o, c, k, k]` (PyTorch's order, as for [`conv2d`]),
/// `bias`: `[o]` → `[batch, (h − k)/stride + 1, (w − k)/stride + 1, o]`.
///
/// # Panics
/// As [`conv2d`].
pub fn conv2d_nhwc(
    x: Tensor<4>,
    weight: Tensor<4>,
    bias: Tensor<1>,
    stride: usize,
    act: Activation,
) -> Tensor<4> {
    match try_im2col_nhwc(&x, &weight, &bias, stride, act) {
        Some(y) => y,
        None => burn_conv_nhwc(x, weight, bias, stride, act),
    }
}

/// burn's own convolution (and `act`) with the channels-last semantics of
/// [`conv2d_nhwc`]: between two permutations.
pub fn burn_conv_nhwc(
    x: Tensor<4>,
    weight: Tensor<4>,
    bias: Tensor<1>,
    stride: usize,
    act: Activation,
) -> Tensor<4> {
    let run = match act {
        Activation::Relu => burn_conv_relu,
        Activation::Identity => burn_conv,
    };
    run(x.permute([0, 3, 1, 2]), weight, bias, stride).permute([0, 2, 3, 1])
}

/// burn's own convolution and ReLU with the same semantics as [`conv2d_relu`].
pub fn burn_conv_relu(
    x: Tensor<4>,
    weight: Tensor<4>,
    bias: Tensor<1>,
    stride: usize,
) -> Tensor<4> {
    relu(burn_conv(x, weight, bias, stride))
}

/// burn's own convolution with the same semantics as [`conv2d`].
pub fn burn_conv(x: Tensor<4>, weight: Tensor<4>, bias: Tensor<1>, stride: usize) -> Tensor<4> {
    burn_conv2d(
        x,
        weight,
        Some(bias),
        ConvOptions::new([stride, stride], [0, 0], [1, 1], 1),
    )
}

/// The convolution of [`conv2d`] by avn's kernels, or `None` where they do not apply (another
/// backend, another dtype, a non-square kernel, shapes that disagree; [`conv2d`] then leaves
/// it to burn, which also reports bad shapes).
pub fn try_im2col(
    x: &Tensor<4>,
    weight: &Tensor<4>,
    bias: &Tensor<1>,
    stride: usize,
) -> Option<Tensor<4>> {
    channels_first(x, weight, bias, stride, Activation::Identity)
}

/// [`try_im2col`] followed by a ReLU, fused (the kernels of [`conv2d_relu`]).
pub fn try_im2col_relu(
    x: &Tensor<4>,
    weight: &Tensor<4>,
    bias: &Tensor<1>,
    stride: usize,
) -> Option<Tensor<4>> {
    channels_first(x, weight, bias, stride, Activation::Relu)
}

/// [`try_im2col_nhwc`] between the permutations of a channels-first input and output.
fn channels_first(
    x: &Tensor<4>,
    weight: &Tensor<4>,
    bias: &Tensor<1>,
    stride: usize,
    act: Activation,
) -> Option<Tensor<4>> {
    try_im2col_nhwc(&x.clone().permute([0, 2, 3, 1]), weight, bias, stride, act)
        .map(|y| y.permute([0, 3, 1, 2]))
}

/// The convolution of [`conv2d_nhwc`] by avn's kernels (channels last), or `None` where they
/// do not apply (as [`try_im2col`]).
pub fn try_im2col_nhwc(
    x: &Tensor<4>,
    weight: &Tensor<4>,
    bias: &Tensor<1>,
    stride: usize,
    act: Activation,
) -> Option<Tensor<4>> {
    let [_, h, w, c] = x.dims();
    let [o, wc, k, k2] = weight.dims();
    if wc != c || k != k2 || bias.dims() != [o] || x.dtype() != DType::F32 {
        return None;
    }
    let geometry = ConvGeometry::new(c, h, w, k, stride)?;
    if let Ok(xp) = x.clone().try_into_primitive::<Flex>() {
        let wp = weight.clone().try_into_primitive::<Flex>().ok()?;
        let bp = bias.clone().try_into_primitive::<Flex>().ok()?;
        let y = conv_kernels::forward(&xp, &wp, &bp, geometry, act);
        return Some(Tensor::from_primitive::<Flex>(y));
    }
    let xa = x.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let wa = weight.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let ba = bias.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let y = conv_autodiff::conv2d(xa, wa, ba, geometry, act);
    Some(Tensor::from_primitive::<Autodiff<Flex>>(y))
}

/// The masked GRU recurrence of [`crate::MaskedGru`] by avn's fused kernel, or `None` where it
/// does not apply (not flex `f32`, shapes that disagree).
///
/// # Shapes
/// `gi` (the input projection, bias included) `[steps · n, 3H]` time-major, `h0` `[n, H]`,
/// `masks` `[steps · n, 1]`, `w_hh` `[H, 3H]` (`[in, out]`), `b_hh` `[3H]` → all states
/// `[steps · n, H]` (the last `n` rows are the final state).
pub fn try_gru(
    gi: &Tensor<2>,
    h0: &Tensor<2>,
    masks: &Tensor<2>,
    w_hh: &Tensor<2>,
    b_hh: &Tensor<1>,
) -> Option<Tensor<2>> {
    let [rows, g3] = gi.dims();
    let [n, h] = h0.dims();
    if n == 0
        || !rows.is_multiple_of(n)
        || g3 != 3 * h
        || masks.dims() != [rows, 1]
        || w_hh.dims() != [h, 3 * h]
        || b_hh.dims() != [3 * h]
        || gi.dtype() != DType::F32
    {
        return None;
    }
    if let Ok(gp) = gi.clone().try_into_primitive::<Flex>() {
        let prims = [h0, masks, w_hh].map(|t| {
            t.clone()
                .try_into_primitive::<Flex>()
                .ok()
                .map(|p| host::contiguous(&p))
        });
        let [Some(hp), Some(mp), Some(wp)] = prims else {
            return None;
        };
        let bp = host::contiguous(&b_hh.clone().try_into_primitive::<Flex>().ok()?);
        let gp = host::contiguous(&gp);
        let (out, _) = gru_kernels::forward(
            host::values(&gp),
            host::values(&hp),
            host::values(&mp),
            host::values(&wp),
            host::values(&bp),
            h,
            false,
        );
        return Some(Tensor::from_primitive::<Flex>(host::tensor(out, [rows, h])));
    }
    let ga = gi.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let ha = h0.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let ma = masks.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let wa = w_hh.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let ba = b_hh.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let masks = host::values(&host::contiguous(ma.primitive())).to_vec();
    let out = gru_autodiff::gru(ga, ha, masks, wa, ba);
    Some(Tensor::from_primitive::<Autodiff<Flex>>(out))
}

/// Whether `x` lives on the plain (inference) flex device, where avn's kernels run without
/// autodiff.
pub fn is_plain_flex<const D: usize>(x: &Tensor<D>) -> bool {
    x.clone().try_into_primitive::<Flex>().is_ok()
}

/// Rows up to which [`try_linear`] takes a product: rollout inference's batches (one row per
/// environment).
pub const LINEAR_MAX_ROWS: usize = 32;

/// `x · w + b` on the plain (inference) flex device for at most [`LINEAR_MAX_ROWS`] rows,
/// streaming the weight once on two cores; `None` elsewhere (burn's `matmul` then runs it). At
/// batch 5, flex's own `matmul` packs (copies) the paper network's 19 MB of linear weights on
/// every step.
///
/// # Shapes
/// `x` `[rows, d_in]`, `w` `[d_in, d_out]`, `b` `[d_out]` → `[rows, d_out]`.
pub fn try_linear(x: &Tensor<2>, w: &Tensor<2>, b: &Tensor<1>) -> Option<Tensor<2>> {
    let [rows, d_in] = x.dims();
    let [wi, d_out] = w.dims();
    if rows > LINEAR_MAX_ROWS || wi != d_in || b.dims() != [d_out] || x.dtype() != DType::F32 {
        return None;
    }
    let xp = host::contiguous(&x.clone().try_into_primitive::<Flex>().ok()?);
    let wp = host::contiguous(&w.clone().try_into_primitive::<Flex>().ok()?);
    let bp = host::contiguous(&b.clone().try_into_primitive::<Flex>().ok()?);
    let mut y: Vec<f32> = host::values(&bp).repeat(rows);
    host::rows_times_matrix(host::values(&xp), d_in, host::values(&wp), d_out, &mut y);
    Some(Tensor::from_primitive::<Flex>(host::tensor(
        y,
        [rows, d_out],
    )))
}

/// `x · w + b` through avn's GEMM on flex (plain, or with autodiff, recorded as one node whose
/// backward runs avn's GEMM too), or `None` elsewhere (another backend or dtype, shapes that
/// disagree: burn's `matmul` then runs it). Unlike burn-flex's `matmul`, its sums run in one
/// order on every machine.
///
/// # Shapes
/// `x` `[rows, d_in]`, `w` `[d_in, d_out]`, `b` `[d_out]` → `[rows, d_out]`.
pub fn try_dense(x: &Tensor<2>, w: &Tensor<2>, b: &Tensor<1>) -> Option<Tensor<2>> {
    let [_, d_in] = x.dims();
    let [wi, d_out] = w.dims();
    if wi != d_in || b.dims() != [d_out] {
        return None;
    }
    match (place(x.clone()), place(w.clone()), place(b.clone())) {
        (Place::Plain(x), Place::Plain(w), Place::Plain(b)) => Some(
            Tensor::from_primitive::<Flex>(product_autodiff::dense_forward(&x, &w, &b)),
        ),
        (Place::Tracked(x), Place::Tracked(w), Place::Tracked(b)) => Some(
            Tensor::from_primitive::<Autodiff<Flex>>(product_autodiff::dense(x, w, b)),
        ),
        _ => None,
    }
}

/// `Σ x²` over every value of a flex tensor, summed in `f64` in the order of the values (the
/// same bits on every machine: burn-flex's `sum` runs SIMD lanes as wide as the CPU has, so
/// its order follows the CPU), or `None` for a tensor on another backend or of another dtype.
pub fn try_sum_of_squares<const D: usize>(x: &Tensor<D>) -> Option<f64> {
    if x.dtype() != DType::F32 {
        return None;
    }
    let p = host::contiguous(&x.clone().try_into_primitive::<Flex>().ok()?);
    Some(
        host::values(&p)
            .iter()
            .map(|&v| f64::from(v) * f64::from(v))
            .sum(),
    )
}

/// How one of the operations below runs: on plain flex, on autodiff flex (recorded as one node),
/// or on another backend (burn's own operation).
enum Place<T> {
    Plain(FlexTensor),
    Tracked(FloatTensor<Autodiff<Flex>>),
    Other(T),
}

/// Where `x` lives, for the operations below (`f32` only; another dtype runs burn's).
fn place<const D: usize>(x: Tensor<D>) -> Place<Tensor<D>> {
    if x.dtype() != DType::F32 {
        return Place::Other(x);
    }
    match x.clone().try_into_primitive::<Flex>() {
        Ok(p) => Place::Plain(p),
        Err(_) => match x.clone().try_into_primitive::<Autodiff<Flex>>() {
            Ok(p) => Place::Tracked(p),
            Err(_) => Place::Other(x),
        },
    }
}

/// Each row's sum, `[rows, cols]` → `[rows, 1]`, left to right on flex (the same bits on every
/// machine, and so its gradient, [`expand_cols`]); burn's `sum_dim(1)` elsewhere.
pub fn sum_rows(x: Tensor<2>) -> Tensor<2> {
    match place(x) {
        Place::Plain(p) => Tensor::from_primitive::<Flex>(rows::sum_rows_forward(&p)),
        Place::Tracked(p) => Tensor::from_primitive::<Autodiff<Flex>>(rows::sum_rows(p)),
        Place::Other(x) => x.sum_dim(1),
    }
}

/// A column repeated `cols` times, `[rows, 1]` → `[rows, cols]`: an explicit broadcast whose
/// gradient is [`sum_rows`] on flex (burn's broadcasting sums it with `sum_dim`); burn's
/// `expand` elsewhere.
pub fn expand_cols(v: Tensor<2>, cols: usize) -> Tensor<2> {
    match place(v) {
        Place::Plain(p) => Tensor::from_primitive::<Flex>(rows::expand_cols_forward(&p, cols)),
        Place::Tracked(p) => Tensor::from_primitive::<Autodiff<Flex>>(rows::expand_cols(p, cols)),
        Place::Other(v) => {
            let rows = v.dims()[0];
            v.expand([rows, cols])
        }
    }
}

/// The mean of all values, `[rows, cols]` → `[1]`: their sum in row-major order
/// ([`sum_rows`]) over their count.
pub fn mean(x: Tensor<2>) -> Tensor<1> {
    let n = x.dims().iter().product::<usize>();
    sum_rows(x.reshape([1, n]))
        .div_scalar(n as f32)
        .reshape([1])
}

/// `log softmax` over each row, `x − max − log Σ exp(x − max)`, from [`sum_rows`] and
/// [`expand_cols`] (the row maximum detached, as log-softmax does not change with it).
pub fn log_softmax(x: Tensor<2>) -> Tensor<2> {
    let cols = x.dims()[1];
    let shifted = x.clone() - x.max_dim(1).detach();
    let lse = sum_rows(shifted.clone().exp()).log();
    shifted - expand_cols(lse, cols)
}

/// `a · b` through avn's GEMM on flex (with autodiff, one node whose backward runs it too),
/// burn's `matmul` elsewhere.
///
/// # Shapes
/// `a` `[m, k]`, `b` `[k, n]` → `[m, n]`.
///
/// # Panics
/// If the inner sizes differ.
pub fn matmul(a: Tensor<2>, b: Tensor<2>) -> Tensor<2> {
    match (place(a), place(b)) {
        (Place::Plain(a), Place::Plain(b)) => {
            Tensor::from_primitive::<Flex>(product_autodiff::matmul_forward(&a, &b))
        }
        (Place::Tracked(a), Place::Tracked(b)) => {
            Tensor::from_primitive::<Autodiff<Flex>>(product_autodiff::matmul(a, b))
        }
        (a, b) => back(a).matmul(back(b)),
    }
}

/// The tensor of a [`Place`] again.
fn back<const D: usize>(p: Place<Tensor<D>>) -> Tensor<D> {
    match p {
        Place::Plain(p) => Tensor::from_primitive::<Flex>(p),
        Place::Tracked(p) => Tensor::from_primitive::<Autodiff<Flex>>(p),
        Place::Other(x) => x,
    }
}
