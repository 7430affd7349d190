//! `avn render-episode`: run one episode and draw it from above.

use std::path::PathBuf;
use std::sync::Arc;

use avn::train::AgentKind;
use avn_env::listening::{DirectionFollower, ListeningAgent, run_listening_episode};
use avn_env::task::{NavAgent, OracleAgent, RandomAgent, run_episode};
use avn_env::{AudioGoalConfig, AudioGoalEnv, EpisodeSampling, Preset, Scene};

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
    /// Run a trained agent instead (its run's `config.toml` beside it; the world preset is the
    /// run's).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// The episode's sounds: `test` (unheard), `heard`, `train`, `val` or `dir:PATH`.
    #[arg(long, default_value = "test")]
    sounds: String,
    /// Real data instead of a generated home: `soundspaces:ROOT` (SoundSpaces' `data/` folder);
    /// the episode is `--episode` of `--split`.
    #[arg(long, requires = "split", value_name = "soundspaces:ROOT")]
    data: Option<String>,
    /// The dataset under `--data`: `mp3d` or `replica`.
    #[arg(long, default_value = "mp3d", requires = "data")]
    dataset: String,
    /// The split under `--data`.
    #[arg(long, requires = "data")]
    split: Option<String>,
    /// Which episode of the split (0-based, in file order).
    #[arg(long, default_value_t = 0, requires = "data")]
    episode: usize,
    /// The PNG to write.
    #[arg(short, long, value_name = "OUT.png")]
    output: PathBuf,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    use avn::train::load_checkpoint_model as load;
    let trained = match &args.checkpoint {
        Some(ckpt) => Some(match avn::train::checkpoint_config(ckpt)?.model.agent {
            AgentKind::AvNav => Trained::AvNav(Box::new(load::<avn_models::AvNav>(ckpt)?)),
            AgentKind::AvWan => Trained::AvWan(Box::new(load::<avn_models::AvWan>(ckpt)?)),
        }),
        None => None,
    };
    let data = match &args.data {
        Some(d) => Some(super::dataset::soundspaces_world(d, &args.dataset)?),
        None => None,
    };
    let (scene, ep, sounds) = match (&data, &args.split) {
        (Some(world), Some(split)) => {
            let (pairs, sounds) = world.split_episodes(split, None)?;
            let total: usize = pairs.iter().map(|(_, e)| e.len()).sum();
            let (scene, ep) = pairs
                .into_iter()
                .flat_map(|(s, eps)| {
                    let s = Arc::new(s);
                    eps.into_iter().map(move |e| (Arc::clone(&s), e))
                })
                .nth(args.episode)
                .ok_or_else(|| {
                    anyhow::anyhow!("--episode {}: split {split} has {total}", args.episode)
                })?;
            (scene, ep, sounds)
        }
        _ => {
            let preset: Preset = match &trained {
                Some(Trained::AvNav(t)) => t.1.preset,
                Some(Trained::AvWan(t)) => t.1.preset,
                None => args.preset.parse()?,
            };
            let scene = Arc::new(Scene::generate(args.scene, preset)?);
            let sounds = avn_env::sound_set_by_name(&args.sounds, preset.params().sample_rate)?;
            let names: Vec<&str> = sounds.names().iter().map(String::as_str).collect();
            let ep = EpisodeSampling::default()
                .sample(&scene, 1, &names, args.seed)?
                .remove(0);
            (scene, ep, sounds)
        }
    };
    let trained = match trained {
        Some(Trained::AvWan(t)) => {
            let (run_cfg, run_world, model) = *t;
            let world = data.unwrap_or(run_world);
            return draw_waypoint_episode(args, &run_cfg, &world, model, scene, &ep, sounds);
        }
        Some(Trained::AvNav(t)) => Some(*t),
        None => None,
    };
    let cfg = AudioGoalConfig::default();
    let agent_name = if trained.is_some() {
        "trained"
    } else {
        args.agent.as_str()
    };
    let (trajectory, metrics) = match agent_name {
        "oracle" | "random" => {
            let mut agent: Box<dyn NavAgent> = if args.agent == "oracle" {
                Box::new(OracleAgent::default())
            } else {
                Box::new(RandomAgent::new(args.seed))
            };
            let task = run_episode(&scene, &ep, agent.as_mut(), cfg)?;
            (task.trajectory().to_vec(), task.metrics())
        }
        "direction-follower" | "trained" => {
            let (mut env, mut agent): (AudioGoalEnv, Box<dyn ListeningAgent>) = match trained {
                Some((run_cfg, run_world, model)) => {
                    let world = data.unwrap_or(run_world);
                    let env = avn::train::agent_scene_env::<avn_models::AvNav>(
                        &run_cfg,
                        &world,
                        scene.clone(),
                        sounds.clone(),
                        None,
                        args.seed,
                    )?;
                    let layout = avn::train::layout(
                        &avn::train::model_config(&run_cfg, world.preset)?,
                        false,
                    );
                    let agent = avn_rl::PolicyAgent::new(
                        model,
                        layout,
                        avn_rl::ActionChoice::Sample,
                        args.seed,
                        burn::prelude::Device::flex(),
                    );
                    (env, Box::new(agent))
                }
                None => {
                    let world = match data {
                        Some(world) => world,
                        None => {
                            let mut c = avn::train::RunConfig::default();
                            c.world.preset = scene.preset();
                            avn::train::World::new(&c)?
                        }
                    };
                    let env = avn::train::primitive_env(
                        &world,
                        scene.clone(),
                        sounds.clone(),
                        cfg,
                        args.seed,
                    )?;
                    (env, Box::new(DirectionFollower::default()))
                }
            };
            let metrics = run_listening_episode(&mut env, &ep, agent.as_mut())?;
            let task = env.task().expect("the episode ran");
            (task.trajectory().to_vec(), metrics)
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
        agent_name,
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

/// A run's agent, loaded from its checkpoint.
enum Trained {
    AvNav(Box<(avn::train::RunConfig, avn::train::World, avn_models::AvNav)>),
    AvWan(Box<(avn::train::RunConfig, avn::train::World, avn_models::AvWan)>),
}

/// Runs `ep` with a trained AV-WaN agent and draws the path, the waypoints it chose and the
/// occupancy map it built.
fn draw_waypoint_episode(
    args: &Args,
    cfg: &avn::train::RunConfig,
    world: &avn::train::World,
    model: avn_models::AvWan,
    scene: Arc<Scene>,
    ep: &avn_env::EpisodeSpec,
    sounds: avn_acoustics::SoundSet,
) -> anyhow::Result<()> {
    let t = avn::train::draw_waypoint_episode(
        cfg,
        world,
        model,
        scene.clone(),
        ep,
        sounds,
        args.seed,
        &args.output,
    )?;
    let goal = scene.graph().node(ep.goal).position;
    eprintln!(
        "wrote {}: AV-WaN to the {} at ({:.1}, {:.1}); {} waypoints ({} reached, {} unreachable, \
         {} stalled), {} actions, success {}, SPL {:.3}",
        args.output.display(),
        ep.sound,
        goal.x,
        goal.y,
        t.stats.waypoints,
        t.stats.reached,
        t.stats.unreachable,
        t.stats.stalled,
        t.metrics.num_actions,
        t.metrics.success,
        t.metrics.spl
    );
    Ok(())
}
