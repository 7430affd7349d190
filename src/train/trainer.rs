//! A trainer for a run: the agent's network, PPO (with AFSO when the config asks for it), the
//! training environments and the observation layout, on the devices training runs on.

use avn_contrastive::AfsoConfig;
use avn_env::MultiSceneEnv;
use avn_rl::{Ppo, Trainer, TrainerConfig};
use burn::prelude::*;

use super::agents::RunAgent;
use super::config::RunConfig;
use super::envs::training_envs;
use super::error::{Result, invalid};
use super::world::World;

/// The trainer of agent `A` on its environments.
pub type AgentTrainer<A> = Trainer<A, MultiSceneEnv<<A as RunAgent>::SceneEnv>>;

/// Builds a trainer of agent `A` for `cfg` (fresh weights from the seed).
///
/// # Errors
/// Invalid settings; environment errors.
pub fn build_trainer<A: RunAgent>(cfg: &RunConfig, world: &World) -> Result<AgentTrainer<A>> {
    let dev = Device::flex().autodiff();
    let model = A::init(cfg, world, cfg.train.seed, &dev)?;
    let envs = training_envs::<A>(cfg, world)?;
    let trainer_cfg = TrainerConfig {
        ppo: cfg.ppo,
        num_steps: cfg.train.num_steps,
        num_updates: cfg.train.num_updates,
    };
    let mut ppo = Ppo::new(cfg.ppo, model, dev);
    if cfg.afso.enabled {
        let w = cfg.afso.weight;
        if !(w.is_finite() && w >= 0.0) {
            return Err(invalid("afso.weight", w, "must be finite and non-negative"));
        }
        let afso = AfsoConfig {
            temperature: cfg.afso.temperature,
            samples: cfg.afso.samples,
        }
        .build()?;
        ppo = ppo.with_aux(cfg.afso.weight, Box::new(afso));
    }
    Ok(Trainer::new(
        trainer_cfg,
        ppo,
        envs,
        A::layout(cfg, world, cfg.afso.enabled)?,
        cfg.train.seed,
    )?)
}
