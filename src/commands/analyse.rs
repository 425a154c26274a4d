//! `flowtank analyse dmd FILE`: the exact DMD of a recorded field stack
//! ([`flowtank::analysis::dmd`]), read by [`flowtank::record::field_stack`] from a `.npy`
//! stack or by [`flowtank::record::grid_stack`] from a trial recording's `/flow/grid`; writes
//! `dmd.json`, the leading modes' real and imaginary parts as `.npy` stacks and the figure
//! (`dmd.png`, `dmd.svg`).

use super::plumbing::{output_dir, writable_dir};
use super::print_json;
use crate::cli::DmdArgs;
use anyhow::{Context, bail};
use flowtank::analysis::dmd::{
    BopDmd, BopDmdOptions, DmdOptions, OptimizedDmd, OptimizedDmdOptions, RankChoice, bop_dmd, dmd,
    optimized_dmd,
};
use flowtank::record::field_stack::{Crop, FieldStack, StackRequest, read_field_stack};
use flowtank::record::grid_stack::{GridRequest, grid_geometry_beside, read_grid_stack};
use flowtank::record::write_npy;
use flowtank::report::{ModeShape, dmd_figure};
use std::path::PathBuf;
use std::process::ExitCode;

/// Parses `A..B`.
fn frame_range(text: &str) -> anyhow::Result<[usize; 2]> {
    let (a, b) = text
        .split_once("..")
        .with_context(|| format!("--frames {text}: write it as A..B (first..end, end excluded)"))?;
    let parse = |x: &str| {
        x.trim()
            .parse::<usize>()
            .with_context(|| format!("--frames {text}: `{x}` is not a frame index"))
    };
    Ok([parse(a)?, parse(b)?])
}

