//! `avn eval`: an agent on an episode set of the embedded world or of SoundSpaces data.

use std::io::Write;
use std::sync::Arc;

use anyhow::Context;
use avn::train::{CheckpointOverrides, RunConfig, SetKeys, World};
use avn_env::agents::evaluate;
use avn_env::listening::evaluate_listening;
use avn_env::metrics::MeanCi;

use super::baseline::Baseline;
use avn_env::{Aggregate, AudioGoalConfig, EpisodeSpec};

/// Episodes of an embedded evaluation when `--episodes` is not given.
const EMBEDDED_EPISODES: usize = 200;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// `random`, `oracle` (shortest path; knows the goal) or `direction-follower` (listens).
    #[arg(long, value_enum, required_unless_present = "checkpoint")]
    agent: Option<Baseline>,
    /// A trained agent's checkpoint (`RUN_DIR/best.avnckpt` or `ckpt-<update>.avnckpt`; the
    /// run's `config.toml` must sit beside it). Actions are sampled, as SoundSpaces evaluates.
    #[arg(long, conflicts_with = "agent")]
    checkpoint: Option<std::path::PathBuf>,
    /// Scene set of the embedded world: `train`, `val` or `test`.
    #[arg(long, default_value = "test")]
    scenes: String,
    /// Sounds of the embedded world: `heard` (telephone), `train`, `val`, `test` (the catalog
    /// splits) or `dir:PATH` (every WAV in a folder).
    #[arg(long, default_value = "test")]
    sounds: String,
    /// Real data instead: `soundspaces:ROOT`, SoundSpaces' `data/` folder (metadata,
    /// binaural_rirs, datasets, sounds). Its episodes name their scenes and sounds; agents are
    /// audio-only (no meshes, so no depth).
    #[arg(long, requires = "split", value_name = "soundspaces:ROOT")]
    data: Option<String>,
    /// The dataset under `--data`: `mp3d` or `replica`.
    #[arg(long, default_value = "mp3d", requires = "data")]
    dataset: String,
    /// The split under `--data`, e.g. `test_telephone` or `test_multiple_unheard`.
    #[arg(long, requires = "data")]
    split: Option<String>,
    /// Number of episodes: spread evenly over the embedded scenes (default 200), or the first
    /// ones of the split (default all).
    #[arg(long)]
    episodes: Option<usize>,
    /// Seed of the episodes and of the random agent.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// World preset: `mp3d-like`, `replica-like` or `compact` (with `--checkpoint`, the run's
    /// own preset is used; with `--data`, the dataset's).
    #[arg(long, default_value = "mp3d-like")]
    preset: String,
    /// Print one JSON object (means in [0, 1], distance in metres, with 95 % intervals).
    #[arg(long)]
    json: bool,
    /// With `--checkpoint`: how the policy picks actions, `sample` (draw from it) or `argmax`
    /// (its most likely action). Unset: the run's `eval.sample`, else as the agent was released
    /// (AV-NAV samples, AV-WaN takes the argmax). Comparing the two measures AV-WaN's argmax
    /// collapse (the stalled and repeated waypoint rates printed for waypoint agents).
    #[arg(long, value_enum, requires = "checkpoint")]
    actions: Option<Actions>,
    /// With `--checkpoint`: also write videos of the first `--video-episodes` episodes into
    /// this folder (`avn render-episode --video`'s frames and binaural sound track): MP4 when
    /// ffmpeg is on PATH, else an animated GIF with a WAV beside it.
    #[arg(long, requires = "checkpoint", value_name = "DIR")]
    videos: Option<std::path::PathBuf>,
    /// With `--checkpoint`: where the network runs (`cpu`, `wgpu`, `wgpu:cpu`, `cuda[:N]`;
    /// default the run's `model.device`). A checkpoint made on any device loads on any other.
    #[arg(long, requires = "checkpoint", value_name = "DEVICE")]
    device: Option<avn::train::DeviceChoice>,
    /// How many episodes `--videos` records (the first ones of the evaluation, in its order).
    #[arg(long, default_value_t = 4, requires = "videos")]
    video_episodes: usize,
}

/// How a trained policy picks its actions in `avn eval`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Actions {
    /// Draw each action from the policy's distribution.
    Sample,
    /// Take the policy's most likely action.
    Argmax,
}

