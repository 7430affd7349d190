//! The two parametrised layers of the SoundSpaces networks, with their weights made on the host
//! (see [`crate::init`]) so that initialisation is seeded and backend-independent.

use burn::module::Param;
use burn::prelude::*;

use crate::fast;

/// Which implementation runs the networks' convolutions and GRU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Kernels {
    /// avn's forward and backward kernels on burn-flex ([`crate::fast`]: channels-last
    /// convolutions, a fused GRU); burn's operations on other backends.
    #[default]
    Avn,
    /// burn's `conv2d` and tensor operations with their default backward, everywhere (for
    /// comparison).
    Burn,
}

/// A 2-D convolution without padding (all SoundSpaces convolutions are "valid").
///
/// # Shapes
/// `[batch, in, h, w]` → `[batch, out, (h − k)/stride + 1, (w − k)/stride + 1]`.
#[derive(Module, Debug)]
pub struct Conv {
    /// `[out, in, k, k]`.
    pub weight: Param<Tensor<4>>,
    /// `[out]`.
    pub bias: Param<Tensor<1>>,
    /// The stride, both axes.
    pub stride: usize,
    /// Whether [`crate::fast::conv2d`] (avn's im2col kernels on flex) runs the layer, else
    /// burn's `conv2d`. Not stored in records: a loaded model keeps the flag it was built with.
    pub fast: bool,
}

impl Conv {
    /// A layer from PyTorch-layout weights `[out, in, k, k]` and a bias.
    pub fn from_weights(
        weight: Vec<f32>,
        bias: Vec<f32>,
        shape: [usize; 4],
        stride: usize,
        device: &Device,
    ) -> Self {
        Self {
            weight: Param::from_data(TensorData::new(weight, shape), device),
            bias: Param::from_data(TensorData::new(bias, [shape[0]]), device),
            stride,
            fast: true,
        }
    }

    /// The output side for an input side (`None` when the kernel does not fit).
    pub fn out_side(side: usize, kernel: usize, stride: usize) -> Option<usize> {
        (side >= kernel).then(|| (side - kernel) / stride + 1)
    }

    /// Applies the convolution.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let run = if self.fast {
            fast::conv2d
        } else {
            fast::burn_conv
        };
        run(x, self.weight.val(), self.bias.val(), self.stride)
    }

    /// Applies the convolution and a ReLU (fused in avn's kernels, [`fast::conv2d_relu`]).
    pub fn forward_relu(&self, x: Tensor<4>) -> Tensor<4> {
        let run = if self.fast {
            fast::conv2d_relu
        } else {
            fast::burn_conv_relu
        };
        run(x, self.weight.val(), self.bias.val(), self.stride)
    }

    /// Applies the convolution, followed by `act`, to a channels-last input
    /// `[batch, h, w, in]` → `[batch, ho, wo, out]`: avn's kernels' own layout
    /// ([`fast::conv2d_nhwc`]), so a stack of layers runs without permutations between them.
    /// With `fast` off, burn's `conv2d` between two permutations.
    pub fn forward_nhwc(&self, x: Tensor<4>, act: fast::Activation) -> Tensor<4> {
        let run = if self.fast {
            fast::conv2d_nhwc
        } else {
            fast::burn_conv_nhwc
        };
        run(x, self.weight.val(), self.bias.val(), self.stride, act)
    }
}

/// A fully connected layer, `y = x·W + b` with `W` stored `[in, out]` (burn's layout; PyTorch
/// stores `[out, in]`).
///
/// # Shapes
/// `[batch, in]` → `[batch, out]`.
#[derive(Module, Debug)]
pub struct Dense {
    /// `[in, out]`.
    pub weight: Param<Tensor<2>>,
    /// `[out]`.
    pub bias: Param<Tensor<1>>,
}

