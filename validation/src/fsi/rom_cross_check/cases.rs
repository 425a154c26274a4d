//! The rows of the cross-check: each quantity with its reference (the linear theory, a bound
//! or the other model), tolerance and source. The measured figures the sources quote were
//! measured as docs/validation/rom-cross-check.md §5 records.

use super::kinematics::Motion;
use super::linear_theory::LinearTheory;
use super::measurement::{Measurement, Setup, run, wrap};
use crate::convergence::three_grids;
use crate::fsi::SUITE;
use crate::{Case, CaseBuilder, Comparison};
use flowtank_fsi::lbm::Placement;
use flowtank_fsi::{FlowError, Water};

/// The tank's bulk speeds [m/s] (the paper's 0, 5.10, 13.6, 22.7, 32.6 cm/s).
pub const SPEEDS_M_S: [f64; 5] = [0.0, 0.051, 0.136, 0.227, 0.326];

/// A speed in cm/s as the paper writes it (0, 5.10, 13.6, 22.7, 32.6).
fn speed_label(speed_m_s: f64) -> String {
    let cm = speed_m_s * 100.0;
    if cm == 0.0 {
        "0".into()
    } else if cm < 10.0 {
        format!("{cm:.2}")
    } else {
        format!("{cm:.1}")
    }
}

/// The coarsest grid of a grid study [cells across the 0.6 m section]: 8 mm cells, 29 along
/// the body. Coarser grids are not in the asymptotic range (the plate force's 12/8/4 mm
/// extrapolate to +18 % with a GCI of 10 %, 8/4/2 mm to -5 % with 23 %;
/// docs/validation/rom-cross-check.md §5).
const COARSEST_GRID_CELLS: usize = 75;

/// The observed order of a grid study must lie within half an order of the method's formal
/// orders, first (the immersed boundary's diffuse interface) to second (the lattice); outside
/// it the grids are not in the asymptotic range (Celik et al. 2008).
const ORDER_RANGE: [f64; 2] = [0.5, 2.5];

/// The kinematics and the two models, as every row's source names them.
const WHAT: &str = "prescribed travelling wave y = A_tip (s/L)^2 sin(omega t - k s) on the default \
     fish midline (A_tip 40 mm, f 1.2 Hz, wavelength 1.5 L, 1 ms body steps), the reduced-order \
     model (rom: elongated-body theory + resistive drag, no body-carried added mass, no inflow \
     turbulence) against the lattice tank (lbm: 2D mid-plane, Smagorinsky BGK, forces strip-scaled \
     by the local height, added-mass stabilisation off)";

/// Still water, tip amplitude 4 mm: each model against its own linear theory.
pub(super) fn small_amplitude_cases(
    motion: &Motion,
    setup: &Setup,
    placement: &Placement,
    grid: &str,
    out: &mut Vec<Case>,
) {
    let case = "rom-cross-check-small-amplitude";
    let small = Motion {
        tip_amplitude_m: 0.004,
        ..motion.clone()
    };
    let theory = small.linear_theory(0.0, Water::default().density_kg_m3);
    let m = match run(&small, 0.0, setup, placement) {
        Ok(m) => m,
        Err(e) => {
            out.push(Case::failed(
                SUITE,
                case,
                "rom_lateral_force_over_linear_strip_theory",
                1.0,
                "1",
                &e.to_string(),
            ));
            return;
        }
    };
    let s1 = format!(
        "Lighthill 1960 (J. Fluid Mech. 9:305) small-amplitude elongated-body theory, lateral force \
         -d/dt sum m_a w ds with m_a = rho pi h^2 / 4 ({:.4} N here), on the {WHAT} at A_tip = 4 mm \
         (KC = 2 pi A_tip / h = 0.4) in still water: the large-amplitude and drag terms are O(A/L) \
         below it (measured -1.3 %); tolerance 5 %",
        theory.strip.norm()
    );
    out.push(
        CaseBuilder {
            suite: SUITE,
            case,
            source: &s1,
        }
        .relative(
            "rom_lateral_force_over_linear_strip_theory",
            1.0,
            m.rom.lateral_amplitude_n / theory.strip.norm(),
            0.05,
            "1",
        ),
    );
    plate_cases(
        &small,
        &theory,
        setup,
        placement,
        grid,
        m.lbm.lateral_amplitude_n,
        out,
    );
    let s3 = format!(
        "phase of the plate theory's lateral force against the strip theory's, arg(F_plate / \
         F_strip) = {:.1} deg (the plate's added mass weights the body's middle more than the tail), \
         against the measured LBM - ROM phase at A_tip = 4 mm in still water (measured 4-6 deg \
         below it at 4 and 2 mm cells); tolerance 15 deg",
        theory.phase_rad().to_degrees()
    );
    out.push(phase_case(case, &theory, &m, 15.0, &s3));
}