/// Records the first `--video-episodes` episodes of the evaluation as videos in `dir`.
#[allow(clippy::too_many_arguments)]
fn videos(
    args: &Args,
    ckpt: &std::path::Path,
    dir: &std::path::Path,
    world: &World,
    set: &str,
    sounds: &str,
    n: usize,
    over: CheckpointOverrides,
) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let ext = avn::video::default_extension();
    if ext == "gif" {
        eprintln!("ffmpeg is not on PATH: writing animated GIFs with a WAV beside each");
    }
    let (picked, sound_set) =
        avn::train::first_eval_episodes(world, set, sounds, n, args.seed, args.video_episodes)?;
    for (i, (scene, ep)) in picked.into_iter().enumerate() {
        let trace = avn::train::trace_checkpoint_episode(
            ckpt,
            world,
            Arc::clone(&scene),
            &ep,
            sound_set.clone(),
            args.seed,
            over,
        )?;
        let out = dir.join(format!("episode-{i:03}-{}-{}.{ext}", ep.scene_id, ep.sound));
        let v = avn::video::write_episode_video(&out, world, &scene, &sound_set, &trace)?;
        eprintln!(
            "wrote {} ({} frames): success {}, SPL {:.3}",
            v.path.display(),
            v.frames,
            trace.metrics.success,
            trace.metrics.spl
        );
    }
    Ok(())
}

/// The world asked for by `--data` / `--dataset`, if any.
fn data_world(args: &Args) -> anyhow::Result<Option<World>> {
    match &args.data {
        Some(data) => Ok(Some(super::dataset::soundspaces_world(
            data,
            &args.dataset,
        )?)),
        None => Ok(None),
    }
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(args.episodes != Some(0), "--episodes must be at least 1");
    let data = data_world(args)?;
    let (set, sounds) = match (&data, &args.split) {
        (Some(_), Some(split)) => (split.as_str(), "episodes"),
        _ => (args.scenes.as_str(), args.sounds.as_str()),
    };
    let n = args.episodes.unwrap_or(if data.is_some() {
        usize::MAX
    } else {
        EMBEDDED_EPISODES
    });
    // The embedded world's sets are checked first, so that an error names the flag at fault.
    let embedded = match data {
        Some(_) => None,
        None => {
            let mut cfg = RunConfig::default();
            cfg.world.preset = args.preset.parse()?;
            let world = World::new(&cfg)?;
            world.check_set(SetKeys::FLAGS, set, sounds, n)?;
            Some(world)
        }
    };
    if let Some(ckpt) = &args.checkpoint {
        let over = CheckpointOverrides {
            sample: args.actions.map(|a| a == Actions::Sample),
            device: args.device,
        };
        let metrics =
            avn::train::evaluate_checkpoint(ckpt, data.as_ref(), set, sounds, n, args.seed, over)?;
        let world = match data {
            Some(w) => w,
            None => World::new(&avn::train::checkpoint_config(ckpt)?)?,
        };
        if let Some(dir) = &args.videos {
            videos(args, ckpt, dir, &world, set, sounds, n, over)?;
        }
        let name = ckpt.display().to_string();
        return report(
            args,
            &name,
            set,
            sounds,
            &world,
            &Aggregate::new(&metrics, args.seed),
        );
    }
    // Exactly one of the two is set.
    let world = data.or(embedded).context("no world to evaluate in")?;
    let baseline = args
        .agent
        .context("give --agent (an agent without learning) or --checkpoint")?;
    let (scenes, lists, sound_set) = avn::train::eval_episodes(&world, set, sounds, n, args.seed)?;
    let episodes: Vec<EpisodeSpec> = lists.into_iter().flatten().collect();
    let cfg = AudioGoalConfig::default();
    let mut agent = baseline.agent(args.seed);
    // An agent that listens runs through each scene's environment (its sensors render the
    // audio); the others run on the task alone.
    let metrics = if !agent.listens() {
        evaluate(&scenes, &episodes, agent.as_mut(), cfg)?
    } else {
        let mut all = Vec::new();
        for scene in scenes {
            let id = scene.id().to_owned();
            let mine: Vec<EpisodeSpec> = episodes
                .iter()
                .filter(|e| e.scene_id == id)
                .cloned()
                .collect();
            let mut env = avn::train::primitive_env(
                &world,
                Arc::new(scene),
                sound_set.clone(),
                cfg,
                args.seed,
            )?;
            all.extend(evaluate_listening(&mut env, &mine, agent.as_mut())?);
        }
        all
    };
    report(
        args,
        baseline.name(),
        set,
        sounds,
        &world,
        &Aggregate::new(&metrics, args.seed),
    )
}

