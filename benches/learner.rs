//! Where the learner's time goes (issue 10): forward + backward of the AV-NAV network and of
//! its parts on one PPO minibatch of 750 rows (5 environments × 150 steps), for both presets
//! and both convolution implementations, and rollout inference at batch 5.
//!
//! - `{preset}/network/{conv}`: `evaluate_actions` on 750 rows (GRU unrolled over 150 steps
//!   with masks), a loss summing log-probabilities, entropies and values, backward (what a PPO
//!   step costs less the optimiser's ~2 %);
//! - `{preset}/visual/{conv}`, `{preset}/audio/{conv}`: one encoder, forward + backward (the
//!   input not tracked, as observations);
//! - `{preset}/gru`: the masked GRU alone, 150 steps × 5, input tracked;
//! - `{preset}/infer_b5/{conv}`: the plain-device forward for 5 environments, on a thread of
//!   rayon's pool as rollouts run it;
//! - `{preset}/linear_b5`: the visual encoder's linear layer for 5 environments (the largest
//!   small-batch product of inference);
//! - `gemm/{avn,gemm_crate}/MxKxN`: avn's fixed-order product (`fast::matmul`, what the learner
//!   runs) against burn-flex's `matmul` (the `gemm` crate) on the learner's shapes.
//!
//! `cargo bench --bench learner`; `cargo bench --bench learner -- paper` for one preset.

mod common;

use std::hint::black_box;

use avn_core::seed::SplitMixRng;
use avn_models::{AvNavConfig, Kernels, MaskedGru, ObsBatch, Policy, audio_cnn, visual_cnn};
use burn::prelude::*;
use common::random;
use criterion::{Criterion, criterion_group};

const STEPS: usize = 150;
const ENVS: usize = 5;
const ROWS: usize = STEPS * ENVS;
const SPEC: [usize; 2] = [65, 26];

