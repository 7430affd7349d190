//! The `avn` binary, run as a user would.

use std::process::{Command, Output};

use avn::prelude::*;
use avn_core::testing::testdata;

fn avn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(args)
        .output()
        .unwrap()
}

#[derive(serde::Deserialize)]
struct Vector {
    sample_rate: u32,
    input: Vec<Vec<f32>>,
    reflect: Vec<Vec<Vec<f32>>>,
    constant: Vec<Vec<Vec<f32>>>,
}

#[derive(serde::Deserialize)]
struct Printed {
    shape: [usize; 3],
    data: Vec<Vec<Vec<f32>>>,
}

fn max_abs_diff(a: &[Vec<Vec<f32>>], b: &[Vec<Vec<f32>>]) -> f32 {
    let flat = |x: &[Vec<Vec<f32>>]| x.iter().flatten().flatten().copied().collect::<Vec<_>>();
    let (a, b) = (flat(a), flat(b));
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn spectrogram_json_matches_librosa() {
    let Some(path) = testdata("spectrogram/chirp_44100.json") else {
        return;
    };
    let v: Vector = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let wav = dir.path().join("chirp.wav");
    write_wav(
        &wav,
        &AudioBuffer::new(SampleRate(v.sample_rate), v.input).unwrap(),
    )
    .unwrap();
    for (pad, want) in [("reflect", &v.reflect), ("constant", &v.constant)] {
        let out = avn(&["spectrogram", wav.to_str().unwrap(), "--pad", pad, "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let got: Printed = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(got.shape, [2, 65, 69]);
        let err = max_abs_diff(&got.data, want);
        assert!(err <= 1e-4, "{pad}: max abs error {err}");
    }
}

#[test]
fn spectrogram_resamples_and_summarises() {
    let dir = tempfile::tempdir().unwrap();
    let wav = dir.path().join("tone.wav");
    let tone: Vec<f32> = (0..44_100).map(|i| (i as f32 * 0.1).sin() * 0.5).collect();
    write_wav(&wav, &AudioBuffer::mono(SampleRate(44_100), tone).unwrap()).unwrap();
    let out = avn(&[
        "spectrogram",
        wav.to_str().unwrap(),
        "--sample-rate",
        "16000",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: Printed = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(got.shape, [1, 65, 26]);
    let out = avn(&["spectrogram", wav.to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("[1, 65, 69]"), "{text}");
}

/// `avn … | head`: a reader that closes the pipe early ends the command quietly and
/// successfully (the JSON writer once reported "error: Broken pipe").
#[test]
fn output_piped_into_a_reader_that_stops_early_is_no_error() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let wav = dir.path().join("long.wav");
    // 20 s: its JSON spectrogram is far larger than a pipe's buffer.
    let tone: Vec<f32> = (0..320_000).map(|i| (i as f32 * 0.1).sin() * 0.5).collect();
    write_wav(&wav, &AudioBuffer::mono(SampleRate(16_000), tone).unwrap()).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(["spectrogram", wav.to_str().unwrap(), "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 16];
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && err.is_empty(),
        "{:?} {err}",
        out.status
    );
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("notes.wav");
    std::fs::write(&bad, "not audio").unwrap();
    let out = avn(&["spectrogram", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("notes.wav") && err.contains("not a readable WAV"),
        "{err}"
    );

    let three = dir.path().join("three.wav");
    write_wav(
        &three,
        &AudioBuffer::new(SampleRate(16_000), vec![vec![0.1; 1_000]; 3]).unwrap(),
    )
    .unwrap();
    let out = avn(&["spectrogram", three.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("3 channels, expected 1 or 2"),
        "{err}"
    );
}

#[test]
fn convolve_first_samples_matches_direct_convolution() {
    let dir = tempfile::tempdir().unwrap();
    let (src, rir, out) = (
        dir.path().join("s.wav"),
        dir.path().join("r.wav"),
        dir.path().join("o.wav"),
    );
    let x: Vec<f32> = (0..500)
        .map(|i| ((i * 7919) % 23) as f32 / 23.0 - 0.5)
        .collect();
    let h = vec![
        (0..120).map(|i| 0.9_f32.powi(i)).collect::<Vec<_>>(),
        (0..120).map(|i| if i == 3 { 0.5 } else { 0.0 }).collect(),
    ];
    write_wav(
        &src,
        &AudioBuffer::mono(SampleRate(8_000), x.clone()).unwrap(),
    )
    .unwrap();
    write_wav(
        &rir,
        &AudioBuffer::new(SampleRate(8_000), h.clone()).unwrap(),
    )
    .unwrap();
    for first in ["500", "37"] {
        let o = avn(&[
            "convolve",
            src.to_str().unwrap(),
            rir.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--first-samples",
            first,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let y = read_wav(&out, ChannelRule::Stereo).unwrap();
        let n: usize = first.parse().unwrap();
        assert_eq!(y.n_frames(), n);
        for (c, hc) in h.iter().enumerate() {
            for k in 0..n {
                let want: f32 = (0..=k.min(hc.len() - 1)).map(|j| hc[j] * x[k - j]).sum();
                assert!(
                    (y.channel(c)[k] - want).abs() < 1e-4,
                    "channel {c} sample {k}"
                );
            }
        }
    }
    let o = avn(&[
        "convolve",
        src.to_str().unwrap(),
        rir.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(
        read_wav(&out, ChannelRule::Stereo).unwrap().n_frames(),
        500 + 120 - 1
    );
}

#[test]
fn sounds_list_export_plot() {
    let out = avn(&["sounds", "list", "--json"]);
    assert!(out.status.success());
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows.len(), 102);
    let count = |s: &str| rows.iter().filter(|r| r["split"] == s).count();
    assert_eq!((count("train"), count("val"), count("test")), (73, 11, 18));
    assert!(
        rows.iter().any(|r| r["name"] == "telephone"
            && r["split"] == "train"
            && r["family"] == "telephone")
    );
    for r in &rows {
        let f = r["active_fraction"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&f) && f > 0.0, "{r}");
        assert!(r["active_rms_dbfs"].as_f64().unwrap() < 0.0, "{r}");
    }
    let out = avn(&["sounds", "list", "--sample-rate", "4000000000"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("4000000000"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let out = avn(&[
        "sounds",
        "export",
        dir.path().to_str().unwrap(),
        "--sample-rate",
        "8000",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bird = read_wav(dir.path().join("bird_trill.wav"), ChannelRule::Mono).unwrap();
    assert_eq!(
        (bird.n_frames(), bird.sample_rate()),
        (8_000, SampleRate(8_000))
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 102);

    let png = dir.path().join("sounds.png");
    let out = avn(&["sounds", "plot", png.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let out = avn(&["sounds", "plot", "no/such/dir/x.png"]);
    assert!(!out.status.success());
}

#[test]
fn rir_box_and_plan() {
    #[derive(serde::Deserialize)]
    struct Rir {
        sample_rate: u32,
        channels: Vec<Vec<f32>>,
    }
    let out = avn(&[
        "rir",
        "--box",
        "6x5x3",
        "--absorption",
        "0.25",
        "--source",
        "1.5,1.2,1.4",
        "--receiver",
        "4.2,3.1,1.5",
        "--receiver-model",
        "omni",
        "--order",
        "10",
        "--no-tail",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rir: Rir = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((rir.sample_rate, rir.channels.len()), (16_000, 1));
    // The direct path: 3.303 m at 343 m/s is 154.1 samples, amplitude 1 / 3.303.
    let h = &rir.channels[0];
    let peak = (0..h.len())
        .max_by(|&a, &b| h[a].abs().total_cmp(&h[b].abs()))
        .unwrap();
    assert_eq!(peak, 154);
    assert!((h[peak] - 0.3028).abs() < 0.01, "{}", h[peak]);

    let dir = tempfile::tempdir().unwrap();
    let wav = dir.path().join("rir.wav");
    let out = avn(&[
        "rir",
        "--box",
        "6x5x3",
        "--absorption",
        "0.25",
        "--heading",
        "-90",
        "-o",
        wav.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let b = read_wav(&wav, ChannelRule::Stereo).unwrap();
    assert!(b.duration_s() > 0.3, "the tail runs to −60 dB");

    // A 10 km box: the sound arrives after the response ends; an error, no file of zeros.
    let far = dir.path().join("far.wav");
    let out = avn(&[
        "rir",
        "--box",
        "10000x10000x3",
        "--absorption",
        "0.25",
        "-o",
        far.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("silent"), "{err}");
    assert!(!far.exists());

    let plan = dir.path().join("plan.json");
    std::fs::write(&plan, r#"{"rooms": [{"name": "a", "min": [0, 0], "max": [4, 4], "height_m": 2.5, "wall": "plaster", "floor": "carpet", "ceiling": "plaster"},
        {"name": "b", "min": [3, 0], "max": [7, 4], "height_m": 2.5, "wall": "plaster", "floor": "carpet", "ceiling": "plaster"}]}"#).unwrap();
    let out = avn(&[
        "rir",
        "--plan",
        plan.to_str().unwrap(),
        "--source",
        "1,1,1",
        "--receiver",
        "2,2,1",
        "--json",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("plan.json") && err.contains("overlap"),
        "{err}"
    );
    let out = avn(&[
        "rir",
        "--box",
        "6x5x3",
        "--absorption",
        "0.25",
        "--source",
        "9,1,1",
        "--json",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("outside every room"),
        "{err}"
    );
}

#[test]
fn scenes_list_and_show() {
    let out = avn(&["scenes", "list", "--set", "test"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 21, "a header and 20 test scenes");
    assert!(text.contains("mp3d-like-20019"));
    let dir = tempfile::tempdir().unwrap();
    let (png, json) = (dir.path().join("s.png"), dir.path().join("s.json"));
    let out = avn(&[
        "scenes",
        "show",
        "7",
        "--preset",
        "replica-like",
        "-o",
        png.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    let scene = avn_env::Scene::load(&json).unwrap();
    assert_eq!(scene.id(), "replica-like-7");
    let out = avn(&["scenes", "list", "--set", "holdout"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("holdout"), "{err}");
}

#[test]
fn eval_prints_json_metrics() {
    let run = |agent: &str| {
        let out = avn(&[
            "eval",
            "--agent",
            agent,
            "--scenes",
            "test",
            "--sounds",
            "heard",
            "--episodes",
            "40",
            "--seed",
            "3",
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let oracle = run("oracle");
    assert_eq!(oracle["episodes"], 40);
    assert_eq!(
        (oracle["success"].as_f64(), oracle["spl"].as_f64()),
        (Some(1.0), Some(1.0))
    );
    let random = run("random");
    assert!(random["success"].as_f64().unwrap() < 0.1);
    for key in [
        "soft_spl",
        "sna",
        "distance_to_goal",
        "stopped",
        "goal_visited",
    ] {
        assert!(random[key].is_number(), "{key}");
    }
    // The oracle stops on the goal every time: all 40 STOPs in the 0-hop bin.
    assert_eq!(oracle["stopped"].as_f64(), Some(1.0));
    assert_eq!(oracle["stop_hops_histogram"][0], 40);
    assert_eq!(oracle["mean_stop_hops"].as_f64(), Some(0.0));
    let binned: u64 = random["stop_hops_histogram"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .sum();
    let stopped = random["stopped"].as_f64().unwrap() * 40.0;
    assert!(
        (binned as f64 - stopped).abs() < 1e-9,
        "{binned} vs {stopped}"
    );
    let out = avn(&["eval", "--agent", "clever", "--episodes", "4"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("clever"));
    // Bad sets and counts name the flag and the value given (the count was once reported
    // divided by the scene count).
    for (args, expect) in [
        (["--sounds", "nope"], "--sounds = \"nope\""),
        (["--scenes", "nope"], "--scenes = \"nope\""),
        (["--episodes", "100000000000"], "--episodes = 100000000000"),
    ] {
        let out = avn(&[&["eval", "--agent", "random"][..], &args[..]].concat());
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && msg.contains(expect),
            "{args:?}: {msg}"
        );
    }
}

#[test]
fn render_episode_draws_a_picture() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("ep.png");
    for agent in ["oracle", "direction-follower"] {
        let out = avn(&[
            "render-episode",
            "--scene",
            "20003",
            "--agent",
            agent,
            "-o",
            png.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{err}");
        assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
        if agent == "oracle" {
            assert!(
                err.contains("success 1") && err.contains("SPL 1.000"),
                "{err}"
            );
        }
    }
}

#[test]
fn listen_writes_what_the_sensor_hears() {
    use std::sync::Arc;

    use avn_env::sensors::{AudioSensor, Listening};
    let dir = tempfile::tempdir().unwrap();
    let wav = |h: &str| dir.path().join(format!("h{h}.wav"));
    for h in ["90", "270"] {
        let out = avn(&[
            "listen",
            "--preset",
            "compact",
            "--scene",
            "20001",
            "--receiver",
            "1.5,2.5",
            "--source",
            "5.5,7.5",
            "--heading",
            h,
            "--sound",
            "thunder",
            "-o",
            wav(h).to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let a = read_wav(wav("90"), ChannelRule::Stereo).unwrap();
    let rate = avn_env::Preset::Compact.params().sample_rate;
    assert_eq!(a.sample_rate(), rate);
    let n = rate.0 as usize;
    assert_eq!(a.n_frames(), 3 * n, "three seconds");
    // The same second three times, and that second is the sensor's at this pose.
    for ch in a.channels() {
        assert_eq!(ch[..n], ch[n..2 * n]);
        assert_eq!(ch[..n], ch[2 * n..]);
    }
    let mut cfg = avn::train::RunConfig::default();
    cfg.world.preset = avn_env::Preset::Compact;
    let world = avn::train::World::new(&cfg).unwrap();
    let scene = avn_env::Scene::generate(20001, avn_env::Preset::Compact).unwrap();
    let node = |x: f64, y: f64| {
        scene
            .graph()
            .node_at(avn_core::Vec3::new(x, y, 0.0))
            .unwrap()
    };
    let sounds = Catalog.sound_set(&["thunder"], rate).unwrap();
    let mut sensor = AudioSensor::new(Arc::clone(&world.rirs), 16 << 20).unwrap();
    let at = Listening::new(node(5.5, 7.5), node(1.5, 2.5), avn_env::Heading::East);
    sensor
        .observe(&scene, at, sounds.get("thunder").unwrap())
        .unwrap();
    for (ch, want) in a.channels().iter().zip(sensor.last_waveform()) {
        assert_eq!(&ch[..n], &want[..]);
    }
    // Facing the other way changes what each ear hears.
    let b = read_wav(wav("270"), ChannelRule::Stereo).unwrap();
    assert_ne!(a.channel(0), b.channel(0));
    let bad = avn(&[
        "listen",
        "--sound",
        "nope",
        "-o",
        wav("x").to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--sound \"nope\""));
}

#[cfg(not(feature = "wgpu"))]
#[test]
fn a_gpu_device_without_its_feature_says_how_to_build_it() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = avn(&[
        "train",
        "--config",
        "configs/av_nav_cpu.toml",
        "--updates",
        "1",
        "--device",
        "wgpu",
        "--out",
        out.to_str().unwrap(),
    ]);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && msg.contains("--features wgpu"),
        "{msg}"
    );
    // Refused before anything is written, so the folder takes the corrected command.
    assert!(!out.join("config.toml").exists());
    let o = avn(&[
        "train",
        "--config",
        "configs/av_nav_cpu.toml",
        "--device",
        "gpu",
    ]);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && msg.contains("cuda:N"), "{msg}");
}
