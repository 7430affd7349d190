//! avn's im2col + GEMM convolution against burn's `conv2d`: forward and the gradients of the
//! input, weight and bias, on every layer shape the AV-NAV and AV-WaN encoders use.

use avn_core::seed::SplitMixRng;
use avn_models::fast::{burn_conv, try_im2col, try_im2col_relu};
use avn_models::{Stack, VISUAL_STACK, audio_kernel_rule, map_kernel_rule};
use burn::prelude::*;

/// `(in channels, h, w, kernel, stride, out channels)` of each layer of an encoder on a
/// `c × h × w` input.
fn layers(c: usize, [h, w]: [usize; 2], stack: Stack) -> Vec<[usize; 6]> {
    let (mut c, mut h, mut w) = (c, h, w);
    stack
        .iter()
        .map(|&(k, s, o)| {
            let layer = [c, h, w, k, s, o];
            (c, h, w) = (o, (h - k) / s + 1, (w - k) / s + 1);
            layer
        })
        .collect()
}

/// Every convolution shape of the networks (batch left out), named.
fn network_shapes() -> Vec<(String, [usize; 6])> {
    let mut encoders: Vec<(&str, usize, [usize; 2], Stack)> = vec![
        ("visual paper depth", 1, [128, 128], VISUAL_STACK),
        ("visual cpu rgb-depth", 4, [64, 64], VISUAL_STACK),
        ("audio mp3d", 2, [65, 26], audio_kernel_rule([65, 26])),
        ("audio replica", 2, [65, 69], audio_kernel_rule([65, 69])),
    ];
    let mut wan_audio = audio_kernel_rule([65, 26]);
    wan_audio[2].2 = 32;
    encoders.push(("av-wan audio mp3d", 2, [65, 26], wan_audio));
    for side in [400, 200, 100] {
        encoders.push(("geometric map", 2, [side, side], map_kernel_rule(side)));
    }
    encoders.push(("acoustic map", 1, [20, 20], map_kernel_rule(20)));
    encoders
        .into_iter()
        .flat_map(|(name, c, hw, stack)| {
            layers(c, hw, stack)
                .into_iter()
                .enumerate()
                .map(move |(i, l)| (format!("{name} conv{}", i + 1), l))
        })
        .collect()
}

/// A tensor of standard normal draws from `rng` (Box–Muller), made on the host: each test
/// draws its own inputs, so that tests running in parallel never share a random stream (burn's
/// device RNG is global, and shared draws made a test's inputs depend on which test ran first).
fn normal_tensor<const D: usize>(
    shape: [usize; D],
    rng: &mut SplitMixRng,
    dev: &Device,
) -> Tensor<D> {
    let n: usize = shape.iter().product();
    let v: Vec<f32> = (0..n)
        .map(|_| {
            let u1 = f64::from(rng.uniform_f32()).max(1e-12);
            let u2 = f64::from(rng.uniform_f32());
            ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
        })
        .collect();
    Tensor::from_data(TensorData::new(v, shape), dev)
}

/// `max|a − b| / max|b|`.
fn rel<const D: usize>(a: Tensor<D>, b: Tensor<D>) -> f32 {
    let d: f32 = (a - b.clone()).abs().max().into_scalar();
    let m: f32 = b.abs().max().into_scalar();
    d / m.max(f32::MIN_POSITIVE)
}

/// avn's kernels, failing the test where they would fall back to burn's.
fn ours(x: Tensor<4>, w: Tensor<4>, b: Tensor<1>, stride: usize) -> Tensor<4> {
    try_im2col(&x, &w, &b, stride).expect("avn's kernels take flex f32 tensors")
}

/// avn's kernels with the ReLU fused in.
fn ours_relu(x: Tensor<4>, w: Tensor<4>, b: Tensor<1>, stride: usize) -> Tensor<4> {
    try_im2col_relu(&x, &w, &b, stride).expect("avn's kernels take flex f32 tensors")
}

/// A convolution under test.
type Run<'a> = &'a dyn Fn(Tensor<4>, Tensor<4>, Tensor<1>, usize) -> Tensor<4>;

