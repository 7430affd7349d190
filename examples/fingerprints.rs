//! Prints a fingerprint of short fixed-seed training runs of each agent, with and without
//! AFSO: the trainer's state digest (model parameters, next observations, recurrent state,
//! counters and environments) and the bits of each update's losses. Two builds that print the
//! same lines train the same bits; a refactor is checked by running this before and after it
//! on one machine (the kernels' results depend on the CPU's SIMD level, so the lines differ
//! between machines).
//!
//! `cargo run --release --example fingerprints -- [UPDATES]` (default 2 updates per run).

use std::io::Write;

use avn::models::{AvNav, AvWan};
use avn::train::{AgentKind, AgentTrainer, RunAgent, RunConfig, World, build_trainer};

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

fn config(agent: AgentKind, afso: bool) -> anyhow::Result<RunConfig> {
    let mut cfg: RunConfig = toml::from_str(BASE)?;
    cfg.model.agent = agent;
    if afso {
        cfg.enable_afso();
    }
    Ok(cfg)
}

fn run<A: RunAgent>(name: &str, cfg: &RunConfig, updates: u64) -> anyhow::Result<()> {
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
    writeln!(
        std::io::stdout().lock(),
        "{name}: model {:016x} obs {:016x} recurrent {:016x} envs {:016x} losses {}",
        d.model,
        d.observations,
        d.recurrent,
        d.counters_and_envs,
        losses.join(" ")
    )?;
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let updates = match std::env::args().nth(1) {
        Some(n) => n.parse()?,
        None => 2,
    };
    for afso in [false, true] {
        let tag = if afso { "+afso" } else { "" };
        run::<AvNav>(
            &format!("av-nav{tag}"),
            &config(AgentKind::AvNav, afso)?,
            updates,
        )?;
        run::<AvWan>(
            &format!("av-wan{tag}"),
            &config(AgentKind::AvWan, afso)?,
            updates,
        )?;
    }
    Ok(())
}
