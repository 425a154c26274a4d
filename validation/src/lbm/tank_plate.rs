//! High-Reynolds-number stability: the tank's mid-plane at the top speed (32.6 cm/s), the fish
//! replaced by a fixed plate of its size (0.23 m long, 20 mm thick: the chamber section
//! across), Re = U L / nu = 7.5e4. The run must last 5 s of physical time without blowing up
//! and give a plausible drag coefficient. This is a stability check: no published drag of
//! this plate in this channel exists to validate c_D against, and the bounds below are wide.
//!
//! Plausible means bounded by physics on both sides (coefficients on the plate's thickness t):
//! below by the skin friction of both faces of a laminar flat plate, `2 x 1.328 / sqrt(Re_L) x
//! L / t` (Blasius), and above by the flat plate normal to the flow, `c_D = 2.0`, the bluffest
//! two-dimensional section (Hoerner, "Fluid-Dynamic Drag", 1965, ch. 3). Rectangular sections of
//! side ratio 6 or more measure about 0.9-1.3 at Re_t ~ 1e4 (Nakaguchi, Hashimoto & Muto 1968;
//! Okajima 1982), two-dimensional simulations more, as their shedding stays coherent across
//! the span.

use flowtank_fsi::Water;
use flowtank_fsi::lbm::channel_flow::{
    ChannelFlow, ChannelFlowParams, ObstacleSpec, OperatorChoice, TurbulenceSpec,
};
use flowtank_fsi::lbm::{LbmError, Placement};

/// The tank's top speed [m/s].
pub const TOP_SPEED_M_S: f64 = 0.326;
/// Plate (body) length [m].
pub const PLATE_LENGTH_M: f64 = 0.23;
/// Plate thickness [m].
pub const PLATE_THICKNESS_M: f64 = 0.02;

/// The channel of the test: 1.6 m of the 0.6 m wide test section, the plate's leading edge
/// 0.335 m behind the inlet, 2 % inflow turbulence.
#[must_use]
pub fn params(cells_across: usize, operator: OperatorChoice, duration_s: f64) -> ChannelFlowParams {
    ChannelFlowParams {
        cells_across,
        operator,
        duration_s,
        turbulence: Some(TurbulenceSpec {
            intensity: 0.02,
            length_scale_m: 0.05,
            seed: 1,
        }),
        obstacle: Some(ObstacleSpec::Plate {
            center_m: [0.45, 0.3],
            length_m: PLATE_LENGTH_M,
            thickness_m: PLATE_THICKNESS_M,
            angle_deg: 0.0,
        }),
        ..ChannelFlowParams::default()
    }
}

/// What one run gave.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateRun {
    /// Simulated time reached [s].
    pub time_s: f64,
    /// Mean drag coefficient on the thickness over [1 s, end].
    pub c_d_mean: f64,
    /// RMS lift coefficient over the same window.
    pub c_l_rms: f64,
    /// The divergence, if the run blew up.
    pub diverged: Option<LbmError>,
    /// Cells across the plate's thickness.
    pub cells_across_thickness: f64,
    /// Relaxation time of the molecular viscosity.
    pub tau: f64,
}

/// Runs the plate case.
///
/// # Errors
/// A set-up error (a divergence is reported in [`PlateRun::diverged`] instead).
pub fn run(placement: &Placement, params: &ChannelFlowParams) -> Result<PlateRun, LbmError> {
    let mut flow = ChannelFlow::on(placement, params, TOP_SPEED_M_S, Water::default())?;
    let total = flow.total_steps();
    let from = flow.units().steps_for(1.0);
    let (mut sum_d, mut sum_l2, mut n) = (0.0, 0.0, 0.0);
    let mut diverged = None;
    while flow.steps() < total {
        let block = 200.min(total - flow.steps());
        for _ in 0..block {
            // the divergence check is cheap relative to a step only every block
            flow.advance_unchecked()?;
            if flow.steps() >= from {
                let (c_d, c_l) = flow.force_coefficients()?;
                sum_d += c_d;
                sum_l2 += c_l * c_l;
                n += 1.0;
            }
        }
        if let Err(e) = flow.check_finite() {
            diverged = Some(e);
            break;
        }
    }
    Ok(PlateRun {
        time_s: flow.time_s(),
        c_d_mean: sum_d / n,
        c_l_rms: (sum_l2 / n).sqrt(),
        diverged,
        cells_across_thickness: PLATE_THICKNESS_M / flow.units().dx_m,
        tau: flow.units().operator.tau(),
    })
}

