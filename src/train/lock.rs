//! One process per run folder: an exclusive advisory lock (`flock` on Unix, `LockFileEx` on
//! Windows, through `std::fs::File::try_lock`) on `<folder>/.avn.lock`, held for as long as the
//! [`FolderLock`] lives and released by the OS when the process ends, however it ends. The file
//! holds the holder's process id, so that the refusal can name it.

use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use super::error::{Result, TrainError, io};

/// The lock file's name inside a run folder (or an experiment's grid folder).
pub const LOCK_FILE: &str = ".avn.lock";

/// An exclusive lock on a folder, held until dropped.
#[derive(Debug)]
pub struct FolderLock {
    _file: std::fs::File,
    path: PathBuf,
}

impl FolderLock {
    /// Locks `dir` (which must exist) for this process, or fails at once when another process
    /// (or another lock of this one) holds it.
    ///
    /// # Errors
    /// [`TrainError::Locked`] naming the folder and the holder's process id;
    /// [`TrainError::Io`] when the lock file cannot be opened (a symlink there is refused).
    pub fn acquire(dir: &Path) -> Result<Self> {
        let path = dir.join(LOCK_FILE);
        avn_rl::files::refuse_symlink(&path)?;
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io(&path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                // The holder wrote its pid after locking; an empty file means it has just
                // locked and not written yet.
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                return Err(TrainError::Locked {
                    dir: dir.to_owned(),
                    holder: if holder.is_empty() {
                        "another process".into()
                    } else {
                        format!("process {holder}")
                    },
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(&path)(e)),
        }
        file.set_len(0).map_err(io(&path))?;
        file.rewind().map_err(io(&path))?;
        writeln!(file, "{}", std::process::id()).map_err(io(&path))?;
        file.sync_all().map_err(io(&path))?;
        Ok(Self { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_a_folder_is_refused_naming_the_holder_until_the_first_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let first = FolderLock::acquire(dir.path()).unwrap();
        let e = FolderLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains(&format!("process {}", std::process::id())) && e.contains("in use"),
            "{e}"
        );
        drop(first);
        FolderLock::acquire(dir.path()).unwrap();
    }
}
