//! avn's fixed-order operations (`fast::{try_dense, matmul, sum_rows, expand_cols, mean,
//! log_softmax}`) against burn's own, forward and gradients, on flex with autodiff; and the
//! documented order of their sums, bit for bit.

use avn_core::seed::SplitMixRng;
use avn_models::fast;
use burn::prelude::*;
use burn::tensor::activation::log_softmax;

fn tensor<const D: usize>(shape: [usize; D], rng: &mut SplitMixRng, dev: &Device) -> Tensor<D> {
    let n: usize = shape.iter().product();
    let v: Vec<f32> = (0..n).map(|_| 2.0 * rng.uniform_f32() - 1.0).collect();
    Tensor::from_data(TensorData::new(v, shape), dev)
}

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// `max|a − b| / max(max|b|, 1e-6)`.
fn rel(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max);
    let m = b.iter().map(|y| y.abs()).fold(0.0, f32::max);
    d / m.max(1e-6)
}

#[test]
fn the_dense_layer_and_the_product_equal_burns_forward_and_gradients() {
    let dev = Device::flex().autodiff();
    let mut rng = SplitMixRng::new(3);
    // The learner's shapes, and one past the 512 terms where the gemm crate cuts the sum.
    for (rows, d_in, d_out) in [(5, 7, 3), (256, 512, 128), (96, 1100, 33)] {
        let x = tensor([rows, d_in], &mut rng, &dev).require_grad();
        let w = tensor([d_in, d_out], &mut rng, &dev).require_grad();
        let b = tensor([d_out], &mut rng, &dev).require_grad();
        let r = tensor([rows, d_out], &mut rng, &dev);
        let ours = fast::try_dense(&x, &w, &b).expect("flex f32 takes avn's dense layer");
        let theirs = x.clone().matmul(w.clone()) + b.clone().unsqueeze::<2>();
        let g_ours = (ours.clone() * r.clone()).sum().backward();
        let g_theirs = (theirs.clone() * r.clone()).sum().backward();
        let e = rel(&values(ours), &values(theirs));
        assert!(e < 1e-5, "forward {rows}×{d_in}×{d_out}: {e}");
        for (name, a, b) in [
            ("dx", x.grad(&g_ours).unwrap(), x.grad(&g_theirs).unwrap()),
            ("dw", w.grad(&g_ours).unwrap(), w.grad(&g_theirs).unwrap()),
        ] {
            let e = rel(&values(a), &values(b));
            assert!(e < 1e-5, "{name} {rows}×{d_in}×{d_out}: {e}");
        }
        let e = rel(
            &values(b.grad(&g_ours).unwrap()),
            &values(b.grad(&g_theirs).unwrap()),
        );
        assert!(e < 1e-5, "db {rows}×{d_in}×{d_out}: {e}");

        // The plain product: C = X·W, with both gradients.
        let c = fast::matmul(x.clone(), w.clone());
        let g = (c.clone() * r.clone()).sum().backward();
        let g_burn = (x.clone().matmul(w.clone()) * r).sum().backward();
        for (name, a, b) in [
            ("dA", x.grad(&g).unwrap(), x.grad(&g_burn).unwrap()),
            ("dB", w.grad(&g).unwrap(), w.grad(&g_burn).unwrap()),
        ] {
            let e = rel(&values(a), &values(b));
            assert!(e < 1e-5, "matmul {name} {rows}×{d_in}×{d_out}: {e}");
        }
    }
}

#[test]
fn row_sums_means_and_log_softmax_equal_burns_forward_and_gradients() {
    let dev = Device::flex().autodiff();
    let mut rng = SplitMixRng::new(5);
    // AV-NAV's 4 actions, AV-WaN's 81, InfoNCE's 2N = 512 logits.
    for (rows, cols) in [(1, 1), (256, 4), (128, 81), (64, 512)] {
        let x = tensor([rows, cols], &mut rng, &dev).require_grad();
        let r = tensor([rows, cols], &mut rng, &dev);
        let r1 = tensor([rows, 1], &mut rng, &dev);
        let cases: [(&str, Tensor<2>, Tensor<2>, &Tensor<2>); 2] = [
            (
                "log_softmax",
                fast::log_softmax(x.clone()),
                log_softmax(x.clone(), 1),
                &r,
            ),
            (
                "sum_rows",
                fast::sum_rows(x.clone() * x.clone()),
                (x.clone() * x.clone()).sum_dim(1),
                &r1,
            ),
        ];
        for (name, ours, theirs, r) in cases {
            let e = rel(&values(ours.clone()), &values(theirs.clone()));
            assert!(e < 1e-5, "{name} forward {rows}×{cols}: {e}");
            let go = (ours * r.clone()).sum().backward();
            let gt = (theirs * r.clone()).sum().backward();
            let e = rel(&values(x.grad(&go).unwrap()), &values(x.grad(&gt).unwrap()));
            assert!(e < 1e-5, "{name} gradient {rows}×{cols}: {e}");
        }
        // A column expanded over the rows, and the mean of all values.
        let v = tensor([rows, 1], &mut rng, &dev).require_grad();
        let go = (fast::expand_cols(v.clone(), cols) * r.clone())
            .sum()
            .backward();
        let gt = (v.clone().expand([rows, cols]) * r.clone())
            .sum()
            .backward();
        let e = rel(&values(v.grad(&go).unwrap()), &values(v.grad(&gt).unwrap()));
        assert!(e < 1e-5, "expand_cols gradient {rows}×{cols}: {e}");
        let (ours, theirs) = (fast::mean(x.clone() * r.clone()), (x.clone() * r).mean());
        let e = rel(&values(ours.clone()), &values(theirs.clone()));
        assert!(e < 1e-5, "mean {rows}×{cols}: {e}");
        let e = rel(
            &values(x.grad(&ours.backward()).unwrap()),
            &values(x.grad(&theirs.backward()).unwrap()),
        );
        assert!(e < 1e-5, "mean gradient {rows}×{cols}: {e}");
    }
}

/// The sums run in the documented order: a row sum is a left-to-right chain, a product one
/// fused chain per output in the order of the shared index (so that nothing of the CPU enters).
#[test]
fn the_sums_run_in_the_documented_order_bit_for_bit() {
    let dev = Device::flex();
    let mut rng = SplitMixRng::new(7);
    let (rows, cols) = (9, 300);
    let x = tensor([rows, cols], &mut rng, &dev);
    let xv = values(x.clone());
    let sums = values(fast::sum_rows(x.clone()));
    for (i, s) in sums.iter().enumerate() {
        let want = xv[i * cols..(i + 1) * cols]
            .iter()
            .fold(0.0_f32, |a, &v| a + v);
        assert_eq!(s.to_bits(), want.to_bits(), "row {i}");
    }
    let w = tensor([cols, 5], &mut rng, &dev);
    let wv = values(w.clone());
    let c = values(fast::matmul(x, w));
    for i in 0..rows {
        for j in 0..5 {
            let want = (0..cols).fold(0.0_f32, |o, t| xv[i * cols + t].mul_add(wv[t * 5 + j], o));
            assert_eq!(c[i * 5 + j].to_bits(), want.to_bits(), "({i}, {j})");
        }
    }
}