/// Runs the decomposition.
pub fn dmd_command(args: &DmdArgs) -> anyhow::Result<ExitCode> {
    let from_recording = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
    let path = match &args.field {
        Some(field) if !from_recording => {
            let name = args
                .file
                .file_name()
                .and_then(|n| n.to_str())
                .context("the file has no name to add the field to")?;
            args.file.with_file_name(format!("{name}_{field}.npy"))
        }
        _ => args.file.clone(),
    };
    let region_m = match &args.crop {
        None => None,
        Some(r) if r.len() == 4 => Some([r[0], r[1], r[2], r[3]]),
        Some(r) => bail!("--crop {r:?}: give four values, x_min,x_max,y_min,y_max [m]"),
    };
    let rank = match (args.rank, args.energy) {
        (Some(r), _) => RankChoice::Fixed(r),
        (None, Some(e)) => RankChoice::EnergyFraction(e),
        (None, None) => RankChoice::OptimalHardThreshold,
    };
    let frames_range = args.frames.as_deref().map(frame_range).transpose()?;
    let stack = if from_recording {
        if args.dx_m.is_some() || args.origin_m.is_some() {
            bail!(
                "--dx-m and --origin-m are for a .npy stack: a recording's grids carry their own \
                 cell size and corner"
            );
        }
        read_grid_stack(
            &path,
            &GridRequest {
                field: args.field.as_deref(),
                dt_s: args.dt,
                frames: frames_range,
                region_m,
            },
        )?
    } else {
        // the crop's placement: given, or the recording's beside the stack
        let crop = match (region_m, args.dx_m, &args.origin_m) {
            (None, _, _) => None,
            (Some(region_m), Some(dx_m), Some(o)) if o.len() == 2 => Some(Crop {
                region_m,
                dx_m,
                origin_m: [o[0], o[1]],
            }),
            (Some(region_m), None, None) => match grid_geometry_beside(&path)? {
                Some((dx_m, origin_m)) => Some(Crop {
                    region_m,
                    dx_m,
                    origin_m,
                }),
                None => bail!(
                    "--crop needs the grid's placement: no trial recording (`<prefix>.mcap`) \
                     beside {} has it; give --dx-m D and --origin-m X,Y",
                    path.display()
                ),
            },
            _ => bail!(
                "--crop x_min,x_max,y_min,y_max needs both --dx-m D and --origin-m X,Y (two \
                 values), or neither (then the recording beside the stack gives them)"
            ),
        };
        let request = StackRequest {
            dt_s: args.dt,
            frames: frames_range,
            crop,
        };
        read_field_stack(&path, &request)?
    };
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("stack")
        .to_owned();
    let out_dir = output_dir(args.out.as_deref(), &format!("dmd-{stem}"));
    writable_dir(&out_dir)?;
    let frames = stack.frame_slices();
    let options = DmdOptions {
        subtract_mean: args.subtract_mean,
        rank,
        hankel_delays: args.delays,
    };
    let result = dmd(&frames, stack.dt_s, &options).with_context(|| path.display().to_string())?;
    let (optimized, bagged) = fitted(args, &frames, &stack, rank)?;
    let kept: Vec<usize> = (0..result.modes.len().min(args.modes)).collect();
    let modes = result
        .modes(&frames, &kept)
        .with_context(|| path.display().to_string())?;
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let mut shape = vec![kept.len()];
    if args.delays > 1 {
        shape.push(args.delays);
    }
    shape.extend(&stack.frame_shape);
    let mut written: Vec<PathBuf> = Vec::new();
    for (name, part) in [("modes_re.npy", 0), ("modes_im.npy", 1)] {
        #[allow(clippy::cast_possible_truncation)] // written as float32, as the stacks are
        let values: Vec<f32> = modes
            .iter()
            .flat_map(|m| {
                m.iter()
                    .map(move |z| if part == 0 { z.re } else { z.im } as f32)
            })
            .collect();
        let p = out_dir.join(name);
        write_npy(&p, &shape, &values).with_context(|| format!("cannot write {}", p.display()))?;
        written.push(p);
    }
    // the figure's shapes: the leading oscillatory modes (positive frequency) by energy
    let mut oscillatory: Vec<usize> = (0..result.modes.len())
        .filter(|&k| result.modes[k].frequency_hz > 0.0)
        .collect();
    oscillatory.sort_by_key(|&k| result.modes[k].energy_rank);
    oscillatory.truncate(3);
    let shape_values = result
        .modes(&frames, &oscillatory)
        .with_context(|| path.display().to_string())?;
    let shapes: Vec<ModeShape> = oscillatory
        .iter()
        .zip(&shape_values)
        .map(|(&index, values)| ModeShape { index, values })
        .collect();
    let figures = dmd_figure(
        &result,
        &shapes,
        &stack.frame_shape,
        args.mark_hz,
        &out_dir.join("dmd"),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    written.extend(figures);
    let summary = serde_json::json!({
        "file": path,
        "dt_s": stack.dt_s,
        "dt_source": stack.dt_source,
        "first_frame": stack.first_frame,
        "frame_shape": stack.frame_shape,
        "crop_start_cells": stack.crop_start_cells,
        "dmd": result,
        "optimized": optimized,
        "bagging": bagged,
        "modes_written": kept,
        "files": written,
    });
    let json_path = out_dir.join("dmd.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    if args.json {
        print_json(&summary)?;
    } else {
        println!(
            "{}: {} frames of {:?} every {:.6} s (from {}), rank {} ({})",
            path.display(),
            stack.frames,
            stack.frame_shape,
            stack.dt_s,
            stack.dt_source,
            result.rank.rank,
            result.rank.reason
        );
        println!("mode  frequency [Hz]  growth [1/s]  |lambda|  amplitude  energy rank");
        for (k, m) in result.modes.iter().enumerate().take(20) {
            println!(
                "{k:4}  {:14.5}  {:12.5}  {:8.5}  {:9.3e}  {:11}",
                m.frequency_hz, m.growth_rate_1_s, m.eigenvalue_abs, m.amplitude, m.energy_rank
            );
        }
        if let Some(o) = &optimized {
            println!(
                "optimized DMD ({} iterations, {}converged, residual {:.3e}):",
                o.iterations,
                if o.converged { "" } else { "not " },
                o.residual
            );
            println!("mode  frequency [Hz]  growth [1/s]  amplitude  energy rank");
            for (k, m) in o.modes.iter().enumerate().take(20) {
                println!(
                    "{k:4}  {:14.5}  {:12.5}  {:9.3e}  {:11}",
                    m.frequency_hz, m.growth_rate_1_s, m.amplitude, m.energy_rank
                );
            }
        }
        if let Some(b) = &bagged {
            println!(
                "bagged over {} subsets of {} frames ({} fitted, seed {}):",
                b.trials, b.subset_frames, b.fitted_trials, b.seed
            );
            println!("mode  frequency [Hz] (mean +- std)  growth [1/s] (mean +- std)");
            for (k, e) in b.eigenvalues.iter().enumerate().take(20) {
                println!(
                    "{k:4}  {:12.5} +- {:9.2e}  {:12.5} +- {:9.2e}",
                    e.frequency_hz_mean,
                    e.frequency_hz_std,
                    e.growth_rate_1_s_mean,
                    e.growth_rate_1_s_std
                );
            }
        }
        println!(
            "reconstruction error {:.3e}; outputs in {}",
            result.reconstruction_error,
            out_dir.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Optimized DMD and its bagging, when asked for, at the exact DMD's rank rule.
fn fitted(
    args: &DmdArgs,
    frames: &[&[f32]],
    stack: &FieldStack,
    rank: RankChoice,
) -> anyhow::Result<(Option<OptimizedDmd>, Option<BopDmd>)> {
    if !(args.optimized || args.bagging.is_some()) {
        return Ok((None, None));
    }
    if args.delays > 1 {
        bail!("--optimized and --bagging fit the frames themselves: drop --delays");
    }
    let times_s: Vec<f64> = (0..frames.len())
        .map(|k| (stack.first_frame + k) as f64 * stack.dt_s)
        .collect();
    let options = OptimizedDmdOptions {
        subtract_mean: args.subtract_mean,
        rank,
        ..OptimizedDmdOptions::default()
    };
    let file = stack.file.display().to_string();
    match args.bagging {
        Some(trials) => {
            let b = bop_dmd(
                frames,
                &times_s,
                &BopDmdOptions {
                    optimized: options,
                    trials,
                    fraction: args.bagging_fraction,
                    seed: args.seed,
                },
            )
            .with_context(|| file.clone())?;
            Ok((Some(b.reference.clone()), Some(b)))
        }
        None => Ok((
            Some(optimized_dmd(frames, &times_s, &options).with_context(|| file)?),
            None,
        )),
    }
}
