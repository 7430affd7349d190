//! `avn train`, `--resume` and `avn eval --checkpoint`, run as a user would, on a tiny run.

use std::path::Path;
use std::process::{Command, Output};

/// A run of a few seconds: 2 environments × 8 steps, 3 updates, tiny evaluations.
pub(crate) const TINY: &str = r#"
[world]
scenes = "val"
episodes_per_scene = 4
max_steps = 40

[model]
preset = "cpu"
visual = "depth"

[train]
n_envs = 2
num_steps = 8
num_updates = 3
seed = 5
checkpoint_interval = 1

[ppo]
epochs = 2
minibatches = 2

[eval]
interval = 2
val_episodes = 3
test_episodes = 4
"#;

pub(crate) fn avn(args: &[&str]) -> Output {
    // One thread: the resumed run must repeat the uninterrupted one bit for bit.
    Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap()
}

/// `avn train --config CONFIG --out OUT`.
pub(crate) fn train_into(config: &Path, out: &Path) -> Output {
    avn(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

pub(crate) fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Writes `config` to `dir/NAME.toml`, trains it into `dir/NAME` and returns that run folder.
pub(crate) fn train_run(dir: &Path, name: &str, config: &str) -> std::path::PathBuf {
    let cfg = dir.join(format!("{name}.toml"));
    std::fs::write(&cfg, config).unwrap();
    let run = dir.join(name);
    ok(&train_into(&cfg, &run));
    run
}

/// metrics.jsonl's lines without the timings.
pub(crate) fn learning_lines(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            for k in ["fps", "env_s", "infer_s", "learn_s"] {
                v.as_object_mut().unwrap().remove(k);
            }
            v
        })
        .collect()
}

/// A run directory as it was after update 2 of `run`'s 3: its config, metrics, the first two
/// checkpoints and, for a run that validates, the best one (from the validation at update 2,
/// the run's only one; the copied metrics still hold update 2's line, which resuming must drop).
pub(crate) fn copy_up_to_update_2(run: &Path, to: &Path) {
    std::fs::create_dir(to).unwrap();
    for f in [
        "config.toml",
        "metrics.jsonl",
        "ckpt-1.avnckpt",
        "ckpt-2.avnckpt",
    ] {
        std::fs::copy(run.join(f), to.join(f)).unwrap();
    }
    let best = run.join("best.avnckpt");
    if best.exists() {
        assert_eq!(avn::rl::checkpoint_update(&best).unwrap(), 2);
        std::fs::copy(&best, to.join("best.avnckpt")).unwrap();
    }
}