/// Prints the metrics with their intervals, as a table or (`--json`) one object, and a note on
/// impulse-response files that could not be decoded (heard as silence).
fn report(
    args: &Args,
    agent: &str,
    set: &str,
    sounds: &str,
    world: &World,
    agg: &Aggregate,
) -> anyhow::Result<()> {
    let unreadable = world.rirs.unreadable();
    if let Some(first) = unreadable.first() {
        eprintln!(
            "note: {} impulse-response file(s) could not be decoded and were heard as silence, \
             as SoundSpaces does (first: {})",
            unreadable.len(),
            first.display()
        );
    }
    let data = args.data.as_deref().unwrap_or("embedded");
    let mut out = std::io::stdout().lock();
    if args.json {
        #[derive(serde::Serialize)]
        struct Json<'a> {
            agent: &'a str,
            data: &'a str,
            scenes: &'a str,
            sounds: &'a str,
            episodes: usize,
            success: f64,
            spl: f64,
            soft_spl: f64,
            sna: f64,
            distance_to_goal: f64,
            stopped: f64,
            goal_visited: f64,
            missed_goal: f64,
            mean_stop_hops: Option<f64>,
            stop_hops_histogram: &'a [usize],
            stalled_waypoints: Option<f64>,
            repeated_waypoints: Option<f64>,
            unreadable_rirs: usize,
            ci95: &'a Aggregate,
        }
        let j = Json {
            agent,
            data,
            scenes: set,
            sounds,
            episodes: agg.episodes,
            success: agg.success.mean,
            spl: agg.spl.mean,
            soft_spl: agg.soft_spl.mean,
            sna: agg.sna.mean,
            distance_to_goal: agg.distance_to_goal.mean,
            stopped: agg.stopped.mean,
            goal_visited: agg.goal_visited.mean,
            missed_goal: agg.missed_goal.mean,
            mean_stop_hops: agg.mean_stop_hops(),
            stop_hops_histogram: &agg.stop_hops,
            stalled_waypoints: agg.stalled_waypoints.map(|m| m.mean),
            repeated_waypoints: agg.repeated_waypoints.map(|m| m.mean),
            unreadable_rirs: unreadable.len(),
            ci95: agg,
        };
        serde_json::to_writer(&mut out, &j)?;
        writeln!(out)?;
    } else {
        let what = match &args.data {
            Some(d) => format!("split {set} of {d} ({})", args.dataset),
            None => format!("{set} scenes, {sounds} sounds"),
        };
        writeln!(
            out,
            "{agent} on {} episodes ({what}), mean [95 % bootstrap interval]",
            agg.episodes
        )?;
        print_table(&mut out, agg)?;
        print_ends(&mut out, agg)?;
    }
    Ok(())
}

/// How the episodes ended: the share ended by STOP, the goal passed over, and the histogram of
/// hops from the goal at STOP.
pub(crate) fn print_ends(out: &mut dyn Write, agg: &Aggregate) -> std::io::Result<()> {
    writeln!(
        out,
        "ended by STOP {:.3}, visited the goal {:.3}, visited it and failed {:.3}",
        agg.stopped.mean, agg.goal_visited.mean, agg.missed_goal.mean
    )?;
    let last = agg.stop_hops.len() - 1;
    let bins: Vec<String> = agg
        .stop_hops
        .iter()
        .enumerate()
        .map(|(h, c)| {
            if h == last {
                format!("{h}+: {c}")
            } else {
                format!("{h}: {c}")
            }
        })
        .collect();
    writeln!(out, "hops from the goal at STOP  {}", bins.join("  "))?;
    if let (Some(s), Some(r)) = (&agg.stalled_waypoints, &agg.repeated_waypoints) {
        writeln!(
            out,
            "waypoints that left the agent in place {:.3} [{:.3}, {:.3}], repeated the one \
             before {:.3} [{:.3}, {:.3}] (per decision, mean over episodes)",
            s.mean, s.lo, s.hi, r.mean, r.lo, r.hi
        )?;
    }
    if let (Some(o), Some(st)) = (&agg.outside_waypoints, &agg.stop_waypoints) {
        writeln!(
            out,
            "waypoints outside the mapped free space {:.3} [{:.3}, {:.3}], STOP {:.3} [{:.3}, \
             {:.3}] (per decision, mean over episodes)",
            o.mean, o.lo, o.hi, st.mean, st.lo, st.hi
        )?;
    }
    if let Some(a) = &agg.goal_angle_deg {
        writeln!(
            out,
            "angle between a waypoint and the straight line to the goal {:.1}° [{:.1}, {:.1}] \
             (0° towards it, 90° for a choice blind to it; mean over episodes)",
            a.mean, a.lo, a.hi
        )?;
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
