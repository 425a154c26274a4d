//! What `flowtank study continuation` writes and prints: continuation.csv (one row per speed
//! step), continuation.json (the same, the hysteresis rows and the options) and the figure,
//! each written whole or not at all (`write_atomically`).

use crate::cli::ContinuationArgs;
use anyhow::Context;
use flowtank::analysis::bumps::DEFAULT_BAND_HZ;
use flowtank::analysis::continuation::{BLOCKS, Estimate, Hysteresis, StepSummary};
use flowtank::campaign::journal::write_atomically;
use flowtank::report::continuation_figure;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The sweep as asked for.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SweepOptions {
    pub from_cm_s: f64,
    pub to_cm_s: f64,
    pub step_cm_s: f64,
    pub settle_s: f64,
    pub dwell_s: f64,
}

impl SweepOptions {
    /// The options, with the settle and dwell times checked (the speeds are checked where the
    /// sweep is laid out).
    pub fn from_args(args: &ContinuationArgs) -> anyhow::Result<Self> {
        if !(args.settle_s.is_finite() && args.settle_s >= 0.0) {
            anyhow::bail!("--settle-s {}: must be >= 0 s", args.settle_s);
        }
        if !(args.dwell_s.is_finite() && args.dwell_s > 0.0) {
            anyhow::bail!("--dwell-s {}: must be > 0 s", args.dwell_s);
        }
        Ok(Self {
            from_cm_s: args.from_cm_s,
            to_cm_s: args.to_cm_s,
            step_cm_s: args.step_cm_s,
            settle_s: args.settle_s,
            dwell_s: args.dwell_s,
        })
    }
}

/// continuation.json.
#[derive(Debug, Serialize)]
pub struct Report {
    pub scenario: String,
    /// The scenario's file (or the embedded default).
    pub origin: String,
    pub controller: String,
    pub drive: &'static str,
    /// The open loop's command.
    pub command: Option<f64>,
    pub options: SweepOptions,
    pub planned_steps: usize,
    pub completed: bool,
    pub cancelled: bool,
    /// The solver's failure after the last finished step.
    pub failure: Option<String>,
    /// The closed loop's warm-up [s] (0 in open loop).
    pub warmup_s: f64,
    pub warmup_steady: bool,
    pub wall_s: f64,
    pub steps: Vec<StepSummary>,
    pub hysteresis: Hysteresis,
    pub figures: Vec<PathBuf>,
}

/// Writes the CSV, the figure (when a step finished) and the JSON into `dir`; returns the
/// report with the figures' paths.
pub fn write_outputs(mut report: Report, dir: &Path) -> anyhow::Result<Report> {
    let csv = dir.join("continuation.csv");
    write_atomically(&csv, csv_text(&report.steps).as_bytes())
        .with_context(|| format!("cannot write {}", csv.display()))?;
    if !report.steps.is_empty() {
        report.figures =
            continuation_figure(&report.steps, &report.hysteresis, &dir.join("continuation"))?;
    }
    let json = dir.join("continuation.json");
    write_atomically(&json, serde_json::to_string_pretty(&report)?.as_bytes())
        .with_context(|| format!("cannot write {}", json.display()))?;
    Ok(report)
}

/// The CSV's columns; an empty field is a value the dwell does not allow.
pub const CSV_HEADER: &str = "step,direction,speed_cm_s,mean_deflection_rad,mean_deflection_se_rad,\
mean_envelope_rad,mean_envelope_se_rad,tail_amplitude_m,tail_amplitude_se_m,\
flapping_frequency_hz,flapping_frequency_se_hz,bump_frequency_hz,bump_resolution_hz,\
bump_line_resolved,bump_band_power_rad2,bump_band_power_se_rad2,flapping_cycles,blocks";

fn field(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v:.6e}"))
}

