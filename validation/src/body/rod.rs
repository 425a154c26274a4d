//! Cosserat rod cases of the `body` suite. Every reference is computed here from its formula
//! (beam theory, the elastica in elliptic integrals, the clamped-free frequency equation) or
//! taken from the published benchmark table, never from an earlier run of the code.

use flowtank_sim::SimError;
use flowtank_sim::rod::{
    Clamp, Material, Rod, RodLayout, RodParams, RodSegment, SectionProperties,
};

use crate::{Case, CaseBuilder, SuiteOptions};

const SUITE: &str = "body";

/// All rod cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let mut out = Vec::new();
    out.extend(cantilever_euler_bernoulli());
    out.extend(cantilever_timoshenko());
    out.extend(elastica_large_deflection());
    out.extend(clamped_free_frequencies());
    out.extend(energy_drift(options));
    out.extend(turek_hron(TurekHron::Csm1));
    out.extend(turek_hron(TurekHron::Csm2));
    out.extend(convergence_elements());
    out.extend(convergence_time_step());
    out
}

// ---------------------------------------------------------------------------------------------
// Rod construction helpers.

fn single_segment_rod(
    length_m: f64,
    section: SectionProperties,
    elements: usize,
    params: RodParams,
) -> Result<Rod, SimError> {
    Rod::new(
        RodLayout {
            segments: vec![RodSegment {
                name: "beam".into(),
                length_m,
                section,
            }],
            elements,
            clamp: Clamp::default(),
        },
        params,
    )
}

fn static_params() -> RodParams {
    RodParams {
        gravity_m_s2: [0.0; 3],
        newton_tolerance: 1e-12,
        ..RodParams::default()
    }
}

/// The paper's backbone foil alone: t = 0.52 mm, E = 1240 MPa and the width implied by
/// EI = 9.9e-4 N m² (68.1 mm).
fn foil_section() -> SectionProperties {
    let t = 0.52e-3;
    let e = 1.24e9;
    let w = 12.0 * 9.9e-4 / (e * t * t * t);
    SectionProperties::rectangle(
        &Material {
            youngs_modulus_pa: e,
            poisson_ratio: 0.38,
            density_kg_m3: 1380.0,
        },
        t,
        w,
        0.0,
    )
}

/// Applies a lateral (world −y, i.e. −d1) dead load `p_n` at the tip and solves statics.
fn tip_loaded(mut rod: Rod, p_n: f64, load_steps: usize) -> Result<Rod, SimError> {
    let n = rod.element_count();
    rod.loads_mut().force_n[n] = [0.0, -p_n, 0.0];
    rod.solve_static(load_steps)?;
    Ok(rod)
}

fn failed(case: &str, quantity: &str, reference: f64, unit: &str, e: &SimError) -> Vec<Case> {
    vec![Case::failed(
        SUITE,
        case,
        quantity,
        reference,
        unit,
        &e.to_string(),
    )]
}

// ---------------------------------------------------------------------------------------------
// Static cantilever, small deflection.

fn cantilever_euler_bernoulli() -> Vec<Case> {
    const CASE: &str = "cantilever-euler-bernoulli";
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: "Euler-Bernoulli cantilever, tip load: delta = P L^3 / (3 E I) (Timoshenko & Gere, Mechanics of Materials)",
    };
    let section = foil_section();
    let length = 0.23;
    let ei = section.bending_stiffness_n_m2[1];
    // δ/L = 1e-4: geometric nonlinearity ~1e-8, shear part P L/(κGA) ~ 4e-6 of δ.
    let p = 3.0 * ei * 1e-4 * length / length.powi(3);
    let reference = p * length.powi(3) / (3.0 * ei);
    match single_segment_rod(length, section, 50, static_params()).and_then(|r| tip_loaded(r, p, 1))
    {
        Ok(rod) => {
            let reaction = rod.clamp_reaction();
            vec![
                b.relative(
                    "tip deflection (50 elements, paper foil)",
                    reference,
                    -rod.tip_displacement_m()[1],
                    0.01,
                    "m",
                ),
                // Clamp reaction: force +P ŷ and moment +P L ẑ on the rod (statics).
                b.relative("clamp reaction force", p, reaction.force_n[1], 1e-6, "N"),
                b.relative(
                    "clamp reaction moment",
                    p * length,
                    reaction.moment_n_m[2],
                    1e-3,
                    "N m",
                ),
            ]
        }
        Err(e) => failed(CASE, "tip deflection", reference, "m", &e),
    }
}