/// A lattice figure on the setup's grid and on the coarser ones of its grid study (halved,
/// quartered, none coarser than [`COARSEST_GRID_CELLS`]): the cells across and the figure on
/// each, finest first. `fine` is the setup grid's figure, already measured; a coarser run
/// that fails is a failed case of `case`'s `quantity` (and None).
fn grid_study(
    setup: &Setup,
    fine: f64,
    (case, quantity): (&str, &str),
    out: &mut Vec<Case>,
    mut figure_at: impl FnMut(&Setup) -> Result<f64, FlowError>,
) -> Option<(Vec<usize>, Vec<f64>)> {
    let (mut cells, mut values) = (vec![setup.cells_across], vec![fine]);
    for divisor in [2, 4] {
        let coarse = setup.cells_across / divisor;
        if coarse < COARSEST_GRID_CELLS {
            break;
        }
        match figure_at(&Setup {
            cells_across: coarse,
            ..*setup
        }) {
            Ok(v) => {
                cells.push(coarse);
                values.push(v);
            }
            Err(e) => {
                let detail = format!("at {coarse} cells across: {e}");
                out.push(Case::failed(SUITE, case, quantity, 1.0, "1", &detail));
                return None;
            }
        }
    }
    Some((cells, values))
}

/// How a grid study is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Judged {
    /// With three grids, by the Richardson extrapolation ([`grid_cases`]).
    Extrapolated,
    /// By the trend alone: the grids are known not to be in the asymptotic range (a boundary
    /// layer thinner than the cells), so only the error shrinking is asserted.
    Trend,
}

/// The cases of a grid study of a figure whose limit is `reference`. With three grids (the
/// full suite's 2, 4 and 8 mm) and [`Judged::Extrapolated`]: the Richardson extrapolation
/// within the finest grid's GCI (Celik et al. 2008) and the observed order within
/// [`ORDER_RANGE`]. Otherwise (the quick suite's 4 and 8 mm, or [`Judged::Trend`]) the trend:
/// on each pair of neighbouring grids the error on the finer at most the coarser one's.
fn grid_cases(
    b: &CaseBuilder,
    quantity: &str,
    reference: f64,
    study: (&[usize], &[f64], Judged),
    out: &mut Vec<Case>,
) {
    let (cells, values, judged) = study;
    let extrapolated = format!("{quantity} (extrapolated)");
    if values.len() < 2 {
        out.push(Case::failed(
            b.suite,
            b.case,
            &extrapolated,
            reference,
            "1",
            &format!(
                "{cells:?} cells across leave no coarser grid of at least {COARSEST_GRID_CELLS}"
            ),
        ));
        return;
    }
    match (cells, values) {
        ([c1, c2, c3], [f1, f2, f3]) if judged == Judged::Extrapolated => {
            let h = [*c1, *c2, *c3].map(|c| 1.0 / c as f64);
            match three_grids(h, [*f1, *f2, *f3]) {
                Some(g) => {
                    out.push(b.relative(&extrapolated, reference, g.extrapolated, g.gci_fine, "1"));
                    out.push(b.absolute(
                        &format!("{quantity} observed order"),
                        0.5 * (ORDER_RANGE[0] + ORDER_RANGE[1]),
                        g.observed_order,
                        0.5 * (ORDER_RANGE[1] - ORDER_RANGE[0]),
                        "1",
                    ));
                }
                None => out.push(Case::failed(
                    b.suite,
                    b.case,
                    &extrapolated,
                    reference,
                    "1",
                    &format!("no convergence over {cells:?} cells across: {values:?}"),
                )),
            }
        }
        _ => {
            // the departure from the reference, fine over coarse: at most 1 if it shrinks (a
            // first-order method gives 1/2)
            for (c, f) in cells.windows(2).zip(values.windows(2)) {
                out.push(b.at_most(
                    &format!(
                        "{quantity} error, {:.0} mm over {:.0} mm cells",
                        600.0 / c[0] as f64,
                        600.0 / c[1] as f64
                    ),
                    1.0,
                    (f[0] - reference).abs() / (f[1] - reference).abs(),
                    "1",
                ));
            }
        }
    }
}

