//! The trainer on the cue environment: PPO learns, resume is exact, checkpoints fail loudly,
//! auxiliary losses get this forward pass's features and the minibatch's extra views.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use avn_env::{EpisodeIter, EpisodeSpec, Heading, NodeHandle, VecEnv};
use avn_models::{AudioEmbedder, AuxContext, AuxNeeds, AuxiliaryLoss, AvNav, AvNavConfig, Visual};
use avn_rl::{ObsLayout, Ppo, PpoConfig, Trainer, TrainerConfig};
use burn::prelude::*;

use crate::cue_env::{CueEnv, LEN, SIDE};

fn episodes() -> Vec<EpisodeSpec> {
    vec![EpisodeSpec {
        episode_id: "0".into(),
        scene_id: "cue".into(),
        start: NodeHandle(0),
        heading: Heading::ALL[0],
        goal: NodeHandle(0),
        sound: "cue".into(),
        geodesic_m: 1.0,
        num_action: LEN,
    }]
}

fn model_config() -> AvNavConfig {
    AvNavConfig {
        visual: Visual::Blind,
        image_size: 0,
        spectrogram: [SIDE, SIDE],
        hidden: 32,
        pointgoal: false,
        n_actions: 4,
        projection: None,
        kernels: avn_models::Kernels::Avn,
    }
}

fn layout(extra_views: bool) -> ObsLayout {
    ObsLayout {
        visual: Visual::Blind,
        image_size: 0,
        spectrogram: [SIDE, SIDE],
        pointgoal: false,
        extra_views,
        maps: None,
    }
}

fn trainer(
    seed: u64,
    ppo: PpoConfig,
    num_steps: usize,
    updates: u64,
    aux: Option<Box<dyn AuxiliaryLoss<AvNav>>>,
) -> Trainer<AvNav, CueEnv> {
    let extra = aux.as_ref().is_some_and(|a| a.needs().extra_views);
    try_trainer(seed, ppo, num_steps, updates, aux, layout(extra)).unwrap()
}

fn try_trainer(
    seed: u64,
    ppo: PpoConfig,
    num_steps: usize,
    updates: u64,
    aux: Option<Box<dyn AuxiliaryLoss<AvNav>>>,
    layout: ObsLayout,
) -> avn_rl::Result<Trainer<AvNav, CueEnv>> {
    try_trainer_on(seed, ppo, num_steps, updates, aux, layout, 0)
}

/// [`try_trainer`] whose learner has `replicas` data-parallel replicas (on flex too: the
/// arithmetic, not the speed).
fn try_trainer_on(
    seed: u64,
    ppo: PpoConfig,
    num_steps: usize,
    updates: u64,
    aux: Option<Box<dyn AuxiliaryLoss<AvNav>>>,
    layout: ObsLayout,
    replicas: usize,
) -> avn_rl::Result<Trainer<AvNav, CueEnv>> {
    let dev = Device::flex().autodiff();
    let model = model_config().init(seed, &dev).unwrap();
    let mut learner = Ppo::new(ppo, model, dev.clone()).with_replicas(vec![dev; replicas]);
    if let Some(a) = aux {
        learner = learner.with_aux(0.1, a);
    }
    let n = 4;
    let envs = (0..n).map(|i| CueEnv::new(seed * 100 + i)).collect();
    let iters = (0..n)
        .map(|i| EpisodeIter::new(episodes(), i).unwrap())
        .collect();
    let cfg = TrainerConfig {
        ppo,
        num_steps,
        num_updates: updates,
    };
    Trainer::new(
        cfg,
        learner,
        VecEnv::new(envs, iters).unwrap(),
        layout,
        seed,
        Device::flex(),
    )
}

fn fast_ppo() -> PpoConfig {
    PpoConfig {
        lr: 2.5e-3,
        entropy_coef: 0.0,
        clip: 0.2,
        linear_lr_decay: false,
        linear_clip_decay: false,
        ..PpoConfig::default()
    }
}

#[test]
fn ppo_learns_a_visible_cue() {
    // 4 envs × 32 steps = 128 frames per update. The return climbs to 7.5 of 8 by update 40
    // and crosses 0.95 · LEN there or a few updates later, depending on float rounding: avn's
    // and burn's kernels give the same curve to 0.1 but cross at updates 46 and 40.
    let mut t = trainer(1, fast_ppo(), 32, 50, None);
    let mut first = None;
    let mut last = None;
    for _ in 0..50 {
        let r = t.update().unwrap();
        if first.is_none() {
            first = r.window;
        }
        last = r.window;
        if r.frames >= 2048 && last.is_some_and(|w| w.reward >= 0.95 * LEN as f32) {
            break;
        }
    }
    let (start, end) = (first.unwrap().reward, last.unwrap().reward);
    assert!(
        start < 0.5 * LEN as f32,
        "a fresh policy is near random: {start}"
    );
    assert!(
        end >= 0.95 * LEN as f32,
        "reached {end} of {LEN} after {} frames",
        t.frames()
    );
    assert!(t.frames() <= 6400, "took {} frames", t.frames());
}