fn cantilever_timoshenko() -> Vec<Case> {
    const CASE: &str = "cantilever-timoshenko";
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: "Timoshenko cantilever, tip load: delta = P L^3/(3EI) + P L/(k G A); PyElastica TimoshenkoBeamCase parameters (L = 3, r = 0.25, E = 1e6, G = 1e4, k = 27/28, P = 15 N)",
    };
    let (length, r, e, g, kappa, p): (f64, f64, f64, f64, f64, f64) =
        (3.0, 0.25, 1e6, 1e4, 27.0 / 28.0, 15.0);
    let area = std::f64::consts::PI * r * r;
    let i = std::f64::consts::PI * r.powi(4) / 4.0;
    let rho = 5000.0;
    let section = SectionProperties {
        mass_per_length_kg_m: rho * area,
        displaced_area_m2: area,
        mass_moment_per_length_kg_m: [rho * i, rho * i, 2.0 * rho * i],
        bending_stiffness_n_m2: [e * i, e * i, 2.0 * g * i],
        shear_stiffness_n: [kappa * g * area, kappa * g * area, e * area],
    };
    let bending = p * length.powi(3) / (3.0 * e * i);
    let shear = p * length / (kappa * g * area);
    match single_segment_rod(length, section, 50, static_params()).and_then(|r| tip_loaded(r, p, 4))
    {
        Ok(rod) => {
            let measured = -rod.tip_displacement_m()[1];
            vec![
                b.relative(
                    "tip deflection with shear (50 elements)",
                    bending + shear,
                    measured,
                    0.01,
                    "m",
                ),
                // Shear is 35 % of the deflection here: Euler-Bernoulli alone must be far off.
                b.at_least(
                    "deflection / Euler-Bernoulli deflection",
                    1.3,
                    measured / bending,
                    "-",
                ),
            ]
        }
        Err(err) => failed(CASE, "tip deflection", bending + shear, "m", &err),
    }
}

// ---------------------------------------------------------------------------------------------
// Elliptic integrals (independent of the rod code).

/// Arithmetic-geometric mean of a and b.
fn agm(mut a: f64, mut b: f64) -> f64 {
    for _ in 0..64 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
        if (a - b).abs() <= 1e-16 * a {
            break;
        }
    }
    a
}

/// Complete elliptic integrals K(k), E(k) by the AGM (Abramowitz & Stegun 17.6):
/// K = π / (2 AGM(1, k')), E = K (1 − Σ_n 2^{n−1} c_n²) with c_0 = k, c_{n+1} = (a_n − b_n)/2.
fn complete_elliptic(k: f64) -> (f64, f64) {
    let kp = (1.0 - k * k).sqrt();
    let kk = std::f64::consts::PI / (2.0 * agm(1.0, kp));
    let (mut a, mut b) = (1.0_f64, kp);
    let mut sum = 0.5 * k * k; // n = 0: 2^{-1} c_0²
    let mut pow = 0.5;
    for _ in 0..64 {
        let c = 0.5 * (a - b);
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
        pow *= 2.0;
        sum += pow * c * c;
        if c.abs() < 1e-17 {
            break;
        }
    }
    (kk, kk * (1.0 - sum))
}

/// Carlson's R_F by duplication (Numerical Recipes §6.11, error ~ ERRTOL⁶).
fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    let (mut x, mut y, mut z) = (x, y, z);
    let (mut ave, mut dx, mut dy, mut dz);
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * (sy + sz) + sy * sz;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        ave = (x + y + z) / 3.0;
        dx = (ave - x) / ave;
        dy = (ave - y) / ave;
        dz = (ave - z) / ave;
        if dx.abs().max(dy.abs()).max(dz.abs()) <= 0.0025 {
            break;
        }
    }
    let e2 = dx * dy - dz * dz;
    let e3 = dx * dy * dz;
    (1.0 + (e2 / 24.0 - 0.1 - 3.0 / 44.0 * e3) * e2 + e3 / 14.0) / ave.sqrt()
}