/// The lattice's small-amplitude lateral force against the 2D plate theory, judged by a grid
/// study ([`grid_cases`]) and not at one grid: the diffuse interface over-predicts it and the
/// excess shrinks with the cell.
fn plate_cases(
    small: &Motion,
    theory: &LinearTheory,
    setup: &Setup,
    placement: &Placement,
    grid: &str,
    fine_lateral_n: f64,
    out: &mut Vec<Case>,
) {
    let case = "rom-cross-check-small-amplitude";
    let quantity = "lbm_lateral_force_over_linear_plate_theory";
    let plate = theory.plate.norm();
    let Some((cells, ratios)) =
        grid_study(setup, fine_lateral_n / plate, (case, quantity), out, |s| {
            run(small, 0.0, s, placement).map(|m| m.lbm.lateral_amplitude_n / plate)
        })
    else {
        return;
    };
    let source = format!(
        "2D potential flow of the infinitely tall waving plate (non-circulatory at U = 0, zero total \
         circulation; Gauss-Chebyshev solution of the singular integral equation, exact for the \
         heaving plate rho pi (L/2)^2), strip-scaled by the local height: {plate:.4} N, {:.2} times \
         the slender strip's; same wave at A_tip = 4 mm in still water, {grid}; grid study over \
         {cells:?} cells across: the lattice over the theory {ratios:?}. The diffuse interface \
         over-predicts and the excess shrinks with the cell (measured +67 / +45 / +35 / +28 / +17 % \
         at 12 / 8 / 6 / 4 / 2 mm)",
        theory.ratio(),
    );
    let b = CaseBuilder {
        suite: SUITE,
        case,
        source: &source,
    };
    grid_cases(
        &b,
        quantity,
        1.0,
        (&cells, &ratios, Judged::Extrapolated),
        out,
    );
}

/// The LBM − ROM phase of the lateral force's fundamental against the linear theories'
/// `arg(F_plate / F_strip)`, within `tolerance_deg`.
fn phase_case(
    case: &str,
    theory: &LinearTheory,
    m: &Measurement,
    tolerance_deg: f64,
    source: &str,
) -> Case {
    Case::new(
        SUITE,
        case,
        "lateral_force_phase_lbm_minus_rom_deg",
        theory.phase_rad().to_degrees(),
        wrap(m.lbm.lateral_phase_rad - m.rom.lateral_phase_rad).to_degrees(),
        tolerance_deg,
        "deg",
        Comparison::Absolute,
        source,
    )
}

