//! `model.data_parallel` through the facade: a run's config names replicas, the builder gives
//! them to the learner, and the update is the one-device update (flex replicas: the arithmetic,
//! not the speed). The learner's own test is in avn-rl (`trainer.rs`).

use avn::models::AvNav;
use avn::train::{AgentTrainer, RunConfig, World, build_trainer};

use super::train::TINY;

fn config(data_parallel: &str, afso: bool) -> RunConfig {
    let toml = TINY.replace("minibatches = 2", "minibatches = 1").replace(
        "visual = \"depth\"",
        &format!("visual = \"depth\"\n{data_parallel}"),
    );
    let mut cfg: RunConfig = toml::from_str(&toml).unwrap();
    if afso {
        cfg.enable_afso();
    }
    cfg
}

#[test]
fn a_run_with_replicas_takes_the_one_device_steps() {
    let one = config("", false);
    let two = config("data_parallel = [\"cpu\"]", false);
    assert_eq!(two.model.data_parallel.len(), 1);
    // The key is written only when it is set, and reads back.
    let written = two.to_toml();
    assert!(written.contains("data_parallel = [\"cpu\"]"), "{written}");
    assert!(!one.to_toml().contains("data_parallel"));
    let world = World::new(&one).unwrap();
    let stats = |cfg: &RunConfig| {
        let mut t: AgentTrainer<AvNav> = build_trainer(cfg, &world).unwrap();
        let devices = t.ppo().devices();
        let s: Vec<_> = (0..2).map(|_| t.update().unwrap().stats).collect();
        (devices, s)
    };
    let (d1, a) = stats(&one);
    let (d2, b) = stats(&two);
    assert_eq!((d1, d2), (1, 2));
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.policy_loss - y.policy_loss).abs() < 1e-4,
            "{x:?} / {y:?}"
        );
        assert!((x.value_loss - y.value_loss).abs() < 1e-4 * x.value_loss.max(1.0));
        assert!((x.grad_norm - y.grad_norm).abs() < 1e-4 * x.grad_norm.max(1.0));
    }
    // With AFSO the replicas train too (each share draws its own negatives).
    let mut t: AgentTrainer<AvNav> =
        build_trainer(&config("data_parallel = [\"cpu\"]", true), &world).unwrap();
    let r = t.update().unwrap();
    assert!(
        r.stats.aux.iter().all(|a| a.loss.is_finite()),
        "{:?}",
        r.stats
    );
    // Three devices for a minibatch of two environments: refused before any rollout.
    let e = build_trainer::<AvNav>(&config("data_parallel = [\"cpu\", \"cpu\"]", false), &world)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("3 devices for minibatches of 2 environments"),
        "{e}"
    );
}
