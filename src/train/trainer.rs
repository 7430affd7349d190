//! A trainer for a run: the agent's network, PPO with the auxiliary losses the config asks for,
//! the training environments and the observation layout, on the devices training runs on.
//!
//! The auxiliary losses are built first and declare what they need
//! ([`avn_models::AuxiliaryLoss::needs`]); the environments' sampler and the layout's extra
//! views follow from that one declaration, so that they cannot disagree.

use avn_contrastive::AfsoConfig;
use avn_env::MultiSceneEnv;
use avn_models::AuxNeeds;
use avn_rl::{Ppo, Trainer, TrainerConfig, WeightedAux};
use burn::prelude::*;
use burn::store::ModuleRecord;
use burn::tensor::Bytes;

use super::agents::RunAgent;
use super::config::RunConfig;
use super::device::Devices;
use super::envs::training_envs;
use super::error::{Result, invalid};
use super::world::World;

/// The trainer of agent `A` on its environments.
pub type AgentTrainer<A> = Trainer<A, MultiSceneEnv<<A as RunAgent>::SceneEnv>>;

/// Builds a trainer of agent `A` for `cfg` (fresh weights from the seed) on the devices of
/// `model.device` ([`Devices::of`]).
///
/// # Errors
/// Invalid settings; a device this build does not have; environment errors.
pub fn build_trainer<A: RunAgent>(cfg: &RunConfig, world: &World) -> Result<AgentTrainer<A>> {
    build_trainer_on(cfg, world, Devices::of_model(&cfg.model)?)
}

/// [`build_trainer`] on `devices`.
///
/// # Errors
/// Invalid settings; environment errors.
pub fn build_trainer_on<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    devices: Devices,
) -> Result<AgentTrainer<A>> {
    let model = init_on::<A>(cfg, world, cfg.train.seed, &devices)?;
    let Devices {
        train: dev,
        infer,
        replicas,
        ..
    } = devices;
    let aux = aux_losses::<A>(cfg)?;
    let needs = aux
        .iter()
        .fold(AuxNeeds::default(), |acc, (_, l)| acc.union(l.needs()));
    let envs = training_envs::<A>(cfg, world, needs)?;
    let trainer_cfg = TrainerConfig {
        ppo: cfg.ppo,
        num_steps: cfg.train.num_steps,
        num_updates: cfg.train.num_updates,
    };
    let ppo = aux
        .into_iter()
        .fold(Ppo::new(cfg.ppo, model, dev), |ppo, (w, l)| {
            ppo.with_aux(w, l)
        })
        .with_replicas(replicas);
    Ok(Trainer::new(
        trainer_cfg,
        ppo,
        envs,
        A::layout(cfg, world, needs.extra_views)?,
        cfg.train.seed,
        infer,
    )?)
}

/// Agent `A`'s network for `cfg` with weights from `seed`, on `devices.train`. The weights are
/// drawn on flex whatever the device (burn draws them from the device's own generator) and
/// moved through the model's record, so that a run starts from the same weights on every
/// backend.
///
/// # Errors
/// Invalid model settings.
pub fn init_on<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    seed: u64,
    devices: &Devices,
) -> Result<A> {
    let on_flex = A::init(cfg, world, seed, &Device::flex().autodiff())?;
    if devices.choice.is_cpu() {
        return Ok(on_flex);
    }
    let bytes = on_flex
        .into_record()
        .into_bytes()
        .map_err(|e| invalid("model", "record", e.to_string()))?;
    move_record(bytes, A::init(cfg, world, seed, &devices.train)?)
}

/// `model` with the weights of a record's `bytes` (they land on `model`'s device).
///
/// # Errors
/// A record of another network.
pub(crate) fn move_record<A: RunAgent>(bytes: Bytes, model: A) -> Result<A> {
    let record =
        ModuleRecord::from_bytes(bytes).map_err(|e| invalid("model", "record", e.to_string()))?;
    model
        .try_load_record(record)
        .map_err(|e| invalid("model", "record", e.to_string()))
}

/// The auxiliary losses of `cfg` with their weights: AFSO's contrastive term when
/// `afso.enabled`.
///
/// # Errors
/// A weight that is negative or not finite; invalid AFSO settings.
pub fn aux_losses<A: RunAgent>(cfg: &RunConfig) -> Result<Vec<WeightedAux<A>>> {
    let mut out: Vec<WeightedAux<A>> = Vec::new();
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
        out.push((w, Box::new(afso)));
    }
    Ok(out)
}