/// The robot's wave at each tank speed.
pub(super) fn speed_cases(
    motion: &Motion,
    setup: &Setup,
    placement: &Placement,
    grid: &str,
    rho: f64,
    out: &mut Vec<Case>,
) {
    let mut previous: Option<Measurement> = None;
    for &speed in &SPEEDS_M_S {
        let case = format!("rom-cross-check-{}cm_s", speed_label(speed));
        let case = case.as_str();
        let theory = motion.linear_theory(speed, rho);
        let m = match run(motion, speed, setup, placement) {
            Ok(m) => m,
            Err(e) => {
                out.push(Case::failed(
                    SUITE,
                    case,
                    "lbm_thrust_n",
                    0.0,
                    "N",
                    &e.to_string(),
                ));
                previous = None;
                continue;
            }
        };
        // thrust of each model: positive in still water, falling with the speed
        for (name, model, prev) in [
            ("rom", m.rom, previous.map(|p| p.rom.thrust_n)),
            ("lbm", m.lbm, previous.map(|p| p.lbm.thrust_n)),
        ] {
            let quantity = format!("{name}_thrust_n");
            if speed == 0.0 {
                let src = format!(
                    "a backward travelling wave in still water pushes water backwards: Lighthill's mean \
                     thrust (m_a/2) <(dy/dt)^2> at the tail is positive, and no drag opposes it at \
                     U = 0; {WHAT}; {grid}"
                );
                out.push(Case::new(
                    SUITE,
                    case,
                    &quantity,
                    0.0,
                    model.thrust_n,
                    0.0,
                    "N",
                    Comparison::AtLeast,
                    &src,
                ));
            } else if let Some(p) = prev {
                let src = format!(
                    "the mean thrust falls with the speed: elongated-body theory's T(0) - T(U) grows \
                     as U^2 (Lighthill 1960) and the drag grows with U; bound: the same model's thrust \
                     at the next lower tank speed; {WHAT}; {grid}"
                );
                out.push(Case::new(
                    SUITE,
                    case,
                    &quantity,
                    p,
                    model.thrust_n,
                    0.0,
                    "N",
                    Comparison::AtMost,
                    &src,
                ));
            }
        }
        // the sign of the thrust, which the README trusts the reduced-order model's trend for
        // (its zero crossing between 22.7 and 32.6 cm/s); its size differs by what the source
        // says, knowingly, so no band is put on the difference
        let src = format!(
            "the reduced-order model's mean thrust ({:.4} N here): the lattice tank's has the same \
             sign at every tank speed, both crossing zero between 22.7 and 32.6 cm/s. Their \
             difference is knowingly approximate and not banded: measured +0.009, +0.004, -0.001, \
             -0.019, -0.058 N at 4 mm cells and +0.034, +0.031, +0.019, +0.004, -0.031 N at 2 mm \
             from 0 to 32.6 cm/s, the LBM's still-water thrust rising with resolution (2D vortex \
             shedding, 0.108/0.133/0.152 N at 4/2/1 mm) and its drag at the top speeds above \
             Blasius (the straight body's case); LBM thrust {:.4} N; {WHAT}; {grid}",
            m.rom.thrust_n, m.lbm.thrust_n
        );
        out.push(Case::new(
            SUITE,
            case,
            "lbm_thrust_sign_as_rom",
            m.rom.thrust_n.signum(),
            m.lbm.thrust_n.signum(),
            0.0,
            "1",
            Comparison::Absolute,
            &src,
        ));
        // lateral force of each model against its own linear theory
        let large = "at A_tip = 40 mm (A/L = 0.17, tail slope up to 0.8) the linear theory is \
             an upper bound: the section's normal turns away from y (cos^2 of the tail angle = 0.6 \
             on the lateral momentum) and the nonlinear terms take their share; measured 0.52-0.68 \
             of it (rom) and 0.51-0.78 (lbm, 1-4 mm cells). How much below is not derived, so no \
             lower band is set: the case asserts the bound";
        let src = format!(
            "small-amplitude elongated-body theory F = -i omega sum m_a w ds - U (m_a w)(L), \
             m_a = rho pi h^2 / 4, w = (d/dt + U d/ds) y: {:.4} N; {large}; {WHAT}",
            theory.strip.norm()
        );
        out.push(Case::new(
            SUITE,
            case,
            "rom_lateral_force_amplitude_n",
            theory.strip.norm(),
            m.rom.lateral_amplitude_n,
            0.0,
            "N",
            Comparison::AtMost,
            &src,
        ));
        let src = format!(
            "2D unsteady thin-aerofoil theory of the waving plate (Wu 1961, J. Fluid Mech. 10:321; \
             non-circulatory at U = 0), strip-scaled by the local height: {:.4} N; {large}; {WHAT}; \
             {grid}",
            theory.plate.norm()
        );
        out.push(Case::new(
            SUITE,
            case,
            "lbm_lateral_force_amplitude_n",
            theory.plate.norm(),
            m.lbm.lateral_amplitude_n,
            0.0,
            "N",
            Comparison::AtMost,
            &src,
        ));
        // the two models are the strip assumption's two limits, knowingly apart: their ratio
        // and phase differences are not banded (a band would be a margin over what was
        // measured); the cases assert what the theories order without a size: the tall plate
        // carries more lateral force than the slender body, and the two forces point the same
        // way (a sign error in either model's lateral force fails both)
        let src = format!(
            "the strip assumption's two limits: the lattice's mid-plane is the infinitely tall plate \
             (h >> L), the reduced-order model the slender body (h << L); their linear theories' \
             ratio {:.2} at this speed (3.78 in still water, rising with U because the slender body's \
             tail sheds the lateral momentum U (m_a w)(L)), so the plate's force is the larger. \
             How much larger at this amplitude is not derived (the large-amplitude factors of the \
             two differ: measured 0.75-1.45 times the theories' ratio at 1-4 mm cells), so the \
             case asserts the order, not a band; {WHAT}; {grid}",
            theory.ratio()
        );
        out.push(Case::new(
            SUITE,
            case,
            "lateral_force_amplitude_ratio_lbm_over_rom",
            1.0,
            m.lbm.lateral_amplitude_n / m.rom.lateral_amplitude_n,
            0.0,
            "1",
            Comparison::AtLeast,
            &src,
        ));
        let dphi = wrap(m.lbm.lateral_phase_rad - m.rom.lateral_phase_rad);
        let src = format!(
            "the lateral forces' fundamentals point the same way: both are reactive, led by the \
             added mass of the same body wave, and the linear theories put them {:.1} deg apart at \
             this speed (cosine {:.2}); the 2D plate's vortex shedding adds a drag-like lag that \
             grows as the grid is refined (measured -42 to +18 deg from the linear value at 1-4 mm \
             cells), so the phase is not banded: the case asserts cos(LBM - ROM) >= 0 \
             (measured {:.1} deg; the ROM leads the tip's displacement by {:.0} deg, the LBM by \
             {:.0} deg); {WHAT}; {grid}",
            theory.phase_rad().to_degrees(),
            theory.phase_rad().cos(),
            dphi.to_degrees(),
            m.rom.lateral_phase_rad.to_degrees(),
            m.lbm.lateral_phase_rad.to_degrees()
        );
        out.push(Case::new(
            SUITE,
            case,
            "lateral_force_phase_lbm_minus_rom_cosine",
            0.0,
            dphi.cos(),
            0.0,
            "1",
            Comparison::AtLeast,
            &src,
        ));
        let src = format!(
            "Newton's third law between the markers' force on the body and the force the lattice \
             received, per lattice step, over the whole run (CouplingReport::momentum_balance_error; \
             rounding: measured below 1e-13); {grid}"
        );
        out.push(Case::new(
            SUITE,
            case,
            "lbm_momentum_balance_error",
            1e-9,
            m.momentum_balance_error,
            0.0,
            "1",
            Comparison::AtMost,
            &src,
        ));
        let src = format!(
            "largest no-slip error of the tank's markers over the measured periods, relative to the \
             body's fastest point (3 conjugate-residual forcing iterations, Peskin's 4-point kernel; \
             measured about 2 %); bound 5 %; {grid}"
        );
        out.push(Case::new(
            SUITE,
            case,
            "lbm_no_slip_error",
            0.05,
            m.no_slip_error,
            0.0,
            "1",
            Comparison::AtMost,
            &src,
        ));
        previous = Some(m);
    }
}

