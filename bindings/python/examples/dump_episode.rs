//! The reference for the Python parity test (`tests/test_parity.py`): one episode run straight
//! through `avn-env`'s own types, not through the bindings' code, printed as JSON with every
//! float as its IEEE-754 bits (so the comparison is exact).
//!
//! ```text
//! cargo run --release --example dump_episode -- KIND SEED SCENES SOUNDS DEPTH_SIZE MAX_STEPS \
//!     EPISODE_JSON ACTIONS
//! ```
//! `KIND` is `audio-goal` or `waypoint`; `ACTIONS` a comma-separated list of action indices.
//! The environment is made as a user of the Rust crates would make it: the compact preset, the
//! default renderer, a depth camera, the episode's scene out of its scene set. The seeds
//! follow the bindings' documented recipe (each home's simulator seeded with
//! `derive_named(seed, "env-<scene id>")`, the waypoint planner with `seed`).

use std::sync::Arc;

use avn_acoustics::RirConfig;
use avn_core::seed::derive_named;
use avn_env::mapping::MapConfig;
use avn_env::sensors::{DepthConfig, RenderedRirs};
use avn_env::waypoint::{WaypointConfig, WaypointEnv};
use avn_env::{
    Action, AudioGoalConfig, AudioGoalEnv, Environment, EpisodeMetrics, EpisodeSpec, Preset,
    SceneSet, Step,
};

type Error = Box<dyn std::error::Error>;

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// One observation's fields, named as the Python environment names them.
fn fields_json(fields: &[(&str, Vec<u32>)]) -> serde_json::Value {
    serde_json::Value::Object(
        fields
            .iter()
            .map(|(k, v)| ((*k).to_owned(), serde_json::json!(v)))
            .collect(),
    )
}

fn step_json<O>(step: &Step<O>, obs: serde_json::Value) -> serde_json::Value {
    let metrics = step.metrics.as_ref().map(|m: &EpisodeMetrics| {
        serde_json::json!({
            "success": m.success.to_bits(), "spl": m.spl.to_bits(),
            "soft_spl": m.soft_spl.to_bits(), "sna": m.sna.to_bits(),
            "distance_to_goal": m.distance_to_goal.to_bits(), "num_actions": m.num_actions,
        })
    });
    serde_json::json!({
        "obs": obs, "reward": step.reward.to_bits(), "terminated": step.terminated,
        "truncated": step.truncated, "metrics": metrics,
    })
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [
        kind,
        seed,
        scenes,
        sounds,
        depth_size,
        max_steps,
        episode,
        actions,
    ] = args.as_slice()
    else {
        return Err(
            "usage: dump_episode KIND SEED SCENES SOUNDS DEPTH_SIZE MAX_STEPS EPISODE_JSON ACTIONS"
                .into(),
        );
    };
    let seed: u64 = seed.parse()?;
    let depth_size: usize = depth_size.parse()?;
    let episode: EpisodeSpec = serde_json::from_str(episode)?;
    let actions: Vec<usize> = actions
        .split(',')
        .filter(|s| !s.is_empty())
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let preset = Preset::Compact;
    let rate = preset.params().sample_rate;
    let scene = scenes
        .parse::<SceneSet>()?
        .scenes(preset)?
        .into_iter()
        .find(|s| s.id() == episode.scene_id)
        .ok_or("the episode's scene is not in the set")?;
    let scene_seed = derive_named(seed, &format!("env-{}", scene.id()));
    let sounds = avn_env::sound_set_by_name(sounds, rate)?;
    let rirs = Arc::new(RenderedRirs::new(RirConfig {
        sample_rate: rate,
        ..RirConfig::default()
    })?);
    let camera = DepthConfig {
        size: depth_size,
        ..DepthConfig::default()
    };
    let task = AudioGoalConfig {
        max_steps: max_steps.parse()?,
        distance_reward_scale: if kind == "waypoint" { 0.25 } else { 1.0 },
        ..AudioGoalConfig::default()
    };
    let inner = AudioGoalEnv::new(Arc::new(scene), sounds, rirs, task, 64 << 20, scene_seed)?
        .with_depth(camera.build()?);
    let mut out = Vec::new();
    match kind.as_str() {
        "audio-goal" => {
            let mut env = inner;
            let obs = |o: &avn_env::Observation| {
                fields_json(&[
                    ("spectrogram", bits(o.spectrogram.as_slice())),
                    ("depth", bits(o.depth.as_deref().unwrap_or(&[]))),
                    ("pointgoal", bits(&o.pointgoal)),
                ])
            };
            let first = env.reset(&episode)?;
            out.push(serde_json::json!({ "obs": obs(&first) }));
            for a in actions {
                let step = env.step(&Action::from_index(a)?)?;
                out.push(step_json(&step, obs(&step.observation)));
            }
        }
        "waypoint" => {
            let grid = preset.params().grid_m;
            let config = WaypointConfig {
                maps: MapConfig {
                    grid_m: grid,
                    cell_m: grid / 5.0,
                    ..MapConfig::cpu()
                },
                max_primitive_steps: 10,
                camera,
                seed,
            };
            let mut env = WaypointEnv::new(inner, config)?;
            let obs = |o: &avn_env::waypoint::WaypointObservation| {
                fields_json(&[
                    ("spectrogram", bits(o.spectrogram.as_slice())),
                    ("geometric_map", bits(&o.geometric)),
                    ("acoustic_map", bits(&o.acoustic)),
                    ("action_mask", bits(&o.action_mask)),
                ])
            };
            let first = env.reset(&episode)?;
            out.push(serde_json::json!({ "obs": obs(&first) }));
            for a in actions {
                let step = env.step(&a)?;
                out.push(step_json(&step, obs(&step.observation)));
            }
        }
        other => return Err(format!("unknown kind {other:?}").into()),
    }
    println!("{}", serde_json::Value::Array(out));
    Ok(())
}
