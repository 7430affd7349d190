//! SoundSpaces' two encoders (`docs/reference/soundspaces.md` §6): the visual SimpleCNN and the
//! AudioCNN with its kernel rule for small spectrograms.

use avn_core::seed::SplitMixRng;
use burn::prelude::*;
use burn::tensor::activation::relu;

use crate::fast::Activation;
use crate::init::{kaiming_normal_a_sqrt2, kaiming_normal_relu};
use crate::layers::{Conv, Dense, Kernels};
use crate::{Error, Result};

/// Three convolutions (ReLU after the first two only, as SoundSpaces), flatten (channel-major),
/// a linear layer and a ReLU: the shape of both SoundSpaces encoders.
///
/// # Shapes
/// `[batch, channels, h, w]` → `[batch, out]`.
#[derive(Module, Debug)]
pub struct ConvEncoder {
    c1: Conv,
    c2: Conv,
    c3: Conv,
    fc: Dense,
}

/// `(kernel, stride, out channels)` of the three convolutions.
pub type Stack = [(usize, usize, usize); 3];

/// A weight initialiser: `(count, fan_in, rng)` → PyTorch-layout weights.
type Init = fn(usize, usize, &mut SplitMixRng) -> Vec<f32>;

impl ConvEncoder {
    #[allow(clippy::too_many_arguments)]
    fn new(
        what: &'static str,
        in_channels: usize,
        [h, w]: [usize; 2],
        stack: Stack,
        out: usize,
        init: Init,
        rng: &mut SplitMixRng,
        device: &Device,
    ) -> Result<Self> {
        let (mut h_o, mut w_o, mut c_in) = (h, w, in_channels);
        let mut convs = Vec::with_capacity(3);
        for (k, s, c) in stack {
            let (Some(hh), Some(ww)) = (Conv::out_side(h_o, k, s), Conv::out_side(w_o, k, s))
            else {
                return Err(Error::InvalidConfig {
                    name: what,
                    value: format!("{h}×{w}"),
                    reason: "too small for the encoder's kernels",
                });
            };
            let fan_in = c_in * k * k;
            let weight = init(c * fan_in, fan_in, rng);
            convs.push(Conv::from_weights(
                weight,
                vec![0.0; c],
                [c, c_in, k, k],
                s,
                device,
            ));
            (h_o, w_o, c_in) = (hh, ww, c);
        }
        let flat = c_in * h_o * w_o;
        let fc = Dense::from_torch(&init(out * flat, flat, rng), vec![0.0; out], flat, device);
        let [c1, c2, c3] = <[Conv; 3]>::try_from(convs).expect("three layers");
        Ok(Self { c1, c2, c3, fc })
    }

    /// The output width.
    pub fn d_out(&self) -> usize {
        self.fc.d_out()
    }

    /// The encoder with its convolutions run by `kernel` (built with [`Kernels::Avn`]).
    pub fn with_kernels(mut self, kernel: Kernels) -> Self {
        let fast = kernel == Kernels::Avn;
        for c in [&mut self.c1, &mut self.c2, &mut self.c3] {
            c.fast = fast;
        }
        self
    }

    /// Encodes a batch.
    ///
    /// With avn's kernels the convolutions run channels last (their own layout): the input is
    /// permuted once before the first and the output once after the last, back to the
    /// channel-major order SoundSpaces flattens in.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<2> {
        let x = if self.c1.fast {
            // One channel (depth): channels first and last are the same memory.
            let [b, c, h, w] = x.dims();
            let x = if c == 1 {
                x.reshape([b, h, w, 1])
            } else {
                x.permute([0, 2, 3, 1])
            };
            let x = self.c1.forward_nhwc(x, Activation::Relu);
            let x = self.c2.forward_nhwc(x, Activation::Relu);
            self.c3
                .forward_nhwc(x, Activation::Identity)
                .permute([0, 3, 1, 2])
        } else {
            let x = self.c1.forward_relu(x);
            let x = self.c2.forward_relu(x);
            self.c3.forward(x)
        };
        relu(self.fc.forward(x.flatten::<2>(1, 3)))
    }
}

