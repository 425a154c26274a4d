//! The cases: which benchmark runs on which set-up in the quick and the full suite, the
//! quantities compared and their tolerance.

use super::THICKNESS_M;
use super::benchmark::{Benchmark, Reference};
use super::measurement::Measured;
use super::setup::{Coupling, Setup};
use flowtank_fsi::coupling::SchemeChoice;
use flowtank_fsi::coupling::rod::{ImmersedParams, Section};
use flowtank_fsi::lbm::Outlet;

/// One case of the suite: a name, its set-up and how many flapping periods it measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// Case name.
    pub name: &'static str,
    /// The coupled run.
    pub setup: Setup,
    /// Periods of u_y(A) measured at the end.
    pub periods: usize,
}

/// The quantities and their units, in the order of [`quantities`].
pub const QUANTITIES: [(&str, &str); 5] = [
    ("uy_amplitude_m", "m"),
    ("uy_frequency_hz", "Hz"),
    ("ux_mean_m", "m"),
    ("drag_mean_n", "N/m"),
    ("lift_amplitude_n", "N/m"),
];

/// `(reference, measured)` of each of [`QUANTITIES`].
#[must_use]
pub fn quantities(reference: &Reference, m: &Measured) -> [(f64, f64); 5] {
    [
        (reference.uy_amplitude_m, m.uy_m[1]),
        (reference.uy_frequency_hz, m.uy_frequency_hz),
        (reference.ux_mean_m, m.ux_m[0]),
        (reference.drag_mean_n, m.drag_n[0]),
        (reference.lift_amplitude_n, m.lift_n[1]),
    ]
}

/// Relative tolerance of every quantity (docs/fsi-benchmarks.md §3: Cosserat rod + IB-LBM, 10 %).
pub const TOLERANCE: f64 = 0.10;

/// FSI2 at `cells` per diameter for `duration_s`: the contour section, multi-direct
/// forcing, no added mass (rho_s h = 200 kg/m per metre of depth).
#[must_use]
pub fn fsi2(cells: usize, elements: usize, duration_s: f64) -> Setup {
    Setup {
        benchmark: Benchmark::Fsi2,
        cells_per_diameter: cells,
        mean_velocity_lattice: 0.04,
        trt_magic: 0.25,
        elements,
        lattice_steps_per_rod_step: 2,
        added_mass_kg_m: 0.0,
        section: Section::contour(THICKNESS_M),
        duration_s,
        implicitness: 0.7,
        ramp_s: 0.0,
        outlet: Outlet::Convective,
        hold_s: 0.0,
        correct_added_mass: true,
        forcing: ImmersedParams {
            scheme: SchemeChoice::MultiDirect,
            ..ImmersedParams::default()
        },
        coupling: Coupling::Staggered,
    }
}

/// FSI3 at 30 cells per diameter with the staggered coupling (the only resolution it holds,
/// docs/validation/turek-hron.md §15; [`fsi3_sub_iterated`] runs finer) for `duration_s`, the
/// bar held for the first 0.3 s (released into the impulsive start it diverges, §9).
#[must_use]
pub fn fsi3(duration_s: f64) -> Setup {
    Setup {
        benchmark: Benchmark::Fsi3,
        hold_s: 0.3,
        ..fsi2(30, 30, duration_s)
    }
}

/// The sub-iterated coupling of the FSI3 grid study: a residual of 1e-3 of the nodes' step
/// (1e-4 moves the quantities by less than 0.1 %, docs/validation/turek-hron.md §17), at most
/// 20 passes (none of a run reaches 7).
pub const SUB_ITERATED: Coupling = Coupling::SubIterated {
    tolerance: 1e-3,
    max_iterations: 20,
};

/// FSI3 at `cells` per diameter with the sub-iterated coupling, which holds it at 36 and 40
/// cells where the staggered one diverges at release (docs/validation/turek-hron.md §15, §17).
#[must_use]
pub fn fsi3_sub_iterated(cells: usize, duration_s: f64) -> Setup {
    Setup {
        cells_per_diameter: cells,
        coupling: SUB_ITERATED,
        ..fsi3(duration_s)
    }
}

/// The FSI3 grid study's resolutions [cells per diameter], finest first (the full suite).
pub const FSI3_GRIDS: [usize; 3] = [40, 36, 30];

/// The name of FSI3's sub-iterated case at `cells` per diameter.
#[must_use]
pub fn fsi3_grid_name(cells: usize) -> &'static str {
    match cells {
        40 => "turek-hron-fsi3-40-cells",
        36 => "turek-hron-fsi3-36-cells",
        _ => "turek-hron-fsi3-30-cells-sub-iterated",
    }
}

/// The cases of the full or the quick suite (the quick one: FSI2 at 20 cells per diameter,
/// FSI3 over a shorter run; the full one adds FSI3's grid study with the sub-iterated
/// coupling; all against the benchmark's 10 %).
#[must_use]
pub fn variants(quick: bool) -> Vec<Variant> {
    // FSI3 over 4.5 s in both suites: the staggered run at 30 cells gives the same five values
    // to four digits after 4.5 s as after 6 s (docs/validation/turek-hron.md §3), so the full
    // suite spends its time on finer grids rather than on a longer run.
    let fsi3_duration_s = 4.5;
    let fsi2_setup = if quick {
        fsi2(20, 24, 8.0)
    } else {
        fsi2(30, 30, 12.0)
    };
    let mut out = vec![
        Variant {
            name: "turek-hron-fsi2",
            setup: fsi2_setup,
            periods: 2,
        },
        Variant {
            name: "turek-hron-fsi3",
            setup: fsi3(fsi3_duration_s),
            periods: 3,
        },
    ];
    if !quick {
        out.extend(FSI3_GRIDS.iter().map(|&cells| Variant {
            name: fsi3_grid_name(cells),
            setup: fsi3_sub_iterated(cells, fsi3_duration_s),
            periods: 3,
        }));
    }
    out
}
