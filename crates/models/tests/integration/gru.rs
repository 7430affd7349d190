//! The masked GRU: PyTorch's gate equations, and resets where the masks are 0.

use avn_core::seed::SplitMixRng;
use avn_models::MaskedGru;
use burn::prelude::*;

fn vec2(t: Tensor<2>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// One GRU step computed by hand from the weights (PyTorch's equations, `W` stored `[in, out]`).
fn reference_step(
    w_ih: &[f32],
    b_ih: &[f32],
    w_hh: &[f32],
    b_hh: &[f32],
    x: &[f32],
    h: &[f32],
) -> Vec<f32> {
    let (d, hs) = (x.len(), h.len());
    let proj = |w: &[f32], b: &[f32], v: &[f32], rows: usize| -> Vec<f32> {
        (0..3 * hs)
            .map(|j| b[j] + (0..rows).map(|i| v[i] * w[i * 3 * hs + j]).sum::<f32>())
            .collect()
    };
    let gi = proj(w_ih, b_ih, x, d);
    let gh = proj(w_hh, b_hh, h, hs);
    let sig = |v: f32| 1.0 / (1.0 + (-v).exp());
    (0..hs)
        .map(|k| {
            let r = sig(gi[k] + gh[k]);
            let z = sig(gi[hs + k] + gh[hs + k]);
            let n = (gi[2 * hs + k] + r * gh[2 * hs + k]).tanh();
            (1.0 - z) * n + z * h[k]
        })
        .collect()
}

#[test]
#[allow(clippy::needless_range_loop)] // indices mirror the equations
fn steps_follow_pytorch_and_masks_reset_the_state() {
    let dev = Device::flex();
    let (d, hs, n, steps) = (3, 4, 2, 3);
    let gru = MaskedGru::new(d, hs, &mut SplitMixRng::new(3), &dev);
    // Read the weights back through the record (path names are the module's field names).
    let mut params: std::collections::HashMap<String, Vec<f32>> = Default::default();
    struct Collect<'a>(
        &'a mut std::collections::HashMap<String, Vec<f32>>,
        Vec<String>,
    );
    impl burn::module::ModuleVisitor for Collect<'_> {
        fn enter_module(&mut self, name: &str, _: &str) {
            self.1.push(name.to_owned());
        }
        fn exit_module(&mut self, _: &str, _: &str) {
            self.1.pop();
        }
        fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
            let key = self.1.join(".");
            self.0
                .insert(key, p.val().into_data().try_to_vec::<f32>().unwrap());
        }
    }
    gru.visit(&mut Collect(&mut params, vec![]));
    let w = |k: &str| params[k].clone();
    let (w_ih, b_ih, w_hh, b_hh) = (w("ih.weight"), w("ih.bias"), w("hh.weight"), w("hh.bias"));
    // Non-zero biases would be untested by the zero init; the equations hold for any weights,
    // and orthogonal weights are what the layer has.
    let xs: Vec<f32> = (0..steps * n * d)
        .map(|i| ((i * 37 % 11) as f32 - 5.0) / 4.0)
        .collect();
    let h0: Vec<f32> = (0..n * hs).map(|i| (i as f32 - 3.0) / 5.0).collect();
    // Sequence 1 starts a new episode at step 1.
    let masks = [1.0, 1.0, 1.0, 0.0, 1.0, 1.0];
    let (out, last) = gru.forward(
        Tensor::from_data(TensorData::new(xs.clone(), [steps * n, d]), &dev),
        Tensor::from_data(TensorData::new(h0.clone(), [n, hs]), &dev),
        Tensor::from_data(TensorData::new(masks.to_vec(), [steps * n, 1]), &dev),
        n,
    );
    let out = vec2(out);
    let mut h: Vec<Vec<f32>> = (0..n).map(|i| h0[i * hs..(i + 1) * hs].to_vec()).collect();
    for t in 0..steps {
        for i in 0..n {
            let row = t * n + i;
            let hm: Vec<f32> = h[i].iter().map(|v| v * masks[row]).collect();
            h[i] = reference_step(&w_ih, &b_ih, &w_hh, &b_hh, &xs[row * d..(row + 1) * d], &hm);
            for k in 0..hs {
                assert!((out[row * hs + k] - h[i][k]).abs() < 1e-5, "t {t} env {i}");
            }
        }
    }
    for (a, b) in vec2(last).iter().zip(h.concat()) {
        assert!((a - b).abs() < 1e-5);
    }
    // The reset: sequence 1 from step 1 on equals a fresh run from a zero state.
    let fresh: Vec<f32> = (1..steps)
        .flat_map(|t| xs[(t * n + 1) * d..(t * n + 2) * d].to_vec())
        .collect();
    let (alone, _) = gru.forward(
        Tensor::from_data(TensorData::new(fresh, [steps - 1, d]), &dev),
        Tensor::zeros([1, hs], &dev),
        Tensor::ones([steps - 1, 1], &dev),
        1,
    );
    let alone = vec2(alone);
    for t in 1..steps {
        for k in 0..hs {
            let a = out[(t * n + 1) * hs + k];
            assert!((a - alone[(t - 1) * hs + k]).abs() < 1e-6);
        }
    }
}