/// `a.forward(xa)` and `b.forward(xb)`; for rollout inference's few rows (at most
/// [`crate::fast::LINEAR_MAX_ROWS`]) on the plain flex device, the two on two threads of
/// rayon's pool at once, so that each encoder's serial parts (weight reorders, permutes, the
/// hand-offs between its parallel parts) overlap the other's work instead of leaving a core
/// idle. The results are the same either way. Measured at batch 5, 3 alternated criterion
/// pairs each: the paper network's inference 2.08–2.49 ms against 2.69–3.07 sequentially, the
/// cpu network's 0.82–0.94 against 0.98–1.13 ms.
pub(crate) fn encode_two(
    a: &ConvEncoder,
    xa: Tensor<4>,
    b: &ConvEncoder,
    xb: Tensor<4>,
) -> (Tensor<2>, Tensor<2>) {
    if concurrent(&xa) {
        // Modules are `Send`, not `Sync`: each thread gets a clone (shared weights).
        let (a, b) = (a.clone(), b.clone());
        return rayon::join(move || a.forward(xa), move || b.forward(xb));
    }
    (a.forward(xa), b.forward(xb))
}

/// [`encode_two`] for three encoders (AV-WaN's audio and two maps).
pub(crate) fn encode_three(
    [a, b, c]: [&ConvEncoder; 3],
    [xa, xb, xc]: [Tensor<4>; 3],
) -> [Tensor<2>; 3] {
    if concurrent(&xa) {
        let a = a.clone();
        let (ya, (yb, yc)) = rayon::join(move || a.forward(xa), || encode_two(b, xb, c, xc));
        return [ya, yb, yc];
    }
    [a.forward(xa), b.forward(xb), c.forward(xc)]
}

/// Whether encoders of a batch like `x` run concurrently: a few rows on the plain flex device.
fn concurrent(x: &Tensor<4>) -> bool {
    x.dims()[0] <= crate::fast::LINEAR_MAX_ROWS && crate::fast::is_plain_flex(x)
}

/// The visual SimpleCNN's convolutions: 32 × 8×8/4, 64 × 4×4/2, 64 × 3×3/2.
pub const VISUAL_STACK: Stack = [(8, 4, 32), (4, 2, 64), (3, 2, 64)];

/// The visual SimpleCNN: [`VISUAL_STACK`], then a linear layer to `out`.
/// `channels` is 1 for depth, 3 for RGB, 4 for both (RGB first).
///
/// # Errors
/// [`Error::InvalidConfig`] for an image too small for the kernels.
pub fn visual_cnn(
    channels: usize,
    size: usize,
    out: usize,
    rng: &mut SplitMixRng,
    device: &Device,
) -> Result<ConvEncoder> {
    ConvEncoder::new(
        "image size",
        channels,
        [size, size],
        VISUAL_STACK,
        out,
        kaiming_normal_a_sqrt2,
        rng,
        device,
    )
}

/// The kernels and strides SoundSpaces' AudioCNN picks for a `[freq, time]` spectrogram: if
/// either side is below 30 (MP3D's 65×26), kernels 5, 3, 3 with strides 2, 2, 1; otherwise
/// (Replica's 65×69) kernels 8, 4, 3 with strides 4, 2, 1. Channels 32, 64, 64.
pub fn audio_kernel_rule([f, t]: [usize; 2]) -> Stack {
    if f < 30 || t < 30 {
        [(5, 2, 32), (3, 2, 64), (3, 1, 64)]
    } else {
        [(8, 4, 32), (4, 2, 64), (3, 1, 64)]
    }
}

/// The AudioCNN on the 2-channel `[freq, time]` spectrogram, with SoundSpaces' kernel rule,
/// then a linear layer to `out`.
///
/// # Errors
/// [`Error::InvalidConfig`] for a spectrogram too small for the kernels.
pub fn audio_cnn(
    spectrogram: [usize; 2],
    out: usize,
    rng: &mut SplitMixRng,
    device: &Device,
) -> Result<ConvEncoder> {
    ConvEncoder::new(
        "spectrogram size",
        2,
        spectrogram,
        audio_kernel_rule(spectrogram),
        out,
        kaiming_normal_a_sqrt2,
        rng,
        device,
    )
}

