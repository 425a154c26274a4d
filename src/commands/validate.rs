//! `flowtank validate`: runs suites and prints reference, measured, tolerance per case.

use super::print_json;
use crate::cli::ValidateArgs;
use anyhow::bail;
use flowtank_validation::{Case, Comparison, SUITES, SuiteOptions, suite};
use std::process::ExitCode;

/// Runs the selected suites; exit 1 if any case fails. With `--study`, runs that study.
pub fn run(args: &ValidateArgs) -> anyhow::Result<ExitCode> {
    if let Some(name) = &args.study {
        return study(name, args);
    }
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

/// `validate --study NAME`: a study's rows (no pass or fail; exit 0 when it ran).
fn study(name: &str, args: &ValidateArgs) -> anyhow::Result<ExitCode> {
    use flowtank::scenario::speed_m_s;
    use flowtank_validation::fsi::rom_cross_check::{Study, run_study, study_table};
    use flowtank_validation::lbm::Backend;
    if name != "rom-cross-check" {
        bail!("unknown study `{name}`; studies: rom-cross-check");
    }
    let settings = &args.study_settings;
    let mut study = Study::new(args.quick);
    if let Some(n) = settings.cells_across {
        study.setup.cells_across = n;
    }
    if let Some(n) = settings.startup_periods {
        study.setup.startup_periods = n;
    }
    if let Some(n) = settings.measured_periods {
        study.setup.measured_periods = n;
    }
    if let Some(a) = settings.tip_amplitude_m {
        study.tip_amplitude_m = a;
    }
    if let Some(v) = &settings.speeds_cm_s {
        study.speeds_m_s = v.iter().map(|&u| speed_m_s(u)).collect();
    }
    let options = SuiteOptions {
        quick: args.quick,
        gpu: args.backend == flowtank_fsi::lbm::BackendChoice::Gpu,
    };
    let backend = Backend::of(options)?;
    if !args.json {
        eprintln!("running study `{name}`: {study:?}");
    }
    let rows = run_study(&study, &backend.single).map_err(|e| anyhow::anyhow!("{e}"))?;
    if args.json {
        print_json(&serde_json::json!({ "study": name, "rows": rows }))?;
    } else {
        print!("{}", study_table(&rows));
    }
    Ok(ExitCode::SUCCESS)
}