#[test]
fn train_resume_and_evaluate_a_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let a = tmp.path().join("a");
    let out = ok(&train_into(&cfg, &a));
    assert!(
        out.contains("3 updates") && out.contains("success"),
        "{out}"
    );
    for f in [
        "config.toml",
        "metrics.jsonl",
        "ckpt-1.avnckpt",
        "ckpt-3.avnckpt",
        "best.avnckpt",
        "curves.png",
        "test.json",
    ] {
        assert!(a.join(f).exists(), "{f} missing");
    }
    let lines = learning_lines(&a);
    assert_eq!(lines.len(), 3);
    assert!(
        lines[1]["val_spl"].is_number(),
        "validation every 2 updates"
    );
    // The same directory again is refused.
    let again = train_into(&cfg, &a);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));

    // Interrupt after update 2 (without the last checkpoint), then resume.
    let b = tmp.path().join("b");
    copy_up_to_update_2(&a, &b);
    let resumed = avn(&["train", "--resume", b.to_str().unwrap()]);
    ok(&resumed);
    // Stderr is not a terminal here: plain progress lines instead of a bar, the last update's
    // always.
    let log = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        log.contains("update 3/3") && log.contains("ETA 0:00:00"),
        "{log}"
    );
    assert_eq!(
        learning_lines(&b),
        lines,
        "the resumed run differs from the uninterrupted one"
    );
    let test = |d: &Path| -> serde_json::Value {
        serde_json::from_str::<serde_json::Value>(
            &std::fs::read_to_string(d.join("test.json")).unwrap(),
        )
        .unwrap()["results"]
            .clone()
    };
    assert_eq!(test(&a), test(&b));

    // A truncated latest checkpoint is a clear error; the earlier ones are untouched.
    let c = tmp.path().join("c");
    copy_up_to_update_2(&a, &c);
    let bytes = std::fs::read(c.join("ckpt-2.avnckpt")).unwrap();
    std::fs::write(c.join("ckpt-2.avnckpt"), &bytes[..bytes.len() - 100]).unwrap();
    let e = avn(&["train", "--resume", c.to_str().unwrap()]);
    assert!(!e.status.success());
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        msg.contains("ckpt-2.avnckpt")
            && msg.contains("truncated")
            && msg.contains("older checkpoints: 1"),
        "{msg}"
    );
    assert_eq!(
        std::fs::read(c.join("ckpt-1.avnckpt")).unwrap(),
        std::fs::read(a.join("ckpt-1.avnckpt")).unwrap()
    );

    // The checkpoint evaluates on other scenes and sounds.
    let ckpt = a.join("ckpt-3.avnckpt");
    let j = ok(&avn(&[
        "eval",
        "--checkpoint",
        ckpt.to_str().unwrap(),
        "--scenes",
        "test",
        "--sounds",
        "test",
        "--episodes",
        "3",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&j).unwrap();
    assert_eq!(v["episodes"], 3);
    // And draws an episode.
    let png = tmp.path().join("episode.png");
    ok(&avn(&[
        "render-episode",
        "--checkpoint",
        ckpt.to_str().unwrap(),
        "--sounds",
        "heard",
        "--scene",
        "10000",
        "-o",
        png.to_str().unwrap(),
    ]));
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert!((0.0..=1.0).contains(&v["success"].as_f64().unwrap()));
    // `--videos` records the evaluation's first episodes, one file each (a GIF and its WAV
    // here, where PATH has no ffmpeg), and the table is the same as without.
    let videos = tmp.path().join("videos");
    let o = Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(["eval", "--checkpoint", ckpt.to_str().unwrap()])
        .args([
            "--scenes",
            "test",
            "--sounds",
            "test",
            "--episodes",
            "3",
            "--json",
        ])
        .args([
            "--videos",
            videos.to_str().unwrap(),
            "--video-episodes",
            "2",
        ])
        .env("RAYON_NUM_THREADS", "1")
        .env("PATH", "")
        .output()
        .unwrap();
    assert_eq!(ok(&o), j);
    let mut names: Vec<String> = std::fs::read_dir(&videos)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 4, "{names:?}");
    assert!(
        names[0].starts_with("episode-000-") && names[0].ends_with(".gif"),
        "{names:?}"
    );
    assert!(
        names[1].starts_with("episode-000-") && names[1].ends_with(".wav"),
        "{names:?}"
    );
}

#[test]
fn a_config_with_an_unknown_key_is_an_error_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("typo.toml");
    std::fs::write(&cfg, "[ppo]\nentropy = 0.1\n").unwrap();
    let o = train_into(&cfg, &tmp.path().join("r"));
    assert!(!o.status.success());
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        msg.contains("typo.toml") && msg.contains("entropy"),
        "{msg}"
    );
}

#[test]
fn the_shipped_configs_parse() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    for dir in [root.clone(), root.join("pilots")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.is_file() {
                avn::train::RunConfig::from_file(&p).unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }
    // Experiments name their configs relative to the repository root (the tests' directory).
    for entry in std::fs::read_dir(root.join("experiments")).unwrap() {
        let p = entry.unwrap().path();
        let spec = avn::experiment::ExperimentSpec::from_file(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            !spec
                .runs()
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
                .is_empty()
        );
    }
}

