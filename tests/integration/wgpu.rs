//! burn's wgpu backend against flex, on the device `AVN_TEST_DEVICE` names (default
//! `wgpu:cpu`: Mesa's lavapipe, Vulkan on the CPU, which `scripts/gpu_check.sh` installs).
//! Built only with `--features wgpu`: `cargo test --release --features wgpu --test integration
//! -- wgpu`.
//!
//! Tolerances. The two backends sum in other orders, so each loss agrees to float rounding
//! (relative 1e-3 leaves room for the ~1e-6 of one reduction compounded over the minibatches).
//! A parameter can differ by more: Adam moves every parameter by about `lr` per step whatever
//! its gradient's size, so a parameter whose gradient is near zero, and changes sign between
//! the backends, ends up to `2 · lr` apart per optimiser step. The bound on the largest
//! parameter difference is that, `2 · lr · steps`. That bound cannot see a wrong gradient
//! (Adam's steps have that size whatever the gradient), so the mean difference must also stay
//! under a thousandth of it: a gradient wrong everywhere moves most parameters by about `lr`
//! per step, a few sign flips move the mean by nothing (measured on lavapipe: means of 4e-11
//! and 1e-10 against a bound of 4e-3).
//! The rollouts must be equal (the same actions sampled from nearly equal logits), which the
//! equal returns and episode counts check.

use avn::train::{
    AgentTrainer, DeviceChoice, Devices, RunAgent, RunConfig, World, build_trainer_on,
};

use super::train::{TINY, train_run};

fn test_device() -> DeviceChoice {
    std::env::var("AVN_TEST_DEVICE")
        .unwrap_or_else(|_| "wgpu:cpu".into())
        .parse()
        .unwrap()
}

/// Per update: (policy loss, value loss, entropy, AFSO's loss or NaN), and the digest of the
/// environments and observations after it (equal when the same actions were taken); the
/// parameters at the end.
type Run = (Vec<([f64; 4], (u64, u64))>, Vec<f32>);

fn run<A: RunAgent>(cfg: &RunConfig, device: DeviceChoice) -> Run {
    let mut cfg = cfg.clone();
    cfg.model.device = device;
    run_devices::<A>(&cfg)
}

/// [`run`] on the devices `cfg.model` names (its `device` and `data_parallel` replicas).
fn run_devices<A: RunAgent>(cfg: &RunConfig) -> Run {
    let world = World::new(cfg).unwrap();
    let mut t: AgentTrainer<A> =
        build_trainer_on(cfg, &world, Devices::of_model(&cfg.model).unwrap()).unwrap();
    let mut lines = Vec::new();
    for _ in 0..cfg.train.num_updates {
        let r = t.update().unwrap();
        let s = &r.stats;
        let afso = s.aux.first().map_or(f64::NAN, |a| f64::from(a.loss));
        let d = t.state_digest().unwrap();
        lines.push((
            [
                f64::from(s.policy_loss),
                f64::from(s.value_loss),
                f64::from(s.entropy),
                afso,
            ],
            (d.counters_and_envs, d.observations),
        ));
    }
    let params = avn::models::parameter_bits(t.ppo().model())
        .into_iter()
        .map(f32::from_bits)
        .collect();
    (lines, params)
}