/// Carlson's R_D by duplication (Numerical Recipes §6.11).
fn carlson_rd(x: f64, y: f64, z: f64) -> f64 {
    let (c1, c2, c3, c4) = (3.0 / 14.0, 1.0 / 6.0, 9.0 / 22.0, 3.0 / 26.0);
    let (c5, c6) = (0.25 * c3, 1.5 * c4);
    let (mut x, mut y, mut z) = (x, y, z);
    let (mut sum, mut fac) = (0.0, 1.0);
    let (mut ave, mut dx, mut dy, mut dz);
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * (sy + sz) + sy * sz;
        sum += fac / (sz * (z + lam));
        fac *= 0.25;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        ave = 0.2 * (x + y + 3.0 * z);
        dx = (ave - x) / ave;
        dy = (ave - y) / ave;
        dz = (ave - z) / ave;
        if dx.abs().max(dy.abs()).max(dz.abs()) <= 0.0015 {
            break;
        }
    }
    let ea = dx * dy;
    let eb = dz * dz;
    let ec = ea - eb;
    let ed = ea - 6.0 * eb;
    let ee = ed + ec + ec;
    3.0 * sum
        + fac
            * (1.0
                + ed * (-c1 + c5 * ed - c6 * dz * ee)
                + dz * (c2 * ee + dz * (-c3 * ec + dz * c4 * ea)))
            / (ave * ave.sqrt())
}

/// Incomplete elliptic integrals F(φ, k), E(φ, k) (Carlson 1995 forms, DLMF 19.25.5/19.25.9).
fn incomplete_elliptic(phi: f64, k: f64) -> (f64, f64) {
    let (s, c) = phi.sin_cos();
    let y = 1.0 - k * k * s * s;
    let rf = carlson_rf(c * c, y, 1.0);
    let rd = carlson_rd(c * c, y, 1.0);
    (s * rf, s * rf - k * k * s * s * s * rd / 3.0)
}

/// Inextensible elastica of a cantilever under a dead tip load normal to its undeformed axis,
/// for a prescribed tip slope θ_L (Bisshopp & Drucker 1945, Q. Appl. Math. 3:272; Howell,
/// Compliant Mechanisms §5.2): k² = (1 + sin θ_L)/2, sin φ₁ = 1/(k√2),
/// α = √(P L²/EI) = K(k) − F(φ₁, k), x_tip/L = √(2 sin θ_L)/α,
/// δ_tip/L = 1 − (2/α)(E(k) − E(φ₁, k)). Returns (α, x_tip/L, δ_tip/L).
fn elastica_tip(theta_l: f64) -> (f64, f64, f64) {
    let k = ((1.0 + theta_l.sin()) / 2.0).sqrt();
    let phi1 = (1.0 / (k * std::f64::consts::SQRT_2)).asin();
    let (kk, ee) = complete_elliptic(k);
    let (f1, e1) = incomplete_elliptic(phi1, k);
    let alpha = kk - f1;
    (
        alpha,
        (2.0 * theta_l.sin()).sqrt() / alpha,
        1.0 - 2.0 / alpha * (ee - e1),
    )
}

/// A nearly inextensible, unshearable rod (S/P ~ 1e8) of unit EI for the elastica.
fn elastica_section() -> SectionProperties {
    SectionProperties {
        mass_per_length_kg_m: 1.0,
        displaced_area_m2: 0.0,
        mass_moment_per_length_kg_m: [1e-3, 1e-3, 2e-3],
        bending_stiffness_n_m2: [10.0, 1.0, 1.0],
        shear_stiffness_n: [1e9, 1e9, 1e9],
    }
}

/// Tip (axial position / L, deflection / L, tip rotation) of the rod under the elastica load.
fn elastica_rod_tip(elements: usize, theta_l: f64) -> Result<(f64, f64, f64), SimError> {
    let (alpha, _, _) = elastica_tip(theta_l);
    let length = 1.0;
    let ei = 1.0;
    let p = alpha * alpha * ei / (length * length);
    let rod = tip_loaded(
        single_segment_rod(length, elastica_section(), elements, static_params())?,
        p,
        8,
    )?;
    let tip = rod.tip_position_m();
    let t = rod.tangent_at(length)?;
    Ok((tip[0] / length, -tip[1] / length, (-t[1]).atan2(t[0])))
}

fn elastica_large_deflection() -> Vec<Case> {
    const CASE: &str = "elastica-large-deflection";
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: "Inextensible elastica, cantilever with dead tip load (Bisshopp & Drucker 1945), elliptic integrals by AGM and Carlson R_F/R_D",
    };
    let theta_l = 60f64.to_radians();
    let (_, x_ref, y_ref) = elastica_tip(theta_l);
    match elastica_rod_tip(50, theta_l) {
        Ok((x, y, rot)) => vec![
            b.relative("tip rotation (50 elements)", theta_l, rot, 0.01, "rad"),
            b.relative("tip axial position / L", x_ref, x, 0.01, "-"),
            b.relative("tip deflection / L", y_ref, y, 0.01, "-"),
        ],
        Err(e) => failed(CASE, "tip rotation", theta_l, "rad", &e),
    }
}