/// The grid runs seeds outer, arms inner: an experiment stopped part-way holds complete pairs.
#[test]
fn an_experiment_runs_every_arm_of_a_seed_before_the_next_seed() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = avn::experiment::ExperimentSpec::from_file(
        &root.join("configs/experiments/unheard_schedule_cpu.toml"),
    )
    .unwrap();
    let names: Vec<String> = spec
        .runs()
        .unwrap()
        .iter()
        .map(|(cfg, dir)| {
            assert_eq!(cfg.train.num_updates, 2300);
            dir.file_name().unwrap().to_string_lossy().into_owned()
        })
        .collect();
    assert_eq!(names.len(), 15);
    assert_eq!(
        names[..4],
        [
            "av_nav_unheard_cpu-seed0",
            "av_nav_augment_cpu-seed0",
            "av_nav_afso_cpu-seed0",
            "av_nav_unheard_cpu-seed1",
        ]
    );
}

/// A value that is only used at the end (the test's sound set) is refused before anything is
/// written, so the corrected config then runs in the same `--out`; a folder with a run's
/// leftovers but no `config.toml` is refused rather than overwritten.
#[test]
fn a_bad_config_leaves_the_run_directory_usable() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r");
    let bad = tmp.path().join("bad.toml");
    std::fs::write(
        &bad,
        TINY.replace(
            "test_episodes = 4",
            "test_episodes = 4\ntest_sounds = \"nope\"",
        ),
    )
    .unwrap();
    let o = train_into(&bad, &out);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && msg.contains("nope"), "{msg}");
    assert!(!out.join("config.toml").exists(), "nothing written");
    let good = tmp.path().join("good.toml");
    std::fs::write(&good, TINY.replace("num_updates = 3", "num_updates = 1")).unwrap();
    ok(&train_into(&good, &out));
    std::fs::remove_file(out.join("config.toml")).unwrap();
    let o = train_into(&good, &out);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && msg.contains("already holds a run"),
        "{msg}"
    );
}

#[test]
fn non_finite_or_absurd_settings_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    for (i, (key, line)) in [
        ("ppo.adam_eps", "adam_eps = 0.0"),
        ("ppo.entropy_coef", "entropy_coef = nan"),
        ("ppo.value_coef", "value_coef = inf"),
        ("ppo.lr", "lr = 1e30"),
        ("train.num_steps", "num_steps = 100000000"),
        ("world.max_steps", "max_steps = 0"),
        ("eval.val_episodes", "val_episodes = 100000000000"),
        ("train.keep_checkpoints", "keep_checkpoints = 0"),
        (
            "augment.mixup_alpha",
            "[augment]\nepisode_sound = true\nmixup_alpha = nan",
        ),
        ("projection = 1000000000", "[afso]\nprojection = 1000000000"),
    ]
    .into_iter()
    .enumerate()
    {
        let cfg = tmp.path().join(format!("bad{i}.toml"));
        let text = match key {
            "train.num_steps" => TINY.replace("num_steps = 8", line),
            "world.max_steps" => TINY.replace("max_steps = 40", line),
            "eval.val_episodes" => TINY.replace("val_episodes = 3", line),
            "train.keep_checkpoints" => TINY.replace("seed = 5", &format!("seed = 5\n{line}")),
            k if !k.starts_with("ppo.") => format!("{TINY}\n{line}\n"),
            _ => TINY.replace("[ppo]\n", &format!("[ppo]\n{line}\n")),
        };
        std::fs::write(&cfg, text).unwrap();
        let out = tmp.path().join(format!("run{i}"));
        let o = train_into(&cfg, &out);
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && msg.contains(key), "{key}: {msg}");
        assert!(!out.exists(), "{key}: the run directory was created");
    }
}

