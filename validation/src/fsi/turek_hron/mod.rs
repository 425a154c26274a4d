//! Turek & Hron's FSI2 and FSI3: an elastic bar clamped behind the Schäfer-Turek cylinder,
//! flapping in the cylinder's wake (S. Turek, J. Hron, "Proposal for numerical benchmarking
//! of fluid-structure interaction between an elastic object and laminar incompressible flow",
//! in Bungartz & Schäfer (eds.), Fluid-Structure Interaction, LNCSE 53, Springer 2006,
//! pp. 371-385; docs/fsi-benchmarks.md §1).
//!
//! Geometry: the channel [0, 2.5] x [0, 0.41] m, the cylinder of radius 0.05 m at (0.2, 0.2),
//! the bar of thickness h = 0.02 m from the circle (x = 0.2 + sqrt(0.05^2 - 0.01^2) = 0.24899)
//! to x = 0.6 (free length 0.35101 m), point A = (0.6, 0.2) its tip's centre. Parabolic inflow
//! of mean speed U_bar, rho_f = 1000, nu_f = 1e-3. FSI2: rho_s = 1e4, mu_s = 0.5e6, U_bar = 1
//! (Re 100); FSI3: rho_s = 1e3, mu_s = 2e6, U_bar = 2 (Re 200); nu_s = 0.4. Reported as T&H
//! do: mean = (max + min) / 2 and amplitude = (max - min) / 2 over the last periods of
//! u_y(A), the frequency from the upward crossings of u_y(A) through its mean.
//!
//! **Model** (docs/validation/turek-hron.md §2). The lattice of the Schäfer-Turek cases
//! ([`CylinderChannel`](crate::lbm::schafer_turek::CylinderChannel): D2Q9 incompressible TRT,
//! the parabolic velocity inlet, the convective outlet, Bouzidi bounce-back on the cylinder).
//! The bar is a Cosserat rod per unit depth (plane strain, `E' = E / (1 - nu^2)`,
//! `EI = E' h^3 / 12`, shear `5/6 mu h`, clamped at its root along +x), kept in the x-y plane
//! ([`planar`]), immersed through its contour (markers on both faces, retracted 0.3 cells into
//! the bar as Breugem 2012 does, and on the tip; multi-direct forcing, Peskin's 4-point
//! kernel), closed up to the cylinder. Each rod step runs 2 lattice steps with the markers
//! carried along the nodes' velocities and gives the rod their mean force and couple
//! (explicit, staggered coupling; or sub-iterated, [`Coupling::SubIterated`]: the step
//! repeated from a lattice checkpoint until the bar's end nodes agree with where the markers
//! went). The fluid inside the contour moves with the bar, so the
//! markers' force includes its inertia: the bar's hydrodynamic force is `F_IB + rho_f h a`
//! per length (Uhlmann 2005; h the bar's thickness), `a` over the last rod step, and the rod
//! receives that. Drag and lift are the cylinder's momentum-exchange force plus the bar's
//! (plus what the bar's kernels put into the cylinder), in N per metre of depth.
//!
//! **Why so** (each choice measured on these cases; the figures, the attempts and what they
//! gave are in docs/validation/turek-hron.md):
//! - the markers reach the cylinder, the part of a kernel inside it putting its force into the
//!   cylinder: dropping them leaves a slot through the root that stops the shedding (§4);
//! - the contour is retracted 0.3 cells: the diffuse interface's surface lies 0.3-0.4 cells
//!   outside the markers, and an unretracted bar is hydrodynamically a cell thicker and
//!   hardly sheds (§5, §7);
//! - the bar receives the markers' couples, their forces sitting on the faces (§6);
//! - the inflow starts at full speed, and FSI3's light bar is held straight for 0.3 s (§9);
//! - the incompressible TRT: the compressible one's rigid-bar drag is +16 % (§10);
//! - the rod is projected on the plane every step: a 0.2 Hz twist mode grows from round-off
//!   (§11);
//! - contour, not midline, markers: a plate of ~2 cells is too thin a bar (§12);
//! - multi-direct forcing and no added-mass correction: conjugate residuals make FSI3 diverge
//!   at release (§13);
//! - rod implicitness 0.7 damps the stiff axial modes that the lagged forcing grows (§14);
//! - the staggered coupling holds FSI3 only at 30 cells per diameter (§15); the full suite's
//!   grid study (30, 36, 40 cells) sub-iterates each step with Aitken relaxation (§17), and
//!   judges each quantity by how its grids converge (oscillating: the finest value within 10 %
//!   plus half their range).
//!
//! Measured: quick and full suites, FSI2 and FSI3, all five quantities within the benchmark's
//! 10 % (docs/validation/turek-hron.md §3).
//!
//! The pipeline, one file each: the benchmark's parameters and published values
//! (`benchmark.rs`), the coupled run's set-up (`setup.rs`), the rod's projection on the plane
//! (`planar.rs`), the coupled run itself (`coupled_run.rs`), the benchmark's quantities from
//! its history (`measurement.rs`), and the case set-ups with their quantities and tolerance
//! (`cases.rs`); this file holds the geometry and the suite entry, [`cases()`].

