//! The body's torsion under a couple at the fin (issue 20: the twist a lopsided fin puts into
//! the body, which the paper names as a confound of the mast's pitch torque) against the
//! static solution of a shaft of piecewise-uniform torsional stiffness: the twist from the
//! clamp to a section is `T int ds / GJ(s)` (Saint-Venant torsion, compliances in series).

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_sim::fish::{FishBody, FishBodyParams};

#[test]
fn a_couple_at_the_fin_twists_the_body_as_its_static_torsion_says() {
    let params = FishBodyParams {
        gravity_m_s2: 0.0,
        ..FishBodyParams::default()
    };
    let mut body = FishBody::new(params).unwrap();
    let n = body.rod().element_count();
    // a couple about the body's axis on the last element (a dead load along world x, which
    // stays the tangent of the straight body as it twists)
    let torque_n_m = 1e-4;
    body.rod_mut().loads_mut().couple_n_m[n - 1] = [torque_n_m, 0.0, 0.0];
    let length = body.rod().length_m();
    let twist = |b: &FishBody| b.rod().integrated_curvature(0.0, length).unwrap()[2];
    // ring down to rest under the Kelvin-Voigt damping
    let mut last = 0.0;
    for step in 0..20_000 {
        body.step().unwrap();
        let now = twist(&body);
        if step > 100 && (now - last).abs() < 1e-12 {
            break;
        }
        last = now;
    }
    // the carried torque is T from the clamp to the loaded element's midpoint: the twist
    // there is T times the series compliance of the elements, sum l_k / GJ_k less the last
    // half element
    let rod = body.rod();
    let dl = rod.element_length_m();
    let compliance: f64 = (0..n)
        .map(|k| dl / rod.element_bending_stiffness_n_m2(k).unwrap()[2])
        .sum::<f64>()
        - 0.5 * dl / rod.element_bending_stiffness_n_m2(n - 1).unwrap()[2];
    let expected = torque_n_m * compliance;
    let measured = twist(&body);
    println!("twist {measured:.9} rad, static torsion {expected:.9} rad");
    assert!(expected > 0.01, "a twist to measure: {expected} rad");
    // the residual is the step's Newton tolerance (1e-6 of the residual) and what is left of
    // the ring-down (below 1e-12 rad per step when it stopped)
    assert!(
        (measured - expected).abs() < 1e-5 * expected,
        "{measured} vs {expected}"
    );
}