/// `avn weights` writes a checkpoint without the optimizer's state: a third of the size, the
/// same evaluation, and `--resume` refuses it with the reason.
#[test]
fn a_weights_only_checkpoint_evaluates_alike_and_is_not_resumed() {
    let tmp = tempfile::tempdir().unwrap();
    let a = train_run(tmp.path(), "a", TINY);
    let w = tmp.path().join("w");
    std::fs::create_dir(&w).unwrap();
    std::fs::copy(a.join("config.toml"), w.join("config.toml")).unwrap();
    let (full, light) = (a.join("ckpt-3.avnckpt"), w.join("ckpt-3.avnckpt"));
    ok(&avn(&[
        "weights",
        full.to_str().unwrap(),
        "-o",
        light.to_str().unwrap(),
    ]));
    let (n_full, n_light) = (
        std::fs::metadata(&full).unwrap().len(),
        std::fs::metadata(&light).unwrap().len(),
    );
    assert!(
        3 * n_light < n_full + n_full / 10,
        "{n_light} of {n_full} bytes"
    );
    let eval = |ckpt: &Path| {
        let j = ok(&avn(&[
            "eval",
            "--checkpoint",
            ckpt.to_str().unwrap(),
            "--episodes",
            "3",
            "--json",
        ]));
        j.replace(ckpt.parent().unwrap().to_str().unwrap(), "RUN")
    };
    assert_eq!(eval(&light), eval(&full));
    let o = avn(&["train", "--resume", w.to_str().unwrap()]);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && msg.contains("weights alone") && msg.contains("ckpt-3.avnckpt"),
        "{msg}"
    );
    let o = avn(&[
        "weights",
        full.to_str().unwrap(),
        "-o",
        full.to_str().unwrap(),
    ]);
    assert!(
        !o.status.success(),
        "overwrote the checkpoint with its weights"
    );
}

/// A bad scene or sound set is reported under its own key (a bad `world.sounds` once read
/// "world.scenes = …"), before anything is written.
#[test]
fn each_bad_set_is_reported_under_its_own_key() {
    let tmp = tempfile::tempdir().unwrap();
    for (i, (key, from, to)) in [
        ("world.scenes", "scenes = \"val\"", "scenes = \"nope\""),
        (
            "world.sounds",
            "scenes = \"val\"",
            "scenes = \"val\"\nsounds = \"nope\"",
        ),
        (
            "eval.val_sounds",
            "val_episodes = 3",
            "val_episodes = 3\nval_sounds = \"nope\"",
        ),
        (
            "eval.test_scenes",
            "test_episodes = 4",
            "test_episodes = 4\ntest_scenes = \"nope\"",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let cfg = tmp.path().join(format!("bad{i}.toml"));
        std::fs::write(&cfg, TINY.replace(from, to)).unwrap();
        let out = tmp.path().join(format!("run{i}"));
        let o = train_into(&cfg, &out);
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{key}: accepted");
        assert!(msg.contains(&format!("{key} = \"nope\"")), "{key}: {msg}");
        let others = ["world.scenes", "world.sounds", "eval.val_", "eval.test_"];
        let named: Vec<_> = others.iter().filter(|k| msg.contains(*k)).collect();
        assert_eq!(named.len(), 1, "{key}: names more than its key: {msg}");
        assert!(!out.exists(), "{key}: the run directory was created");
    }
}

/// `--out` refuses a folder that holds other files (a home folder, a dataset) and leaves them
/// be; an empty folder is fine.
#[test]
fn a_non_empty_folder_that_is_no_run_is_refused_as_out() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(&cfg, TINY.replace("num_updates = 3", "num_updates = 1")).unwrap();
    let out = tmp.path().join("papers");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = train_into(&cfg, &out);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && msg.contains("not empty and holds no avn run"),
        "{msg}"
    );
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["notes.txt"], "the folder was written to");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    ok(&train_into(&cfg, &empty));
    assert!(empty.join("ckpt-1.avnckpt").exists());
}

