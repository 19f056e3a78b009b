//! The `volscope` binary: headless rendering, baking and benchmarks.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Interrupted (Ctrl-C, SIGTERM): remove the hidden temporary of a write in
    // progress, as a failed write does, then exit as a shell does on SIGINT. If
    // the handler cannot be installed the default (exit at once) stays.
    let _ = ctrlc::set_handler(|| {
        volscope::output::remove_unfinished_writes();
        std::process::exit(130);
    });
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("volscope: error: {}", message(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes joined by ": ", leaving out a cause whose text the
/// message already ends with (library errors name their cause in their own
/// message, and also report it as their `source`).
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.ends_with(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}
