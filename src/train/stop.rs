//! A clean stop on request: SIGTERM, SIGUSR1 (Slurm's warning before a time limit or a
//! preemption, `sbatch --signal=B:USR1@120`) or SIGINT (Ctrl-C) sets a flag; the run finishes
//! the update under way, writes a checkpoint at it and returns [`TrainError::Stopped`], which
//! `avn` turns into exit status [`EXIT_STOPPED`]. `--resume` then continues bit for bit. A second
//! Ctrl-C ends the process at once (status 130), for a stop that hangs.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The exit status of a run stopped by a signal with its checkpoint written: 75, `EX_TEMPFAIL`
/// of `sysexits.h` ("try again later"), which a Slurm task reads as "requeue me".
pub const EXIT_STOPPED: u8 = 75;

/// Whether a stop was asked for, and by which signal (shared with the signal handlers).
#[derive(Clone, Debug, Default)]
pub struct StopRequest {
    signal: Arc<AtomicUsize>,
}

impl StopRequest {
    /// A request nothing sets but [`StopRequest::request`] (the library's default).
    pub fn new() -> Self {
        Self::default()
    }

    /// A request set by SIGTERM, SIGINT and (on Unix) SIGUSR1; a second Ctrl-C exits at once
    /// with status 130. A repeated SIGTERM or SIGUSR1 does not: a scheduler may send one to
    /// every process of a job and the job's shell forward another, and its own SIGKILL after a
    /// grace period ends a stop that hangs.
    ///
    /// # Errors
    /// The OS refusing a signal handler.
    pub fn on_signals() -> std::io::Result<Self> {
        use signal_hook::consts::signal::{SIGINT, SIGTERM};
        let req = Self::new();
        let armed = Arc::new(AtomicBool::new(false));
        #[cfg(unix)]
        let signals = [SIGTERM, SIGINT, signal_hook::consts::signal::SIGUSR1];
        #[cfg(not(unix))]
        let signals = [SIGTERM, SIGINT];
        for sig in signals {
            if sig == SIGINT {
                // The shutdown first: it fires only once the first Ctrl-C has armed it.
                signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&armed))?;
                signal_hook::flag::register(sig, Arc::clone(&armed))?;
            }
            signal_hook::flag::register_usize(sig, Arc::clone(&req.signal), sig as usize)?;
        }
        Ok(req)
    }

    /// Asks for a stop as `signal` would (tests, or a caller's own reason).
    pub fn request(&self, signal: i32) {
        self.signal.store(signal.max(1) as usize, Ordering::SeqCst);
    }

    /// The signal that asked for a stop, if one did.
    pub fn requested(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }
}

/// A signal's name (`SIGTERM`), or its number.
pub fn signal_name(signal: i32) -> String {
    use signal_hook::consts::signal::{SIGINT, SIGTERM};
    match signal {
        SIGINT => "SIGINT".into(),
        SIGTERM => "SIGTERM".into(),
        #[cfg(unix)]
        signal_hook::consts::signal::SIGUSR1 => "SIGUSR1".into(),
        s => format!("signal {s}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_is_seen_by_every_clone() {
        let a = StopRequest::new();
        let b = a.clone();
        assert_eq!(b.requested(), None);
        let term = signal_hook::consts::signal::SIGTERM;
        a.request(term);
        assert_eq!(b.requested(), Some(term));
        assert_eq!(signal_name(term), "SIGTERM");
    }
}
