//! `avn eval`: the agents without learning on an episode set of the embedded world.

use std::io::Write;
use std::sync::Arc;

use avn_acoustics::RirConfig;
use avn_env::listening::{DirectionFollower, evaluate_listening};
use avn_env::metrics::MeanCi;
use avn_env::sensors::RenderedRirs;
use avn_env::task::{OracleAgent, RandomAgent, evaluate};
use avn_env::{Aggregate, AudioGoalConfig, AudioGoalEnv, EpisodeSpec, Preset};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// `random`, `oracle` (shortest path; knows the goal) or `direction-follower` (listens).
    #[arg(long, required_unless_present = "checkpoint")]
    agent: Option<String>,
    /// A trained agent's checkpoint (`RUN_DIR/best.avnckpt` or `ckpt-<update>.avnckpt`; the
    /// run's `config.toml` must sit beside it). Actions are sampled, as SoundSpaces evaluates.
    #[arg(long, conflicts_with = "agent")]
    checkpoint: Option<std::path::PathBuf>,
    /// Scene set: `train`, `val` or `test`.
    #[arg(long, default_value = "test")]
    scenes: String,
    /// Sounds: `heard` (telephone), `train`, `val`, `test` (the catalog splits) or `dir:PATH`
    /// (every WAV in a folder).
    #[arg(long, default_value = "test")]
    sounds: String,
    /// Number of episodes, spread evenly over the scenes.
    #[arg(long, default_value_t = 200)]
    episodes: usize,
    /// Seed of the episodes and of the random agent.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// World preset: `mp3d-like`, `replica-like` or `compact` (with `--checkpoint`, the run's
    /// own preset is used).
    #[arg(long, default_value = "mp3d-like")]
    preset: String,
    /// Print one JSON object (means in [0, 1], distance in metres, with 95 % intervals).
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(args.episodes > 0, "--episodes must be at least 1");
    if let Some(ckpt) = &args.checkpoint {
        let (cfg, world, model) = avn::train::load_checkpoint_model(ckpt)?;
        let metrics = avn::train::evaluate_model(
            &cfg,
            &world,
            &model,
            &args.scenes,
            &args.sounds,
            args.episodes,
            args.seed,
        )?;
        let name = ckpt.display().to_string();
        return report(args, &name, &Aggregate::new(&metrics, args.seed));
    }
    let agent = args.agent.as_deref().unwrap_or_default();
    let preset: Preset = args.preset.parse()?;
    let (scenes, lists, sounds) =
        avn::train::eval_episodes(preset, &args.scenes, &args.sounds, args.episodes, args.seed)?;
    let episodes: Vec<EpisodeSpec> = lists.into_iter().flatten().collect();
    let cfg = AudioGoalConfig::default();
    let metrics = match agent {
        "random" => evaluate(&scenes, &episodes, &mut RandomAgent::new(args.seed), cfg)?,
        "oracle" => evaluate(&scenes, &episodes, &mut OracleAgent::default(), cfg)?,
        "direction-follower" => {
            let rirs = Arc::new(RenderedRirs::new(RirConfig {
                sample_rate: preset.params().sample_rate,
                ..RirConfig::default()
            })?);
            let mut all = Vec::new();
            for scene in scenes {
                let id = scene.id().to_owned();
                let mine: Vec<EpisodeSpec> = episodes
                    .iter()
                    .filter(|e| e.scene_id == id)
                    .cloned()
                    .collect();
                let mut env = AudioGoalEnv::new(
                    Arc::new(scene),
                    sounds.clone(),
                    rirs.clone(),
                    cfg,
                    256 << 20,
                    args.seed,
                )?;
                all.extend(evaluate_listening(
                    &mut env,
                    &mine,
                    &mut DirectionFollower::default(),
                )?);
            }
            all
        }
        other => anyhow::bail!("unknown agent {other:?}: use random, oracle or direction-follower"),
    };
    report(args, agent, &Aggregate::new(&metrics, args.seed))
}

/// Prints the metrics with their intervals, as a table or (`--json`) one object.
fn report(args: &Args, agent: &str, agg: &Aggregate) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    if args.json {
        #[derive(serde::Serialize)]
        struct Json<'a> {
            agent: &'a str,
            scenes: &'a str,
            sounds: &'a str,
            episodes: usize,
            success: f64,
            spl: f64,
            soft_spl: f64,
            sna: f64,
            distance_to_goal: f64,
            ci95: &'a Aggregate,
        }
        let j = Json {
            agent,
            scenes: &args.scenes,
            sounds: &args.sounds,
            episodes: agg.episodes,
            success: agg.success.mean,
            spl: agg.spl.mean,
            soft_spl: agg.soft_spl.mean,
            sna: agg.sna.mean,
            distance_to_goal: agg.distance_to_goal.mean,
            ci95: agg,
        };
        serde_json::to_writer(&mut out, &j)?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "{agent} on {} episodes ({} scenes, {} sounds), mean [95 % bootstrap interval]",
            agg.episodes, args.scenes, args.sounds
        )?;
        print_table(&mut out, agg)?;
    }
    Ok(())
}

/// The metrics table: one row per metric, mean and 95 % interval.
pub(crate) fn print_table(out: &mut dyn Write, agg: &Aggregate) -> std::io::Result<()> {
    let row =
        |name: &str, m: &MeanCi| format!("{name:<18} {:>7.3}  [{:.3}, {:.3}]", m.mean, m.lo, m.hi);
    for (name, m) in [
        ("success", &agg.success),
        ("SPL", &agg.spl),
        ("soft SPL", &agg.soft_spl),
        ("SNA", &agg.sna),
        ("distance to goal m", &agg.distance_to_goal),
    ] {
        writeln!(out, "{}", row(name, m))?;
    }
    Ok(())
}