/// Masks of five sequences with an episode start at step 0 and one in the middle.
fn masks(dev: &Device) -> Tensor<2> {
    let m: Vec<f32> = (0..ROWS)
        .map(|r| {
            if r / ENVS == 0 || r / ENVS == STEPS / 2 {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    Tensor::from_data(TensorData::new(m, [ROWS, 1]), dev)
}

fn obs(cfg: &AvNavConfig, rows: usize, dev: &Device) -> ObsBatch {
    let s = cfg.image_size;
    ObsBatch {
        visual: Some(random([rows, 1, s, s], 1, dev)),
        spectrogram: random([rows, 2, SPEC[0], SPEC[1]], 2, dev),
        pointgoal: None,
        maps: None,
    }
}

fn bench_preset(c: &mut Criterion, preset: &str, base: AvNavConfig) {
    let ad = Device::flex().autodiff();
    let plain = Device::flex();
    let h = base.hidden;
    let mut g = c.benchmark_group(preset);
    g.sample_size(10);
    for (kernel, name) in [(Kernels::Avn, "avn"), (Kernels::Burn, "burn")] {
        let cfg = AvNavConfig {
            kernels: kernel,
            ..base
        };
        let net = cfg.init(0, &ad).expect("preset network");
        let batch = obs(&cfg, ROWS, &ad);
        let inputs = net.take_inputs(batch.clone()).expect("AV-NAV's inputs");
        let actions = Tensor::<2, Int>::zeros([ROWS, 1], &ad);
        let (h0, m) = (Tensor::<2>::zeros([ENVS, h], &ad), masks(&ad));
        g.bench_function(format!("network/{name}"), |b| {
            b.iter(|| {
                let e = net.evaluate_actions(
                    inputs.clone(),
                    h0.clone(),
                    m.clone(),
                    ENVS,
                    actions.clone(),
                );
                let loss = e.log_probs.sum() + e.entropy.sum() + e.values.sum();
                black_box(loss.backward())
            })
        });
        let mut rng = SplitMixRng::new(3);
        let vis = visual_cnn(1, cfg.image_size, h, &mut rng, &ad)
            .expect("visual encoder")
            .with_kernels(kernel);
        let images = batch.visual.clone().expect("images");
        g.bench_function(format!("visual/{name}"), |b| {
            b.iter(|| black_box(vis.forward(images.clone()).sum().backward()))
        });
        let aud = audio_cnn(SPEC, h, &mut rng, &ad)
            .expect("audio encoder")
            .with_kernels(kernel);
        g.bench_function(format!("audio/{name}"), |b| {
            b.iter(|| black_box(aud.forward(batch.spectrogram.clone()).sum().backward()))
        });
        let inf = cfg.init(0, &plain).expect("preset network");
        let small = inf
            .take_inputs(obs(&cfg, ENVS, &plain))
            .expect("AV-NAV's inputs");
        let (h5, m5) = (
            Tensor::<2>::zeros([ENVS, h], &plain),
            Tensor::<2>::ones([ENVS, 1], &plain),
        );
        g.bench_function(format!("infer_b5/{name}"), |b| {
            b.iter(|| {
                // On a thread of rayon's pool, as `avn_rl::policy_step` runs it.
                let inf = inf.clone();
                let (small, h5, m5) = (small.clone(), h5.clone(), m5.clone());
                rayon::scope(move |_| {
                    let out = inf.forward(small, h5, m5, ENVS);
                    black_box(out.logits.into_data())
                })
            })
        });
    }
    // The largest small-batch product of inference: the visual encoder's linear layer (the
    // paper's 2304 → 512, 4.7 MB of weights), as `try_linear` runs it for 5 environments.
    let flat = 64 * 6 * 6;
    let (xl, wl, bl) = (
        random([ENVS, flat], 6, &plain),
        random([flat, h], 7, &plain),
        random([h], 8, &plain),
    );
    g.bench_function("linear_b5", |b| {
        b.iter(|| {
            black_box(
                avn_models::fast::try_linear(&xl, &wl, &bl)
                    .expect("a small-batch product")
                    .into_data(),
            )
        })
    });
    let gru = MaskedGru::new(2 * h, h, &mut SplitMixRng::new(4), &ad);
    let x = random([ROWS, 2 * h], 5, &ad).require_grad();
    let (h0, m) = (Tensor::<2>::zeros([ENVS, h], &ad), masks(&ad));
    g.bench_function("gru", |b| {
        b.iter(|| {
            let (out, _) = gru.forward(x.clone(), h0.clone(), m.clone(), ENVS);
            black_box(out.sum().backward())
        })
    });
    g.finish();
}

/// avn's GEMM against the `gemm` crate's on the shapes of the learner's products: a dense
/// layer's weight gradient and input gradient at 256 rows, a first convolution's weight
/// gradient over a run of 1024 positions, and its forward.
fn bench_gemm(c: &mut Criterion) {
    let dev = Device::flex();
    let mut g = c.benchmark_group("gemm");
    for [m, k, n] in [
        [512, 256, 128],
        [256, 512, 128],
        [32, 1024, 64],
        [1024, 64, 32],
    ] {
        let a = random([m, k], 3, &dev);
        let b = random([k, n], 4, &dev);
        let name = format!("{m}x{k}x{n}");
        g.bench_function(format!("avn/{name}"), |bench| {
            bench.iter(|| black_box(avn_models::fast::matmul(a.clone(), b.clone())))
        });
        g.bench_function(format!("gemm_crate/{name}"), |bench| {
            bench.iter(|| black_box(a.clone().matmul(b.clone())))
        });
    }
    g.finish();
}

fn learner(c: &mut Criterion) {
    bench_gemm(c);
    bench_preset(c, "cpu", AvNavConfig::cpu(SPEC));
    bench_preset(c, "paper", AvNavConfig::paper(SPEC));
}

criterion_group!(benches, learner);

fn main() {
    // The same allocator settings as the `avn` binary (see `avn::malloc`).
    avn::malloc::reexec_with_tunables();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
