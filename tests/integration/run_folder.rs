//! A run folder nobody can lose (issue 35): one process per folder, no write through a planted
//! symlink, and an experiment grid checked whole before its first run. (The crash at every
//! write point is `crash.rs`, built with `--features fault-injection`.)

use std::path::Path;

use avn::train::FolderLock;

use crate::train::{TINY, avn, ok, train_into, train_run};

fn fails_with(o: &std::process::Output, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        !o.status.success() && o.status.code() != Some(101),
        "expected a refusal, got: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "missing {n:?} in: {err}");
    }
    err
}

/// Finding 2: while a process holds a run folder, `avn train --out`, `avn train --resume` and
/// `avn experiment` on it are refused, naming the holder's pid; once it lets go they work.
#[test]
fn a_run_folder_in_use_is_refused_naming_its_holder() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let holder = format!("in use by process {}", std::process::id());

    let fresh = tmp.path().join("fresh");
    std::fs::create_dir(&fresh).unwrap();
    let lock = FolderLock::acquire(&fresh).unwrap();
    fails_with(&train_into(&cfg, &fresh), &[&holder]);
    assert!(!fresh.join("config.toml").exists());
    drop(lock);
    // The lock file left behind does not make the folder "not empty".
    ok(&train_into(&cfg, &fresh));

    let lock = FolderLock::acquire(&fresh).unwrap();
    let before = std::fs::read(fresh.join("metrics.jsonl")).unwrap();
    fails_with(
        &avn(&["train", "--resume", fresh.to_str().unwrap()]),
        &[&holder],
    );
    assert_eq!(std::fs::read(fresh.join("metrics.jsonl")).unwrap(), before);
    drop(lock);

    let grid = tmp.path().join("grid");
    std::fs::create_dir(&grid).unwrap();
    let spec = tmp.path().join("exp.toml");
    std::fs::write(
        &spec,
        format!(
            "out = {:?}\nconfigs = [{:?}]\nseeds = [1]\n",
            grid.to_str().unwrap(),
            cfg.to_str().unwrap()
        ),
    )
    .unwrap();
    let lock = FolderLock::acquire(&grid).unwrap();
    fails_with(&avn(&["experiment", spec.to_str().unwrap()]), &[&holder]);
    assert!(!grid.join("tiny-seed1").exists());
    drop(lock);
}

/// Finding 4: a symlink planted in a run folder (here in place of `curves.png` and of a
/// checkpoint's temporary file) makes `--resume` refuse, naming it, and nothing outside the run
/// is written.
#[cfg(unix)]
#[test]
fn a_planted_symlink_in_a_run_folder_is_refused_and_nothing_outside_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let run = train_run(
        tmp.path(),
        "r",
        &TINY.replace("num_updates = 3", "num_updates = 2"),
    );
    // Continue the 2-update run to 3 updates.
    let cfg = run.join("config.toml");
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(&cfg, text.replacen("num_updates = 2", "num_updates = 3", 1)).unwrap();
    let outside = tmp.path().join("outside.txt");
    for planted in ["curves.png", ".ckpt-3.avnckpt.tmp"] {
        std::fs::write(&outside, b"keep").unwrap();
        let link = run.join(planted);
        let saved = tmp.path().join("saved");
        if link.exists() {
            std::fs::rename(&link, &saved).unwrap();
        }
        std::os::unix::fs::symlink(&outside, &link).unwrap();
        fails_with(
            &avn(&["train", "--resume", run.to_str().unwrap()]),
            &["symbolic link", planted],
        );
        assert_eq!(std::fs::read(&outside).unwrap(), b"keep", "{planted}");
        std::fs::remove_file(&link).unwrap();
        if saved.exists() {
            std::fs::rename(&saved, &link).unwrap();
        }
    }
    ok(&avn(&["train", "--resume", run.to_str().unwrap()]));
    assert!(run.join("ckpt-3.avnckpt").exists());
}

/// Finding 8: a seed listed twice is refused (it would count one run as two), and a bad second
/// config is found before the first run trains.
#[test]
fn an_experiment_grid_is_checked_whole_before_its_first_run() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("good.toml");
    std::fs::write(&good, TINY).unwrap();
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, TINY.replace("minibatches = 2", "minibatches = 3")).unwrap();
    let grid = tmp.path().join("grid");
    let spec = |configs: &[&Path], seeds: &str| {
        let p = tmp.path().join("exp.toml");
        let list: Vec<String> = configs
            .iter()
            .map(|c| format!("{:?}", c.to_str().unwrap()))
            .collect();
        std::fs::write(
            &p,
            format!(
                "out = {:?}\nconfigs = [{}]\nseeds = {seeds}\n",
                grid.to_str().unwrap(),
                list.join(", ")
            ),
        )
        .unwrap();
        p
    };
    let p = spec(&[&good], "[0, 0]");
    fails_with(
        &avn(&["experiment", p.to_str().unwrap()]),
        &["seed 0 is listed twice"],
    );
    let p = spec(&[&good, &bad], "[0]");
    fails_with(
        &avn(&["experiment", p.to_str().unwrap()]),
        &["bad-seed0", "minibatches"],
    );
    assert!(
        !grid.join("good-seed0").join("metrics.jsonl").exists(),
        "the first run trained before the bad second config was found"
    );
}

/// Finding 9: `avn report -o` replaces an earlier report, never a run's own file, and leaves a
/// `.OUT.parts` folder it did not make (and its contents) alone.
#[test]
fn a_report_never_overwrites_a_file_that_is_not_a_report() {
    let tmp = tempfile::tempdir().unwrap();
    let run = train_run(
        tmp.path(),
        "r",
        &TINY.replace("num_updates = 3", "num_updates = 1"),
    );
    let report = |out: &Path| {
        avn(&[
            "report",
            run.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--episodes",
            "0",
        ])
    };
    let cfg = run.join("config.toml");
    let before = std::fs::read(&cfg).unwrap();
    fails_with(&report(&cfg), &["not an avn report"]);
    assert_eq!(std::fs::read(&cfg).unwrap(), before);

    let page = tmp.path().join("page.html");
    let parts = tmp.path().join(".page.html.parts");
    std::fs::create_dir(&parts).unwrap();
    std::fs::write(parts.join("mine.txt"), b"keep").unwrap();
    fails_with(&report(&page), &["exists already"]);
    assert_eq!(std::fs::read(parts.join("mine.txt")).unwrap(), b"keep");
    std::fs::remove_dir_all(&parts).unwrap();

    ok(&report(&page));
    // An earlier report is replaced.
    ok(&report(&page));
    assert!(!parts.exists());
}