impl Dense {
    /// A layer from PyTorch-layout weights `[out, in]` (transposed here) and a bias.
    pub fn from_torch(weight_out_in: &[f32], bias: Vec<f32>, d_in: usize, device: &Device) -> Self {
        let d_out = bias.len();
        assert_eq!(weight_out_in.len(), d_in * d_out, "weight is [out, in]");
        let w = crate::init::transpose(weight_out_in, d_out, d_in);
        Self {
            weight: Param::from_data(TensorData::new(w, [d_in, d_out]), device),
            bias: Param::from_data(TensorData::new(bias, [d_out]), device),
        }
    }

    /// The output width.
    pub fn d_out(&self) -> usize {
        self.bias.dims()[0]
    }

    /// Applies the layer: on flex through avn's kernels (for a few rows on the inference
    /// device [`crate::fast::try_linear`], else [`crate::fast::try_dense`], with the same bits
    /// on every machine), elsewhere burn's `matmul`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let (w, b) = (self.weight.val(), self.bias.val());
        if let Some(y) = fast::try_linear(&x, &w, &b).or_else(|| fast::try_dense(&x, &w, &b)) {
            return y;
        }
        x.matmul(w) + b.unsqueeze::<2>()
    }
}

/// A two-layer projection head, `Dense(d_in → w)`, ReLU, `Dense(w → w)` (SimCLR's head), with
/// Kaiming-normal (a = √2) weights and zero biases like the encoders' linear layers.
///
/// # Shapes
/// `[batch, d_in]` → `[batch, w]`.
#[derive(Module, Debug)]
pub struct ProjectionHead {
    /// The first layer.
    pub hidden: Dense,
    /// The output layer.
    pub out: Dense,
}

impl ProjectionHead {
    /// The widest head [`Self::optional`] builds: 4096 (a 4096 × 4096 second layer is 64 MiB
    /// of weights, 192 MiB with Adam's moments), so that a mistyped width is an error, not an
    /// allocation the machine cannot make.
    pub const MAX_WIDTH: usize = 4096;

    /// A head of width `w` on `d_in` features, weights drawn from `rng`.
    pub fn new(
        d_in: usize,
        w: usize,
        rng: &mut avn_core::seed::SplitMixRng,
        device: &Device,
    ) -> Self {
        let layer = |i: usize, o: usize, rng: &mut avn_core::seed::SplitMixRng| {
            Dense::from_torch(
                &crate::init::kaiming_normal_a_sqrt2(i * o, i, rng),
                vec![0.0; o],
                i,
                device,
            )
        };
        let hidden = layer(d_in, w, rng);
        Self {
            hidden,
            out: layer(w, w, rng),
        }
    }

    /// The head a network's `projection` setting asks for: none for `None`, one of width `w` on
    /// `d_in` features for `Some(w)`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidConfig`] for `Some(0)` or a width above
    /// [`Self::MAX_WIDTH`].
    pub fn optional(
        width: Option<usize>,
        d_in: usize,
        rng: &mut avn_core::seed::SplitMixRng,
        device: &Device,
    ) -> crate::Result<Option<Self>> {
        match width {
            None => Ok(None),
            Some(0) => Err(crate::Error::InvalidConfig {
                name: "projection",
                value: "0".into(),
                reason: "a projection head needs a positive width",
            }),
            Some(w) if w > Self::MAX_WIDTH => Err(crate::Error::InvalidConfig {
                name: "projection",
                value: w.to_string(),
                reason: "at most 4096 wide (the head's second layer holds width² weights; \
                         SimCLR-style heads are 128 to 2048)",
            }),
            Some(w) => Ok(Some(Self::new(d_in, w, rng, device))),
        }
    }

    /// `x` through `head` where the network has one (the counterpart of [`Self::optional`]),
    /// else `x` itself.
    pub fn apply_optional(head: Option<&Self>, x: Tensor<2>) -> Tensor<2> {
        match head {
            Some(head) => head.forward(x),
            None => x,
        }
    }

    /// Applies the head.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.out
            .forward(burn::tensor::activation::relu(self.hidden.forward(x)))
    }
}