fn agree(what: &str, cfg: &RunConfig, flex: &Run, gpu: &Run) {
    for (u, ((a, da), (b, db))) in flex.0.iter().zip(&gpu.0).enumerate() {
        assert_eq!(
            da, db,
            "{what} update {u}: the rollouts differ (environments, observations)"
        );
        for (k, name) in ["policy loss", "value loss", "entropy", "afso loss"]
            .iter()
            .enumerate()
        {
            if a[k].is_nan() && b[k].is_nan() {
                continue;
            }
            let tol = 1e-3 * a[k].abs().max(1e-1);
            assert!(
                (a[k] - b[k]).abs() <= tol,
                "{what} update {u} {name}: flex {} wgpu {}",
                a[k],
                b[k]
            );
        }
    }
    assert_eq!(flex.1.len(), gpu.1.len());
    let steps = (cfg.train.num_updates * cfg.ppo.epochs as u64 * cfg.ppo.minibatches as u64) as f64;
    let bound = 2.0 * cfg.ppo.lr * steps + 1e-5;
    let diffs: Vec<f64> = flex
        .1
        .iter()
        .zip(&gpu.1)
        .map(|(a, b)| f64::from((a - b).abs()))
        .collect();
    let max = diffs.iter().copied().fold(0.0, f64::max);
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    eprintln!(
        "{what}: {} parameters, largest difference {max:.2e}, mean {mean:.2e} (bound {bound:.2e})",
        diffs.len()
    );
    assert!(
        max <= bound,
        "{what}: a parameter differs by {max} > {bound}"
    );
    assert!(
        mean <= bound / 1000.0,
        "{what}: parameters differ by {mean} on average"
    );
}

#[test]
fn av_nav_trains_the_same_on_wgpu_as_on_flex() {
    let mut cfg: RunConfig = toml::from_str(TINY).unwrap();
    cfg.train.num_updates = 2;
    let flex = run::<avn::models::AvNav>(&cfg, DeviceChoice::Cpu);
    let gpu = run::<avn::models::AvNav>(&cfg, test_device());
    agree("AV-NAV", &cfg, &flex, &gpu);
}

#[test]
fn av_wan_with_afso_trains_the_same_on_wgpu_as_on_flex() {
    let text = TINY
        .replace("[model]\n", "[model]\nagent = \"av-wan\"\n")
        .replace("[world]\n", "[world]\nsounds = \"train\"\n")
        + "\n[afso]\nsamples = 6\n";
    let mut cfg: RunConfig = toml::from_str(&text).unwrap();
    cfg.train.num_updates = 2;
    cfg.enable_afso();
    let flex = run::<avn::models::AvWan>(&cfg, DeviceChoice::Cpu);
    let gpu = run::<avn::models::AvWan>(&cfg, test_device());
    assert!(
        flex.0.iter().all(|l| l.0[3].is_finite()),
        "AFSO's loss is logged"
    );
    agree("AV-WaN + AFSO", &cfg, &flex, &gpu);
}

#[test]
fn a_checkpoint_trained_on_flex_evaluates_the_same_on_wgpu() {
    let tmp = tempfile::tempdir().unwrap();
    let wan = TINY.replace("[model]\n", "[model]\nagent = \"av-wan\"\n");
    let dir = train_run(tmp.path(), "wan", &wan);
    let ckpt = dir.join("ckpt-3.avnckpt");
    // AV-WaN evaluates by argmax: the same episodes give the same metrics unless two logits
    // tie to rounding.
    let eval = |d| {
        let over = avn::train::CheckpointOverrides {
            device: Some(d),
            ..Default::default()
        };
        avn::train::evaluate_checkpoint(&ckpt, None, "test", "test", 4, 0, over).unwrap()
    };
    let (flex, gpu) = (eval(DeviceChoice::Cpu), eval(test_device()));
    assert_eq!(flex.len(), gpu.len());
    for (a, b) in flex.iter().zip(&gpu) {
        assert_eq!((a.num_actions, a.success), (b.num_actions, b.success));
        assert!((a.spl - b.spl).abs() < 1e-9);
    }
}

/// Data parallelism across backends: a flex learner with a replica on the test device. The
/// replica's gradients come to flex (`GradientsParams::to_device`) and the stepped weights go
/// back to it (`fork`), so the update is flex's to the two backends' rounding.
#[test]
fn a_wgpu_replica_of_a_flex_learner_gives_the_flex_update() {
    let mut cfg: RunConfig =
        toml::from_str(&TINY.replace("minibatches = 2", "minibatches = 1")).unwrap();
    cfg.train.num_updates = 2;
    let flex = run::<avn::models::AvNav>(&cfg, DeviceChoice::Cpu);
    cfg.model.data_parallel = vec![test_device()];
    let split = run_devices::<avn::models::AvNav>(&cfg);
    agree("AV-NAV, flex + a replica", &cfg, &flex, &split);
}