/// Forward and gradients of `run` for one shape: `(y, dx, dw, db)`, the loss `Σ y ⊙ r`.
fn grads(
    run: Run<'_>,
    [x, w, r]: [&Tensor<4>; 3],
    bias: &Tensor<1>,
    stride: usize,
) -> (Tensor<4>, Tensor<4>, Tensor<4>, Tensor<1>) {
    let x = x.clone().require_grad();
    let w = w.clone().require_grad();
    let bias = bias.clone().require_grad();
    let y = run(x.clone(), w.clone(), bias.clone(), stride);
    let g = (y.clone() * r.clone()).sum().backward();
    (
        y.inner(),
        x.grad(&g).expect("input gradient"),
        w.grad(&g).expect("weight gradient"),
        bias.grad(&g).expect("bias gradient"),
    )
}

#[test]
fn gradients_equal_burn_conv2d_on_every_network_shape() {
    let dev = Device::flex().autodiff();
    let mut rng = SplitMixRng::new(11);
    let shapes = network_shapes();
    assert!(shapes.len() >= 27, "{} shapes", shapes.len());
    for (name, [c, h, w, k, s, o]) in shapes {
        // Large inputs with 2 images, small ones with 11 (several uneven runs of images).
        let batch = if h * w > 10_000 { 2 } else { 11 };
        let x = normal_tensor::<4>([batch, c, h, w], &mut rng, &dev);
        let wt = normal_tensor::<4>([o, c, k, k], &mut rng, &dev);
        let bias = normal_tensor::<1>([o], &mut rng, &dev);
        let y_dims = [batch, o, (h - k) / s + 1, (w - k) / s + 1];
        let r = normal_tensor::<4>(y_dims, &mut rng, &dev);
        // Plain, and with the ReLU that follows the encoders' first two layers fused in. The
        // ReLU's reference is burn's convolution times the fused kernel's own mask (y > 0): where
        // a pre-activation is within rounding of 0 the two summation orders may put it on
        // either side, and the mask, not the arithmetic, would then decide the gradient.
        for relu in ["", " + relu"] {
            let (fast, theirs) = if relu.is_empty() {
                (
                    grads(&ours, [&x, &wt, &r], &bias, s),
                    grads(&burn_conv, [&x, &wt, &r], &bias, s),
                )
            } else {
                let fast = grads(&ours_relu, [&x, &wt, &r], &bias, s);
                let mask = Tensor::<4>::from_inner(fast.0.clone().greater_elem(0.0).float());
                let masked = move |x, w, b, s| burn_conv(x, w, b, s) * mask.clone();
                (fast, grads(&masked, [&x, &wt, &r], &bias, s))
            };
            assert_eq!(fast.0.dims(), y_dims, "{name}");
            let errs = [
                ("forward", rel(fast.0, theirs.0)),
                ("input gradient", rel(fast.1, theirs.1)),
                ("weight gradient", rel(fast.2, theirs.2)),
                (
                    "bias gradient",
                    rel(fast.3.unsqueeze::<4>(), theirs.3.unsqueeze::<4>()),
                ),
            ];
            for (what, e) in errs {
                assert!(
                    e < 1e-4,
                    "{name}{relu} {c}×{h}×{w} k{k} s{s} → {o}: {what} differs by {e:e}"
                );
            }
        }
    }
}

#[test]
fn inference_device_matches_burn_and_leaves_untracked_inputs_alone() {
    let dev = Device::flex();
    let mut rng = SplitMixRng::new(5);
    let x = normal_tensor::<4>([5, 2, 65, 26], &mut rng, &dev);
    let w = normal_tensor::<4>([32, 2, 5, 5], &mut rng, &dev);
    let b = normal_tensor::<1>([32], &mut rng, &dev);
    let e = rel(
        ours(x.clone(), w.clone(), b.clone(), 2),
        burn_conv(x, w, b, 2),
    );
    assert!(e < 1e-5, "{e:e}");
    // On the autodiff device an observation input (not tracked) gets no gradient, the weight
    // does.
    let ad = Device::flex().autodiff();
    let x = normal_tensor::<4>([3, 1, 16, 16], &mut rng, &ad);
    let w = normal_tensor::<4>([4, 1, 8, 8], &mut rng, &ad).require_grad();
    let b = Tensor::<1>::zeros([4], &ad);
    let g = ours(x.clone(), w.clone(), b, 4).sum().backward();
    assert!(x.grad(&g).is_none());
    assert_eq!(w.grad(&g).expect("weight gradient").dims(), [4, 1, 8, 8]);
}

