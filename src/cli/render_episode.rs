//! `avn render-episode`: run one episode and draw it from above, and/or write its video with
//! the binaural audio the agent heard ([`avn::video`]).

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use avn::train::{EpisodeTrace, RunConfig, World};
use avn_acoustics::SoundSet;
use avn_env::agents::run_episode;
use avn_env::listening::run_listening_episode;
use avn_env::{AudioGoalConfig, EpisodeSampling, EpisodeSpec, Preset, Scene};

use super::baseline::Baseline;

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
    #[arg(long, value_enum, default_value_t = Baseline::Oracle)]
    agent: Baseline,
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
    /// The PNG to write: the home from above, the path, the source (and AV-WaN's waypoints
    /// and map).
    #[arg(short, long, value_name = "OUT.png", required_unless_present = "video")]
    output: Option<PathBuf>,
    /// Also (or instead) the episode's video: a frame per step (map and path, what the agent
    /// saw, the spectrogram it heard, its action) with the binaural audio it heard as the sound
    /// track. `.mp4`/`.mkv`/`.mov`/`.webm` need ffmpeg on PATH; `.gif` writes an animated GIF
    /// and a `.wav` beside it without ffmpeg.
    #[arg(long, value_name = "OUT.mp4|OUT.gif")]
    video: Option<PathBuf>,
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
    let (agent, world, trace) = match trained {
        Some((ckpt, cfg, own)) => {
            let world = data.unwrap_or(own);
            let trace = avn::train::trace_checkpoint_episode(
                ckpt,
                &world,
                Arc::clone(&scene),
                &ep,
                sounds.clone(),
                args.seed,
                Default::default(),
            )?;
            (cfg.model.agent.to_string(), world, trace)
        }
        None => {
            let world = match data {
                Some(world) => world,
                None => {
                    let mut c = RunConfig::default();
                    c.world.preset = scene.preset();
                    World::new(&c)?
                }
            };
            let trace = walk(args, &world, &scene, &ep, &sounds)?;
            (args.agent.name().to_owned(), world, trace)
        }
    };
    if let Some(png) = &args.output {
        avn::train::draw_trace(png, &scene, &trace)?;
        eprintln!("wrote {}", png.display());
    }
    if let Some(video) = &args.video {
        let v = avn::video::write_episode_video(video, &world, &scene, &sounds, &trace)?;
        let beside = v
            .audio
            .map(|a| format!(" and its sound track {}", a.display()))
            .unwrap_or_default();
        eprintln!(
            "wrote {}{beside}: {} frames, {:.0} s",
            v.path.display(),
            v.frames,
            v.seconds
        );
    }
    report(&agent, &scene, &trace);
    Ok(())
}

/// The episode of an agent without a network, recorded by its walk.
fn walk(
    args: &Args,
    world: &World,
    scene: &Arc<Scene>,
    ep: &EpisodeSpec,
    sounds: &SoundSet,
) -> anyhow::Result<EpisodeTrace> {
    let cfg = AudioGoalConfig::default();
    let mut agent = args.agent.agent(args.seed);
    // An agent that listens runs through the environment (its sensors render the audio); the
    // others run on the task alone.
    let (trajectory, metrics) = if !agent.listens() {
        let task = run_episode(scene, ep, agent.as_mut(), cfg)?;
        (task.trajectory().to_vec(), task.metrics())
    } else {
        let mut env =
            avn::train::primitive_env(world, Arc::clone(scene), sounds.clone(), cfg, args.seed)?;
        let metrics = run_listening_episode(&mut env, ep, agent.as_mut())?;
        let task = env.task().context("the episode ran")?;
        (task.trajectory().to_vec(), metrics)
    };
    Ok(EpisodeTrace::from_walk(ep, &trajectory, metrics))
}

/// Prints how the episode went.
fn report(agent: &str, scene: &Scene, trace: &EpisodeTrace) {
    let g = scene.graph();
    let ep = &trace.episode;
    let goal = g.node(ep.goal).position;
    let m = &trace.metrics;
    let waypoints = trace
        .waypoints
        .map(|w| {
            format!(
                "; {} waypoints ({} reached, {} unreachable, {} stalled)",
                w.waypoints, w.reached, w.unreachable, w.stalled
            )
        })
        .unwrap_or_default();
    let start = g.node(ep.start).position;
    eprintln!(
        "{agent} from ({:.1}, {:.1}) to the {} at ({:.1}, {:.1}){waypoints}; {} actions, \
         success {}, SPL {:.3}",
        start.x, start.y, ep.sound, goal.x, goal.y, m.num_actions, m.success, m.spl
    );
}