#[test]
fn a_run_stopped_before_its_first_checkpoint_resumes_from_the_start() {
    let tmp = tempfile::tempdir().unwrap();
    let a = train_run(tmp.path(), "a", TINY);
    // The folder as a kill before the first checkpoint leaves it: its config and a metrics line.
    let b = tmp.path().join("b");
    std::fs::create_dir(&b).unwrap();
    std::fs::copy(a.join("config.toml"), b.join("config.toml")).unwrap();
    let first = std::fs::read_to_string(a.join("metrics.jsonl")).unwrap();
    std::fs::write(b.join("metrics.jsonl"), first.lines().next().unwrap()).unwrap();
    ok(&avn(&["train", "--resume", b.to_str().unwrap()]));
    assert_eq!(learning_lines(&b), learning_lines(&a));
}

#[test]
fn keep_checkpoints_prunes_all_but_the_newest_and_keeps_the_best() {
    let tmp = tempfile::tempdir().unwrap();
    let run = train_run(
        tmp.path(),
        "run",
        &TINY
            .replace("num_updates = 3", "num_updates = 4")
            .replace("seed = 5", "seed = 5\nkeep_checkpoints = 2"),
    );
    let mut ckpts: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".avnckpt"))
        .collect();
    ckpts.sort();
    assert_eq!(ckpts, ["best.avnckpt", "ckpt-3.avnckpt", "ckpt-4.avnckpt"]);
    // The setting is part of the run (its config.toml), so a resume keeps pruning.
    let cfg_text = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(cfg_text.contains("keep_checkpoints = 2"), "{cfg_text}");
}

