//! `flowtank run [SCENARIO]`: checks the scenario once, then runs the study it describes.
//!
//! - [`campaign`]: the paper's protocol (trials of the fish under each controller at each flow
//!   speed), with progress bars, Ctrl-C handling, recordings and the report;
//! - [`channel`]: a lattice-Boltzmann channel with a fixed obstacle and no body (forces and
//!   snapshots per speed);
//! - [`sweep`]: a scenario with `[sweep]` axes, planned, run and gathered in its folder.

mod campaign;
mod channel;
mod channel3d;
mod speeds;
mod sweep;

use super::plumbing::output_dir;
use crate::cli::RunArgs;
use anyhow::Context;
use flowtank::campaign::journal::Journal;
use flowtank::campaign::{Campaign, TrialResult};
use flowtank::scenario::{LoadedScenario, Study};
use std::process::ExitCode;

/// Runs a scenario (the embedded paper campaign without one), or completes an interrupted
/// run (`--resume DIR`).
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    if let Some(folder) = &args.resume
        && folder.join("plan.json").is_file()
    {
        return sweep::run(args, None, Some(folder));
    }
    let journal = args.resume.as_deref().map(Journal::in_folder);
    let loaded = match (&journal, &args.scenario) {
        (Some(j), _) => {
            let text = j.scenario_text().context(
                "--resume needs the output folder of a `flowtank run` (its journal/ holds the \
                 scenario)",
            )?;
            LoadedScenario::from_text(format!("{} (journal)", j.scenario_path().display()), text)?
        }
        (None, Some(path)) => LoadedScenario::from_file(path)?,
        (None, None) => LoadedScenario::paper_campaign()?,
    };
    if loaded.scenario.sweep.is_some() {
        return sweep::run(args, Some(loaded), None);
    }
    let checked = loaded.check(args.backend)?;
    let name = checked
        .scenario()
        .name
        .clone()
        .unwrap_or_else(|| "scenario".into());
    let out_dir = match &args.resume {
        Some(dir) => dir.clone(),
        None => output_dir(args.out.as_deref(), &name),
    };
    if let Some(free) = super::plumbing::free_bytes(&out_dir) {
        checked.check_snapshot_room(free)?;
    }
    if journal.is_some() && checked.study != Study::Trials {
        anyhow::bail!("--resume completes trial campaigns; a channel study is rerun whole");
    }
    if let Some(lattice) = &checked.lattice
        && !args.json
    {
        eprintln!("lattice-Boltzmann backend: {}", lattice.description);
    }
    match checked.study {
        Study::Trials => {
            let campaign = Campaign::plan(checked);
            let prior = match &journal {
                Some(j) => kept_trials(j, &campaign)?,
                None => Vec::new(),
            };
            campaign::run(&campaign, args, &name, &out_dir, prior)
        }
        Study::Channel => channel::run(&checked, args, &name, &out_dir),
        Study::Channel3 => channel3d::run(&checked, args, &name, &out_dir),
    }
}

/// The journal's trials, each checked against the campaign's plan (the same trial, the same
/// seeds): a journal from another scenario or version is refused, not mixed in. A trial whose
/// recording was lost (a full disk) is not kept: the resume runs it again.
fn kept_trials(journal: &Journal, campaign: &Campaign) -> anyhow::Result<Vec<TrialResult>> {
    let mut kept = journal.results()?;
    kept.retain(|r| r.recording_error.is_none());
    for r in &kept {
        let planned = campaign.trials.get(r.spec.index);
        if planned != Some(&r.spec) {
            anyhow::bail!(
                "the journal's trial {} does not match the scenario's plan (another scenario, \
                 seed or flowtank version): start a new run instead of resuming",
                r.spec.index
            );
        }
    }
    Ok(kept)
}
