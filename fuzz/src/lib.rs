//! Helpers shared by avn's fuzz targets.

use std::path::PathBuf;

/// Writes `bytes` to a file of this process's own (in `/dev/shm` where it exists, else the
/// temporary folder) named `name`, and returns its path: the readers under test take paths.
pub fn scratch_file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = if std::path::Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    let dir = dir.join(format!("avn-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let path = dir.join(name);
    std::fs::write(&path, bytes).expect("a scratch file");
    path
}