#[test]
fn same_inputs_give_the_same_bits() {
    let dev = Device::flex().autodiff();
    let mut rng = SplitMixRng::new(9);
    let x = normal_tensor::<4>([13, 32, 15, 15], &mut rng, &dev);
    let w = normal_tensor::<4>([64, 32, 4, 4], &mut rng, &dev);
    let b = normal_tensor::<1>([64], &mut rng, &dev);
    let r = normal_tensor::<4>([13, 64, 6, 6], &mut rng, &dev);
    let once = || grads(&ours, [&x, &w, &r], &b, 2);
    let (a, b2) = (once(), once());
    assert_eq!(a.1.into_data(), b2.1.into_data());
    assert_eq!(a.2.into_data(), b2.2.into_data());
}

/// The GEMMs split their work across rayon's threads; the split never cuts a sum, so 1, 2 or 3
/// threads give the same bits. Shapes large enough that the GEMMs do split (a run of one
/// 1024-position image, `64 × 576 × 1024`; the GRU's `128 × 750 × 384` weight gradient).
#[test]
fn bits_do_not_depend_on_the_thread_count() {
    use avn_models::{Kernels, MaskedGru};
    let dev = Device::flex().autodiff();
    let mut rng = SplitMixRng::new(10);
    let x = normal_tensor::<4>([3, 64, 34, 34], &mut rng, &dev);
    let w = normal_tensor::<4>([64, 64, 3, 3], &mut rng, &dev);
    let b = normal_tensor::<1>([64], &mut rng, &dev);
    let r = normal_tensor::<4>([3, 64, 32, 32], &mut rng, &dev);
    let (rows, n, d, h) = (750, 5, 256, 128);
    let xg = normal_tensor::<2>([rows, d], &mut rng, &dev);
    let h0 = normal_tensor::<2>([n, h], &mut rng, &dev);
    let masks = Tensor::<2>::ones([rows, 1], &dev);
    let r_out = normal_tensor::<2>([rows, h], &mut rng, &dev);
    let all = || {
        let (y, dx, dw, db) = grads(&ours, [&x, &w, &r], &b, 1);
        let gru = MaskedGru::new(d, h, &mut SplitMixRng::new(4), &dev).with_kernels(Kernels::Avn);
        let xg = xg.clone().require_grad();
        let (out, _) = gru.forward(xg.clone(), h0.clone(), masks.clone(), n);
        let g = (out * r_out.clone()).sum().backward();
        let mut all = vec![
            y.into_data(),
            dx.into_data(),
            dw.into_data(),
            db.into_data(),
        ];
        all.push(xg.grad(&g).expect("input gradient").into_data());
        all.extend(
            param_grads(&gru, &g)
                .into_iter()
                .map(|(_, t)| t.into_data()),
        );
        all
    };
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
            .install(all)
    };
    let one = on(1);
    for threads in [2, 3] {
        assert_eq!(on(threads), one, "{threads} threads");
    }
}

/// Every float parameter's gradient of `m`, by parameter path.
fn param_grads<M: burn::module::Module>(
    m: &M,
    grads: &burn::tensor::Gradients,
) -> Vec<(String, Tensor<2>)> {
    struct Collect<'a> {
        grads: &'a burn::tensor::Gradients,
        path: Vec<String>,
        out: Vec<(String, Tensor<2>)>,
    }
    impl burn::module::ModuleVisitor for Collect<'_> {
        fn enter_module(&mut self, name: &str, _: &str) {
            self.path.push(name.to_owned());
        }
        fn exit_module(&mut self, _: &str, _: &str) {
            self.path.pop();
        }
        fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
            let g = p
                .val()
                .grad(self.grads)
                .expect("every parameter has a gradient");
            let n = g.shape().num_elements();
            self.out.push((self.path.join("."), g.reshape([1, n])));
        }
    }
    let mut c = Collect {
        grads,
        path: Vec::new(),
        out: Vec::new(),
    };
    m.visit(&mut c);
    c.out
}

