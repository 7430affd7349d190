//! `avn scenes`: the procedural homes of the embedded world.

use std::io::Write;
use std::path::PathBuf;

use avn_env::{Preset, Scene, SceneSet};

#[derive(Debug, clap::Subcommand)]
pub(crate) enum Command {
    /// List the scenes of a set with their sizes.
    List {
        /// `train` (64 homes), `val` (10) or `test` (20).
        #[arg(long, default_value = "train")]
        set: String,
        /// `mp3d-like` or `replica-like`.
        #[arg(long, default_value = "mp3d-like")]
        preset: String,
    },
    /// Draw one home from above: rooms, doors, furniture and the navigation graph.
    Show {
        /// The scene's seed (train 0..64, val 10000..10010, test 20000..20020, or any other).
        seed: u64,
        /// `mp3d-like` or `replica-like`.
        #[arg(long, default_value = "mp3d-like")]
        preset: String,
        /// The PNG to write.
        #[arg(short, long, value_name = "OUT.png")]
        output: PathBuf,
        /// Also write the scene as JSON here.
        #[arg(long, value_name = "SCENE.json")]
        json: Option<PathBuf>,
    },
}

pub(crate) fn run(cmd: &Command) -> anyhow::Result<()> {
    match cmd {
        Command::List { set, preset } => {
            let (set, preset): (SceneSet, Preset) = (set.parse()?, preset.parse()?);
            let mut out = std::io::stdout().lock();
            writeln!(
                out,
                "{:<22} {:>5} {:>6} {:>6} {:>9}",
                "scene", "rooms", "nodes", "edges", "area m²"
            )?;
            for s in set.scenes(preset)? {
                let plan = s.require_plan("a floor-plan summary")?;
                let area: f64 = plan.rooms.iter().map(|r| r.size_x() * r.size_y()).sum();
                writeln!(
                    out,
                    "{:<22} {:>5} {:>6} {:>6} {:>9.1}",
                    s.id(),
                    plan.rooms.len(),
                    s.graph().len(),
                    s.graph().n_edges(),
                    area
                )?;
            }
        }
        Command::Show {
            seed,
            preset,
            output,
            json,
        } => {
            let scene = Scene::generate(*seed, preset.parse()?)?;
            avn::plot::scene_top_down(output, &scene, &[], None)?;
            eprintln!("wrote {}", output.display());
            if let Some(path) = json {
                scene.save(path)?;
                eprintln!("wrote {}", path.display());
            }
        }
    }
    Ok(())
}