/// The straight body at rest in the top speed's stream: the drag both models give it.
pub(super) fn straight_body_cases(
    motion: &Motion,
    setup: &Setup,
    placement: &Placement,
    grid: &str,
    rho: f64,
    out: &mut Vec<Case>,
) {
    let speed = SPEEDS_M_S[SPEEDS_M_S.len() - 1];
    let case = format!("rom-cross-check-straight-body-{}cm_s", speed_label(speed));
    let case = case.as_str();
    let straight = Motion {
        tip_amplitude_m: 0.0,
        ..motion.clone()
    };
    // Blasius' laminar friction on both sides, strip-wise: rho C_f U^2 int h ds
    let nu = Water::default().kinematic_viscosity_m2_s;
    let cf = 1.328 / (speed * motion.length_m() / nu).sqrt();
    let wetted: f64 = (0..motion.arc_m.len())
        .map(|i| {
            let (lo, hi) = motion.cell(i);
            motion.heights_m[i] * (hi - lo)
        })
        .sum();
    let blasius = rho * cf * speed * speed * wetted;
    let m = match run(&straight, speed, setup, placement) {
        Ok(m) => m,
        Err(e) => {
            out.push(Case::failed(
                SUITE,
                case,
                "lbm_drag_over_blasius",
                1.0,
                "1",
                &e.to_string(),
            ));
            return;
        }
    };
    let src = format!(
        "Blasius' laminar flat-plate friction on both sides, C_f = 1.328 / sqrt(Re_L) at Re_L = \
         {:.2e}: {blasius:.5} N on the straight body at rest (the reduced-order model's resistive \
         friction by construction)",
        speed * motion.length_m() / nu
    );
    out.push(Case::new(
        SUITE,
        case,
        "rom_drag_over_blasius",
        1.0,
        -m.rom.thrust_n / blasius,
        1e-6,
        "1",
        Comparison::Relative,
        &src,
    ));
    let quantity = "lbm_drag_over_blasius";
    let Some((cells, ratios)) = grid_study(
        setup,
        -m.lbm.thrust_n / blasius,
        (case, quantity),
        out,
        |s| run(&straight, speed, s, placement).map(|m| -m.lbm.thrust_n / blasius),
    ) else {
        return;
    };
    let src = format!(
        "the lattice tank's drag on the straight body against Blasius' laminar friction \
         ({blasius:.5} N): the immersed boundary's diffuse interface (Peskin's 4-point kernel, two \
         cells either side) and the unresolved boundary layer over-predict the skin friction, and \
         the excess shrinks with the cell (measured 8.6 / 5.1 / 2.9 times at 8 / 4 / 2 mm). The \
         boundary layer (5 L / sqrt(Re_L) = 4 mm at the tail) is one or two cells thick at the \
         finest grid, so the grids are not in the asymptotic range (observed order 0.63, the \
         extrapolation below zero) and the case tests the trend, not a value; {grid}; grid study \
         over {cells:?} cells across: {ratios:?} times Blasius. The flapping body's thrust \
         deficit against the ROM at this speed carries the excess"
    );
    let b = CaseBuilder {
        suite: SUITE,
        case,
        source: &src,
    };
    grid_cases(&b, quantity, 1.0, (&cells, &ratios, Judged::Trend), out);
    // from above: the diffuse interface thickens the body and the friction with it
    out.push(b.at_least("lbm_drag_over_blasius", 1.0, ratios[0], "1"));
}
