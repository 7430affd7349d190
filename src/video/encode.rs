//! Turning frames and the sound track into a file: ffmpeg (rawvideo RGB frames on its stdin, the
//! track as a WAV) or, for `.gif`, plotters' GIF encoder with the WAV beside it.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use avn_acoustics::Spectrogram;
use avn_core::AudioBuffer;
use avn_env::Scene;
use plotters::prelude::*;

use super::VideoError;
use super::frame::{HEIGHT, WIDTH, draw_frame};
use crate::train::EpisodeTrace;

/// How a video is encoded, read off its file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoFormat {
    /// H.264 video and AAC audio (`.mp4`, `.mov`, `.mkv`), through ffmpeg: what browsers and
    /// TensorBoard-era tools play.
    H264,
    /// VP9 video and Opus audio (`.webm`), through ffmpeg.
    Vp9,
    /// An animated GIF (`.gif`) and the sound track as a WAV of the same name; no ffmpeg needed.
    Gif,
}

impl VideoFormat {
    /// The format `path`'s extension names.
    ///
    /// # Errors
    /// [`VideoError::UnknownFormat`] for another extension or none.
    pub fn of(path: &Path) -> Result<Self, VideoError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("mp4" | "mov" | "mkv") => Ok(Self::H264),
            Some("webm") => Ok(Self::Vp9),
            Some("gif") => Ok(Self::Gif),
            _ => Err(VideoError::UnknownFormat {
                path: path.to_owned(),
            }),
        }
    }
}

/// The extension videos get when the caller does not choose: `mp4` when ffmpeg is on `PATH`,
/// else `gif` (with its WAV beside it).
pub fn default_extension() -> &'static str {
    if ffmpeg_available() { "mp4" } else { "gif" }
}

/// Whether `ffmpeg` runs (it is on `PATH`).
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> VideoError + '_ {
    move |source| VideoError::Io {
        path: path.to_owned(),
        source,
    }
}

fn draw_err(out: &Path, frame: usize) -> impl Fn(&dyn std::fmt::Display) -> VideoError + '_ {
    move |e| VideoError::Draw {
        path: out.to_owned(),
        frame,
        reason: e.to_string(),
    }
}

fn write_track(path: &Path, out: &Path, audio: &AudioBuffer) -> Result<(), VideoError> {
    avn_acoustics::write_wav(path, audio).map_err(|e| VideoError::Audio {
        path: out.to_owned(),
        reason: e.to_string(),
    })
}

/// Writes the frames of `trace` (one per step, `heard[k]` the spectrogram of step `k`) and
/// `audio` to `out` in `format`; returns the WAV written beside a GIF.
pub(super) fn encode(
    out: &Path,
    format: VideoFormat,
    scene: &Scene,
    trace: &EpisodeTrace,
    heard: &[Spectrogram],
    audio: &AudioBuffer,
) -> Result<Option<PathBuf>, VideoError> {
    match format {
        VideoFormat::Gif => {
            let wav = out.with_extension("wav");
            write_track(&wav, out, audio)?;
            let root = BitMapBackend::gif(out, (WIDTH, HEIGHT), 1000)
                .map_err(|e| draw_err(out, 0)(&e))?
                .into_drawing_area();
            for (k, spec) in heard.iter().enumerate() {
                draw_frame(&root, scene, trace, k, spec).map_err(|e| draw_err(out, k)(&e))?;
                root.present().map_err(|e| draw_err(out, k)(&e))?;
            }
            Ok(Some(wav))
        }
        VideoFormat::H264 | VideoFormat::Vp9 => {
            if !ffmpeg_available() {
                return Err(VideoError::NoFfmpeg {
                    path: out.to_owned(),
                });
            }
            let wav = out.with_extension("track.wav");
            write_track(&wav, out, audio)?;
            let result = ffmpeg(out, format, scene, trace, heard, &wav);
            let _ = std::fs::remove_file(&wav);
            result.map(|()| None)
        }
    }
}

/// Pipes the frames to ffmpeg as raw RGB at one frame per second, muxed with the WAV `track`.
fn ffmpeg(
    out: &Path,
    format: VideoFormat,
    scene: &Scene,
    trace: &EpisodeTrace,
    heard: &[Spectrogram],
    track: &Path,
) -> Result<(), VideoError> {
    let codecs: &[&str] = match format {
        VideoFormat::Vp9 => &[
            "-c:v",
            "libvpx-vp9",
            "-b:v",
            "0",
            "-crf",
            "40",
            "-c:a",
            "libopus",
        ],
        _ => &[
            "-c:v",
            "libx264",
            "-preset",
            "veryfast",
            "-c:a",
            "aac",
            "-b:a",
            "160k",
            "-movflags",
            "+faststart",
        ],
    };
    let size = format!("{WIDTH}x{HEIGHT}");
    let mut child = Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-y"])
        .args([
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
            &size,
            "-framerate",
            "1",
        ])
        .args(["-i", "pipe:0", "-i"])
        .arg(track)
        .args(["-map", "0:v", "-map", "1:a", "-pix_fmt", "yuv420p"])
        .args(codecs)
        .arg(out)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(io_err(out))?;
    let mut buf = vec![0_u8; (WIDTH * HEIGHT * 3) as usize];
    let mut wrote = Ok(());
    if let Some(mut stdin) = child.stdin.take() {
        for (k, spec) in heard.iter().enumerate() {
            {
                let root =
                    BitMapBackend::with_buffer(&mut buf, (WIDTH, HEIGHT)).into_drawing_area();
                draw_frame(&root, scene, trace, k, spec).map_err(|e| draw_err(out, k)(&e))?;
                root.present().map_err(|e| draw_err(out, k)(&e))?;
            }
            // A write that fails means ffmpeg stopped; its message says why.
            if let Err(e) = stdin.write_all(&buf) {
                wrote = Err(e);
                break;
            }
        }
    }
    let output = child.wait_with_output().map_err(io_err(out))?;
    if !output.status.success() {
        return Err(VideoError::Ffmpeg {
            path: out.to_owned(),
            status: output.status.to_string(),
            stderr: String::from_utf8_lossy(&output.stderr).trim().to_owned(),
        });
    }
    wrote.map_err(io_err(out))
}
