//! `avn dataset check`: what a SoundSpaces data folder holds, and what is missing.

use std::io::Write;
use std::path::PathBuf;

use avn_env::soundspaces::{Dataset, DatasetSummary, Layout, RirCheck};

#[derive(Debug, clap::Subcommand)]
pub(crate) enum Command {
    /// Read every scene's metadata and every split's episodes; count nodes, edges, episodes and
    /// the binaural RIR files the episodes need that are missing, and decode every present one
    /// (two channels, non-empty, finite samples). Exits with an error when anything is missing or
    /// unreadable.
    Check {
        /// SoundSpaces' `data/` folder (holding metadata/, binaural_rirs/, datasets/, sounds/).
        root: PathBuf,
        /// `mp3d` or `replica`.
        #[arg(long, default_value = "mp3d")]
        dataset: String,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
        /// Only check that each RIR file exists, without decoding it (one `stat` per file
        /// instead of reading all of them: minutes instead of hours on Matterport3D).
        #[arg(long)]
        exists_only: bool,
    },
}

/// The world of a `--data soundspaces:ROOT --dataset mp3d|replica` argument pair.
pub(crate) fn soundspaces_world(data: &str, dataset: &str) -> anyhow::Result<avn::train::World> {
    let root = data.strip_prefix("soundspaces:").ok_or_else(|| {
        anyhow::anyhow!("--data {data:?}: write soundspaces:ROOT (SoundSpaces' data folder)")
    })?;
    let dataset: Dataset = dataset.parse()?;
    Ok(avn::train::World::soundspaces(root, dataset)?)
}

pub(crate) fn run(cmd: &Command) -> anyhow::Result<()> {
    let Command::Check {
        root,
        dataset,
        json,
        exists_only,
    } = cmd;
    let check = if *exists_only {
        RirCheck::Exists
    } else {
        RirCheck::Decode
    };
    let dataset: Dataset = dataset.parse()?;
    let layout = Layout::new(root, dataset)?;
    let bar = super::progress::spinner("reading");
    let summary = DatasetSummary::scan(&layout, check, |step| bar.set_message(step.to_owned()))?;
    bar.finish_and_clear();
    let mut out = std::io::stdout().lock();
    if *json {
        serde_json::to_writer(&mut out, &summary)?;
        writeln!(out)?;
    } else {
        print(&mut out, &layout, &summary)?;
    }
    anyhow::ensure!(
        summary.is_clean(),
        "{}: some scenes, splits or RIR files are missing or unreadable (see above)",
        root.display()
    );
    Ok(())
}

fn print(out: &mut dyn Write, layout: &Layout, s: &DatasetSummary) -> std::io::Result<()> {
    writeln!(
        out,
        "{} ({}): {} scenes, {} splits",
        layout.root().display(),
        s.dataset,
        s.scenes.len(),
        s.splits.len()
    )?;
    writeln!(
        out,
        "{:<28} {:>7} {:>7} {:>9} {:>10}",
        "scene", "nodes", "edges", "left out", "components"
    )?;
    for sc in &s.scenes {
        match &sc.error {
            None => writeln!(
                out,
                "{:<28} {:>7} {:>7} {:>9} {:>10}",
                sc.name, sc.nodes, sc.edges, sc.edges_left_out, sc.components
            )?,
            Some(e) => writeln!(out, "{:<28} error: {e}", sc.name)?,
        }
    }
    writeln!(
        out,
        "{:<28} {:>8} {:>6} {:>6} {:>10} {:>10} {:>12} {:>10}",
        "split",
        "episodes",
        "scenes",
        "sounds",
        "num_action",
        "geodesic≠",
        "RIRs missing",
        "unreadable"
    )?;
    for sp in &s.splits {
        match &sp.error {
            None => {
                writeln!(
                    out,
                    "{:<28} {:>8} {:>6} {:>6} {:>10} {:>10} {:>12} {:>10}",
                    sp.split,
                    sp.episodes,
                    sp.scenes,
                    sp.sounds,
                    format!("{} null", sp.computed_num_action),
                    sp.geodesic_mismatches,
                    format!("{} / {}", sp.rirs_missing, sp.rirs_needed),
                    sp.rirs_unreadable
                )?;
                for p in &sp.missing_examples {
                    writeln!(out, "    missing {}", p.display())?;
                }
                for (p, why) in &sp.unreadable_examples {
                    writeln!(out, "    unreadable {}: {why}", p.display())?;
                }
            }
            Some(e) => writeln!(out, "{:<28} error: {e}", sp.split)?,
        }
    }
    Ok(())
}
