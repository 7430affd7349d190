//! avn's kernels (im2col convolutions, fused GRU) against burn's: the same seed trains the same
//! run, AV-NAV and AV-WaN, to 1e-4 over 10 updates.

use avn::train::{KernelChoice, RunAgent, RunConfig, World, build_trainer};

use super::train::TINY;

/// PPO's losses and gradient norm of the first `updates` updates of `cfg` with `kernels`.
fn losses<A: RunAgent>(cfg: &RunConfig, kernels: KernelChoice, updates: u64) -> Vec<[f32; 4]> {
    let mut cfg = cfg.clone();
    cfg.model.kernels = kernels;
    let world = World::new(&cfg).unwrap();
    let mut t = build_trainer::<A>(&cfg, &world).unwrap();
    (0..updates)
        .map(|_| {
            let s = t.update().unwrap().stats;
            [s.policy_loss, s.value_loss, s.entropy, s.grad_norm]
        })
        .collect()
}

fn assert_same_run<A: RunAgent>(toml_text: &str) {
    let mut cfg: RunConfig = toml::from_str(toml_text).unwrap();
    cfg.train.num_updates = 10;
    cfg.eval.interval = 0;
    let (ours, theirs) = (
        losses::<A>(&cfg, KernelChoice::Avn, 10),
        losses::<A>(&cfg, KernelChoice::Burn, 10),
    );
    for (u, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        for (what, x, y) in ["policy loss", "value loss", "entropy", "gradient norm"]
            .iter()
            .zip(a)
            .zip(b)
            .map(|((w, x), y)| (w, x, y))
        {
            let tol = 1e-4 * y.abs().max(1.0);
            assert!(
                (x - y).abs() <= tol,
                "update {u}: {what} {x} (avn) vs {y} (burn)"
            );
        }
    }
}

#[test]
fn av_nav_trains_the_same_run_with_either_kernels() {
    assert_same_run::<avn::models::AvNav>(TINY);
}

#[test]
fn av_wan_trains_the_same_run_with_either_kernels() {
    assert_same_run::<avn::models::AvWan>(
        &TINY.replace("[model]\n", "[model]\nagent = \"av-wan\"\n"),
    );
}
