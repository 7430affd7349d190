//! `avn listen`: what the agent hears at a pose of a generated home, as a binaural WAV, for
//! checking the renderer by ear (with headphones: left ear in the left channel).

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use avn::train::{RunConfig, World};
use avn_acoustics::sources::Catalog;
use avn_core::{AudioBuffer, Vec3};
use avn_env::sensors::{AudioSensor, Listening};
use avn_env::{Heading, NodeHandle, Preset, Scene};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The scene's seed (test scenes: 20000..20020).
    #[arg(long, default_value_t = 20_000)]
    scene: u64,
    /// World preset: `mp3d-like`, `replica-like` or `compact`.
    #[arg(long, default_value = "mp3d-like")]
    preset: String,
    /// Where the source stands, `x,y` in metres (the graph node whose cell holds it; see
    /// `avn scenes draw`). Default: the node farthest from the listener's in hops.
    #[arg(long, value_name = "x,y")]
    source: Option<String>,
    /// Where the listener stands, `x,y` in metres. Default: the scene's first node.
    #[arg(long, value_name = "x,y")]
    receiver: Option<String>,
    /// Which way the listener faces, degrees clockwise from +y: 0, 90, 180 or 270.
    #[arg(long, default_value_t = 0)]
    heading: u32,
    /// The source's sound, a name of the catalog (`avn sounds list`).
    #[arg(long, default_value = "telephone")]
    sound: String,
    /// Seconds written: the agent hears one second per step; standing still it hears the same
    /// second again, so the file repeats it.
    #[arg(long, default_value_t = 3)]
    seconds: usize,
    /// The binaural WAV to write (32-bit float, left ear first).
    #[arg(short, long, value_name = "OUT.wav")]
    output: PathBuf,
}

/// The node whose cell holds `x,y` (metres).
fn node_at(scene: &Scene, what: &str, text: &str) -> anyhow::Result<NodeHandle> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--{what} {text:?}: expected x,y in metres"))?;
    anyhow::ensure!(v.len() == 2, "--{what} {text:?}: expected two numbers, x,y");
    scene
        .graph()
        .node_at(Vec3::new(v[0], v[1], 0.0))
        .with_context(|| {
            format!(
                "--{what} {text:?}: no navigable node there in scene {} (see `avn scenes draw`)",
                scene.id()
            )
        })
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=60).contains(&args.seconds),
        "--seconds {}: between 1 and 60",
        args.seconds
    );
    let heading = Heading::ALL
        .into_iter()
        .find(|h| h.degrees() as u32 == args.heading)
        .with_context(|| format!("--heading {}: use 0, 90, 180 or 270", args.heading))?;
    let preset: Preset = args.preset.parse()?;
    let mut cfg = RunConfig::default();
    cfg.world.preset = preset;
    let world = World::new(&cfg)?;
    let scene = Arc::new(Scene::generate(args.scene, preset)?);
    let g = scene.graph();
    let receiver = match &args.receiver {
        Some(t) => node_at(&scene, "receiver", t)?,
        None => g.handles().next().context("the scene has no node")?,
    };
    let source = match &args.source {
        Some(t) => node_at(&scene, "source", t)?,
        None => {
            let hops = g.hops_from(receiver);
            g.handles()
                .filter(|n| hops[n.index()] != u32::MAX)
                .max_by_key(|n| hops[n.index()])
                .context("the scene has no node")?
        }
    };
    let rate = preset.params().sample_rate;
    let sounds = Catalog
        .sound_set(&[args.sound.as_str()], rate)
        .with_context(|| format!("--sound {:?} (`avn sounds list` names them)", args.sound))?;
    let signal = sounds.get(&args.sound)?;
    let mut sensor = AudioSensor::new(Arc::clone(&world.rirs), 16 << 20)?;
    let at = Listening::new(source, receiver, heading);
    let spec = sensor.observe(&scene, at, signal)?;
    let [left, right] = sensor.last_waveform().clone();
    let repeat = |ch: &[f32]| ch.repeat(args.seconds);
    let audio = AudioBuffer::new(rate, vec![repeat(&left), repeat(&right)])?;
    avn_acoustics::write_wav(&args.output, &audio)?;
    let db = |ch: &[f32]| {
        let ms = ch.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>() / ch.len().max(1) as f64;
        10.0 * ms.max(1e-20).log10()
    };
    let (s, r) = (g.node(source).position, g.node(receiver).position);
    eprintln!(
        "wrote {}: {} at ({:.1}, {:.1}) heard at ({:.1}, {:.1}) facing {}°, {} hops away; \
         RMS left {:.1} dBFS, right {:.1} dBFS; spectrogram mean {:.3}",
        args.output.display(),
        args.sound,
        s.x,
        s.y,
        r.x,
        r.y,
        args.heading,
        g.hops_from(receiver)[source.index()],
        db(&left),
        db(&right),
        spec.as_slice().iter().sum::<f32>() / spec.as_slice().len() as f32
    );
    Ok(())
}