mod benchmark;
mod cases;
mod coupled_run;
mod measurement;
mod planar;
mod setup;

pub use benchmark::{Benchmark, Reference};
pub use cases::{
    FSI3_GRIDS, QUANTITIES, SUB_ITERATED, TOLERANCE, Variant, fsi2, fsi3, fsi3_grid_name,
    fsi3_sub_iterated, quantities, variants,
};
pub use coupled_run::simulate;
pub use measurement::{History, Measured, Sample};
pub use planar::planar;
pub use setup::{Coupling, Setup};

use super::SUITE;
use crate::convergence::{ConvergenceKind, IB_LBM_ORDER_RANGE, three_grid_estimate};
use crate::lbm::Backend;
use crate::lbm::schafer_turek::{CENTER_M, DIAMETER_M};
use crate::{Case, CaseBuilder, SuiteOptions};
use flowtank_fsi::lbm::{Placement, Precision};

/// Channel length [m].
pub const LENGTH_M: f64 = 2.5;
/// Fluid density [kg/m^3].
pub const FLUID_DENSITY_KG_M3: f64 = 1000.0;
/// Kinematic viscosity [m^2/s].
pub const VISCOSITY_M2_S: f64 = 1e-3;
/// The bar's thickness [m].
pub const THICKNESS_M: f64 = 0.02;
/// Point A at rest: the tip's centre [m].
pub const POINT_A_M: [f64; 2] = [0.6, 0.2];
/// The solid's Poisson ratio.
pub const POISSON: f64 = 0.4;
/// T&H's inflow ramp `(1 - cos(pi t / 2)) / 2` [s] ([`Setup::ramp_s`]; the cases start at
/// full speed instead, docs/validation/turek-hron.md §9).
pub const RAMP_S: f64 = 2.0;

/// Where the bar leaves the cylinder, `0.2 + sqrt(0.05^2 - 0.01^2)` [m].
#[must_use]
pub fn root_x_m() -> f64 {
    let r = 0.5 * DIAMETER_M;
    let half = 0.5 * THICKNESS_M;
    CENTER_M[0] + (r * r - half * half).sqrt()
}

/// The bar's free length [m].
#[must_use]
pub fn bar_length_m() -> f64 {
    POINT_A_M[0] - root_x_m()
}

