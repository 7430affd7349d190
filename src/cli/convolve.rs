//! `avn convolve`: a source sound through a room impulse response.

use std::path::PathBuf;

use anyhow::Context;
use avn_acoustics::{ChannelRule, Convolver, read_wav, resample, write_wav};
use avn_core::AudioBuffer;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The source sound, a mono WAV file; resampled to the RIR's rate if they differ.
    source: PathBuf,
    /// The impulse response, a WAV file with one channel per ear (or any number of channels).
    rir: PathBuf,
    /// Where to write the result (32-bit float WAV, one channel per RIR channel).
    #[arg(short, long, value_name = "OUT.wav")]
    output: PathBuf,
    /// Keep only the first N samples of the full convolution (zero-padded if it is shorter).
    /// With N equal to the source length this is what SoundSpaces computes per step.
    #[arg(long, value_name = "N")]
    first_samples: Option<usize>,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.first_samples != Some(0),
        "--first-samples must be at least 1"
    );
    let rir = read_wav(&args.rir, ChannelRule::Any)?;
    let mut source = read_wav(&args.source, ChannelRule::Mono)?;
    if source.sample_rate() != rir.sample_rate() {
        eprintln!(
            "note: resampling the source from {} to the RIR's {}",
            source.sample_rate(),
            rir.sample_rate()
        );
        source = resample(&source, rir.sample_rate())?;
    }
    let x = source.channel(0);
    let full_len = x.len() + rir.n_frames() - 1;
    if let Some(n) = args.first_samples {
        anyhow::ensure!(
            n <= full_len,
            "--first-samples {n}: the full convolution of these files has {full_len} samples"
        );
    }
    let mut conv = Convolver::default();
    let channels: Vec<Vec<f32>> = match args.first_samples {
        Some(n) if n == x.len() => {
            let plan = conv.first_n_plan(n, rir.n_frames())?;
            let spectrum = plan.rir_spectrum(rir.channels());
            let mut out = vec![vec![0.0; n]; rir.n_channels()];
            plan.process(
                x,
                &spectrum,
                &mut out,
                &mut plan.make_source_spectrum(),
                &mut plan.make_scratch(),
            );
            out
        }
        first => rir
            .channels()
            .iter()
            .map(|h| {
                let mut y = conv.full(x, h);
                if let Some(n) = first {
                    y.resize(n, 0.0);
                }
                y
            })
            .collect(),
    };
    // The inputs are bounded (avn_core::limits::MAX_SAMPLE_MAGNITUDE), so this holds; checked
    // anyway, so that a NaN file is never written with a message of success.
    for (c, ch) in channels.iter().enumerate() {
        if let Some(k) = ch.iter().position(|v| !v.is_finite()) {
            anyhow::bail!(
                "the convolution of {} with {} is not finite at sample {k} of channel {c}; \
                 nothing was written",
                args.source.display(),
                args.rir.display()
            );
        }
    }
    let out = AudioBuffer::new(rir.sample_rate(), channels)?;
    write_wav(&args.output, &out).with_context(|| "writing the convolved audio")?;
    eprintln!(
        "wrote {}: {} channel(s) × {} samples at {}, peak {:.4}",
        args.output.display(),
        out.n_channels(),
        out.n_frames(),
        out.sample_rate(),
        out.peak()
    );
    Ok(())
}
