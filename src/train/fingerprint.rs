//! Fingerprints of short fixed-seed training runs: AV-NAV and AV-WaN, each with and without
//! AFSO, 2 updates each; for every run the trainer's state digest (model parameters, next
//! observations, recurrent state, counters and environments) and the bits of each update's
//! losses. Two builds, or two machines, that print the same lines trained the same bits.
//!
//! `tests/goldens/fingerprints.txt` holds the lines per SIMD level; the integration test
//! `goldens::simd_training_fingerprints_match_the_goldens` fails when they move, and
//! `scripts/update_goldens.sh` writes them again after a change that means to move them.

use avn_models::{AvNav, AvWan};

use super::{AgentKind, AgentTrainer, Result, RunAgent, RunConfig, World, build_trainer};

/// The runs: a compact world, 2 environments × 16 steps, PPO 2 epochs × 2 minibatches.
const BASE: &str = r#"
[world]
preset = "compact"
scenes = "val"
sounds = "train"
episodes_per_scene = 4
max_steps = 60

[model]
preset = "cpu"
visual = "depth"

[train]
n_envs = 2
num_steps = 16
num_updates = 10
seed = 5

[ppo]
epochs = 2
minibatches = 2

[afso]
samples = 16
"#;

/// Updates per run of [`fingerprints`]' default (the goldens').
pub const FINGERPRINT_UPDATES: u64 = 2;

/// One fingerprint line per run, `name: model … obs … recurrent … envs … losses …`, for runs of
/// `updates` updates: `av-nav`, `av-wan`, `av-nav+afso`, `av-wan+afso`.
///
/// # Errors
/// A run that cannot be built or diverges.
pub fn fingerprints(updates: u64) -> Result<Vec<String>> {
    let mut lines = Vec::with_capacity(4);
    for afso in [false, true] {
        let tag = if afso { "+afso" } else { "" };
        lines.push(run::<AvNav>(
            &format!("av-nav{tag}"),
            &config(AgentKind::AvNav, afso)?,
            updates,
        )?);
        lines.push(run::<AvWan>(
            &format!("av-wan{tag}"),
            &config(AgentKind::AvWan, afso)?,
            updates,
        )?);
    }
    Ok(lines)
}

fn config(agent: AgentKind, afso: bool) -> Result<RunConfig> {
    let mut cfg: RunConfig = toml::from_str(BASE)
        .map_err(|e| super::invalid("fingerprint config", "BASE", e.to_string()))?;
    cfg.model.agent = agent;
    if afso {
        cfg.enable_afso();
    }
    Ok(cfg)
}

fn run<A: RunAgent>(name: &str, cfg: &RunConfig, updates: u64) -> Result<String> {
    let world = World::new(cfg)?;
    let mut t: AgentTrainer<A> = build_trainer(cfg, &world)?;
    let mut losses = Vec::new();
    for _ in 0..updates {
        let r = t.update()?;
        let mut bits = vec![
            r.stats.policy_loss.to_bits(),
            r.stats.value_loss.to_bits(),
            r.stats.entropy.to_bits(),
        ];
        bits.extend(r.stats.aux.iter().map(|a| a.loss.to_bits()));
        let bits: Vec<String> = bits.iter().map(|b| format!("{b:08x}")).collect();
        losses.push(bits.join("/"));
    }
    let d = t.state_digest()?;
    Ok(format!(
        "{name}: model {:016x} obs {:016x} recurrent {:016x} envs {:016x} losses {}",
        d.model,
        d.observations,
        d.recurrent,
        d.counters_and_envs,
        losses.join(" ")
    ))
}
