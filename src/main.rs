//! The `avn` command-line tool: argument parsing and composition only; the work is done by the
//! library crates.

// A command-line tool prints its results on standard output.
#![allow(clippy::print_stdout)]

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    avn::malloc::reexec_with_tunables();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => std::process::ExitCode::SUCCESS,
        Err(e) if is_stop(&e) => {
            eprintln!("{}", chain_message(&e));
            std::process::ExitCode::from(avn::train::EXIT_STOPPED)
        }
        Err(e) => {
            eprintln!("error: {}", chain_message(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and its causes joined by ": ", skipping a cause whose text the message before it
/// already contains (our errors print their source, and also expose it as `source()`).
fn chain_message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !out.contains(&text) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&text);
        }
    }
    out
}

/// A run stopped by a signal with its checkpoint written (exit status 75, not 1).
fn is_stop(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<avn::train::TrainError>()
            .is_some_and(|t| t.stopped().is_some())
    })
}

/// Output piped into `head` and closed early is not an error of ours.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    let pipe = Some(std::io::ErrorKind::BrokenPipe);
    e.chain().any(|c| {
        // serde_json's writer wraps the io::Error in its own error type.
        c.downcast_ref::<std::io::Error>().map(std::io::Error::kind) == pipe
            || c.downcast_ref::<serde_json::Error>()
                .and_then(serde_json::Error::io_error_kind)
                == pipe
    })
}