#[test]
fn resume_gives_the_same_parameters_bit_for_bit() {
    resume_matches_the_uninterrupted_run(0);
}

/// Runs 3 updates straight, and 2 + a checkpoint + 1 in a fresh trainer from another seed
/// (with `replicas` data-parallel replicas each): the same parameters, and the same state over
/// a few more updates.
fn resume_matches_the_uninterrupted_run(replicas: usize) {
    // One thread: rayon's float reductions are not ordered across threads.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let dir = tempfile::tempdir().unwrap();
        let ppo = PpoConfig::default();
        let make = |seed| try_trainer_on(seed, ppo, 12, 10, None, layout(false), replicas).unwrap();
        let mut straight = make(3);
        for _ in 0..3 {
            straight.update().unwrap();
        }
        let mut first = make(3);
        for _ in 0..2 {
            first.update().unwrap();
        }
        let path = dir.path().join("ckpt-2.avnckpt");
        first
            .save_checkpoint(&path, serde_json::json!({"best": 0.5}))
            .unwrap();
        drop(first);
        // A fresh trainer from another seed: everything must come from the checkpoint.
        let mut resumed = make(99);
        let extra = resumed.load_checkpoint(&path).unwrap();
        assert_eq!(extra["best"], 0.5);
        assert_eq!(resumed.updates_done(), 2);
        let r = resumed.update().unwrap();
        assert_eq!(r.update, 2);
        assert_eq!(resumed.frames(), straight.frames());
        assert!(
            avn_models::parameter_bits(resumed.ppo().model())
                == avn_models::parameter_bits(straight.ppo().model()),
            "the resumed run's parameters differ from the uninterrupted run's"
        );
        // Everything else that decides the rest of the run, over a few more updates.
        for _ in 0..3 {
            let (a, b) = (
                straight.state_digest().unwrap(),
                resumed.state_digest().unwrap(),
            );
            assert_eq!(
                (a.model, a.observations, a.recurrent, a.counters_and_envs),
                (b.model, b.observations, b.recurrent, b.counters_and_envs)
            );
            straight.update().unwrap();
            resumed.update().unwrap();
        }
    });
}

#[test]
fn a_truncated_checkpoint_is_a_clear_error_and_the_previous_one_survives() {
    let dir = tempfile::tempdir().unwrap();
    let mut t = trainer(4, PpoConfig::default(), 6, 10, None);
    t.update().unwrap();
    let one = dir.path().join("ckpt-1.avnckpt");
    t.save_checkpoint(&one, serde_json::Value::Null).unwrap();
    t.update().unwrap();
    let two = dir.path().join("ckpt-2.avnckpt");
    t.save_checkpoint(&two, serde_json::Value::Null).unwrap();
    let bytes = std::fs::read(&two).unwrap();
    std::fs::write(&two, &bytes[..bytes.len() / 2]).unwrap();
    let mut fresh = trainer(4, PpoConfig::default(), 6, 10, None);
    let e = fresh.load_checkpoint(&two).unwrap_err().to_string();
    assert!(
        e.contains("ckpt-2.avnckpt") && e.contains("truncated"),
        "{e}"
    );
    fresh.load_checkpoint(&one).unwrap();
    assert_eq!(fresh.updates_done(), 1);
    // Not a checkpoint at all; a flipped byte; another run shape.
    std::fs::write(&two, b"hello").unwrap();
    assert!(
        fresh
            .load_checkpoint(&two)
            .unwrap_err()
            .to_string()
            .contains("not an avn checkpoint")
    );
    let mut flipped = bytes.clone();
    let k = flipped.len() - 10;
    flipped[k] ^= 1;
    std::fs::write(&two, &flipped).unwrap();
    assert!(
        fresh
            .load_checkpoint(&two)
            .unwrap_err()
            .to_string()
            .contains("checksum")
    );
    let mut other = trainer(4, PpoConfig::default(), 7, 10, None);
    let e = other.load_checkpoint(&one).unwrap_err().to_string();
    assert!(e.contains("another run shape"), "{e}");
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

/// Checks that the context's features are this forward pass's audio features of the
/// minibatch's observations, and that the extra views arrive row for row: the cue env's extra
/// view is its spectrogram times 2, so embedding half of it must give the same features.
struct MockAux {
    calls: Arc<AtomicUsize>,
}

impl AuxiliaryLoss<AvNav> for MockAux {
    fn name(&self) -> &str {
        "mock"
    }

    fn needs(&self) -> AuxNeeds {
        AuxNeeds { extra_views: true }
    }

    fn loss(&self, agent: &AvNav, ctx: AuxContext<'_>, _: &mut dyn rand_core::Rng) -> Tensor<1> {
        let extra = ctx.extra_views.expect("extra views reach the loss").clone();
        let [rows, d] = ctx.audio_features.dims();
        assert_eq!(extra.dims(), [rows, 2, SIDE, SIDE]);
        assert_eq!(d, 32);
        let again = agent.embed_audio(extra.mul_scalar(0.5));
        let diff: f32 = (again - ctx.audio_features.clone())
            .abs()
            .max()
            .into_scalar();
        assert!(diff < 1e-5, "features differ by {diff}");
        self.calls.fetch_add(1, Ordering::SeqCst);
        ctx.audio_features.clone().powi_scalar(2).mean()
    }
}

#[test]
fn auxiliary_losses_get_the_features_and_the_extra_views() {
    let calls = Arc::new(AtomicUsize::new(0));
    let aux = MockAux {
        calls: calls.clone(),
    };
    let mut t = trainer(5, PpoConfig::default(), 5, 10, Some(Box::new(aux)));
    let r = t.update().unwrap();
    // 4 epochs × 1 minibatch.
    assert_eq!(calls.load(Ordering::SeqCst), 4);
    assert_eq!(r.stats.aux.len(), 1);
    assert_eq!(r.stats.aux[0].name, "mock");
    assert!(r.stats.aux[0].loss > 0.0 && r.stats.aux[0].weight == 0.1);
}

/// The extra views are laid out exactly when a loss declares it needs them: a loss that needs
/// them without them would find none at its first update, and views nobody uses cost a second
/// render per step.
#[test]
fn a_layout_that_does_not_fit_the_losses_needs_is_refused() {
    let mock = || {
        Some(Box::new(MockAux {
            calls: Arc::new(AtomicUsize::new(0)),
        }) as Box<dyn AuxiliaryLoss<AvNav>>)
    };
    let ppo = PpoConfig::default();
    let e = try_trainer(5, ppo, 5, 10, mock(), layout(false))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("needs extra views"), "{e}");
    let e = try_trainer(5, ppo, 5, 10, None, layout(true))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("no auxiliary loss uses extra views"), "{e}");
    assert!(try_trainer(5, ppo, 5, 10, mock(), layout(true)).is_ok());
}