// ---------------------------------------------------------------------------------------------
// Natural frequencies.

/// A slender steel strip: L = 0.5 m, 20 mm x 1 mm (L/t = 500, so shear and rotary inertia
/// corrections to Euler-Bernoulli are ~1e-5).
fn steel_strip() -> (f64, SectionProperties) {
    let steel = Material {
        youngs_modulus_pa: 2.0e11,
        poisson_ratio: 0.3,
        density_kg_m3: 7850.0,
    };
    (0.5, SectionProperties::rectangle(&steel, 0.001, 0.02, 0.0))
}

fn clamped_free_frequencies() -> Vec<Case> {
    const CASE: &str = "clamped-free-frequencies";
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: "Clamped-free Euler-Bernoulli beam: omega_i = (beta_i L)^2 sqrt(EI/(rho A L^4)), beta L = 1.8751, 4.6941, 7.8548 (Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1)",
    };
    let (length, section) = steel_strip();
    let beta_l = [1.8751, 4.6941, 7.8548];
    let ei = section.bending_stiffness_n_m2[1];
    let rho_a = section.mass_per_length_kg_m;
    let reference: Vec<f64> = beta_l
        .iter()
        .map(|bl| bl * bl * (ei / (rho_a * length.powi(4))).sqrt())
        .collect();
    let modes = single_segment_rod(length, section, 50, static_params())
        .and_then(|mut r| r.linear_modes(8));
    match modes {
        Ok(modes) => {
            // Lateral bending modes: mostly world-y (d1) translation.
            let lateral: Vec<f64> = modes
                .iter()
                .filter(|m| {
                    let t = m.translational_share;
                    let total = t[0] + t[1] + t[2] + m.rotational_share.iter().sum::<f64>();
                    t[1] > 0.5 * total
                })
                .map(|m| m.angular_frequency_rad_s)
                .take(3)
                .collect();
            (0..3)
                .map(|i| {
                    b.relative(
                        &format!(
                            "lateral bending mode {} angular frequency (50 elements)",
                            i + 1
                        ),
                        reference[i],
                        lateral.get(i).copied().unwrap_or(f64::NAN),
                        0.02,
                        "rad/s",
                    )
                })
                .collect()
        }
        Err(e) => failed(CASE, "mode 1 angular frequency", reference[0], "rad/s", &e),
    }
}

// ---------------------------------------------------------------------------------------------
// Energy conservation of the implicit midpoint rule.

/// Releases the strip (20 elements, no gravity, no damping) from a static tip-loaded shape
/// and returns (max |E − E0|/E0, periods run, dt / T1).
fn energy_drift_run(periods: usize, steps_per_period: usize) -> Result<(f64, f64, f64), SimError> {
    let (length, section) = steel_strip();
    let ei = section.bending_stiffness_n_m2[1];
    let omega1 = 1.8751f64.powi(2) * (ei / (section.mass_per_length_kg_m * length.powi(4))).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega1;
    let dt = period / steps_per_period as f64;
    let params = RodParams {
        time_step_s: dt,
        implicitness: 0.5,
        damping_time_s: 0.0,
        ..static_params()
    };
    // Tip deflection 1 % of L: mildly nonlinear.
    let p = 3.0 * ei * 0.01 * length / length.powi(3);
    let mut rod = tip_loaded(single_segment_rod(length, section, 20, params)?, p, 1)?;
    rod.loads_mut().clear();
    let e0 = rod.kinetic_energy_j() + rod.strain_energy_j();
    let mut worst: f64 = 0.0;
    for _ in 0..periods * steps_per_period {
        rod.step()?;
        let e = rod.kinetic_energy_j() + rod.strain_energy_j();
        worst = worst.max((e - e0).abs() / e0);
    }
    Ok((worst, periods as f64, dt / period))
}

