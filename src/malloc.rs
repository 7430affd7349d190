//! glibc's allocator settings for the learner's large, short-lived tensors.
//!
//! A PPO step of the paper network allocates and frees a few dozen buffers of 10–200 MB
//! (activations, their gradients, patch matrices). With glibc's defaults each buffer above
//! 32 MB is a fresh `mmap` and goes back to the system when freed, so every step pays a page
//! fault and a page clear for each 4 KB of them, again and again: measured on the 2-core
//! machine, the paper preset's PPO step took 2276 ms with the defaults and 1454 ms with the
//! heap kept (`docs/benchmarks.md`). glibc reads its settings only when a process starts, from
//! `GLIBC_TUNABLES`, so [`reexec_with_tunables`] restarts the program once with them set.
//!
//! The price: memory freed by the learner stays with the process (its peak, a few GB for the
//! paper preset) instead of going back to the system.

/// The settings: no `mmap` below 2 GB, never trim the heap.
pub const TUNABLES: &str =
    "glibc.malloc.mmap_threshold=2147483647:glibc.malloc.trim_threshold=4294967295";

/// Set (to anything) to keep glibc's defaults: [`reexec_with_tunables`] then does nothing.
pub const OPT_OUT: &str = "AVN_DEFAULT_MALLOC";

/// Replaces the running program by itself with [`TUNABLES`] added to `GLIBC_TUNABLES`, unless
/// they (or other malloc tunables) are already there, [`OPT_OUT`] is set, or this is not a
/// glibc Linux build. Call it first thing in `main`: on success it does not return (the same
/// process, arguments and environment carry on from the start); on failure it prints a note
/// and returns, and the program runs with the defaults.
pub fn reexec_with_tunables() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        use std::os::unix::process::CommandExt;
        if std::env::var_os(OPT_OUT).is_some() {
            return;
        }
        let current = std::env::var("GLIBC_TUNABLES").unwrap_or_default();
        if current.contains("glibc.malloc.") {
            return;
        }
        let Ok(exe) = std::env::current_exe() else {
            return;
        };
        let mut args = std::env::args_os();
        let argv0 = args.next().unwrap_or_else(|| exe.clone().into_os_string());
        let value = if current.is_empty() {
            TUNABLES.to_owned()
        } else {
            format!("{current}:{TUNABLES}")
        };
        let err = std::process::Command::new(&exe)
            .arg0(argv0)
            .args(args)
            .env("GLIBC_TUNABLES", value)
            .exec();
        eprintln!(
            "note: could not restart {} with glibc malloc tunables ({err}); running with the \
             defaults (slower learning)",
            exe.display()
        );
    }
}
