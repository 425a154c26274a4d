//! flowtank: fluid-structure co-simulation testbed for soft robotic swimmers.
//!
//! The CLI is the only part of flowtank that talks to the user: commands in `commands/` run
//! the solvers and controllers of the workspace crates and print human text or, with `--json`,
//! one JSON document on stdout.

mod cli;
mod commands;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match commands::run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes on one line, each said once: an error whose message already
/// holds its cause's (`cannot write X: No space left on device`) does not repeat it.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}
