//! Episode videos ([`write_episode_video`]): one frame per decision of the agent
//! (`frame.rs`: the home from above with the path so far, what it saw, the binaural spectrogram
//! it heard, the action it took) and, as the sound track, the second of binaural audio it heard
//! at each decision, rendered again from the recorded pose exactly as the sensor rendered it. A
//! viewer hears the source get louder and move between the ears as the agent turns and walks.
//!
//! A frame lasts one second, as the audio of one step does (SoundSpaces' agent hears one second
//! per step). Encoded with `ffmpeg` (H.264 + AAC in MP4, or any container ffmpeg knows by the
//! file's extension), or, for a `.gif`, as an animated GIF with a WAV of the same name beside it,
//! which needs nothing installed.

mod encode;
mod frame;

use std::path::{Path, PathBuf};

use avn_acoustics::{SoundSet, Spectrogram};
use avn_core::AudioBuffer;
use avn_env::Scene;
use avn_env::sensors::AudioSensor;

pub use encode::{VideoFormat, default_extension, ffmpeg_available};
pub use frame::{HEIGHT, WIDTH};

use crate::train::{EpisodeTrace, World};

/// Errors of writing an episode video.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VideoError {
    /// ffmpeg is needed for the requested container and is not on `PATH`.
    #[error(
        "writing {path}: ffmpeg is not on PATH (Debian: apt-get install ffmpeg); without it, \
         write a .gif (an animated GIF with a .wav beside it)"
    )]
    NoFfmpeg {
        /// The requested output.
        path: PathBuf,
    },
    /// ffmpeg ran and failed.
    #[error("ffmpeg failed writing {path} ({status}): {stderr}")]
    Ffmpeg {
        /// The requested output.
        path: PathBuf,
        /// Its exit status.
        status: String,
        /// What it printed.
        stderr: String,
    },
    /// An output name without an extension that says the format.
    #[error("{path}: name the video .mp4 (or .mkv, .webm, .mov; needs ffmpeg) or .gif")]
    UnknownFormat {
        /// The requested output.
        path: PathBuf,
    },
    /// An episode with no step to show.
    #[error("episode {episode}: no step recorded, nothing to show")]
    Empty {
        /// The episode's id.
        episode: String,
    },
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// Drawing a frame.
    #[error("drawing frame {frame} of {path}: {reason}")]
    Draw {
        /// The output.
        path: PathBuf,
        /// The frame (0-based).
        frame: usize,
        /// The backend's message.
        reason: String,
    },
    /// Rendering the audio.
    #[error("rendering the audio of {path}: {source}")]
    Env {
        /// The output.
        path: PathBuf,
        /// The environment's error.
        source: avn_env::Error,
    },
    /// Making or writing the sound track.
    #[error("the sound track of {path}: {reason}")]
    Audio {
        /// The output.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
}

/// What [`write_episode_video`] wrote.
#[derive(Clone, Debug)]
pub struct VideoSummary {
    /// The video.
    pub path: PathBuf,
    /// The WAV beside it (GIF only: a GIF has no sound).
    pub audio: Option<PathBuf>,
    /// Frames written (one per step of the agent).
    pub frames: usize,
    /// Its length in seconds (one per frame, as long as the sound track).
    pub seconds: f64,
}

/// Each step's spectrogram and binaural waveform (`[left, right]`, one second each), rendered
/// again from the recorded poses with the episode's sound.
struct HeardTrack {
    spectrograms: Vec<Spectrogram>,
    audio: AudioBuffer,
}

/// RIR spectra kept while rendering a video's audio (a few hundred poses at most).
const AUDIO_CACHE_BYTES: usize = 64 << 20;

fn render_audio(
    out: &Path,
    world: &World,
    scene: &Scene,
    sounds: &SoundSet,
    trace: &EpisodeTrace,
) -> Result<HeardTrack, VideoError> {
    let env_err = |source| VideoError::Env {
        path: out.to_owned(),
        source,
    };
    let audio_err = |reason: &dyn std::fmt::Display| VideoError::Audio {
        path: out.to_owned(),
        reason: reason.to_string(),
    };
    let signal = sounds
        .get(&trace.episode.sound)
        .map_err(|e| audio_err(&e))?;
    let mut sensor =
        AudioSensor::new(std::sync::Arc::clone(&world.rirs), AUDIO_CACHE_BYTES).map_err(env_err)?;
    let (mut left, mut right) = (Vec::new(), Vec::new());
    let mut spectrograms = Vec::with_capacity(trace.steps.len());
    for step in &trace.steps {
        spectrograms.push(sensor.observe(scene, step.at, signal).map_err(env_err)?);
        let [l, r] = sensor.last_waveform();
        left.extend_from_slice(l);
        right.extend_from_slice(r);
    }
    let audio =
        AudioBuffer::new(sounds.sample_rate(), vec![left, right]).map_err(|e| audio_err(&e))?;
    Ok(HeardTrack {
        spectrograms,
        audio,
    })
}

/// Writes the video of `trace` (an episode of `scene` with `sounds`, in `world`) to `out`: the
/// format from its extension ([`VideoFormat::of`]).
///
/// # Errors
/// [`VideoError`]: no ffmpeg for an MP4, an unknown extension, an empty trace, a file that
/// cannot be written, audio that cannot be rendered.
pub fn write_episode_video(
    out: &Path,
    world: &World,
    scene: &Scene,
    sounds: &SoundSet,
    trace: &EpisodeTrace,
) -> Result<VideoSummary, VideoError> {
    if trace.steps.is_empty() {
        return Err(VideoError::Empty {
            episode: trace.episode.episode_id.clone(),
        });
    }
    let format = VideoFormat::of(out)?;
    let heard = render_audio(out, world, scene, sounds, trace)?;
    let audio = encode::encode(out, format, scene, trace, &heard.spectrograms, &heard.audio)?;
    let frames = trace.steps.len();
    Ok(VideoSummary {
        path: out.to_owned(),
        audio,
        frames,
        seconds: heard.audio.duration_s(),
    })
}