#[test]
fn fused_gru_equals_burns_step_by_step_gru() {
    use avn_models::{Kernels, MaskedGru};
    let dev = Device::flex().autodiff();
    let mut rng = SplitMixRng::new(21);
    // (d_in, hidden, steps, n): the cpu AV-NAV, the paper AV-NAV (fewer steps), AV-WaN cpu.
    for (d, h, steps, n) in [(256, 128, 150, 5), (1024, 512, 12, 5), (384, 128, 32, 8)] {
        let rows = steps * n;
        let x = normal_tensor::<2>([rows, d], &mut rng, &dev);
        let h0 = normal_tensor::<2>([n, h], &mut rng, &dev);
        // Episode starts at step 0 for all, and mid-way for every other sequence.
        let m: Vec<f32> = (0..rows)
            .map(|r| {
                let (t, i) = (r / n, r % n);
                if t == 0 || (t == steps / 2 && i % 2 == 0) {
                    0.0
                } else {
                    1.0
                }
            })
            .collect();
        let masks = Tensor::<2>::from_data(TensorData::new(m, [rows, 1]), &dev);
        let r_out = normal_tensor::<2>([rows, h], &mut rng, &dev);
        let r_last = normal_tensor::<2>([n, h], &mut rng, &dev);
        let run = |kernels: Kernels| {
            let gru = MaskedGru::new(d, h, &mut SplitMixRng::new(4), &dev).with_kernels(kernels);
            let (x, h0) = (x.clone().require_grad(), h0.clone().require_grad());
            let (out, last) = gru.forward(x.clone(), h0.clone(), masks.clone(), n);
            let loss = (out.clone() * r_out.clone()).sum() + (last.clone() * r_last.clone()).sum();
            let g = loss.backward();
            let mut all = vec![
                ("output".to_owned(), out.inner()),
                ("last state".to_owned(), last.inner()),
                (
                    "input gradient".to_owned(),
                    x.grad(&g).expect("input gradient"),
                ),
                ("h0 gradient".to_owned(), h0.grad(&g).expect("h0 gradient")),
            ];
            all.extend(param_grads(&gru, &g));
            all
        };
        // The fused kernel takes these shapes (rather than falling back to burn's steps).
        let gi = Tensor::<2>::zeros([rows, 3 * h], &dev);
        let (w, b) = (
            Tensor::<2>::zeros([h, 3 * h], &dev),
            Tensor::<1>::zeros([3 * h], &dev),
        );
        assert!(avn_models::fast::try_gru(&gi, &h0, &masks, &w, &b).is_some());
        let (fast, theirs) = (run(Kernels::Avn), run(Kernels::Burn));
        assert_eq!(fast.len(), 8, "4 tensors and 4 parameters");
        for ((what, a), (_, b)) in fast.into_iter().zip(theirs) {
            let e = rel(a, b);
            assert!(
                e < 1e-4,
                "d {d} h {h} steps {steps} n {n}: {what} differs by {e:e}"
            );
        }
    }
}

#[test]
fn small_batch_linear_layers_equal_burns_matmul() {
    let dev = Device::flex();
    let mut rng = SplitMixRng::new(17);
    // Rollout batches through the paper network's linear layers, layers too small to split,
    // and sizes that leave remainders everywhere (inner sizes not a multiple of the 8-row pass,
    // halves of unequal size, output widths not a multiple of the SIMD width).
    for (rows, d_in, d_out) in [
        (5, 2304, 512),
        (16, 1024, 1536),
        (1, 512, 4),
        (3, 7, 5),
        (2, 300, 37),
        (7, 1001, 129),
    ] {
        let x = normal_tensor::<2>([rows, d_in], &mut rng, &dev);
        let w = normal_tensor::<2>([d_in, d_out], &mut rng, &dev);
        let b = normal_tensor::<1>([d_out], &mut rng, &dev);
        let ours = avn_models::fast::try_linear(&x, &w, &b).expect("rows within the limit");
        let e = rel(ours, x.matmul(w) + b.unsqueeze::<2>());
        assert!(e < 1e-5, "{rows}×{d_in}→{d_out}: {e:e}");
    }
    // More rows than a rollout batch: left to burn.
    let x = Tensor::<2>::zeros([avn_models::fast::LINEAR_MAX_ROWS + 1, 4], &dev);
    let (w, b) = (
        Tensor::<2>::zeros([4, 4], &dev),
        Tensor::<1>::zeros([4], &dev),
    );
    assert!(avn_models::fast::try_linear(&x, &w, &b).is_none());
}