/// The lower bound: laminar skin friction of both faces, on the thickness.
#[must_use]
pub fn friction_bound() -> f64 {
    let re_l = TOP_SPEED_M_S * PLATE_LENGTH_M / Water::default().kinematic_viscosity_m2_s;
    2.0 * 1.328 / re_l.sqrt() * PLATE_LENGTH_M / PLATE_THICKNESS_M
}

/// The upper bound: a flat plate normal to the flow.
pub const NORMAL_PLATE_C_D: f64 = 2.0;

/// The case name.
pub const CASE: &str = "tank-plate-re75k";

const SOURCE: &str = "bounds: 2 x Blasius laminar skin friction 1.328/sqrt(Re_L) on both faces (lower), \
     flat plate normal to the flow c_D = 2.0 (Hoerner 1965, upper); rectangular sections of side \
     ratio >= 6 measure 0.9-1.3 (Nakaguchi et al. 1968)";

/// The stability cases: Smagorinsky LES-BGK at 150 cells across (quick; dx = 4 mm, 5 cells
/// across the plate) or 300 (full; dx = 2 mm), 5 s; the full suite also shows that TRT (the
/// best-behaved unstabilised operator here) blows up at the same resolution.
pub fn cases(options: crate::SuiteOptions) -> Vec<crate::Case> {
    use crate::{Case, CaseBuilder};
    let cells = if options.quick { 150 } else { 300 };
    let b = CaseBuilder {
        suite: "lbm",
        case: CASE,
        source: SOURCE,
    };
    let mut out = Vec::new();
    let backend = match super::Backend::for_cases(options, "lbm", &[CASE]) {
        Ok(b) => b,
        Err(failed) => return failed,
    };
    let placement = &backend.single;
    match run(
        placement,
        &params(cells, OperatorChoice::SmagorinskyBgk, 5.0),
    ) {
        Ok(r) => {
            let label = format!(
                "smagorinsky-bgk, {cells} cells across, tau={:.6}, {}",
                r.tau,
                backend.name()
            );
            out.push(b.at_least(
                &format!("simulated time without blow-up ({label})"),
                5.0 - 1e-9,
                r.time_s,
                "s",
            ));
            out.push(b.at_least(
                &format!(
                    "mean c_d on the thickness over [1, 5] s within physical bounds (a \
                     stability check, not a validation of c_d) ({label})"
                ),
                friction_bound(),
                r.c_d_mean,
                "1",
            ));
            out.push(b.at_most(
                &format!(
                    "mean c_d on the thickness over [1, 5] s within physical bounds (a \
                     stability check, not a validation of c_d) ({label})"
                ),
                NORMAL_PLATE_C_D,
                r.c_d_mean,
                "1",
            ));
        }
        Err(e) => out.push(Case::failed(
            "lbm",
            CASE,
            "simulated time without blow-up",
            5.0,
            "s",
            &e.to_string(),
        )),
    }
    if !options.quick {
        // why the LES operator: the recursive-regularised BGK (no subgrid model) and TRT blow
        // up in the same channel (measured at 300 cells: 0.46 s; TRT at 150 cells: 0.24 s)
        for (name, op) in [
            ("regularized-bgk", OperatorChoice::RegularizedBgk),
            ("trt", OperatorChoice::Trt),
        ] {
            match run(placement, &params(cells, op, 5.0)) {
                Ok(r) => out.push(b.at_most(
                    &format!(
                        "{name} (no subgrid model) blows up before 5 s, {cells} cells: time reached"
                    ),
                    5.0 - 1e-9,
                    r.time_s,
                    "s",
                )),
                Err(e) => out.push(Case::failed("lbm", CASE, name, 5.0, "s", &e.to_string())),
            }
        }
    }
    out
}