fn energy_drift(options: SuiteOptions) -> Vec<Case> {
    const CASE: &str = "energy-drift";
    let periods = if options.quick { 100 } else { 1000 };
    let steps_per_period = 40;
    let source = format!(
        "Energy conservation of the undamped implicit midpoint rule: free vibration of a clamped steel strip (20 elements) released from a static tip deflection of 1 % L, {periods} periods of mode 1 at dt = T1/{steps_per_period}; bound 0.5 % from the issue"
    );
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: &source,
    };
    match energy_drift_run(periods, steps_per_period) {
        Ok((worst, _, _)) => vec![b.at_most(
            &format!("max |E - E0| / E0 over {periods} periods"),
            0.005,
            worst,
            "-",
        )],
        Err(e) => failed(CASE, "energy drift", 0.005, "-", &e),
    }
}

// ---------------------------------------------------------------------------------------------
// Turek & Hron CSM1 / CSM2.

#[derive(Clone, Copy)]
enum TurekHron {
    Csm1,
    Csm2,
}

/// Tip displacement (ux, uy) of the Turek-Hron bar under gravity as a plane-strain rod.
fn turek_hron_tip(shear_modulus_pa: f64, elements: usize) -> Result<(f64, f64), SimError> {
    let (length, h, rho, nu, g): (f64, f64, f64, f64, f64) = (0.35, 0.02, 1000.0, 0.4, 2.0);
    let mu = shear_modulus_pa;
    let e = 2.0 * mu * (1.0 + nu);
    // Per unit depth (2D). Plane strain: E' = E/(1 − ν²) for bending and stretch; shear μ, κ = 5/6.
    let e_ps = e / (1.0 - nu * nu);
    let i = h.powi(3) / 12.0;
    let k = 5.0 / 6.0;
    let section = SectionProperties {
        mass_per_length_kg_m: rho * h,
        displaced_area_m2: h,
        mass_moment_per_length_kg_m: [rho * h / 12.0, rho * i, rho * (i + h / 12.0)],
        // Out-of-plane bending and twist (not loaded here) get plate-like stiff values.
        bending_stiffness_n_m2: [e_ps * h / 12.0, e_ps * i, mu * h.powi(3) / 3.0],
        shear_stiffness_n: [k * mu * h, k * mu * h, e_ps * h],
    };
    let params = RodParams {
        gravity_m_s2: [0.0, -g, 0.0],
        newton_tolerance: 1e-12,
        ..RodParams::default()
    };
    let mut rod = single_segment_rod(length, section, elements, params)?;
    rod.solve_static(8)?;
    let u = rod.tip_displacement_m();
    Ok((u[0], u[1]))
}

fn turek_hron(which: TurekHron) -> Vec<Case> {
    let (case, mu, ux_ref, uy_ref) = match which {
        TurekHron::Csm1 => ("turek-hron-csm1", 0.5e6, -7.187e-3, -6.610e-2),
        TurekHron::Csm2 => ("turek-hron-csm2", 2.0e6, -4.690e-4, -1.697e-2),
    };
    let b = CaseBuilder {
        suite: SUITE,
        case,
        source: "Turek & Hron 2006 CSM benchmark (FeatFlow CSM table, level 5+1; docs/fsi-benchmarks.md §2); rod with plane-strain EI = E h^3/(12(1-nu^2)), shear k = 5/6, clamped at the bar root, 50 elements",
    };
    match turek_hron_tip(mu, 50) {
        Ok((ux, uy)) => vec![
            b.relative("tip displacement ux", ux_ref, ux, 0.01, "m"),
            b.relative("tip displacement uy", uy_ref, uy, 0.01, "m"),
        ],
        Err(e) => failed(case, "tip displacement uy", uy_ref, "m", &e),
    }
}

// ---------------------------------------------------------------------------------------------
// Convergence studies.

/// Observed order of the elastica tip error (against the exact elastica) for 10 → 20 → 40
/// elements.
fn convergence_elements() -> Vec<Case> {
    const CASE: &str = "convergence-elements";
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: "Element refinement 10/20/40 of the 60-degree elastica: observed order log2(e_n / e_2n) of the tip-deflection error against the exact elastica; the staggered Cosserat discretisation is second order",
    };
    let theta_l = 60f64.to_radians();
    let (_, _, y_ref) = elastica_tip(theta_l);
    let errors: Result<Vec<f64>, SimError> = [10, 20, 40]
        .iter()
        .map(|&n| elastica_rod_tip(n, theta_l).map(|(_, y, _)| (y - y_ref).abs()))
        .collect();
    match errors {
        Ok(e) => vec![
            b.absolute(
                "observed order 10 -> 20 elements",
                2.0,
                (e[0] / e[1]).log2(),
                0.2,
                "-",
            ),
            b.absolute(
                "observed order 20 -> 40 elements",
                2.0,
                (e[1] / e[2]).log2(),
                0.2,
                "-",
            ),
        ],
        Err(err) => failed(CASE, "observed order", 2.0, "-", &err),
    }
}

