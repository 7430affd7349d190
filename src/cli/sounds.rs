//! `avn sounds`: the procedural sound catalog.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use avn::plot::{ImagePanel, image_grid};
use avn_acoustics::sources::Catalog;
use avn_acoustics::{StftConfig, write_wav};
use avn_core::{AudioBuffer, SampleRate};

#[derive(Debug, clap::Subcommand)]
pub(crate) enum Command {
    /// List every sound with its family and split.
    List {
        /// Print an array of `{"name", "family", "split"}` objects.
        #[arg(long)]
        json: bool,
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
        Command::List { json } => {
            let mut out = std::io::stdout().lock();
            if *json {
                #[derive(serde::Serialize)]
                struct Row<'a> {
                    name: &'a str,
                    family: &'a str,
                    split: &'a str,
                }
                let rows: Vec<Row<'_>> = cat
                    .entries()
                    .map(|e| Row {
                        name: e.name,
                        family: e.family,
                        split: e.split.as_str(),
                    })
                    .collect();
                serde_json::to_writer(&mut out, &rows)?;
                writeln!(out)?;
            } else {
                writeln!(out, "{:<22} {:<12} split", "name", "family")?;
                for e in cat.entries() {
                    writeln!(out, "{:<22} {:<12} {}", e.name, e.family, e.split.as_str())?;
                }
            }
        }
        Command::Export { dir, sample_rate } => {
            anyhow::ensure!(*sample_rate > 0, "--sample-rate must be positive");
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
            anyhow::ensure!(*sample_rate > 0, "--sample-rate must be positive");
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
