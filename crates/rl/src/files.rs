//! Every write avn makes into a run folder goes through this module: whole files replaced
//! atomically ([`write_atomic`]), lines appended ([`AppendFile`]), and neither ever follows a
//! symbolic link planted in the folder.
//!
//! The commit protocol is the one PyTorch users rely on with `torch.save` into a temporary file
//! and `os.replace`: a crash at any point leaves either the old file or the new one, never a
//! half-written one. Temporary files are created exclusively (`O_CREAT | O_EXCL`, which refuses
//! any existing entry, a symlink included) after a stale one from an earlier crash is unlinked
//! (unlinking removes a link, not its target). A file of the run that is itself a symlink is
//! refused rather than replaced or written through.
//!
//! With the `fault-injection` feature (test builds only), `AVN_FAULT_AT_WRITE=k` aborts the
//! process at the k-th write point (counted from 1) of this module, so that a test can crash a
//! run at every point a crash can hit and check what `--resume` makes of it.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// The error for a path that is a symbolic link.
fn symlink_refused(path: &Path) -> Error {
    Error::Io {
        path: path.to_owned(),
        source: std::io::Error::other(
            "is a symbolic link; avn writes its run files only as regular files and does not \
             follow links inside a run folder (remove the link)",
        ),
    }
}

/// Fails when `path` exists and is a symbolic link (a dangling one included).
///
/// # Errors
/// [`Error::Io`] naming the link.
pub fn refuse_symlink(path: &Path) -> Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => Err(symlink_refused(path)),
        _ => Ok(()),
    }
}

/// The temporary name beside `path`: `.<name>.tmp` in the same folder.
pub fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Whether `name` is one of this module's temporary names (what a crash can leave behind).
pub fn is_temp_name(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp")
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, created
/// exclusively, flushed and synced, then renamed over `path`, and the folder synced so that
/// the rename itself survives a power cut (where the platform lets a folder be opened).
///
/// # Errors
/// [`Error::Io`] naming the file, also when `path` is a symbolic link.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    refuse_symlink(path)?;
    let tmp = temp_name(path);
    fault_point(&tmp);
    match std::fs::remove_file(&tmp) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(Error::io(&tmp)(e)),
    }
    let mut f = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(Error::io(&tmp))?;
    f.write_all(bytes).map_err(Error::io(&tmp))?;
    f.sync_all().map_err(Error::io(&tmp))?;
    drop(f);
    fault_point(path);
    std::fs::rename(&tmp, path).map_err(Error::io(path))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    if let Ok(d) = File::open(dir) {
        d.sync_all().map_err(Error::io(dir))?;
    }
    Ok(())
}

/// A file opened for appending, never through a symbolic link (`metrics.jsonl`).
#[derive(Debug)]
pub struct AppendFile {
    file: File,
    path: PathBuf,
}

impl AppendFile {
    /// Opens (creating) `path` for appending.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file, also when it is a symbolic link.
    pub fn open(path: &Path) -> Result<Self> {
        refuse_symlink(path)?;
        let mut options = OpenOptions::new();
        options.create(true).append(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            options.custom_flags(libc::O_NOFOLLOW);
        }
        let file = options.open(path).map_err(|e| {
            if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
                symlink_refused(path)
            } else {
                Error::io(path)(e)
            }
        })?;
        Ok(Self {
            file,
            path: path.to_owned(),
        })
    }

    /// Appends `bytes` in one write.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub fn append(&mut self, bytes: &[u8]) -> Result<()> {
        fault_point(&self.path);
        self.file.write_all(bytes).map_err(Error::io(&self.path))
    }
}

/// A point where a crash can hit a run: with the `fault-injection` feature and
/// `AVN_FAULT_AT_WRITE=k`, the k-th call aborts the process (after saying where on stderr).
#[cfg(feature = "fault-injection")]
pub fn fault_point(what: &Path) {
    use std::sync::OnceLock;
    use std::sync::atomic::{AtomicU64, Ordering};
    static AT: OnceLock<Option<u64>> = OnceLock::new();
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let at = *AT.get_or_init(|| {
        std::env::var("AVN_FAULT_AT_WRITE")
            .ok()
            .and_then(|v| v.parse().ok())
    });
    let n = COUNT.fetch_add(1, Ordering::SeqCst) + 1;
    if at == Some(n) {
        eprintln!(
            "fault injection: abort at write point {n} ({})",
            what.display()
        );
        std::process::abort();
    }
}

/// A point where a crash can hit a run (a no-op without the `fault-injection` feature).
#[cfg(not(feature = "fault-injection"))]
#[inline(always)]
pub fn fault_point(_what: &Path) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_planted_temp_link_is_replaced_and_its_target_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let outside = dir.path().join("outside.txt");
        std::fs::write(&outside, b"keep").unwrap();
        let run = dir.path().join("run");
        std::fs::create_dir(&run).unwrap();
        let target = run.join("ckpt-4.avnckpt");
        std::os::unix::fs::symlink(&outside, temp_name(&target)).unwrap();
        write_atomic(&target, b"new").unwrap();
        assert_eq!(std::fs::read(&outside).unwrap(), b"keep");
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert!(!temp_name(&target).exists());
    }

    #[cfg(unix)]
    #[test]
    fn a_file_that_is_a_link_is_refused_for_both_kinds_of_write() {
        let dir = tempfile::tempdir().unwrap();
        let outside = dir.path().join("outside.txt");
        std::fs::write(&outside, b"keep").unwrap();
        let link = dir.path().join("curves.png");
        std::os::unix::fs::symlink(&outside, &link).unwrap();
        let e = write_atomic(&link, b"x").unwrap_err().to_string();
        assert!(
            e.contains("symbolic link") && e.contains("curves.png"),
            "{e}"
        );
        let e = AppendFile::open(&link).unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read(&outside).unwrap(), b"keep");
    }

    #[test]
    fn appends_accumulate() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("metrics.jsonl");
        AppendFile::open(&p).unwrap().append(b"a\n").unwrap();
        AppendFile::open(&p).unwrap().append(b"b\n").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "a\nb\n");
        assert!(is_temp_name(".ckpt-3.avnckpt.tmp") && !is_temp_name("ckpt-3.avnckpt"));
    }
}
