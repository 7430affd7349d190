//! Helpers shared by the benches (each bench is its own crate and includes this module).

use avn_core::seed::SplitMixRng;
use burn::prelude::*;

/// A tensor of `shape` with values uniform in `[0, 1)` drawn from `seed`, on `dev`.
pub(crate) fn random<const D: usize>(shape: [usize; D], seed: u64, dev: &Device) -> Tensor<D> {
    let mut rng = SplitMixRng::new(seed);
    let n = shape.iter().product();
    let v: Vec<f32> = (0..n).map(|_| rng.uniform_f32()).collect();
    Tensor::from_data(TensorData::new(v, shape), dev)
}