/// With `decay_updates` set, the learning rate and the clip of an update do not depend on the
/// run's length (`--updates`); unset, they follow it, as SoundSpaces' decays do. Past the
/// horizon both stay at 0.
#[test]
fn the_decay_horizon_is_independent_of_the_run_length() {
    let fixed = PpoConfig {
        decay_updates: Some(600),
        ..PpoConfig::default()
    };
    for u in [0, 1, 150, 299] {
        assert_eq!(fixed.lr_at(u, 300), fixed.lr_at(u, 600), "update {u}");
        assert_eq!(fixed.clip_at(u, 300), fixed.clip_at(u, 600), "update {u}");
    }
    assert!((fixed.lr_at(299, 300) - fixed.lr * 0.5).abs() < 1e-12);
    assert_eq!((fixed.lr_at(700, 800), fixed.clip_at(700, 800)), (0.0, 0.0));
    let follows = PpoConfig::default();
    assert!(follows.lr_at(150, 300) < follows.lr_at(150, 600));
    assert_eq!(follows.clip_at(150, 300), follows.clip * 0.5);
    let zero = PpoConfig {
        decay_updates: Some(0),
        ..PpoConfig::default()
    };
    let e = zero.validate(4).unwrap_err().to_string();
    assert!(e.contains("ppo.decay_updates"), "{e}");
}

/// A loss that turns NaN from its `from`-th call on (counting from 0).
struct NanFrom {
    calls: Arc<AtomicUsize>,
    from: usize,
}

impl AuxiliaryLoss<AvNav> for NanFrom {
    fn name(&self) -> &str {
        "poisoned"
    }

    fn loss(&self, _: &AvNav, ctx: AuxContext<'_>, _: &mut dyn rand_core::Rng) -> Tensor<1> {
        let k = self.calls.fetch_add(1, Ordering::SeqCst);
        let l = ctx.audio_features.clone().powi_scalar(2).mean();
        if k >= self.from {
            l.mul_scalar(f32::NAN)
        } else {
            l
        }
    }
}

