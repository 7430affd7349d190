//! Test helpers shared by the workspace's test suites (feature `testing`).

use std::path::PathBuf;

/// The environment variable that points at the reference vectors made with librosa,
/// pyroomacoustics and networkx (kept outside the repository; `.ci/run` sets it).
pub const TESTDATA_VAR: &str = "AVN_TESTDATA";

/// Locates a file or folder under the shared test-data folder.
///
/// Returns `None`, after printing a note, when `AVN_TESTDATA` is unset (a fresh clone without the
/// shared folder): the caller then skips its check.
///
/// # Panics
/// When `AVN_TESTDATA` is set but `relative` does not exist under it: CI sets the variable, and
/// there a missing reference file must fail the test rather than skip it.
pub fn testdata(relative: &str) -> Option<PathBuf> {
    let Some(root) = std::env::var_os(TESTDATA_VAR) else {
        eprintln!("note: {TESTDATA_VAR} is unset; skipping the check that needs {relative}");
        return None;
    };
    let path = PathBuf::from(root).join(relative);
    assert!(
        path.exists(),
        "{TESTDATA_VAR} is set but {} does not exist",
        path.display()
    );
    Some(path)
}