/// AV-WaN's AudioCNN (`docs/reference/av_wan_and_afso.md` §1.5): SoundSpaces' kernel rule with channels
/// 32, 64, **32**, a linear layer to `out`, Kaiming-normal (ReLU gain) weights.
///
/// # Errors
/// [`Error::InvalidConfig`] for a spectrogram too small for the kernels.
pub fn wan_audio_cnn(
    spectrogram: [usize; 2],
    out: usize,
    rng: &mut SplitMixRng,
    device: &Device,
) -> Result<ConvEncoder> {
    let mut stack = audio_kernel_rule(spectrogram);
    stack[2].2 = 32;
    ConvEncoder::new(
        "spectrogram size",
        2,
        spectrogram,
        stack,
        out,
        kaiming_normal_relu,
        rng,
        device,
    )
}

/// The kernels and strides of AV-WaN's MapCNN for a square map of side `side`
/// (`docs/reference/av_wan_and_afso.md` §1.5), channels 32, 64, 32: MP3D's 400-cell geometric crop
/// (and larger) 8/5, 4/4, 3/2; Replica's 200-cell crop (and sides down to 40) 8/4, 4/2, 3/1;
/// the 20-cell acoustic crop (and smaller) 5/2, 3/1, 3/1.
pub fn map_kernel_rule(side: usize) -> Stack {
    if side >= 400 {
        [(8, 5, 32), (4, 4, 64), (3, 2, 32)]
    } else if side >= 40 {
        [(8, 4, 32), (4, 2, 64), (3, 1, 32)]
    } else {
        [(5, 2, 32), (3, 1, 64), (3, 1, 32)]
    }
}

/// AV-WaN's MapCNN on a `channels × side × side` map with [`map_kernel_rule`], a linear layer
/// to `out`, Kaiming-normal (ReLU gain) weights.
///
/// # Errors
/// [`Error::InvalidConfig`] for a map too small for the kernels.
pub fn map_cnn(
    channels: usize,
    side: usize,
    out: usize,
    rng: &mut SplitMixRng,
    device: &Device,
) -> Result<ConvEncoder> {
    ConvEncoder::new(
        "map size",
        channels,
        [side, side],
        map_kernel_rule(side),
        out,
        kaiming_normal_relu,
        rng,
        device,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The concurrent path (a few rows on the plain device) gives each encoder's own bits.
    #[test]
    fn concurrent_encoders_give_the_sequential_bits() {
        let dev = Device::flex();
        let mut rng = SplitMixRng::new(7);
        let audio = audio_cnn([65, 26], 32, &mut rng, &dev).expect("audio encoder");
        let visual = visual_cnn(1, 64, 32, &mut rng, &dev).expect("visual encoder");
        let maps = map_cnn(2, 20, 16, &mut rng, &dev).expect("map encoder");
        let input = |shape: [usize; 4], f: f32| {
            let v: Vec<f32> = (0..shape.iter().product::<usize>())
                .map(|i| (i as f32 * f).sin())
                .collect();
            Tensor::<4>::from_data(TensorData::new(v, shape), &dev)
        };
        let (s, i, m) = (
            input([5, 2, 65, 26], 0.1),
            input([5, 1, 64, 64], 0.3),
            input([5, 2, 20, 20], 0.7),
        );
        assert!(concurrent(&s));
        let bits = |t: Tensor<2>| {
            t.into_data()
                .try_to_vec::<f32>()
                .expect("f32")
                .into_iter()
                .map(f32::to_bits)
                .collect::<Vec<_>>()
        };
        let (a, v) = encode_two(&audio, s.clone(), &visual, i.clone());
        assert_eq!(bits(a), bits(audio.forward(s.clone())));
        assert_eq!(bits(v), bits(visual.forward(i.clone())));
        let [a, v, mm] = encode_three([&audio, &visual, &maps], [s.clone(), i.clone(), m.clone()]);
        assert_eq!(bits(a), bits(audio.forward(s)));
        assert_eq!(bits(v), bits(visual.forward(i)));
        assert_eq!(bits(mm), bits(maps.forward(m)));
    }
}
