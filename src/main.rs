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
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
