//! Synthesises one second of a telephone ring heard from the listener's left, writes it as a
//! stereo WAV and prints its SoundSpaces spectrogram.
//!
//! `cargo run --release --example spectrogram -- [OUT.wav] [--sample-rate HZ]`
//! (defaults: `target/ring.wav`, 16 000 Hz). The repository's `assets/ring_16k.wav` was written
//! by this example with its defaults.

use anyhow::Context;
use avn::prelude::*;

fn main() -> anyhow::Result<()> {
    let mut out = std::path::PathBuf::from("target/ring.wav");
    let mut rate = 16_000_u32;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--sample-rate" => {
                rate = args
                    .next()
                    .context("--sample-rate needs a value")?
                    .parse()?
            }
            "--steps" => {
                args.next(); // accepted for CI smoke runs; this example has no steps
            }
            path => out = path.into(),
        }
    }
    let sr = rate as usize;
    // A North-American ring: 440 Hz + 480 Hz, 0.4 s on, 0.2 s off, 0.4 s on.
    let ring: Vec<f32> = (0..sr)
        .map(|i| {
            let t = i as f32 / rate as f32;
            let on = t < 0.4 || (0.6..1.0).contains(&t);
            let tone = (2.0 * std::f32::consts::PI * 440.0 * t).sin()
                + (2.0 * std::f32::consts::PI * 480.0 * t).sin();
            if on { 0.4 * tone } else { 0.0 }
        })
        .collect();
    // The source is to the left: the right ear hears it 0.6 ms later and at half the level.
    let delay = (0.0006 * rate as f32).round() as usize;
    let right: Vec<f32> = (0..sr)
        .map(|i| {
            if i >= delay {
                0.5 * ring[i - delay]
            } else {
                0.0
            }
        })
        .collect();
    let audio = AudioBuffer::new(SampleRate(rate), vec![ring, right])?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    write_wav(&out, &audio)?;

    let plan = SpectrogramConfig::default().build(sr)?;
    let spec = plan.process(audio.channels());
    let [c, f, t] = spec.shape();
    let energy = |ch: usize| spec.channel(ch).iter().sum::<f32>();
    eprintln!("wrote {}", out.display());
    eprintln!("spectrogram [channel, freq, time] = [{c}, {f}, {t}]");
    eprintln!(
        "left ear sum {:.2} > right ear sum {:.2}: the source is on the left",
        energy(0),
        energy(1)
    );
    Ok(())
}
