//! One module per subcommand. Each returns the process exit code.

mod analyse;
mod bench;
mod calibrate;
mod compare;
mod controller;
mod plumbing;
mod run;
mod study;
mod sweep;
mod validate;

use crate::cli::{AnalyseCommand, Cli, Command, ControllerCommand, StudyCommand, SweepCommand};
use std::process::ExitCode;

/// Dispatches a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Controller(ControllerCommand::Report(args)) => controller::report(&args),
        Command::Controller(ControllerCommand::Presets(args)) => controller::presets(args.json),
        Command::Run(args) => run::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Analyse(AnalyseCommand::Dmd(args)) => analyse::dmd_command(&args),
        Command::Study(StudyCommand::Continuation(args)) => study::continuation::run(&args),
        Command::Study(StudyCommand::Bumps(args)) => study::bumps::run(&args),
        Command::Sweep(SweepCommand::Plan(args)) => sweep::plan(&args),
        Command::Sweep(SweepCommand::Run(args)) => sweep::run(&args),
        Command::Sweep(SweepCommand::Status(args)) => sweep::status(&args),
        Command::Sweep(SweepCommand::Slurm(args)) => sweep::slurm::run(&args),
        Command::Sweep(SweepCommand::Gather(args)) => sweep::gather(&args),
    }
}

/// Prints a serialisable value as one pretty JSON document.
pub fn print_json(value: &impl serde::Serialize) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
