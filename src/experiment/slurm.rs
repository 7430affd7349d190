//! An experiment's grid as Slurm jobs: a job array with one task per run (config × seed), each
//! running `avn experiment SPEC --run N`, and a job after it (`--dependency=afterany`) running
//! `avn experiment SPEC --collect` (the extra evaluations and the comparison).
//!
//! Preemption and time limits: each task asks for `--signal=B:USR1@<warning>`; its batch shell
//! forwards USR1 (and TERM) to `avn`, which finishes the update under way, writes a checkpoint and
//! exits with [`EXIT_STOPPED`]; the task then requeues itself (`scontrol requeue`) and, started
//! again, continues the run bit for bit. A task requeued from outside (`scontrol requeue`,
//! preemption with `PreemptMode=REQUEUE`) gets SIGTERM and does the same.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::train::{EXIT_STOPPED, Result, io};

/// What each task of the array asks Slurm for (`[slurm]` in the experiment file, or flags).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlurmSettings {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time`, Slurm's format (`2:00:00`, `1-00:00:00`).
    pub time: Option<String>,
    /// `--cpus-per-task` (also the run's `RAYON_NUM_THREADS`; 2 when unset).
    pub cpus_per_task: Option<u32>,
    /// `--mem`, Slurm's format (`8G`).
    pub mem: Option<String>,
    /// GPUs per task (`--gres=gpu:N`); the configs' `model.device` must then name one.
    pub gpus: Option<u32>,
    /// `--account`.
    pub account: Option<String>,
    /// Seconds of warning before a time limit (`--signal=B:USR1@S`; 120 when unset): enough to
    /// finish one update and write a checkpoint.
    pub warning_s: Option<u32>,
}

impl SlurmSettings {
    /// `self`, with each setting of `over` that is set replacing it.
    pub fn overridden_by(&self, over: &SlurmSettings) -> SlurmSettings {
        SlurmSettings {
            partition: over.partition.clone().or_else(|| self.partition.clone()),
            time: over.time.clone().or_else(|| self.time.clone()),
            cpus_per_task: over.cpus_per_task.or(self.cpus_per_task),
            mem: over.mem.clone().or_else(|| self.mem.clone()),
            gpus: over.gpus.or(self.gpus),
            account: over.account.clone().or_else(|| self.account.clone()),
            warning_s: over.warning_s.or(self.warning_s),
        }
    }
}

/// The files [`write_slurm_jobs`] wrote.
#[derive(Clone, Debug)]
pub struct SlurmJobs {
    /// The job array (`sbatch` it first).
    pub array: PathBuf,
    /// The collection job (`sbatch --dependency=afterany:<array id>` it).
    pub collect: PathBuf,
    /// Submits both in that order and prints their job ids (`bash submit.sh`).
    pub submit: PathBuf,
    /// The number of tasks.
    pub tasks: usize,
}

