//! `avn probe`: linear probes on checkpoints' frozen audio features (on the goal, the goal's
//! quadrant, hops to the goal), fitted on training sounds, scored on heard and unheard sounds.

use std::io::Write;
use std::path::PathBuf;

use avn::experiment::{ProbeReport, ProbeSpec, probe_checkpoint};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Checkpoints (`.avnckpt`, with the run's `config.toml` beside them).
    #[arg(required = true)]
    checkpoints: Vec<PathBuf>,
    /// Scene set of the views (default `val`: neither trained nor tested on).
    #[arg(long, default_value = "val")]
    scenes: String,
    /// Sounds the probes are fitted on.
    #[arg(long, default_value = "train")]
    fit_sounds: String,
    /// Unheard sounds they are scored on.
    #[arg(long, default_value = "test")]
    unheard_sounds: String,
    /// Goals per scene.
    #[arg(long, default_value_t = 6)]
    goals: usize,
    /// Nodes per ring of equal hops from the goal.
    #[arg(long, default_value_t = 4)]
    ring: usize,
    /// Farthest ring (hops).
    #[arg(long, default_value_t = 3)]
    max_hops: u32,
    /// Sounds per view in each set.
    #[arg(long, default_value_t = 2)]
    sounds_per_view: usize,
    /// Seed of the draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Also probe the first checkpoint's network at its initial weights (a reference).
    #[arg(long)]
    untrained: bool,
    /// Print JSON (one report per model) instead of a table.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let spec = ProbeSpec {
        scenes: args.scenes.clone(),
        fit_sounds: args.fit_sounds.clone(),
        unheard_sounds: args.unheard_sounds.clone(),
        goals_per_scene: args.goals,
        ring: args.ring,
        max_hops: args.max_hops,
        sounds_per_view: args.sounds_per_view,
        seed: args.seed,
    };
    let mut reports: Vec<ProbeReport> = Vec::new();
    for (i, ckpt) in args.checkpoints.iter().enumerate() {
        eprintln!(
            "probing {} ({}/{})",
            ckpt.display(),
            i + 1,
            args.checkpoints.len()
        );
        reports.extend(probe_checkpoint(ckpt, &spec, args.untrained && i == 0)?);
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&reports)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "linear probes on the audio features: {} scenes, fitted on {} sounds, balanced accuracy \
         (chance 1/classes); on-goal AUROC heard / unheard",
        args.scenes, args.fit_sounds
    )?;
    for r in &reports {
        writeln!(
            out,
            "\n{}  ({} views × {} sounds per set, {} features)",
            r.model, r.views, args.sounds_per_view, r.features
        )?;
        writeln!(
            out,
            "{:<9} {:>7} {:>6} {:>6} {:>8}  AUROC",
            "probe", "classes", "fit", "heard", "unheard"
        )?;
        for s in &r.scores {
            let auc = s
                .auroc
                .map(|[h, u]| format!("{h:.3} / {u:.3}"))
                .unwrap_or_default();
            writeln!(
                out,
                "{:<9} {:>7} {:>6.3} {:>6.3} {:>8.3}  {auc}",
                s.task, s.classes, s.fit, s.heard, s.unheard
            )?;
        }
    }
    Ok(())
}
