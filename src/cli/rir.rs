//! `avn rir`: render a room impulse response from a floor plan or a box.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use avn_acoustics::{ReceiverModel, RirConfig, write_wav};
use avn_core::{FloorPlan, SampleRate, Vec3};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// A floor plan (JSON, the `avn_core::FloorPlan` schema).
    #[arg(
        long,
        value_name = "PLAN.json",
        conflicts_with = "box_size",
        required_unless_present = "box_size"
    )]
    plan: Option<PathBuf>,
    /// A single box room `LxWxH` in metres, corner at the origin, z up.
    #[arg(long = "box", value_name = "LxWxH")]
    box_size: Option<String>,
    /// Frequency-flat energy absorption of every surface of the `--box` room, in [0, 1).
    #[arg(long, value_name = "A", requires = "box_size")]
    absorption: Option<f64>,
    /// Source position `x,y,z` in metres (default for `--box`: near one corner).
    #[arg(long, value_name = "x,y,z")]
    source: Option<String>,
    /// Receiver position `x,y,z` in metres (default for `--box`: near the opposite corner).
    #[arg(long, value_name = "x,y,z")]
    receiver: Option<String>,
    /// Receiver heading in degrees, clockwise from +y.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    heading: f64,
    /// One omnidirectional channel or two ears.
    #[arg(long, value_enum, default_value = "binaural")]
    receiver_model: Model,
    /// Image-source order in the receiver's room.
    #[arg(long, default_value_t = 6)]
    order: u32,
    /// Image sources only (no diffuse tail), e.g. to compare with pyroomacoustics.
    #[arg(long)]
    no_tail: bool,
    /// Output sample rate in Hz.
    #[arg(long, default_value_t = 16_000)]
    sample_rate: u32,
    /// Seed of the diffuse tail.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write a 32-bit float WAV file.
    #[arg(short, long, value_name = "OUT.wav", required_unless_present = "json")]
    output: Option<PathBuf>,
    /// Print `{"sample_rate": HZ, "channels": [[...], ...]}`.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Model {
    Omni,
    Binaural,
}

fn parse_triple(what: &str, text: &str, sep: char) -> anyhow::Result<Vec3> {
    let v: Vec<f64> = text
        .split(sep)
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("{what} {text:?}: expected three numbers separated by '{sep}'"))?;
    anyhow::ensure!(
        v.len() == 3,
        "{what} {text:?}: expected three numbers, got {}",
        v.len()
    );
    Ok(Vec3::new(v[0], v[1], v[2]))
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let (plan, default_src, default_rcv) = if let Some(path) = &args.plan {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let plan = FloorPlan::from_json(&text).with_context(|| format!("{}", path.display()))?;
        (plan, None, None)
    } else {
        let text = args
            .box_size
            .as_deref()
            .context("--plan or --box is required")?;
        let size = parse_triple("--box", text, 'x')?;
        let absorption = args.absorption.context("--box needs --absorption A")?;
        let plan = FloorPlan::shoebox(size, absorption)?;
        let z = (size.z / 2.0).min(1.5);
        (
            plan,
            Some(Vec3::new(0.25 * size.x, 0.3 * size.y, z)),
            Some(Vec3::new(0.7 * size.x, 0.65 * size.y, z)),
        )
    };
    let source = match &args.source {
        Some(s) => parse_triple("--source", s, ',')?,
        None => default_src.context("--source x,y,z is required with --plan")?,
    };
    let receiver = match &args.receiver {
        Some(s) => parse_triple("--receiver", s, ',')?,
        None => default_rcv.context("--receiver x,y,z is required with --plan")?,
    };
    let config = RirConfig {
        sample_rate: SampleRate(super::checked_sample_rate(args.sample_rate)?),
        max_order: args.order,
        tail: !args.no_tail,
        receiver: match args.receiver_model {
            Model::Omni => ReceiverModel::Omni,
            Model::Binaural => ReceiverModel::Binaural,
        },
        seed: args.seed,
        ..RirConfig::default()
    };
    let rir = config
        .build()?
        .render(&plan, source, receiver, args.heading)?;
    // A source farther than the response is long (a 10 km box) gives silence: say so rather
    // than write a file of zeros with a message of success.
    if rir.channels().iter().all(|c| c.iter().all(|&v| v == 0.0)) {
        let d = (source - receiver).norm();
        anyhow::bail!(
            "the impulse response is silent: the source is {d:.1} m from the receiver, and its \
             sound arrives after {:.2} s, beyond the response's {:.2} s; move them closer \
             (nothing was written)",
            d / config.speed_of_sound,
            rir.duration_s()
        );
    }
    if let Some(out) = &args.output {
        write_wav(out, &rir)?;
        eprintln!(
            "wrote {}: {} channel(s) × {} samples ({:.3} s) at {}",
            out.display(),
            rir.n_channels(),
            rir.n_frames(),
            rir.duration_s(),
            rir.sample_rate()
        );
    }
    if args.json {
        #[derive(serde::Serialize)]
        struct Json<'a> {
            sample_rate: u32,
            channels: &'a [Vec<f32>],
        }
        let mut out = std::io::stdout().lock();
        serde_json::to_writer(
            &mut out,
            &Json {
                sample_rate: args.sample_rate,
                channels: rir.channels(),
            },
        )?;
        writeln!(out)?;
    }
    Ok(())
}