/// A word for a shell script, single-quoted.
fn quoted(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

/// Writes the array, collection and submission scripts of an experiment of `tasks` runs into
/// `dir` (made if missing; logs go to `dir/logs/`). `avn` is the binary the tasks run, `spec`
/// the experiment file and `workdir` the folder its paths are relative to; all three are written
/// as absolute paths, which the cluster's nodes must see (a shared file system).
///
/// # Errors
/// A folder or file that cannot be written; a relative path.
pub fn write_slurm_jobs(
    dir: &Path,
    name: &str,
    tasks: usize,
    paths: SlurmPaths<'_>,
    settings: &SlurmSettings,
) -> Result<SlurmJobs> {
    for (what, p) in [
        ("avn", paths.avn),
        ("spec", paths.spec),
        ("workdir", paths.workdir),
    ] {
        if !p.is_absolute() {
            return Err(crate::train::invalid(
                "slurm path",
                p.display(),
                format!("the {what} path must be absolute: the jobs run on other nodes"),
            ));
        }
    }
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).map_err(io(&logs))?;
    let cpus = settings.cpus_per_task.unwrap_or(2);
    let mut common = String::new();
    for (flag, v) in [
        ("partition", settings.partition.as_deref()),
        ("time", settings.time.as_deref()),
        ("mem", settings.mem.as_deref()),
        ("account", settings.account.as_deref()),
    ] {
        if let Some(v) = v {
            let _ = writeln!(common, "#SBATCH --{flag}={v}");
        }
    }
    let _ = writeln!(common, "#SBATCH --cpus-per-task={cpus}");
    let avn = quoted(paths.avn);
    let spec = quoted(paths.spec);
    let workdir = quoted(paths.workdir);
    let mut array = format!(
        "#!/bin/bash\n# avn experiment {name}: one task per run (config × seed), written by `avn \
         experiment --slurm`.\n#SBATCH --job-name=avn-{name}\n#SBATCH --array=0-{last}\n\
         {common}",
        last = tasks.saturating_sub(1)
    );
    if let Some(g) = settings.gpus {
        let _ = writeln!(array, "#SBATCH --gres=gpu:{g}");
    }
    let warning = settings.warning_s.unwrap_or(120);
    let _ = write!(
        array,
        "#SBATCH --signal=B:USR1@{warning}\n#SBATCH --requeue\n#SBATCH --open-mode=append\n\
         #SBATCH --output={logs}/%x-%A_%a.out\nset -u\ncd {workdir}\n\
         export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n\
         echo \"task $SLURM_ARRAY_TASK_ID on $(hostname) (restart ${{SLURM_RESTART_COUNT:-0}})\"\n\
         {avn} experiment {spec} --run \"$SLURM_ARRAY_TASK_ID\" &\n\
         pid=$!\n\
         # Slurm's warning (USR1, to this shell only) and a requeue's TERM go to avn, which\n\
         # checkpoints the update under way and exits with {EXIT_STOPPED}.\n\
         trap 'kill -USR1 $pid 2>/dev/null' USR1\n\
         trap 'kill -TERM $pid 2>/dev/null' TERM\n\
         status=0\n\
         wait $pid || status=$?\n\
         while kill -0 $pid 2>/dev/null; do status=0; wait $pid || status=$?; done\n\
         if [ \"$status\" -eq {EXIT_STOPPED} ]; then\n\
         \x20 echo \"run stopped with its checkpoint; requeueing\"\n\
         \x20 scontrol requeue \"${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}\"\n\
         fi\n\
         exit \"$status\"\n",
        logs = logs.display(),
    );
    let collect = format!(
        "#!/bin/bash\n# avn experiment {name}: the extra evaluations and the comparison, after the \
         array.\n#SBATCH --job-name=avn-{name}-collect\n{common}\
         #SBATCH --output={logs}/%x-%j.out\nset -eu\ncd {workdir}\n\
         export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n\
         {avn} experiment {spec} --status\n\
         {avn} experiment {spec} --collect\n",
        logs = logs.display(),
    );
    let files = SlurmJobs {
        array: dir.join("array.sbatch"),
        collect: dir.join("collect.sbatch"),
        submit: dir.join("submit.sh"),
        tasks,
    };
    let submit = format!(
        "#!/bin/bash\n# Submits the array, then the collection job after it; prints both job ids.\n\
         set -euo pipefail\n\
         array=$(sbatch --parsable {})\n\
         collect=$(sbatch --parsable --dependency=afterany:\"$array\" {})\n\
         echo \"array $array\"\necho \"collect $collect\"\n",
        quoted(&files.array),
        quoted(&files.collect),
    );
    for (path, text) in [
        (&files.array, &array),
        (&files.collect, &collect),
        (&files.submit, &submit),
    ] {
        avn_rl::write_atomic(path, text.as_bytes())?;
    }
    Ok(files)
}

/// The absolute paths the jobs use.
#[derive(Clone, Copy, Debug)]
pub struct SlurmPaths<'a> {
    /// The `avn` binary.
    pub avn: &'a Path,
    /// The experiment file.
    pub spec: &'a Path,
    /// The folder its relative paths start from.
    pub workdir: &'a Path,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_array_has_a_task_per_run_forwards_the_warning_and_requeues_on_a_stop() {
        let dir = tempfile::tempdir().unwrap();
        let settings = SlurmSettings {
            partition: Some("cpu".into()),
            time: Some("2:00:00".into()),
            gpus: Some(1),
            ..Default::default()
        };
        let jobs = write_slurm_jobs(
            dir.path(),
            "unheard",
            15,
            SlurmPaths {
                avn: Path::new("/opt/avn/bin/avn"),
                spec: Path::new("/home/me/it's/exp.toml"),
                workdir: Path::new("/home/me"),
            },
            &settings,
        )
        .unwrap();
        let array = std::fs::read_to_string(&jobs.array).unwrap();
        for want in [
            "#SBATCH --array=0-14",
            "#SBATCH --partition=cpu",
            "#SBATCH --time=2:00:00",
            "#SBATCH --gres=gpu:1",
            "#SBATCH --signal=B:USR1@120",
            "'/home/me/it'\\''s/exp.toml' --run \"$SLURM_ARRAY_TASK_ID\"",
            "-eq 75 ]",
            "scontrol requeue",
        ] {
            assert!(array.contains(want), "{want:?} missing:\n{array}");
        }
        let submit = std::fs::read_to_string(&jobs.submit).unwrap();
        assert!(
            submit.contains("--dependency=afterany:\"$array\""),
            "{submit}"
        );
        let collect = std::fs::read_to_string(&jobs.collect).unwrap();
        assert!(collect.contains("--collect"), "{collect}");
        let relative = write_slurm_jobs(
            dir.path(),
            "x",
            1,
            SlurmPaths {
                avn: Path::new("avn"),
                spec: Path::new("/e.toml"),
                workdir: Path::new("/"),
            },
            &settings,
        );
        assert!(relative.is_err());
    }
}
