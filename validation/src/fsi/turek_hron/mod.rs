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
//! (explicit, staggered coupling). The fluid inside the contour moves with the bar, so the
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
//! - FSI3 only at 30 cells per diameter, the one resolution found stable (§15, §16).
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
pub use cases::{QUANTITIES, TOLERANCE, Variant, fsi2, fsi3, quantities, variants};
pub use coupled_run::simulate;
pub use measurement::{History, Measured, Sample};
pub use planar::planar;
pub use setup::Setup;

use super::SUITE;
use crate::lbm::Backend;
use crate::lbm::schafer_turek::{CENTER_M, DIAMETER_M};
use crate::{Case, CaseBuilder, SuiteOptions};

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
    for v in &variants {
        let reference = v.setup.benchmark.reference();
        let result =
            simulate(&backend.single, &v.setup).and_then(|h| h.measure(v.periods).map(|m| (h, m)));
        match result {
            Ok((h, m)) => {
                let source = format!(
                    "{}; model: {} ({} backend, {:.0} s wall, {} lattice steps)",
                    v.setup.benchmark.source(),
                    v.setup.describe(),
                    backend.name(),
                    h.wall_s,
                    h.lattice_steps
                );
                let b = CaseBuilder {
                    suite: SUITE,
                    case: v.name,
                    source: &source,
                };
                for ((q, unit), (r, x)) in QUANTITIES.iter().zip(quantities(&reference, &m)) {
                    out.push(b.relative(q, r, x, TOLERANCE, unit));
                }
            }
            Err(e) => {
                for ((q, unit), (r, _)) in QUANTITIES.iter().zip(quantities(
                    &reference,
                    &Measured {
                        ux_m: [f64::NAN; 2],
                        uy_m: [f64::NAN; 2],
                        uy_frequency_hz: f64::NAN,
                        drag_n: [f64::NAN; 2],
                        lift_n: [f64::NAN; 2],
                        periods: 0,
                    },
                )) {
                    out.push(Case::failed(SUITE, v.name, q, r, unit, &e));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bar_spans_the_benchmark_geometry() {
        assert!((root_x_m() - 0.248_989_8).abs() < 1e-7);
        assert!((bar_length_m() - 0.351_010_2).abs() < 1e-7);
    }
}
