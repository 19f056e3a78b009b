//! The `volscope` binary: headless rendering, baking and benchmarks.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("volscope: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
