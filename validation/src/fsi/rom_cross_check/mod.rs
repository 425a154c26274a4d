//! The reduced-order flow model against the lattice-Boltzmann tank, on the same prescribed
//! body kinematics at each of the tank's five speeds, each model against its own linear
//! theory (docs/validation/rom-cross-check.md).
//!
//! A pipeline of four stages, one file each: the prescribed midline motion
//! (`kinematics.rs`), the linear (strip and plate) theories computed from it
//! (`linear_theory.rs`), both models run on it and reduced to thrust and lateral-force
//! harmonics (`measurement.rs`), and the rows with reference, tolerance and source
//! (`cases.rs`); this file holds the suite entry, [`cases()`]. The same runs without pass or
//! fail, at any grid, amplitude and speeds, are a study ([`run_study`], `study.rs`).
//!
//! Cases (`fsi` suite; the tolerances and why each is what it is: docs/validation/rom-cross-check.md §5):
//! - `rom-cross-check-small-amplitude`: A_tip = 4 mm in still water, where both theories hold:
//!   the ROM's lateral force against the strip theory (5 %), the tank's against the plate
//!   theory by a grid study (full: the 2/4/8 mm Richardson extrapolation within its GCI;
//!   quick: the error shrinking from 8 to 4 mm), and the phase between the two models against
//!   the theories' (15 deg);
//! - `rom-cross-check-<U>cm_s` at each tank speed, the robot's amplitude: each model's mean
//!   thrust (positive in still water, falling with U), the lattice's thrust with the ROM's sign,
//!   each model's lateral-force amplitude at most its own linear theory, the lattice's at least
//!   the ROM's and the two pointing the same way (the order the theories give: no band on
//!   their ratio or phase), the coupling's momentum balance (1e-9) and no-slip error (5 %);
//! - `rom-cross-check-straight-body-32.6cm_s`: the straight body at rest in the top speed's
//!   stream, both drags against Blasius' laminar friction (the ROM's within its stated model,
//!   the tank's above it and shrinking with the cell: not in the asymptotic range, so the
//!   trend is tested, not a band).
//!
//! Grids: quick 150 cells across the 0.6 m test section (dx = 4 mm), 1.0 m long, 2 start-up +
//! 2 measured periods; full 300 cells (2 mm, the tank scenario's), 2 + 4 periods (run times
//! in docs/validation/rom-cross-check.md §5).

mod cases;
mod kinematics;
mod linear_theory;
mod measurement;
mod study;

pub use cases::SPEEDS_M_S;
pub use kinematics::Motion;
pub use linear_theory::LinearTheory;
pub use measurement::{BODY_STEP_S, Measurement, ModelForces, Setup, full, quick, run};
pub use study::{Study, StudyRow, run_study, study_table};

use super::SUITE;
use crate::lbm::Backend;
use crate::{Case, SuiteOptions};
use flowtank_fsi::Water;

/// The cross-check cases: a small-amplitude wave in still water against each model's linear
/// theory, the robot's wave at each tank speed (both models, their differences), and the
/// straight body's drag at the top speed.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let backend = match Backend::for_cases(options, SUITE, &["rom-cross-check"]) {
        Ok(b) => b,
        Err(failed) => return failed,
    };
    let motion = match Motion::default_fish() {
        Ok(m) => m,
        Err(e) => {
            return vec![Case::failed(
                SUITE,
                "rom-cross-check",
                "default fish body",
                1.0,
                "-",
                &e,
            )];
        }
    };
    let setup = if options.quick { quick() } else { full() };
    let placement = &backend.single;
    let rho = Water::default().density_kg_m3;
    let grid = format!(
        "{} cells across 0.6 m (dx = {:.1} mm), {:.1} m test section, {} start-up + {} measured periods, {} backend",
        setup.cells_across,
        600.0 / setup.cells_across as f64,
        setup.length_m,
        setup.startup_periods,
        setup.measured_periods,
        backend.name()
    );
    let mut out = Vec::new();
    cases::small_amplitude_cases(&motion, &setup, placement, &grid, &mut out);
    cases::speed_cases(&motion, &setup, placement, &grid, rho, &mut out);
    cases::straight_body_cases(&motion, &setup, placement, &grid, rho, &mut out);
    out
}