/// The run's TensorBoard events, `(tag, step, value)` in file order, from every event file of
/// `dir`.
fn tensorboard_scalars(dir: &Path) -> Vec<(String, i64, f32)> {
    use tfrecord::protobuf::event::What;
    use tfrecord::protobuf::summary::value::Value as V;
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains("tfevents"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        for event in tfrecord::EventIter::open(&f, Default::default()).unwrap() {
            let event = event.unwrap();
            if let Some(What::Summary(s)) = event.what {
                for v in s.value {
                    if let Some(V::SimpleValue(x)) = v.value {
                        out.push((v.tag, event.step, x));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn a_run_writes_tensorboard_events_that_read_back_as_its_metrics() {
    let tmp = tempfile::tempdir().unwrap();
    let run = train_run(tmp.path(), "tb", TINY);
    let scalars = tensorboard_scalars(&run);
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(run.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    // Every number of every line, at the line's frame count, as f32.
    let mut want = 0;
    for line in &lines {
        let step = line["frames"].as_i64().unwrap();
        for (k, v) in line.as_object().unwrap() {
            let Some(x) = v.as_f64() else { continue };
            if k == "frames" || k == "update" {
                continue;
            }
            want += 1;
            let tag = avn::train::tag_of(k);
            assert!(
                scalars
                    .iter()
                    .any(|(t, s, y)| *t == tag && *s == step && *y == x as f32),
                "{tag} at {step} = {x} missing"
            );
        }
    }
    // Validation (every 2 updates) and the final test are there too.
    assert!(scalars.iter().any(|(t, _, _)| t == "val/spl"));
    let test: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("test.json")).unwrap()).unwrap();
    let spl = test["results"]["spl"]["mean"].as_f64().unwrap() as f32;
    assert!(scalars.iter().any(|(t, _, y)| t == "test/spl" && *y == spl));
    assert_eq!(
        scalars.len(),
        want + 5,
        "the lines' numbers and five test means"
    );
    // Without them on request.
    let cfg = tmp.path().join("tb.toml");
    let off = tmp.path().join("off");
    ok(&avn(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        off.to_str().unwrap(),
        "--no-tensorboard",
    ]));
    assert!(tensorboard_scalars(&off).is_empty());
}

/// A resumed run is held to the checks of a new one (a `config.toml` edited to
/// `keep_checkpoints = 0` deleted every checkpoint on resume, and `checkpoint_interval = 0`
/// panicked), and a run whose checkpoints were removed is refused instead of silently started
/// again from update 0 over its metrics, best checkpoint and test (issue 35, finding 1).
#[test]
fn a_resume_is_checked_like_a_new_run_and_never_restarts_a_run_that_had_checkpoints() {
    let tmp = tempfile::tempdir().unwrap();
    let run = train_run(tmp.path(), "r", TINY);
    let copy = |name: &str| {
        let to = tmp.path().join(name);
        std::fs::create_dir_all(&to).unwrap();
        for e in std::fs::read_dir(&run).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
            }
        }
        to
    };
    let files = |dir: &Path| {
        // The folder's lock file (made by the refused resume's lock) is not the run's.
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name() != avn::train::LOCK_FILE)
            .map(|e| {
                let p = e.unwrap().path();
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let resume = |dir: &Path| avn(&["train", "--resume", dir.to_str().unwrap()]);
    for (name, key, edit) in [
        (
            "keep",
            "train.keep_checkpoints",
            ("[train]", "[train]\nkeep_checkpoints = 0"),
        ),
        (
            "interval",
            "train.checkpoint_interval",
            ("checkpoint_interval = 1", "checkpoint_interval = 0"),
        ),
    ] {
        let dir = copy(name);
        let cfg = dir.join("config.toml");
        let text = std::fs::read_to_string(&cfg).unwrap();
        assert!(text.contains(edit.0), "{text}");
        std::fs::write(&cfg, text.replacen(edit.0, edit.1, 1)).unwrap();
        let before = files(&dir);
        let out = resume(&dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && out.status.code() != Some(101),
            "{name}: {err}"
        );
        assert!(err.contains(key), "{name}: {err}");
        assert_eq!(
            files(&dir),
            before,
            "{name}: the refused resume changed the run"
        );
    }
    // Checkpoints pruned, the best one kept: refused, naming what shows the run had them.
    let dir = copy("pruned");
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let n = p.file_name().unwrap().to_string_lossy().into_owned();
        if n.starts_with("ckpt-") {
            std::fs::remove_file(&p).unwrap();
        }
    }
    let before = files(&dir);
    let out = resume(&dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("best.avnckpt") && err.contains("removed"),
        "{err}"
    );
    assert_eq!(files(&dir), before);
}

/// `world.distance_reward_scale` overrides the agent's own (AV-NAV 1.0, AV-WaN 0.25); a
/// negative or non-finite value is refused naming the key.
#[test]
fn the_distance_reward_scale_is_a_setting_checked_before_training() {
    let tmp = tempfile::tempdir().unwrap();
    for bad in ["-1.0", "nan"] {
        let cfg = tmp.path().join(format!("bad{bad}.toml"));
        std::fs::write(
            &cfg,
            TINY.replace(
                "[world]",
                &format!("[world]\ndistance_reward_scale = {bad}"),
            ),
        )
        .unwrap();
        let o = train_into(&cfg, &tmp.path().join(format!("bad{bad}")));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains("world.distance_reward_scale"),
            "{bad}: {err}"
        );
    }
    let one = TINY.replace("num_updates = 3", "num_updates = 1");
    let reward = |text: &str, name: &str| -> Vec<f64> {
        let run = train_run(tmp.path(), name, text);
        learning_lines(&run)
            .iter()
            .filter_map(|l| l["reward"].as_f64())
            .collect()
    };
    let default = reward(&one, "default");
    let same = reward(
        &one.replace("[world]", "[world]\ndistance_reward_scale = 1.0"),
        "same",
    );
    let double = reward(
        &one.replace("[world]", "[world]\ndistance_reward_scale = 2.0"),
        "double",
    );
    assert_eq!(default, same, "1.0 is AV-NAV's own scale");
    assert_ne!(default, double);
}