/// Tip deflection of the strip (20 elements) at t = T1 when a lateral tip load
/// P(t) = P0 sin²(π t / T1) acts from rest: a smooth forcing, so the response is smooth in time
/// and the self-convergence is not polluted by the aliased stiff modes a sudden release would
/// excite. The load of each step is taken at its midpoint time (second-order forcing).
fn forced_tip_after_one_period(steps_per_period: usize) -> Result<f64, SimError> {
    let (length, section) = steel_strip();
    let ei = section.bending_stiffness_n_m2[1];
    let omega1 = 1.8751f64.powi(2) * (ei / (section.mass_per_length_kg_m * length.powi(4))).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega1;
    let dt = period / steps_per_period as f64;
    let params = RodParams {
        time_step_s: dt,
        ..static_params()
    };
    let p0 = 3.0 * ei * 0.01 * length / length.powi(3);
    let mut rod = single_segment_rod(length, section, 20, params)?;
    let n = rod.element_count();
    for i in 0..steps_per_period {
        let t_mid = (i as f64 + 0.5) * dt;
        rod.loads_mut().force_n[n] = [
            0.0,
            -p0 * (std::f64::consts::PI * t_mid / period).sin().powi(2),
            0.0,
        ];
        rod.step()?;
    }
    Ok(rod.tip_displacement_m()[1])
}

/// Observed order of the implicit midpoint rule from three step sizes (self-convergence).
fn convergence_time_step() -> Vec<Case> {
    const CASE: &str = "convergence-time-step";
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: "Step refinement T1/25, T1/50, T1/100 of a smoothly forced vibration (tip load P0 sin^2(pi t/T1) from rest, one period of mode 1): observed order log2(|u_dt - u_dt/2| / |u_dt/2 - u_dt/4|); the implicit midpoint rule is second order",
    };
    let tips: Result<Vec<f64>, SimError> = [25, 50, 100]
        .iter()
        .map(|&s| forced_tip_after_one_period(s))
        .collect();
    match tips {
        Ok(u) => vec![b.absolute(
            "observed order in dt",
            2.0,
            ((u[0] - u[1]) / (u[1] - u[2])).abs().log2(),
            0.2,
            "-",
        )],
        Err(e) => failed(CASE, "observed order in dt", 2.0, "-", &e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agm_and_carlson_agree_on_complete_integrals() {
        for k in [0.1, 0.5, 0.9, 0.99] {
            let (kk, ee) = complete_elliptic(k);
            let (f, e) = incomplete_elliptic(std::f64::consts::FRAC_PI_2, k);
            assert!((kk - f).abs() < 1e-13 * kk, "K({k}): {kk} vs {f}");
            assert!((ee - e).abs() < 1e-13 * ee, "E({k}): {ee} vs {e}");
        }
        // K(1/√2) = Γ(1/4)² / (4 √π) = 1.854074677301372.
        let (kk, _) = complete_elliptic(std::f64::consts::FRAC_1_SQRT_2);
        assert!((kk - 1.854_074_677_301_372).abs() < 1e-13);
    }

    #[test]
    fn elastica_reduces_to_beam_theory_for_small_loads() {
        // Small tip slope: θ_L ≈ P L² / (2 EI), δ ≈ P L³ / (3 EI) = (2/3) θ_L L.
        let theta = 1e-3;
        let (alpha, x, y) = elastica_tip(theta);
        assert!((alpha * alpha / 2.0 - theta).abs() < 1e-5 * theta);
        assert!((y - 2.0 / 3.0 * theta).abs() < 1e-4 * theta);
        assert!((x - 1.0).abs() < 1e-5);
    }

    #[test]
    fn every_rod_case_passes() {
        let cases = cases(SuiteOptions {
            quick: true,
            gpu: false,
        });
        for c in &cases {
            eprintln!(
                "{} | {} | ref {:.6e} | measured {:.6e} | pass {}",
                c.case, c.quantity, c.reference, c.measured, c.pass
            );
        }
        assert!(cases.iter().all(|c| c.pass));
        assert!(cases.len() >= 9);
    }
}
