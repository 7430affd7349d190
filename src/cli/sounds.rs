//! `avn sounds`: the procedural sound catalog.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use avn::plot::{ImagePanel, image_grid};
use avn_acoustics::sources::{Catalog, Loudness, loudness};
use avn_acoustics::{StftConfig, write_wav};
use avn_core::{AudioBuffer, SampleRate};

#[derive(Debug, clap::Subcommand)]
pub(crate) enum Command {
    /// List every sound with its family, split and loudness (active-segment RMS in dBFS, the
    /// fraction of its second that is active, peak), measured at `--sample-rate`.
    List {
        /// Print an array of `{"name", "family", "split", "active_rms_dbfs", "rms_dbfs",
        /// "active_fraction", "peak"}` objects.
        #[arg(long)]
        json: bool,
        /// Sample rate in Hz the sounds are rendered and measured at.
        #[arg(long, default_value_t = 16_000)]
        sample_rate: u32,
    },
    /// Write every sound as a 32-bit float mono WAV file, `DIR/{name}.wav`.
    Export {
        /// Output folder (created if missing).
        dir: PathBuf,
        /// Sample rate in Hz.
        #[arg(long, default_value_t = 16_000)]
        sample_rate: u32,
    },
    /// Draw the spectrogram of one sound per family into a PNG.
    Plot {
        /// The PNG to write.
        out: PathBuf,
        /// Sample rate in Hz.
        #[arg(long, default_value_t = 16_000)]
        sample_rate: u32,
    },
}

pub(crate) fn run(cmd: &Command) -> anyhow::Result<()> {
    let cat = Catalog;
    match cmd {
        Command::List { json, sample_rate } => {
            let rate = SampleRate(super::checked_sample_rate(*sample_rate)?);
            let mut out = std::io::stdout().lock();
            #[derive(serde::Serialize)]
            struct Row<'a> {
                name: &'a str,
                family: &'a str,
                split: &'a str,
                #[serde(flatten)]
                loudness: Loudness,
            }
            let rows = cat
                .entries()
                .map(|e| {
                    Ok(Row {
                        name: e.name,
                        family: e.family,
                        split: e.split.as_str(),
                        loudness: loudness(&cat.render(e.name, rate)?, rate.0),
                    })
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            if *json {
                serde_json::to_writer(&mut out, &rows)?;
                writeln!(out)?;
            } else {
                writeln!(
                    out,
                    "{:<22} {:<12} {:<5} {:>15} {:>7} {:>6}",
                    "name", "family", "split", "active RMS dBFS", "active", "peak"
                )?;
                for r in &rows {
                    writeln!(
                        out,
                        "{:<22} {:<12} {:<5} {:>15.2} {:>7.2} {:>6.3}",
                        r.name,
                        r.family,
                        r.split,
                        r.loudness.active_rms_dbfs,
                        r.loudness.active_fraction,
                        r.loudness.peak
                    )?;
                }
            }
        }
        Command::Export { dir, sample_rate } => {
            super::checked_sample_rate(*sample_rate)?;
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            let rate = SampleRate(*sample_rate);
            let mut n = 0;
            for e in cat.entries() {
                let audio = AudioBuffer::mono(rate, cat.render(e.name, rate)?)?;
                write_wav(dir.join(format!("{}.wav", e.name)), &audio)?;
                n += 1;
            }
            eprintln!("wrote {n} sounds at {rate} to {}", dir.display());
        }
        Command::Plot { out, sample_rate } => {
            super::checked_sample_rate(*sample_rate)?;
            let rate = SampleRate(*sample_rate);
            let stft = StftConfig {
                n_fft: 512,
                hop_len: 128,
                win_len: 512,
                ..StftConfig::default()
            }
            .build()?;
            let mut panels = Vec::new();
            for family in cat.families() {
                let entry = cat
                    .entries()
                    .find(|e| e.family == family)
                    .context("every family has a sound")?;
                let x = cat.render(entry.name, rate)?;
                let db: Vec<f32> = stft
                    .magnitude(&x)
                    .iter()
                    .map(|m| 20.0 * (m + 1e-4).log10())
                    .collect();
                panels.push(ImagePanel {
                    title: format!("{family}: {} ({})", entry.name, entry.split.as_str()),
                    values: db,
                    n_rows: stft.n_bins(),
                    n_cols: stft.n_frames(x.len()),
                });
            }
            let title = format!(
                "One sound per family: |STFT| in dB, 0–{} Hz up, 0–1 s across",
                rate.0 / 2
            );
            image_grid(out, &title, &panels, 6)?;
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}
