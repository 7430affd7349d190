//! `avn render-episode`: run one episode and draw it from above.

use std::path::PathBuf;
use std::sync::Arc;

use avn::train::{DrawnEpisode, ForAgent, RunAgent, RunConfig, World, load_checkpoint_model};
use avn_acoustics::SoundSet;
use avn_env::listening::{DirectionFollower, run_listening_episode};
use avn_env::task::{NavAgent, OracleAgent, RandomAgent, run_episode};
use avn_env::{AudioGoalConfig, EpisodeMetrics, EpisodeSampling, EpisodeSpec, Preset, Scene};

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
    // A trained agent: its run's config and world now (the world's preset makes the scene), its
    // model once the episode is known.
    let trained = match &args.checkpoint {
        Some(ckpt) => {
            let cfg = avn::train::checkpoint_config(ckpt)?;
            let world = World::new(&cfg)?;
            Some((ckpt.as_path(), cfg, world))
        }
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
                Some((_, _, world)) => world.preset,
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
    let g = scene.graph();
    let goal = g.node(ep.goal).position;
    if let Some((ckpt, cfg, own)) = trained {
        let world = data.unwrap_or(own);
        let drawn = cfg.model.agent.dispatch(Draw {
            ckpt,
            world: &world,
            scene: Arc::clone(&scene),
            episode: &ep,
            sounds,
            seed: args.seed,
            png: &args.output,
        })?;
        let m = drawn.metrics;
        match drawn.waypoints {
            Some(w) => eprintln!(
                "wrote {}: AV-WaN to the {} at ({:.1}, {:.1}); {} waypoints ({} reached, {} \
                 unreachable, {} stalled), {} actions, success {}, SPL {:.3}",
                args.output.display(),
                ep.sound,
                goal.x,
                goal.y,
                w.waypoints,
                w.reached,
                w.unreachable,
                w.stalled,
                m.num_actions,
                m.success,
                m.spl
            ),
            None => report(args, "trained", &scene, &ep, &m),
        }
        return Ok(());
    }
    let cfg = AudioGoalConfig::default();
    let (trajectory, metrics) = match args.agent.as_str() {
        "oracle" | "random" => {
            let mut agent: Box<dyn NavAgent> = if args.agent == "oracle" {
                Box::new(OracleAgent::default())
            } else {
                Box::new(RandomAgent::new(args.seed))
            };
            let task = run_episode(&scene, &ep, agent.as_mut(), cfg)?;
            (task.trajectory().to_vec(), task.metrics())
        }
        "direction-follower" => {
            let world = match data {
                Some(world) => world,
                None => {
                    let mut c = RunConfig::default();
                    c.world.preset = scene.preset();
                    World::new(&c)?
                }
            };
            let mut env = avn::train::primitive_env(&world, scene.clone(), sounds, cfg, args.seed)?;
            let metrics = run_listening_episode(&mut env, &ep, &mut DirectionFollower::default())?;
            let task = env.task().expect("the episode ran");
            (task.trajectory().to_vec(), metrics)
        }
        other => anyhow::bail!("unknown agent {other:?}: use oracle, random or direction-follower"),
    };
    let path = avn::train::path_of(&scene, &trajectory);
    avn::plot::scene_top_down(&args.output, &scene, &path, Some((goal.x, goal.y)))?;
    report(args, &args.agent, &scene, &ep, &metrics);
    Ok(())
}

/// Prints where the picture went and how the episode ended.
fn report(args: &Args, agent: &str, scene: &Scene, ep: &EpisodeSpec, m: &EpisodeMetrics) {
    let g = scene.graph();
    let goal = g.node(ep.goal).position;
    eprintln!(
        "wrote {}: {} from {:?} to the {} at ({:.1}, {:.1}); {} actions, success {}, SPL {:.3}",
        args.output.display(),
        agent,
        g.node(ep.start).position,
        ep.sound,
        goal.x,
        goal.y,
        m.num_actions,
        m.success,
        m.spl
    );
}

/// A checkpoint's episode, drawn by its agent ([`avn::train::RunAgent::draw_episode`]).
struct Draw<'a> {
    ckpt: &'a std::path::Path,
    world: &'a World,
    scene: Arc<Scene>,
    episode: &'a EpisodeSpec,
    sounds: SoundSet,
    seed: u64,
    png: &'a std::path::Path,
}

impl ForAgent for Draw<'_> {
    type Output = avn::train::Result<DrawnEpisode>;

    fn run<A: RunAgent>(self) -> Self::Output {
        let (cfg, _, model) = load_checkpoint_model::<A>(self.ckpt)?;
        A::draw_episode(
            &cfg,
            self.world,
            model,
            self.scene,
            self.episode,
            self.sounds,
            self.seed,
            self.png,
        )
    }
}
