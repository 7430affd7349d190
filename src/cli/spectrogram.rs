//! `avn spectrogram`: the SoundSpaces spectrogram of a WAV file.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use avn_acoustics::{ChannelRule, PadMode, SpectrogramConfig, StftConfig, read_wav, resample};
use avn_core::SampleRate;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// A mono or stereo WAV file (8/16/24/32-bit integer or 32-bit float).
    wav: PathBuf,
    /// STFT edge padding: `reflect` (SoundSpaces 2020, librosa < 0.10) or `constant` (zeros,
    /// librosa ≥ 0.10).
    #[arg(long, value_enum, default_value = "reflect")]
    pad: Pad,
    /// Resample to this rate (Hz) first if the file's rate differs.
    #[arg(long, value_name = "HZ")]
    sample_rate: Option<u32>,
    /// Print `{"shape":[c,f,t],"data":[[[..]]]}` instead of a summary.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Pad {
    Reflect,
    Constant,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let mut audio = read_wav(&args.wav, ChannelRule::MonoOrStereo)?;
    if let Some(hz) = args.sample_rate {
        let hz = super::checked_sample_rate(hz)?;
        if audio.sample_rate() != SampleRate(hz) {
            audio = resample(&audio, SampleRate(hz))
                .with_context(|| format!("resampling {}", args.wav.display()))?;
        }
    }
    let pad_mode = match args.pad {
        Pad::Reflect => PadMode::Reflect,
        Pad::Constant => PadMode::Constant,
    };
    let config = SpectrogramConfig {
        stft: StftConfig {
            pad_mode,
            ..StftConfig::default()
        },
        ..SpectrogramConfig::default()
    };
    let plan = config
        .build(audio.n_frames())
        .with_context(|| format!("{}: {} samples", args.wav.display(), audio.n_frames()))?;
    let spec = plan.process(audio.channels());
    let [nc, nf, nt] = spec.shape();
    let mut out = std::io::stdout().lock();
    if args.json {
        // Serialised as f32 (shortest round-trip form), keys in the documented order.
        #[derive(serde::Serialize)]
        struct Json<'a> {
            shape: [usize; 3],
            data: Vec<Vec<&'a [f32]>>,
        }
        let data = (0..nc)
            .map(|c| spec.channel(c).chunks_exact(nt).collect())
            .collect();
        serde_json::to_writer(
            &mut out,
            &Json {
                shape: [nc, nf, nt],
                data,
            },
        )?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "{}: {} channel(s), {} samples at {} ({:.3} s)",
            args.wav.display(),
            audio.n_channels(),
            audio.n_frames(),
            audio.sample_rate(),
            audio.duration_s()
        )?;
        writeln!(
            out,
            "spectrogram [channel, freq, time] = [{nc}, {nf}, {nt}], pad {:?}",
            args.pad
        )?;
        for c in 0..nc {
            let v = spec.channel(c);
            let (min, max) = v
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let mean = v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
            writeln!(
                out,
                "  channel {c}: min {min:.4}  mean {mean:.4}  max {max:.4}"
            )?;
        }
    }
    Ok(())
}