/// The Turek-Hron FSI cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let variants = variants(options.quick);
    let names: Vec<&str> = variants.iter().map(|v| v.name).collect();
    let backend = match Backend::for_cases(options, SUITE, &names) {
        Ok(b) => b,
        Err(failed) => return failed,
    };
    let mut out = Vec::new();
    let mut grid_study: Vec<(usize, Measured)> = Vec::new();
    for v in &variants {
        let reference = v.setup.benchmark.reference();
        // a sub-iterated run repeats its steps from a checkpoint, which only the CPU lattice
        // keeps: it runs there whatever the suite's backend (its source says so)
        let (placement, backend_name) = match v.setup.coupling {
            Coupling::SubIterated { .. } => (Placement::Cpu(Precision::F32), "cpu (f32)"),
            Coupling::Staggered => (backend.single.clone(), backend.name()),
        };
        let result =
            simulate(&placement, &v.setup).and_then(|h| h.measure(v.periods).map(|m| (h, m)));
        let in_study = FSI3_GRIDS.iter().any(|&c| fsi3_grid_name(c) == v.name);
        match result {
            Ok((h, m)) => {
                let passes = match v.setup.coupling {
                    Coupling::Staggered => String::new(),
                    Coupling::SubIterated { .. } => format!(
                        ", {:.2} lattice passes per rod step on average, at most {:.0}, {} steps \
                         at the pass limit",
                        h.passes[0], h.passes[1], h.unconverged.0
                    ),
                };
                let source = format!(
                    "{}; model: {} ({backend_name} backend, {:.0} s wall, {} lattice steps{passes})",
                    v.setup.benchmark.source(),
                    v.setup.describe(),
                    h.wall_s,
                    h.lattice_steps
                );
                let b = CaseBuilder {
                    suite: SUITE,
                    case: v.name,
                    source: &source,
                };
                if in_study {
                    // a grid of the study: it must run to the end and flap periodically; its
                    // values are judged by the study (a lone grid of a study that converges
                    // by oscillation is not a measure of the model's error)
                    out.push(b.at_least(
                        "periods_measured",
                        v.periods as f64,
                        m.periods as f64,
                        "1",
                    ));
                    grid_study.push((v.setup.cells_per_diameter, m));
                } else {
                    for ((q, unit), (r, x)) in QUANTITIES.iter().zip(quantities(&reference, &m)) {
                        out.push(b.relative(q, r, x, TOLERANCE, unit));
                    }
                }
            }
            Err(e) if in_study => out.push(Case::failed(
                SUITE,
                v.name,
                "periods_measured",
                v.periods as f64,
                "1",
                &e,
            )),
            Err(e) => {
                for ((q, unit), (r, _)) in QUANTITIES
                    .iter()
                    .zip(quantities(&reference, &Measured::missing()))
                {
                    out.push(Case::failed(SUITE, v.name, q, r, unit, &e));
                }
            }
        }
    }
    if !options.quick {
        out.extend(grid_study_cases(&grid_study));
    }
    out
}

