//! `flowtank run [SCENARIO]`: checks the scenario once, then runs the study it describes.
//!
//! - [`campaign`]: the paper's protocol (trials of the fish under each controller at each flow
//!   speed), with progress bars, Ctrl-C handling, recordings and the report;
//! - [`channel`]: a lattice-Boltzmann channel with a fixed obstacle and no body (forces and
//!   snapshots per speed).

mod campaign;
mod channel;

use super::plumbing::output_dir;
use crate::cli::RunArgs;
use flowtank::campaign::Campaign;
use flowtank::scenario::{LoadedScenario, Study};
use std::process::ExitCode;

/// Runs a scenario (the embedded paper campaign without one).
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let loaded = match &args.scenario {
        Some(path) => LoadedScenario::from_file(path)?,
        None => LoadedScenario::paper_campaign()?,
    };
    let checked = loaded.check(args.backend)?;
    let name = checked
        .scenario()
        .name
        .clone()
        .unwrap_or_else(|| "scenario".into());
    let out_dir = output_dir(args.out.as_deref(), &name);
    if let Some(lattice) = &checked.lattice
        && !args.json
    {
        eprintln!("lattice-Boltzmann backend: {}", lattice.description);
    }
    match checked.study {
        Study::Trials => campaign::run(&Campaign::plan(checked), args, &name, &out_dir),
        Study::Channel => channel::run(&checked, args, &name, &out_dir),
    }
}
