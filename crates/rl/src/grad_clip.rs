//! Gradient clipping by the global norm over all parameters, PyTorch's `clip_grad_norm_`
//! semantics. burn's built-in `GradientClipping::Norm` clips each tensor by its own norm,
//! which is not what PPO implementations do (`docs/reference/burn.md` §2).

use burn::module::{ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::prelude::*;

struct SquaredNorm<'a> {
    grads: &'a GradientsParams,
    total: f64,
}

impl ModuleVisitor for SquaredNorm<'_> {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(p.id) {
            // On flex in one fixed order (the same bits on every machine), else on the device.
            self.total += avn_models::fast::try_sum_of_squares(&g)
                .unwrap_or_else(|| f64::from(g.square().sum().into_scalar::<f32>()));
        }
    }
}

struct Scale<'a> {
    grads: &'a mut GradientsParams,
    coef: f32,
}

impl ModuleVisitor for Scale<'_> {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(p.id) {
            self.grads.register::<D>(p.id, g.mul_scalar(self.coef));
        }
    }
}

/// Scales all of `module`'s gradients by `max_norm / (‖g‖ + 1e-6)` when the global L2 norm
/// `‖g‖` exceeds `max_norm` (PyTorch's `clip_grad_norm_`), and returns `‖g‖` before clipping.
pub fn clip_global_norm<M: Module>(module: &M, grads: &mut GradientsParams, max_norm: f32) -> f32 {
    let mut v = SquaredNorm { grads, total: 0.0 };
    module.visit(&mut v);
    let norm = v.total.sqrt() as f32;
    if norm > max_norm {
        module.visit(&mut Scale {
            grads,
            coef: max_norm / (norm + 1e-6),
        });
    }
    norm
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use burn::module::Param;

    #[derive(Module, Debug)]
    struct Two {
        a: Param<Tensor<1>>,
        b: Param<Tensor<2>>,
    }

    #[test]
    fn clips_by_the_global_norm_as_torch() {
        let dev = Device::flex().autodiff();
        let m = Two {
            a: Param::from_data(TensorData::new(vec![1.0f32, 2.0], [2]), &dev),
            b: Param::from_data(TensorData::new(vec![1.0f32, -1.0, 0.5, 2.0], [2, 2]), &dev),
        };
        // loss = 3·Σa + 4·Σb → grads 3 (×2) and 4 (×4): global norm √(2·9 + 4·16) = √82.
        let loss = m.a.val().sum().mul_scalar(3.0) + m.b.val().sum().mul_scalar(4.0);
        let mut grads = GradientsParams::from_grads(loss.backward(), &m);
        let norm = clip_global_norm(&m, &mut grads, 0.5);
        assert!((norm - 82f32.sqrt()).abs() < 1e-5);
        // torch: every gradient times 0.5/(√82 + 1e-6), so the new global norm is ≈ 0.5 and
        // the ratio between tensors is kept (per-tensor clipping would make each 0.5).
        let coef = 0.5 / (82f32.sqrt() + 1e-6);
        let ga: Vec<f32> = grads
            .get::<1>(m.a.id)
            .unwrap()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let gb: Vec<f32> = grads
            .get::<2>(m.b.id)
            .unwrap()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        assert!(ga.iter().all(|g| (g - 3.0 * coef).abs() < 1e-7));
        assert!(gb.iter().all(|g| (g - 4.0 * coef).abs() < 1e-7));
        // Below the threshold nothing changes.
        let loss = m.a.val().sum().mul_scalar(0.01);
        let mut grads = GradientsParams::from_grads(loss.backward(), &m);
        clip_global_norm(&m, &mut grads, 0.5);
        let ga: Vec<f32> = grads
            .get::<1>(m.a.id)
            .unwrap()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        assert_eq!(ga, vec![0.01, 0.01]);
    }
}
