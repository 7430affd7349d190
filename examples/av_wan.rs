//! Trains AV-WaN with PPO on the embedded world, tests it, and draws one test episode: the
//! path, the waypoints it chose and the occupancy map it built. A short run by default.
//!
//! `cargo run --release --example av_wan -- [--afso] [--updates N] [--config CONFIG.toml]
//! [--out DIR]` (defaults: 10 updates of `configs/av_wan_cpu.toml` into
//! `target/av_wan_example`; `--afso` turns AFSO on and logs its loss; the picture is
//! `episode.png` in the run directory). For the full run use
//! `cargo run --release -- train --config configs/av_wan_cpu.toml`.

use std::sync::Arc;

use avn::env::{EpisodeSampling, Scene, SceneSet};
use avn::models::AvWan;
use avn::train::{
    World, draw_trace, load_checkpoint_model, tested_checkpoint, trace_policy_episode,
};

mod common;

fn main() -> anyhow::Result<()> {
    let (summary, cfg) = common::short_run("configs/av_wan_cpu.toml", "target/av_wan_example")?;
    let Some(ckpt) = tested_checkpoint(&summary.dir)? else {
        return Ok(());
    };
    let (_, world, model): (_, World, AvWan) = load_checkpoint_model(&ckpt)?;
    // The first test scene, one episode with the test sounds.
    let seed = SceneSet::Test.seeds().start;
    let scene = Arc::new(Scene::generate(seed, world.preset)?);
    let sounds =
        avn::env::sound_set_by_name(&cfg.eval.test_sounds, world.preset.params().sample_rate)?;
    let names: Vec<&str> = sounds.names().iter().map(String::as_str).collect();
    let ep = EpisodeSampling::default()
        .sample(&scene, 1, &names, 0)?
        .remove(0);
    let png = summary.dir.join("episode.png");
    let t = trace_policy_episode(&cfg, &world, model, scene.clone(), &ep, sounds, 0)?;
    draw_trace(&png, &scene, &t)?;
    let w = t.waypoints.unwrap_or_default();
    eprintln!(
        "drew {}: {} waypoints ({} reached, {} unreachable), {} actions, success {}",
        png.display(),
        w.waypoints,
        w.reached,
        w.unreachable,
        t.metrics.num_actions,
        t.metrics.success
    );
    Ok(())
}
