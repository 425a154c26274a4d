//! `flowtank validate`: runs suites and prints reference, measured, tolerance per case.

use super::print_json;
use crate::cli::ValidateArgs;
use anyhow::bail;
use flowtank_validation::{Case, Comparison, SUITES, SuiteOptions, suite};
use std::process::ExitCode;

/// Runs the selected suites; exit 1 if any case fails.
pub fn run(args: &ValidateArgs) -> anyhow::Result<ExitCode> {
    let selected: Vec<_> = match &args.suite {
        Some(name) => match suite(name) {
            Some(s) => vec![s],
            None => {
                let names: Vec<_> = SUITES.iter().map(|s| s.name).collect();
                bail!("unknown suite `{name}`; suites: {}", names.join(", "));
            }
        },
        None => SUITES.iter().collect(),
    };
    use flowtank_fsi::lbm::gpu::{Selected, select_backend};
    let gpu = match select_backend(args.backend)? {
        Selected::Gpu(ctx) => {
            if !args.json {
                eprintln!("lattice-Boltzmann cases on the GPU: {}", ctx.adapter());
            }
            true
        }
        Selected::Cpu { reason } => {
            if !args.json && args.backend != flowtank_fsi::lbm::BackendChoice::Cpu {
                eprintln!("lattice-Boltzmann cases on the CPU: {reason}");
            }
            false
        }
    };
    let options = SuiteOptions {
        quick: args.quick,
        gpu,
    };
    let mut cases: Vec<Case> = Vec::new();
    for s in selected {
        if !args.json {
            eprintln!(
                "running suite `{}`{}: {}",
                s.name,
                if args.quick { " (quick)" } else { "" },
                s.description
            );
        }
        cases.extend((s.run)(options));
    }
    let failed = cases.iter().filter(|c| !c.pass).count();
    if args.json {
        print_json(&serde_json::json!({ "cases": cases }))?;
    } else {
        println!(
            "{:<11} {:<28} {:<46} {:>14} {:>14} {:>10} {:<6} result",
            "suite", "case", "quantity", "reference", "measured", "tolerance", "unit"
        );
        for c in &cases {
            let tolerance = match c.comparison {
                Comparison::Absolute => format!("{:.2e}", c.tolerance),
                Comparison::Relative => format!("{:.2e}r", c.tolerance),
                Comparison::AtMost => "<= ref".to_owned(),
                Comparison::AtLeast => ">= ref".to_owned(),
            };
            println!(
                "{:<11} {:<28} {:<46} {:>14.6e} {:>14.6e} {:>10} {:<6} {}",
                c.suite,
                c.case,
                c.quantity,
                c.reference,
                c.measured,
                tolerance,
                c.unit,
                if c.pass { "pass" } else { "FAIL" }
            );
            if !c.pass {
                println!("    source: {}", c.source);
            }
        }
        println!("{} passed, {} failed", cases.len() - failed, failed);
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