/// FSI3's three-grid study of each quantity over [`FSI3_GRIDS`]
/// ([`three_grid_estimate`]): where the grids are asymptotic, the Richardson extrapolation
/// within the benchmark's 10 % plus the fine grid's GCI; where they oscillate or are monotone
/// outside the method's orders, the finest grid's value within 10 % plus half the three values'
/// range (Stern et al. 2001); grids that diverge fail, naming their values.
fn grid_study_cases(measured: &[(usize, Measured)]) -> Vec<Case> {
    const NAME: &str = "turek-hron-fsi3-grid-study";
    let reference = Benchmark::Fsi3.reference();
    let at = |cells: usize| measured.iter().find(|(c, _)| *c == cells).map(|(_, m)| m);
    let runs: Option<Vec<&Measured>> = FSI3_GRIDS.iter().map(|&c| at(c)).collect();
    let Some(runs) = runs else {
        return QUANTITIES
            .iter()
            .zip(quantities(&reference, &Measured::missing()))
            .map(|((q, unit), (r, _))| {
                Case::failed(
                    SUITE,
                    NAME,
                    &format!("{q} (grid study)"),
                    r,
                    unit,
                    "a grid of the study did not run to the end (its own case says why)",
                )
            })
            .collect();
    };
    let h = FSI3_GRIDS.map(|c| 1.0 / c as f64);
    let per_grid: Vec<[(f64, f64); 5]> = runs.iter().map(|m| quantities(&reference, m)).collect();
    let mut out = Vec::new();
    for (k, (q, unit)) in QUANTITIES.iter().enumerate() {
        let r = per_grid[0][k].0;
        let f = [per_grid[0][k].1, per_grid[1][k].1, per_grid[2][k].1];
        let quantity = format!("{q} (grid study)");
        let Some(g) = three_grid_estimate(h, f, IB_LBM_ORDER_RANGE) else {
            out.push(Case::failed(
                SUITE,
                NAME,
                &quantity,
                r,
                unit,
                &format!("the grids {FSI3_GRIDS:?} cells per diameter diverge: {f:?} {unit}"),
            ));
            continue;
        };
        let how = match g.kind {
            ConvergenceKind::Asymptotic { estimate } => format!(
                "Richardson extrapolation at the observed order {:.2}, its uncertainty the fine \
                 grid's GCI {:.1} % (Celik, Ghia, Roache & Freitas, J. Fluids Eng. 130, 078001, \
                 2008)",
                estimate.observed_order,
                100.0 * g.uncertainty
            ),
            ConvergenceKind::MonotoneOutsideRange { observed_order } => format!(
                "monotone at an observed order {observed_order:.2}, outside the method's \
                 {IB_LBM_ORDER_RANGE:?}: not asymptotic, so the finest grid's value, its \
                 uncertainty half the three values' range, {:.1} %",
                100.0 * g.uncertainty
            ),
            ConvergenceKind::Oscillatory | ConvergenceKind::Divergent => format!(
                "oscillatory convergence: the finest grid's value, its uncertainty half the three \
                 values' range, {:.1} % (Stern, Wilson, Coleman & Paterson, J. Fluids Eng. 123, \
                 793-802, 2001)",
                100.0 * g.uncertainty
            ),
        };
        let source = format!(
            "{}; FSI3 at {FSI3_GRIDS:?} cells per diameter (sub-iterated coupling): {f:?} {unit}; \
             {how}; tolerance the benchmark's 10 % (docs/fsi-benchmarks.md §3) plus that \
             uncertainty",
            Benchmark::Fsi3.source(),
        );
        out.push(
            CaseBuilder {
                suite: SUITE,
                case: NAME,
                source: &source,
            }
            .relative(&quantity, r, g.value, TOLERANCE + g.uncertainty, unit),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fsi3_measured(values: [f64; 5]) -> Measured {
        Measured {
            ux_m: [values[2], 0.0],
            uy_m: [0.0, values[0]],
            uy_frequency_hz: values[1],
            drag_n: [values[3], 0.0],
            lift_n: [0.0, values[4]],
            periods: 3,
        }
    }

    #[test]
    fn the_grid_study_judges_each_quantity_by_how_its_grids_converge() {
        // FSI3 as measured at 40, 36 and 30 cells (docs/validation/turek-hron.md §17)
        let measured = [
            (
                40,
                fsi3_measured([35.06e-3, 5.3435, -2.914e-3, 466.52, 141.19]),
            ),
            (
                36,
                fsi3_measured([35.82e-3, 5.3377, -3.046e-3, 473.44, 145.96]),
            ),
            (
                30,
                fsi3_measured([33.65e-3, 5.2944, -2.714e-3, 466.07, 142.61]),
            ),
        ];
        let cases = grid_study_cases(&measured);
        assert_eq!(cases.len(), 5);
        assert!(cases.iter().all(|c| c.pass), "{cases:#?}");
        // the oscillating u_y amplitude is judged on the finest grid, within 10 % plus half the
        // range: (35.82 - 33.65) / 2 / 35.06
        let uy = &cases[0];
        assert_eq!(uy.measured, 35.06e-3);
        assert!((uy.tolerance - (0.10 + 1.085e-3 / 35.06e-3)).abs() < 1e-12);
        // a finest grid 20 % off fails although the coarser ones bracket the reference
        let off = [
            (
                40,
                fsi3_measured([41.3e-3, 5.3435, -2.914e-3, 466.52, 141.19]),
            ),
            measured[1],
            measured[2],
        ];
        assert!(!grid_study_cases(&off)[0].pass);
        // a missing grid fails every quantity
        assert!(grid_study_cases(&measured[..2]).iter().all(|c| !c.pass));
    }

    #[test]
    fn the_bar_spans_the_benchmark_geometry() {
        assert!((root_x_m() - 0.248_989_8).abs() < 1e-7);
        assert!((bar_length_m() - 0.351_010_2).abs() < 1e-7);
    }
}
