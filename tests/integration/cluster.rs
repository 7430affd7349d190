//! What a cluster needs of `avn`: a clean stop on SIGTERM that resumes bit for bit, one grid
//! run per task (`--run N`), the collection after them (`--collect`) and each run's state from
//! its folder (`--status`). `scripts/slurm_check.sh` runs the same against a real Slurm.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::resume::test_results;
use crate::train::{TINY, avn, learning_lines, ok, train_into};

/// 40 updates of a small run with a checkpoint only at the end: the stop's own checkpoint is
/// the only one a stopped run can resume from.
fn long_tiny() -> String {
    TINY.replace("num_updates = 3", "num_updates = 40")
        .replace("checkpoint_interval = 1", "checkpoint_interval = 100")
        .replace("max_steps = 40", "max_steps = 200")
}

#[cfg(unix)]
#[test]
fn sigterm_during_training_stops_with_a_checkpoint_and_the_run_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("run.toml");
    std::fs::write(&cfg, long_tiny()).unwrap();
    let straight = tmp.path().join("straight");
    ok(&train_into(&cfg, &straight));
    let lines = learning_lines(&straight);

    let run = tmp.path().join("stopped");
    let child = Command::new(env!("CARGO_BIN_EXE_avn"))
        .args(["train", "--config", cfg.to_str().unwrap()])
        .args(["--out", run.to_str().unwrap()])
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // After the third update's line, before the last.
    let start = Instant::now();
    while std::fs::read_to_string(run.join("metrics.jsonl")).map_or(0, |t| t.lines().count()) < 3 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(75), "{err}");
    assert!(err.contains("stopped by SIGTERM after update"), "{err}");
    let done = learning_lines(&run).len();
    assert!((3..40).contains(&done), "stopped after {done} updates");
    assert!(run.join(format!("ckpt-{done}.avnckpt")).exists());
    let record = std::fs::read_to_string(run.join(avn::train::LAST_ERROR_FILE)).unwrap();
    assert!(record.contains("SIGTERM"), "{record}");

    ok(&avn(&["train", "--resume", run.to_str().unwrap()]));
    assert_eq!(learning_lines(&run), lines, "the resumed run differs");
    assert_eq!(test_results(&run), test_results(&straight));
    assert!(!run.join(avn::train::LAST_ERROR_FILE).exists());
}

#[test]
fn a_grid_runs_task_by_task_then_collects_and_reports_each_runs_state() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a.toml");
    std::fs::write(&a, TINY).unwrap();
    let b = tmp.path().join("b.toml");
    std::fs::write(&b, TINY.replace("seed = 5", "seed = 6")).unwrap();
    let out = tmp.path().join("grid");
    let spec = tmp.path().join("exp.toml");
    std::fs::write(
        &spec,
        format!(
            "out = {:?}\nconfigs = [{:?}, {:?}]\nseeds = [0]\nupdates = 2\n\n[[evaluations]]\n\
             name = \"heard\"\nscenes = \"test\"\nsounds = \"train\"\nepisodes = 2\n",
            out.to_str().unwrap(),
            a.to_str().unwrap(),
            b.to_str().unwrap()
        ),
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    let status = || ok(&avn(&["experiment", s, "--status"]));
    let st = status();
    assert_eq!(st.matches("not started").count(), 2, "{st}");

    let e = avn(&["experiment", s, "--collect"]);
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        !e.status.success() && msg.contains("2 of 2 runs are not finished"),
        "{msg}"
    );
    let e = avn(&["experiment", s, "--run", "2"]);
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        !e.status.success() && msg.contains("numbered 0 to 1"),
        "{msg}"
    );

    ok(&avn(&["experiment", s, "--run", "1"]));
    assert!(out.join("b-seed0/test.json").exists());
    assert!(
        !out.join("b-seed0/eval-heard.json").exists(),
        "a task ran the evaluations"
    );
    let st = status();
    assert!(
        st.contains("a-seed0  not started") && st.contains("finished (2 updates)"),
        "{st}"
    );
    ok(&avn(&["experiment", s, "--run", "0"]));
    let table = ok(&avn(&["experiment", s, "--collect"]));
    assert!(
        table.contains("a-seed0") && table.contains("b-seed0"),
        "{table}"
    );
    assert!(out.join("a-seed0/eval-heard.json").exists());
    assert_eq!(learning_lines(&out.join("a-seed0")).len(), 2);
}

/// `--slurm DIR` writes the array, the collection job and the submission script.
#[test]
fn slurm_jobs_are_written_for_the_grid() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("a.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let spec = tmp.path().join("exp.toml");
    std::fs::write(
        &spec,
        format!(
            "configs = [{:?}]\nseeds = [0, 1, 2]\n\n[slurm]\npartition = \"cpu\"\ntime = \"1:00:00\"\n",
            cfg.to_str().unwrap()
        ),
    )
    .unwrap();
    let jobs = tmp.path().join("jobs");
    let o = avn(&[
        "experiment",
        spec.to_str().unwrap(),
        "--slurm",
        jobs.to_str().unwrap(),
        "--time",
        "2:00:00",
    ]);
    ok(&o);
    let array = std::fs::read_to_string(jobs.join("array.sbatch")).unwrap();
    assert!(
        array.contains("--array=0-2") && array.contains("--partition=cpu"),
        "{array}"
    );
    assert!(
        array.contains("--time=2:00:00"),
        "the flag overrides the file: {array}"
    );
    assert!(jobs.join("collect.sbatch").exists() && jobs.join("submit.sh").exists());
}