#[test]
fn a_non_finite_loss_stops_training_before_the_step_naming_the_update_and_the_loss() {
    let calls = Arc::new(AtomicUsize::new(0));
    // 4 epochs × 1 minibatch per update: calls 0..4 are update 0, 4..8 update 1.
    let aux = NanFrom {
        calls: calls.clone(),
        from: 5,
    };
    let mut t = trainer(6, PpoConfig::default(), 5, 10, Some(Box::new(aux)));
    t.update().unwrap();
    let e = t.update().unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, avn_rl::Error::Diverged { update: 1, .. }),
        "{msg}"
    );
    assert!(
        msg.contains("the poisoned loss") && msg.contains("NaN"),
        "{msg}"
    );
    // No step was taken from the NaN: every parameter is finite.
    assert!(
        avn_models::parameter_bits(t.ppo().model())
            .iter()
            .all(|&b| f32::from_bits(b).is_finite())
    );
}

#[test]
fn ppo_settings_must_be_finite_and_in_range() {
    let base = PpoConfig::default();
    for (name, cfg) in [
        (
            "ppo.adam_eps",
            PpoConfig {
                adam_eps: 0.0,
                ..base
            },
        ),
        (
            "ppo.entropy_coef",
            PpoConfig {
                entropy_coef: f32::NAN,
                ..base
            },
        ),
        (
            "ppo.value_coef",
            PpoConfig {
                value_coef: f32::INFINITY,
                ..base
            },
        ),
        ("ppo.lr", PpoConfig { lr: 1e30, ..base }),
        (
            "ppo.lr",
            PpoConfig {
                lr: f64::NAN,
                ..base
            },
        ),
        (
            "ppo.max_grad_norm",
            PpoConfig {
                max_grad_norm: f32::NAN,
                ..base
            },
        ),
        (
            "ppo.clip",
            PpoConfig {
                clip: f32::NAN,
                ..base
            },
        ),
        (
            "ppo.gamma",
            PpoConfig {
                gamma: f32::NAN,
                ..base
            },
        ),
        (
            "ppo.epochs",
            PpoConfig {
                epochs: 1_000_000,
                ..base
            },
        ),
    ] {
        let e = cfg.validate(4).unwrap_err().to_string();
        assert!(e.contains(name), "{name}: {e}");
    }
    base.validate(4).unwrap();
}

/// Data parallelism changes where the gradient is computed, not the update: sharding the
/// minibatch over 2 or 4 replicas gives the one-device losses and gradient norm to rounding,
/// and the parameters after two updates within Adam's bound for near-zero gradients whose
/// sign flips with the summation order (each step moves a parameter by at most about `lr`).
#[test]
fn data_parallel_replicas_give_the_one_device_update() {
    let ppo = PpoConfig {
        epochs: 2,
        ..fast_ppo()
    };
    let run = |replicas| {
        let mut t = try_trainer_on(3, ppo, 8, 2, None, layout(false), replicas).unwrap();
        assert_eq!(t.ppo().devices(), 1 + replicas);
        let stats: Vec<_> = (0..2).map(|_| t.update().unwrap().stats).collect();
        let params: Vec<f32> = avn_models::parameter_bits(t.ppo().model())
            .into_iter()
            .map(f32::from_bits)
            .collect();
        (stats, params)
    };
    let (one, p1) = run(0);
    // Every optimiser step after the first is computed on the replicas' copies, so these agree
    // only if each step's weights reach them.
    for replicas in [1, 3] {
        let (many, pn) = run(replicas);
        for (a, b) in one.iter().zip(&many) {
            for (x, y, what) in [
                (a.policy_loss, b.policy_loss, "policy loss"),
                (a.value_loss, b.value_loss, "value loss"),
                (a.entropy, b.entropy, "entropy"),
                (a.grad_norm, b.grad_norm, "gradient norm"),
            ] {
                assert!(
                    (x - y).abs() <= 1e-4 * x.abs().max(1.0),
                    "{replicas} replicas: {what} {y} against {x}"
                );
            }
        }
        // 2 updates × 2 epochs × 1 minibatch optimiser steps.
        let bound = 2.0 * ppo.lr as f32 * 4.0;
        let diffs: Vec<f32> = p1.iter().zip(&pn).map(|(a, b)| (a - b).abs()).collect();
        let max = diffs.iter().copied().fold(0.0, f32::max);
        let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
        eprintln!("{replicas} replicas: parameters differ by {max:e} at most, {mean:e} on average");
        assert!(
            max <= bound,
            "{replicas} replicas: largest difference {max} > {bound}"
        );
        assert!(
            mean <= bound * 1e-3,
            "{replicas} replicas: mean difference {mean}"
        );
    }
    // More devices than a minibatch has environments: refused.
    let e = try_trainer_on(3, ppo, 8, 2, None, layout(false), 4)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("5 devices for minibatches of 4 environments"),
        "{e}"
    );
}

/// A data-parallel run resumes bit for bit too: loading a checkpoint gives the replicas the
/// loaded weights (a fresh trainer from another seed would otherwise shard with its own).
#[test]
fn a_data_parallel_run_resumes_bit_for_bit() {
    resume_matches_the_uninterrupted_run(1);
}
