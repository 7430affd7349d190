//! Subcommands of the `avn` tool.

mod baseline;
mod bench;
mod compare;
mod convolve;
mod dataset;
mod eval;
mod experiment;
mod listen;
mod probe;
mod progress;
mod render_episode;
mod report;
mod rir;
mod scenes;
mod sounds;
mod spectrogram;
mod train;
mod weights;

use clap::{Parser, Subcommand};

use avn::core::limits::MAX_SAMPLE_RATE_HZ;

/// `hz` when it is a usable sample rate (1 Hz to [`MAX_SAMPLE_RATE_HZ`]), else an error naming it.
fn checked_sample_rate(hz: u32) -> anyhow::Result<u32> {
    anyhow::ensure!(
        (1..=MAX_SAMPLE_RATE_HZ).contains(&hz),
        "--sample-rate {hz}: must be between 1 and {MAX_SAMPLE_RATE_HZ} Hz"
    );
    Ok(hz)
}

/// avn: audio-visual navigation research (AFSO on AV-NAV and AV-WaN) with an embedded simulator.
#[derive(Debug, Parser)]
#[command(name = "avn", version, about, long_about = None)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Measure speed: `avn bench train --preset cpu|paper [--json]`.
    #[command(subcommand)]
    Bench(bench::Command),
    /// Compute the SoundSpaces spectrogram of a mono or stereo WAV file.
    Spectrogram(spectrogram::Args),
    /// Convolve a mono source WAV with a (binaural) RIR WAV and write the result.
    Convolve(convolve::Args),
    /// Evaluate an agent on the embedded world or on SoundSpaces data: a trained checkpoint, or
    /// one without learning (random, oracle, direction follower).
    Eval(eval::Args),
    /// SoundSpaces data: `avn dataset check ROOT --dataset mp3d|replica`.
    #[command(subcommand)]
    Dataset(dataset::Command),
    /// Train an agent (AV-NAV with PPO, optionally with AFSO) from a configuration file;
    /// resume a run.
    Train(train::Args),
    /// Train a grid of configurations × seeds as resumable runs, evaluate them, compare them.
    Experiment(experiment::Args),
    /// Compare run directories: SPL, success and SNA with intervals, curves in one picture.
    Compare(compare::Args),
    /// Linear probes on checkpoints' frozen audio features: on the goal, its quadrant, hops to
    /// it; fitted on training sounds, scored on heard and unheard sounds.
    Probe(probe::Args),
    /// Run one episode with an agent: draw the home, the graph and the trajectory, and/or
    /// write its video with the binaural audio the agent heard.
    RenderEpisode(render_episode::Args),
    /// Run directories as one self-contained HTML page: configs, curves, evaluation tables,
    /// episodes with their sound, the arms side by side.
    Report(report::Args),
    /// What the agent hears at a pose of a generated home, as a binaural WAV.
    Listen(listen::Args),
    /// Render a (binaural) room impulse response from a floor plan or a box room.
    Rir(rir::Args),
    /// The procedural homes: list a scene set, draw a scene.
    #[command(subcommand)]
    Scenes(scenes::Command),
    /// The procedural sound catalog: list, export as WAV, plot.
    #[command(subcommand)]
    Sounds(sounds::Command),
    /// A checkpoint's weights alone, without the optimizer's state (a third of its size): for
    /// evaluation, probes and sharing, not for resuming.
    Weights(weights::Args),
}

/// Runs one parsed command line.
pub(crate) fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Bench(cmd) => bench::run(&cmd),
        Command::Spectrogram(args) => spectrogram::run(&args),
        Command::Convolve(args) => convolve::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Dataset(cmd) => dataset::run(&cmd),
        Command::Train(args) => train::run(&args),
        Command::Experiment(args) => experiment::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Probe(args) => probe::run(&args),
        Command::RenderEpisode(args) => render_episode::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Listen(args) => listen::run(&args),
        Command::Rir(args) => rir::run(&args),
        Command::Scenes(cmd) => scenes::run(&cmd),
        Command::Sounds(cmd) => sounds::run(&cmd),
        Command::Weights(args) => weights::run(&args),
    }
}
