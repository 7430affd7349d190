//! A run resumed from any checkpoint, in a fresh process, repeats the uninterrupted run bit for
//! bit: every line of `metrics.jsonl`, the final weights and the test, with one thread and with
//! two.

use std::path::Path;
use std::process::Command;

use avn::models::{AvNav, parameter_bits};
use avn::train::load_checkpoint_model;

use crate::train::{learning_lines, ok};

/// Long enough episodes (500 steps on the train scenes) that environments are mid-episode at
/// every checkpoint, so that a resume restores episodes in progress and fresh impulse-response
/// renderers and convolvers take over from warm ones (before 2026-12-18 their FFT plans depended
/// on what they had planned before, and a run resumed at update 7 drifted at update 11).
const RUN: &str = r#"
[world]
preset = "compact"
scenes = "train"
sounds = "heard"
episodes_per_scene = 200
max_steps = 500

[model]
preset = "cpu"
visual = "depth"

[train]
n_envs = 4
num_steps = 8
num_updates = 20
seed = 0
checkpoint_interval = 1

# configs/av_nav_cpu.toml's PPO settings
[ppo]
clip = 0.2
epochs = 2
minibatches = 2
value_coef = 0.5
entropy_coef = 0.02
lr = 7e-4
adam_eps = 1e-5
max_grad_norm = 0.5
gamma = 0.99
gae_lambda = 0.95
linear_lr_decay = true
linear_clip_decay = true

[eval]
interval = 5
val_scenes = "val"
val_sounds = "heard"
val_episodes = 4
test_scenes = "test"
test_sounds = "heard"
test_episodes = 4
"#;

fn avn_threads(threads: usize, args: &[&str]) {
    ok(&Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .unwrap());
}

fn weights(ckpt: &Path) -> Vec<u32> {
    let (_, _, model) = load_checkpoint_model::<AvNav>(ckpt).unwrap();
    parameter_bits(&model)
}

/// The update whose validation made the run's `best.avnckpt` (from its JSON part, after the
/// 8-byte magic and four 8-byte lengths).
fn best_update(ckpt: &Path) -> u64 {
    let bytes = std::fs::read(ckpt).unwrap();
    let len = u64::from_le_bytes(bytes[8..16].try_into().unwrap()) as usize;
    let state: serde_json::Value = serde_json::from_slice(&bytes[40..40 + len]).unwrap();
    state["extra"]["best_update"].as_u64().unwrap()
}

/// The `results` of a run's `test.json`.
pub(crate) fn test_results(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("test.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()["results"].clone()
}

#[test]
fn a_run_resumed_at_any_update_repeats_the_uninterrupted_run_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("run.toml");
    std::fs::write(&cfg, RUN).unwrap();
    for threads in [1, 2] {
        let straight = tmp.path().join(format!("straight-{threads}"));
        avn_threads(
            threads,
            &[
                "train",
                "--config",
                cfg.to_str().unwrap(),
                "--out",
                straight.to_str().unwrap(),
            ],
        );
        let lines = learning_lines(&straight);
        assert_eq!(lines.len(), 20);
        let last = weights(&straight.join("ckpt-20.avnckpt"));
        // Between validations (7, 13) and right after one (10).
        for at in [7, 10, 13] {
            let resumed = tmp.path().join(format!("resumed-{threads}-{at}"));
            std::fs::create_dir(&resumed).unwrap();
            std::fs::copy(straight.join("config.toml"), resumed.join("config.toml")).unwrap();
            let ckpt = format!("ckpt-{at}.avnckpt");
            std::fs::copy(straight.join(&ckpt), resumed.join(&ckpt)).unwrap();
            // The best checkpoint as it stood at update `at`, when it was made by then.
            let best = straight.join("best.avnckpt");
            if best_update(&best) <= at as u64 {
                std::fs::copy(&best, resumed.join("best.avnckpt")).unwrap();
            }
            let metrics = std::fs::read_to_string(straight.join("metrics.jsonl")).unwrap();
            let kept: String = metrics.lines().take(at).map(|l| format!("{l}\n")).collect();
            std::fs::write(resumed.join("metrics.jsonl"), kept).unwrap();
            avn_threads(threads, &["train", "--resume", resumed.to_str().unwrap()]);
            let again = learning_lines(&resumed);
            for (u, (a, b)) in lines.iter().zip(&again).enumerate() {
                assert_eq!(
                    a, b,
                    "{threads} thread(s), resumed at {at}: update {u} differs"
                );
            }
            assert_eq!(again.len(), lines.len());
            assert!(
                weights(&resumed.join("ckpt-20.avnckpt")) == last,
                "{threads} thread(s), resumed at {at}: the final weights differ"
            );
            assert_eq!(test_results(&resumed), test_results(&straight));
        }
    }
}
