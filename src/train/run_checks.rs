//! The checks a run's folder and settings pass before a run starts or resumes: one set for new
//! and resumed runs alike, and the refusal to start again a run whose checkpoints were removed.

use std::path::{Path, PathBuf};

use super::config::RunConfig;
use super::error::{Result, invalid, io};
use super::lock::LOCK_FILE;
use super::run_dir::checkpoints;
use super::sets::SetKeys;
use super::world::World;

/// The checks of a run's own settings, the same for a new run and a resumed one (a resumed
/// run's `config.toml` may have been edited since it started).
pub fn check_run_settings(cfg: &RunConfig) -> Result<()> {
    if cfg.train.checkpoint_interval == 0 {
        return Err(invalid(
            "train.checkpoint_interval",
            0,
            "must be at least 1",
        ));
    }
    if cfg.train.keep_checkpoints == Some(0) {
        return Err(invalid(
            "train.keep_checkpoints",
            0,
            "must be at least 1 (leave it out to keep every checkpoint)",
        ));
    }
    if let Some(r) = cfg.world.distance_reward_scale
        && !(r.is_finite() && r >= 0.0)
    {
        return Err(invalid(
            "world.distance_reward_scale",
            r,
            "must be finite and at least 0",
        ));
    }
    cfg.ppo.validate(cfg.train.n_envs)?;
    Ok(())
}

/// A resumed run with no checkpoint left starts again from its `config.toml`, which is right for
/// a run stopped before its first checkpoint and wrong for one whose checkpoints were removed: it
/// would replace `metrics.jsonl`, `best.avnckpt` and `test.json` with a run from update 0. The
/// latter is refused: when the run has a `test.json`, a `best.avnckpt` from after its first
/// checkpoint (one from before it is what a crash before that checkpoint leaves, and the restart
/// writes it again), or more lines of metrics than its checkpoint interval (the line after the
/// first checkpoint's; a crash between a line and its checkpoint leaves exactly that many).
pub(crate) fn refuse_restart_of_a_run_that_had_checkpoints(
    cfg: &RunConfig,
    dir: &Path,
) -> Result<()> {
    let lines = std::fs::read_to_string(dir.join("metrics.jsonl"))
        .map(|t| t.lines().filter(|l| !l.trim().is_empty()).count())
        .unwrap_or(0);
    let interval = cfg.train.checkpoint_interval;
    let best = dir.join("best.avnckpt");
    let late_best =
        best.exists() && avn_rl::checkpoint_update(&best).map_or(true, |u| u > interval);
    let test = dir.join("test.json");
    let had = if late_best {
        Some(format!(
            "it holds {}, made after its first checkpoint",
            best.display()
        ))
    } else if test.exists() {
        Some(format!("it holds {}", test.display()))
    } else if lines as u64 > interval {
        Some(format!(
            "its metrics.jsonl has {lines} updates, more than the checkpoint interval of {interval}"
        ))
    } else {
        None
    };
    match had {
        Some(why) => Err(invalid(
            "--resume",
            dir.display(),
            format!(
                "has no ckpt-<update>.avnckpt to continue from, yet {why}: its checkpoints were \
                 removed. Starting again from update 0 would replace its metrics, best \
                 checkpoint and test; restore a checkpoint, or train into a new --out"
            ),
        )),
        None => Ok(()),
    }
}

/// A new run's `--out`: absent, or an empty folder. The folder's lock file and the temporary
/// files a crash can leave (`.<name>.tmp`) do not count, so that a run killed while writing its
/// first file can be started again into the same folder.
pub(crate) fn check_new_run_folder(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(invalid("--out", dir.display(), "is a file, not a folder"));
    }
    if !dir.is_dir() {
        return Ok(());
    }
    let leftovers = dir.join("config.toml").exists()
        || dir.join("metrics.jsonl").exists()
        || !checkpoints(dir)?.is_empty();
    if leftovers {
        return Err(invalid(
            "--out",
            dir.display(),
            "already holds a run (config.toml, metrics.jsonl or checkpoints); pass --resume \
             to continue it or choose another --out",
        ));
    }
    for e in std::fs::read_dir(dir).map_err(io(dir))? {
        let name = e.map_err(io(dir))?.file_name();
        let name = name.to_string_lossy();
        if name != LOCK_FILE && !avn_rl::files::is_temp_name(&name) {
            return Err(invalid(
                "--out",
                dir.display(),
                format!(
                    "is a folder that is not empty and holds no avn run (it holds {name:?}); a \
                     run writes its files into a new or empty folder"
                ),
            ));
        }
    }
    Ok(())
}

/// A run folder to resume holds no symbolic link: every file avn writes there is its own, and
/// a link planted in its place would have a resume write outside the run.
pub(crate) fn refuse_links_in_run(dir: &Path) -> Result<()> {
    for e in std::fs::read_dir(dir).map_err(io(dir))? {
        let e = e.map_err(io(dir))?;
        if e.file_type().map_err(io(e.path()))?.is_symlink() {
            return Err(invalid(
                "--resume",
                dir.display(),
                format!(
                    "holds a symbolic link, {}: avn writes only its own regular files into a \
                     run folder; remove the link",
                    e.path().display()
                ),
            ));
        }
    }
    Ok(())
}

/// The checkpoint a finished run is tested with, from its own record: `best.avnckpt` when its
/// checkpoints name a best update (`best_update`), which that file must hold; else the newest
/// `ckpt-<update>`. A missing or stale best file is an error rather than a test of another
/// checkpoint under the best one's name.
pub(crate) fn run_tested_checkpoint(
    dir: &Path,
    best_update: Option<u64>,
) -> Result<Option<PathBuf>> {
    let Some(update) = best_update else {
        return Ok(checkpoints(dir)?.first().map(|c| c.1.clone()));
    };
    let best = dir.join("best.avnckpt");
    if !best.exists() {
        return Err(invalid(
            "best checkpoint",
            best.display(),
            format!(
                "is missing, yet the run's checkpoints record its best validation at update \
                 {update}; restore the file, or evaluate a numbered checkpoint with `avn eval`"
            ),
        ));
    }
    let holds = avn_rl::checkpoint_update(&best)?;
    if holds != update {
        return Err(invalid(
            "best checkpoint",
            best.display(),
            format!(
                "holds update {holds}, but the run's checkpoints record its best validation at \
                 update {update}: it is not this run's best (replaced, or left from another \
                 run); restore it, or evaluate a numbered checkpoint with `avn eval`"
            ),
        ));
    }
    Ok(Some(best))
}

/// The run's validation and test sets, checked in its `world` (a set with no episodes is never
/// built, so it is not checked); the training set is checked by `build_trainer`.
pub(crate) fn check_eval_sets(cfg: &RunConfig, world: &World) -> Result<()> {
    let e = &cfg.eval;
    for (keys, scenes, sounds, n) in [
        (SetKeys::VAL, &e.val_scenes, &e.val_sounds, e.val_episodes),
        (
            SetKeys::TEST,
            &e.test_scenes,
            &e.test_sounds,
            e.test_episodes,
        ),
    ] {
        if n > 0 {
            world.check_set(keys, scenes, sounds, n)?;
        }
    }
    Ok(())
}
