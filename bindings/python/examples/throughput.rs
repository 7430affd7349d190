//! The Rust side of the Python throughput comparison (`examples/python/throughput.py` runs
//! both): `N` AudioGoal environments made as the Python vector environment makes them, stepped
//! by `avn-env`'s `VecEnv` (the training loop's environment part: rayon over the environments,
//! autoreset) with uniformly drawn FORWARD/LEFT/RIGHT actions, no learning.
//!
//! ```text
//! cargo run --release --example throughput -- [N_ENVS] [STEPS] [SEED]
//! ```
//! Prints one JSON line: environments, steps per environment, seconds, environment steps/s.

use _native::options::{EnvOptions, TaskKind};
use _native::world::{Shared, episode_pool, multi_scene};
use avn_env::{Action, AudioGoalEnv, Preset, SceneSet, VecEnv};

type Error = Box<dyn std::error::Error>;

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(Ok(8), |s| s.parse())?;
    let steps: usize = args.get(1).map_or(Ok(1000), |s| s.parse())?;
    let seed: u64 = args.get(2).map_or(Ok(0), |s| s.parse())?;
    let options = EnvOptions {
        kind: TaskKind::AudioGoal,
        preset: Preset::Compact,
        scenes: SceneSet::Train,
        sounds: "train".into(),
        depth: true,
        depth_size: 64,
        extra_view: false,
        pointgoal: false,
        max_steps: 500,
        episodes_per_scene: 200,
        rir_cache_bytes: 256 << 20,
    };
    let shared = Shared::new(&options)?;
    let mut envs = Vec::with_capacity(n);
    let mut iters = Vec::with_capacity(n);
    for i in 0..n as u64 {
        envs.push(multi_scene::<AudioGoalEnv>(&options, &shared, seed + i)?);
        iters.push(episode_pool(&shared, options.episodes_per_scene, seed + i)?);
    }
    let mut vec = VecEnv::new(envs, iters)?;
    vec.reset()?;
    let mut rng = avn_core::seed::SplitMixRng::new(seed ^ 0x7468_726f);
    let mut draw = || {
        (0..n)
            .map(|_| Action::ALL[1 + rng.below(3)])
            .collect::<Vec<_>>()
    };
    let start = std::time::Instant::now();
    for _ in 0..steps {
        vec.step(&draw())?;
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{}",
        serde_json::json!({
            "side": "rust", "n_envs": n, "steps": steps, "seconds": secs,
            "env_steps_per_s": (n * steps) as f64 / secs,
        })
    );
    Ok(())
}