fn csv_text(steps: &[StepSummary]) -> String {
    let mut text = format!("{CSV_HEADER}\n");
    for s in steps {
        let pair = |e: &Estimate| format!("{},{}", field(e.value), field(e.standard_error));
        let bump = s.bump.map_or_else(
            || ",,,,".to_owned(),
            |b| {
                format!(
                    "{:.6},{:.6},{},{:.6e},{:.6e}",
                    b.frequency_hz,
                    b.resolution_hz,
                    b.line_resolved,
                    b.band_power_rad2,
                    b.band_power_standard_error_rad2
                )
            },
        );
        let _ = writeln!(
            text,
            "{},{},{:.4},{},{},{},{},{bump},{},{}",
            s.step,
            s.direction.name(),
            100.0 * s.flow_speed_m_s,
            pair(&s.mean_deflection_rad),
            pair(&s.mean_envelope_rad),
            pair(&s.tail_amplitude_m),
            pair(&s.flapping_frequency_hz),
            s.flapping_cycles,
            s.mean_deflection_rad.blocks
        );
    }
    text
}

fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// A few lines: what ran, the ranges of the quantities, the branch changes, where the files are.
pub fn print_summary(r: &Report, dir: &Path) {
    let o = &r.options;
    let drive = match r.command {
        Some(c) => format!("open loop at command {c:.4}"),
        None => format!("closed loop (warm-up {:.2} s)", r.warmup_s),
    };
    println!(
        "U continuation of {} ({}), {drive}: {} of {} speed steps ({}..{} cm/s by {} cm/s, up \
         then down), settle {} s + dwell {} s each; {:.1} s wall",
        r.scenario,
        r.controller,
        r.steps.len(),
        r.planned_steps,
        o.from_cm_s,
        o.to_cm_s,
        o.step_cm_s,
        o.settle_s,
        o.dwell_s,
        r.wall_s
    );
    let range = |name: &str, unit: &str, scale: f64, get: fn(&StepSummary) -> Option<f64>| {
        if let Some((lo, hi)) = span(r.steps.iter().filter_map(get)) {
            println!("  {name:<22} {:.4} .. {:.4} {unit}", lo * scale, hi * scale);
        }
    };
    range("mean deflection", "rad", 1.0, |s| {
        s.mean_deflection_rad.value
    });
    range("mean envelope", "rad", 1.0, |s| s.mean_envelope_rad.value);
    range("tail amplitude (p-p)", "cm", 100.0, |s| {
        s.tail_amplitude_m.value
    });
    range("flapping frequency", "Hz", 1.0, |s| {
        s.flapping_frequency_hz.value
    });
    range("bump frequency", "Hz", 1.0, |s| {
        s.bump.map(|b| b.frequency_hz)
    });
    let bumps: Vec<_> = r.steps.iter().filter_map(|s| s.bump).collect();
    if let Some(b) = bumps.first() {
        println!(
            "  bump: {:.1}-{:.1} Hz band, PSD bins {:.3} Hz apart; a line above the floor at {} \
             of {} steps",
            DEFAULT_BAND_HZ.0,
            DEFAULT_BAND_HZ.1,
            b.resolution_hz,
            bumps.iter().filter(|b| b.line_resolved).count(),
            bumps.len()
        );
    }
    let h = &r.hysteresis;
    let changed: Vec<String> = h
        .rows
        .iter()
        .filter(|row| row.branch_change)
        .map(|row| {
            let v = format!("{:.4}", 100.0 * row.flow_speed_m_s);
            v.trim_end_matches('0').trim_end_matches('.').to_owned()
        })
        .collect();
    println!(
        "  hysteresis: {} speeds in both sweeps, standard errors over up to {BLOCKS} blocks, \
         family-wise false-alarm rate {:.0} % per quantity: {}",
        h.rows.len(),
        100.0 * h.family_alpha,
        if changed.is_empty() {
            "no branch change".to_owned()
        } else {
            format!("a branch change at {} cm/s", changed.join(", "))
        }
    );
    if r.cancelled {
        println!("interrupted: the finished speed steps are written");
    }
    println!("outputs in {}", dir.display());
}
