//! `avn bench train`: the learner's and the loop's speed, measured on the embedded world.
//!
//! - `update_ms`: one PPO optimiser step (forward, backward, global-norm clip, Adam) on a
//!   750-sample minibatch (5 environments × 150 steps, the GRU unrolled with masks), the unit
//!   of SoundSpaces' update; a SoundSpaces update is 4 of them (4 epochs × 1 minibatch).
//! - `infer_ms_b5` / `infer_ms_b16`: one rollout-inference step of the non-autodiff model for 5
//!   and 16 environments, the trainer's own [`policy_step`] (host buffers in, log-probabilities,
//!   values and states back to the host).
//! - `loop_steps_per_s`: environment steps per second of the whole training loop of the
//!   preset's configuration (environments, inference and learning), after a warm-up update.

use std::time::Instant;

use avn_rl::policy_step;

use super::agents::{layout, model_config};
use super::choices::ModelPreset;
use super::config::RunConfig;
use super::error::Result;
use super::trainer::build_trainer;
use super::world::World;

/// The measured figures (milliseconds and steps per second; medians).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct TrainBench {
    /// One PPO optimiser step on 750 samples, ms.
    pub update_ms: f64,
    /// Rollout inference for 5 environments, ms.
    pub infer_ms_b5: f64,
    /// Rollout inference for 16 environments, ms.
    pub infer_ms_b16: f64,
    /// Environment steps per second of the whole loop.
    pub loop_steps_per_s: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Measures `preset` with `loop_config` as the loop's configuration;
/// `repeats` samples per figure.
///
/// # Errors
/// Configuration and environment errors.
pub fn bench_train(
    preset: ModelPreset,
    loop_config: RunConfig,
    repeats: usize,
) -> Result<TrainBench> {
    let repeats = repeats.max(1);
    let mut learner_cfg = loop_config.clone();
    learner_cfg.model.preset = preset;
    learner_cfg.train.n_envs = 5;
    learner_cfg.train.num_steps = 150;
    learner_cfg.ppo.epochs = 1;
    learner_cfg.ppo.minibatches = 1;
    let world = World::new(&learner_cfg)?;
    // The learner: each update's `learn` part is exactly one optimiser step on 750 samples.
    let mut t = build_trainer::<avn_models::AvNav>(&learner_cfg, &world)?;
    t.update()?;
    let mut learn = Vec::new();
    for _ in 0..repeats {
        learn.push(t.update()?.seconds.learn * 1e3);
    }
    // Inference on the plain device.
    let model = t.inference_model();
    let m = model_config(&learner_cfg, world.preset)?;
    let dev = super::Devices::of(learner_cfg.model.device)?.infer;
    let layout = layout(&m, false);
    let infer = |b: usize| -> Result<f64> {
        // Zero observations: the cost does not depend on the values.
        let batch = avn_rl::ObsRows::new(layout, b);
        let (hidden, masks) = (vec![0.0; b * m.hidden], vec![1.0; b]);
        let mut times = Vec::new();
        for k in 0..repeats * 10 + 3 {
            let clock = Instant::now();
            let out = policy_step(&model, &layout, batch.all(), &hidden, &masks, &dev)?;
            std::hint::black_box(out);
            if k >= 3 {
                times.push(clock.elapsed().as_secs_f64() * 1e3);
            }
        }
        Ok(median(times))
    };
    let (b5, b16) = (infer(5)?, infer(16)?);
    drop(t);
    // The whole loop of the given configuration with this preset's network.
    let mut loop_cfg = loop_config;
    loop_cfg.model.preset = preset;
    let mut t = build_trainer::<avn_models::AvNav>(&loop_cfg, &world)?;
    t.update()?;
    let mut fps = Vec::new();
    for _ in 0..repeats {
        fps.push(t.update()?.frames_per_second());
    }
    Ok(TrainBench {
        update_ms: median(learn),
        infer_ms_b5: b5,
        infer_ms_b16: b16,
        loop_steps_per_s: median(fps),
    })
}
