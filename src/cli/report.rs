//! `avn report`: run directories as one self-contained HTML page ([`avn::report`]).

use std::path::PathBuf;

use avn::report::{ReportOptions, write_report};

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Run directories (each with `config.toml`; `metrics.jsonl`, evaluations and checkpoints
    /// are shown when present). Several runs are also compared side by side.
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// The page to write.
    #[arg(short, long, value_name = "OUT.html")]
    output: PathBuf,
    /// Test episodes recorded per run with a checkpoint, each from above and as a video with
    /// its binaural sound (MP4 when ffmpeg is on PATH, else GIF and WAV); 0 for none.
    #[arg(long, default_value_t = 2)]
    episodes: usize,
    /// The arm the others are compared with (a run label without `-seed<S>`; default: the
    /// first run's).
    #[arg(long)]
    baseline: Option<String>,
    /// Seed of the recorded episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<()> {
    let opts = ReportOptions {
        episodes: args.episodes,
        baseline: args.baseline.clone(),
        seed: args.seed,
    };
    let r = write_report(&args.runs, &args.output, &opts)?;
    eprintln!(
        "wrote {}: {} runs, {} episodes recorded, {:.1} MB; open it in a browser (file://)",
        r.path.display(),
        r.runs,
        r.episodes,
        r.bytes as f64 / 1e6
    );
    Ok(())
}
