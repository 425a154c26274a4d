//! Validation suites of flowtank. Each suite is a module with `cases(options)`, and each case
//! compares a measured quantity with an independent reference (analytic solution, published
//! benchmark value, high-precision computation) whose source it names.

pub mod body;
pub mod case;
pub mod controller;
pub mod convergence;
pub mod fsi;
pub mod fsi3d;
pub mod lbm;
pub mod lbm3d;

pub use case::{Case, CaseBuilder, Comparison};

/// Options common to all suites.
#[derive(Debug, Clone, Copy, Default)]
pub struct SuiteOptions {
    /// Run the quick subset (what CI runs) instead of the full suite.
    pub quick: bool,
    /// Run the lattice-Boltzmann cases on the GPU path (f32 on the device) instead of the CPU.
    pub gpu: bool,
}

/// A runnable suite.
pub struct Suite {
    pub name: &'static str,
    pub description: &'static str,
    pub run: fn(SuiteOptions) -> Vec<Case>,
}

/// Every suite, in the order `flowtank validate` runs them.
pub const SUITES: &[Suite] = &[
    Suite {
        name: "controller",
        description: "Padé approximants, the modal LRLES realisation, gain mapping and closed-loop behaviour of PID and PID-LRLES",
        run: controller::cases,
    },
    Suite {
        name: "body",
        description: "Cosserat rod statics, large deflection, modes, energy, Turek-Hron CSM; pneumatics and bend sensor",
        run: body::cases,
    },
    Suite {
        name: "lbm",
        description: "D2Q9 lattice Boltzmann: Poiseuille with the bounce-back slip, Taylor-Green and Womersley convergence orders, mass conservation, Schäfer-Turek cylinder benchmarks, the tank mid-plane at Re 7.5e4 with a fixed plate",
        run: lbm::cases,
    },
    Suite {
        name: "lbm3d",
        description: "D3Q19 lattice Boltzmann (CPU): square-duct Poiseuille against White's series, 3D Taylor-Green energy decay, convergence orders and GCI, mass conservation with every wall kind",
        run: lbm3d::cases,
    },
    Suite {
        name: "fsi",
        description: "Immersed-boundary coupling: oscillating cylinder against Morison/Stokes-Wang, Turek-Hron FSI2/FSI3, reduced-order model cross-check",
        run: fsi::cases,
    },
    Suite {
        name: "fsi3d",
        description: "The fish in the 3D tank: the body's torsion under a couple at the fin against the rod's static solution (the published 3D cases are not in it yet)",
        run: fsi3d::cases,
    },
];

/// Looks a suite up by name.
pub fn suite(name: &str) -> Option<&'static Suite> {
    SUITES.iter().find(|s| s.name == name)
}
