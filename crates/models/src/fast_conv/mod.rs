//! avn's convolution for the SoundSpaces encoders: im2col + GEMM on burn-flex, forward and
//! backward, as a custom autodiff operation (issue 10).
//!
//! [`conv2d`] runs [`kernels`] when its tensors live on burn-flex (`f32`), plain or with
//! autodiff (no gradient checkpointing), and burn's own `conv2d` otherwise, so models built
//! with it work on every backend. [`crate::Conv`]'s `fast` flag chooses between the two; the
//! tests hold the two equal (forward and all three gradients) on every shape the networks use.

mod autodiff;
mod geometry;
mod kernels;

use burn::backend::{Autodiff, Flex};
use burn::prelude::*;
use burn::tensor::DType;
use burn::tensor::module::conv2d as burn_conv2d;
use burn::tensor::ops::ConvOptions;

use geometry::ConvGeometry;

/// A "valid" convolution (no padding, dilation 1, one group) with a square kernel and the
/// same `stride` on both axes, through avn's kernels where the backend allows.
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
    let [_, c, h, w] = x.dims();
    let [o, wc, k, k2] = weight.dims();
    if wc != c || k != k2 || bias.dims() != [o] || x.dtype() != DType::F32 {
        return None;
    }
    let geometry = ConvGeometry::new(c, h, w, k, stride)?;
    if let Ok(xp) = x.clone().try_into_primitive::<Flex>() {
        let wp = weight.clone().try_into_primitive::<Flex>().ok()?;
        let bp = bias.clone().try_into_primitive::<Flex>().ok()?;
        let y = kernels::forward(&xp, &wp, &bp, geometry);
        return Some(Tensor::from_primitive::<Flex>(y));
    }
    let xa = x.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let wa = weight.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let ba = bias.clone().try_into_primitive::<Autodiff<Flex>>().ok()?;
    let y = autodiff::conv2d(xa, wa, ba, geometry);
    Some(Tensor::from_primitive::<Autodiff<Flex>>(y))
}
