//! Episode videos: a frame per step and, as the sound track, the binaural second the agent
//! heard at each step; GIF + WAV without ffmpeg, MP4 with it (checked with ffprobe).

use std::path::Path;
use std::process::Command;
use std::sync::Arc;

use avn::env::agents::{OracleAgent, run_episode};
use avn::env::sensors::{AudioSensor, Listening};
use avn::env::{AudioGoalConfig, EpisodeSampling, Preset, Scene};
use avn::train::{EpisodeTrace, RunConfig, World};
use avn::video::{VideoError, write_episode_video};

/// Whether the external program `name` runs. With `AVN_REQUIRE_TOOLS` set (`.ci/run` installs
/// ffmpeg and Chromium and sets it) a missing one fails the test; without, the test skips that
/// part with a note.
pub(crate) fn tool(name: &str) -> bool {
    let found = Command::new(name)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
        || Command::new(name)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("AVN_REQUIRE_TOOLS").is_none(),
            "{name} is required (AVN_REQUIRE_TOOLS is set) and not on PATH"
        );
        eprintln!("note: {name} not on PATH; that part of the test is skipped");
    }
    found
}

/// The oracle's episode on the first test home, as a trace, with its world and sounds.
fn oracle_episode() -> (World, Arc<Scene>, avn::acoustics::SoundSet, EpisodeTrace) {
    let mut cfg = RunConfig::default();
    cfg.world.preset = Preset::Compact;
    let world = World::new(&cfg).unwrap();
    let scene = Arc::new(Scene::generate(20_000, world.preset).unwrap());
    let sounds = avn::env::sound_set_by_name("test", world.preset.params().sample_rate).unwrap();
    let names: Vec<&str> = sounds.names().iter().map(String::as_str).collect();
    let ep = EpisodeSampling::default()
        .sample(&scene, 1, &names, 3)
        .unwrap()
        .remove(0);
    let task = run_episode(
        &scene,
        &ep,
        &mut OracleAgent::default(),
        AudioGoalConfig::default(),
    )
    .unwrap();
    let trace = EpisodeTrace::from_walk(&ep, task.trajectory(), task.metrics());
    (world, scene, sounds, trace)
}

fn gif_frames(path: &Path) -> usize {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let mut n = 0;
    while d.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    n
}

#[test]
fn a_video_has_a_frame_per_step_and_the_binaural_second_heard_at_each() {
    let (world, scene, sounds, trace) = oracle_episode();
    let steps = trace.steps.len();
    assert_eq!(steps, trace.metrics.num_actions as usize);
    assert!(steps >= 4, "the oracle's episode has {steps} steps");
    assert_eq!(trace.steps.last().unwrap().note.action, "STOP");
    let dir = tempfile::tempdir().unwrap();

    // Without ffmpeg: a GIF, and the sound track beside it.
    let gif = dir.path().join("oracle.gif");
    let v = write_episode_video(&gif, &world, &scene, &sounds, &trace).unwrap();
    assert_eq!((v.frames, gif_frames(&gif)), (steps, steps));
    let wav = v.audio.expect("a GIF has its WAV beside it");
    let track = avn::acoustics::read_wav(&wav, avn::acoustics::ChannelRule::Stereo).unwrap();
    let rate = world.preset.params().sample_rate;
    assert_eq!(track.sample_rate(), rate);
    assert_eq!(track.n_frames(), steps * rate.0 as usize);
    assert!((v.seconds - steps as f64).abs() < 1e-9);
    // Step k's second is what the agent's sensor renders at step k's pose: the source gets
    // louder as the oracle walks to it.
    let signal = sounds.get(&trace.episode.sound).unwrap();
    let mut sensor = AudioSensor::new(Arc::clone(&world.rirs), 16 << 20).unwrap();
    let second = |k: usize, c: usize| &track.channel(c)[k * rate.0 as usize..][..rate.0 as usize];
    let energy = |x: &[f32]| x.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>();
    for k in [0, steps - 1] {
        let s = &trace.steps[k];
        assert_eq!(
            s.at,
            Listening::new(trace.episode.goal, s.at.receiver, s.at.heading)
        );
        sensor.observe(&scene, s.at, signal).unwrap();
        let [l, r] = sensor.last_waveform().clone();
        assert_eq!((second(k, 0), second(k, 1)), (&l[..], &r[..]), "step {k}");
    }
    let near = energy(second(steps - 1, 0)) + energy(second(steps - 1, 1));
    let far = energy(second(0, 0)) + energy(second(0, 1));
    assert!(near > far, "at the source {near}, at the start {far}");

    // An extension that names no format is refused, naming the file.
    let err = write_episode_video(&dir.path().join("x.avi"), &world, &scene, &sounds, &trace)
        .unwrap_err();
    assert!(matches!(err, VideoError::UnknownFormat { .. }), "{err}");

    // With ffmpeg: one H.264 frame per step and an AAC track as long as the episode.
    if tool("ffprobe") && tool("ffmpeg") {
        let mp4 = dir.path().join("oracle.mp4");
        let v = write_episode_video(&mp4, &world, &scene, &sounds, &trace).unwrap();
        assert!(v.audio.is_none());
        let probe = |stream: &str, entry: &str| -> String {
            let o = Command::new("ffprobe")
                .args(["-v", "error", "-count_frames", "-select_streams", stream])
                .args([
                    "-show_entries",
                    &format!("stream={entry}"),
                    "-of",
                    "csv=p=0",
                ])
                .arg(&mp4)
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            String::from_utf8_lossy(&o.stdout).trim().to_owned()
        };
        assert_eq!(
            probe("v:0", "codec_name,nb_read_frames"),
            format!("h264,{steps}")
        );
        let audio = probe("a:0", "channels,duration");
        let (channels, duration) = audio.split_once(',').unwrap();
        assert_eq!(channels, "2");
        let duration: f64 = duration.parse().unwrap();
        assert!(
            (duration - steps as f64).abs() < 0.1,
            "audio {duration} s for {steps} steps"
        );
    }
}

#[test]
fn an_mp4_without_ffmpeg_is_refused_with_a_message_that_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let mp4 = dir.path().join("x.mp4");
    let o = Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(["render-episode", "--agent", "oracle", "--video"])
        .arg(&mp4)
        .env("PATH", "")
        .output()
        .unwrap();
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && msg.contains("ffmpeg is not on PATH"),
        "{msg}"
    );
    assert!(
        msg.contains(".gif"),
        "the message says how to do without: {msg}"
    );
    // And the GIF works without anything on PATH.
    let gif = dir.path().join("x.gif");
    let o = Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(["render-episode", "--agent", "oracle", "--video"])
        .arg(&gif)
        .env("PATH", "")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(gif_frames(&gif) > 0 && gif.with_extension("wav").exists());
}
