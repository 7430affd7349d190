//! `avn render-episode`: run one episode and draw it from above.

use std::path::PathBuf;
use std::sync::Arc;

use avn_acoustics::RirConfig;
use avn_acoustics::sources::{Catalog, Split};
use avn_env::listening::{DirectionFollower, ListeningAgent};
use avn_env::sensors::RenderedRirs;
use avn_env::task::{NavAgent, OracleAgent, RandomAgent};
use avn_env::{
    AudioGoal, AudioGoalConfig, AudioGoalEnv, Environment, EpisodeSampling, Preset, Scene,
};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The scene's seed (test scenes: 20000..20020).
    #[arg(long, default_value_t = 20_000)]
    scene: u64,
    /// World preset: `mp3d-like` or `replica-like`.
    #[arg(long, default_value = "mp3d-like")]
    preset: String,
    /// Seed of the episode drawn on the scene.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// `oracle`, `random` or `direction-follower`.
    #[arg(long, default_value = "oracle")]
    agent: String,
    /// The PNG to write.
    #[arg(short, long, value_name = "OUT.png")]
    output: PathBuf,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let preset: Preset = args.preset.parse()?;
    let scene = Arc::new(Scene::generate(args.scene, preset)?);
    let sounds = Catalog.split_set(Split::Test, preset.params().sample_rate)?;
    let names: Vec<&str> = sounds.names().iter().map(String::as_str).collect();
    let ep = EpisodeSampling::default()
        .sample(&scene, 1, &names, args.seed)?
        .remove(0);
    let cfg = AudioGoalConfig::default();
    let (trajectory, metrics) = match args.agent.as_str() {
        "oracle" | "random" => {
            let mut agent: Box<dyn NavAgent> = if args.agent == "oracle" {
                Box::new(OracleAgent::default())
            } else {
                Box::new(RandomAgent::new(args.seed))
            };
            let mut task = AudioGoal::reset(&scene, &ep, cfg)?;
            agent.reset(&scene, &task);
            while !task.is_done() {
                let a = agent.act(&scene, &task);
                task.step(&scene, a);
            }
            (task.trajectory().to_vec(), task.metrics())
        }
        "direction-follower" => {
            let rirs = Arc::new(RenderedRirs::new(RirConfig {
                sample_rate: preset.params().sample_rate,
                ..RirConfig::default()
            })?);
            let mut env = AudioGoalEnv::new(
                scene.clone(),
                sounds.clone(),
                rirs,
                cfg,
                256 << 20,
                args.seed,
            )?;
            let mut agent = DirectionFollower::default();
            let mut obs = env.reset(&ep)?;
            agent.reset(&obs);
            loop {
                let step = env.step(&agent.act(&obs))?;
                if step.terminated || step.truncated {
                    break;
                }
                obs = step.observation;
            }
            let task = env.task().expect("reset made a task");
            (task.trajectory().to_vec(), task.metrics())
        }
        other => anyhow::bail!("unknown agent {other:?}: use oracle, random or direction-follower"),
    };
    let g = scene.graph();
    let mut path: Vec<(f64, f64)> = trajectory
        .iter()
        .map(|(n, _)| (g.node(*n).position.x, g.node(*n).position.y))
        .collect();
    path.dedup();
    let goal = g.node(ep.goal).position;
    avn::plot::scene_top_down(&args.output, &scene, &path, Some((goal.x, goal.y)))?;
    eprintln!(
        "wrote {}: {} from {:?} to the {} at ({:.1}, {:.1}); {} actions, success {}, SPL {:.3}",
        args.output.display(),
        args.agent,
        g.node(ep.start).position,
        ep.sound,
        goal.x,
        goal.y,
        metrics.num_actions,
        metrics.success,
        metrics.spl
    );
    Ok(())
}
