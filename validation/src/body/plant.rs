//! The assembled plant: the bend sensor reads the rod's own curvature, and the F/T sensor the
//! body's weight, both against hand computations.

use crate::{Case, CaseBuilder, SuiteOptions};
use flowtank_controller::valves::ValvePattern;
use flowtank_sim::fish::{ACTIVE, FishBody, FishBodyParams};
use flowtank_sim::plant::{FishPlant, FishPlantParams};

const SUITE: &str = "body";

/// Plant cases.
pub fn cases(_options: SuiteOptions) -> Vec<Case> {
    let mut out = Vec::new();
    match sensor_case() {
        Ok(c) => out.extend(c),
        Err(e) => out.push(Case::failed(
            SUITE,
            "bend-sensor-reads-rod-curvature",
            "angle_rad",
            0.3,
            "rad",
            &e,
        )),
    }
    match weight_case() {
        Ok(c) => out.extend(c),
        Err(e) => out.push(Case::failed(
            SUITE,
            "ft-reads-body-weight",
            "force_z_n",
            0.0,
            "N",
            &e,
        )),
    }
    out
}

/// A pure active moment bends the active section into a circular arc (curvature M / EI, zero
/// on the unloaded cuffs, no gravity), so the angle between the cuff tangents is M L_a / EI
/// exactly, even at large deflection; the bend sensor and the rod's curvature integral must
/// both report it.
fn sensor_case() -> Result<Vec<Case>, String> {
    let params = FishBodyParams {
        gravity_m_s2: 0.0,
        ..FishBodyParams::default()
    };
    let mut body = FishBody::new(params.clone()).map_err(|e| e.to_string())?;
    let target = 0.6;
    let moment = body.moment_for_bending_angle_n_m(target);
    body.set_active_moment(moment).map_err(|e| e.to_string())?;
    body.rod_mut().solve_static(4).map_err(|e| e.to_string())?;
    let reference = moment * params.active_length_m / body.active_lateral_stiffness_n_m2();
    let tangent_angle = body.bend_sensor_angle_rad().map_err(|e| e.to_string())?;
    let (s0, s1) = body.bend_sensor_span_m();
    let curvature = body
        .rod()
        .integrated_curvature(s0, s1)
        .map_err(|e| e.to_string())?;
    let span = body
        .rod()
        .segment_span_m(ACTIVE)
        .ok_or("no active segment")?;
    let b = CaseBuilder {
        suite: SUITE,
        case: "bend-sensor-reads-rod-curvature",
        source: "pure bending: kappa = M / EI on the active section, theta = M L_a / EI (Euler-Bernoulli, exact for a pure moment)",
    };
    Ok(vec![
        b.relative("tangent_angle_rad", reference, tangent_angle, 1e-2, "rad"),
        b.relative(
            "curvature_integral_rad",
            reference,
            curvature[1],
            1e-2,
            "rad",
        ),
        b.absolute(
            "active_span_m",
            params.active_length_m,
            span.1 - span.0,
            1e-12,
            "m",
        ),
    ])
}

/// At rest under gravity and buoyancy, the mast carries the body's net weight plus the cuff's
/// weight; the F/T sensor must read F_z = -(m_body - rho V_body) g - m_cuff g.
fn weight_case() -> Result<Vec<Case>, String> {
    let params = FishPlantParams::default();
    let mut plant = FishPlant::new(&params).map_err(|e| e.to_string())?;
    plant
        .body_mut()
        .rod_mut()
        .solve_static(2)
        .map_err(|e| e.to_string())?;
    // Let the held F/T sample refresh with the static state (valves closed, no command).
    let closed = ValvePattern {
        left_supply_open: false,
        left_exhaust_open: true,
        right_supply_open: false,
        right_exhaust_open: true,
    };
    let mut out = plant.outputs();
    for _ in 0..200 {
        out = plant.step(0.0, closed).map_err(|e| e.to_string())?;
    }
    let rod = plant.body().rod();
    let (mut mass, mut volume) = (0.0, 0.0);
    for k in 0..rod.element_count() {
        let (m, v) = rod
            .element_mass_and_volume(k)
            .ok_or("element out of range")?;
        mass += m;
        volume += v;
    }
    let g = params.body.gravity_m_s2;
    let reference =
        -(mass - params.body.water_density_kg_m3 * volume) * g - params.mount.cuff_mass_kg * g;
    let b = CaseBuilder {
        suite: SUITE,
        case: "ft-reads-body-weight",
        source: "static equilibrium: net weight of the rod (element masses minus displaced water) plus the cuff's weight",
    };
    Ok(vec![b.relative(
        "force_z_n",
        reference,
        out.wrench.force_n[2],
        2e-2,
        "N",
    )])
}
