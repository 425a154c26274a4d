//! `body-torsion-static`: a couple about the body's axis on the fin's last element twists the
//! fish, at rest after its ring-down, by the static twist of a shaft of the elements'
//! torsional stiffnesses in series (Saint-Venant torsion: `phi = T int ds / GJ(s)`, the carried
//! torque `T` from the clamp to the loaded element's midpoint). The reference is that sum over
//! the rod's own element stiffnesses, computed here; the tolerance is the step's Newton
//! tolerance (1e-6 of the residual) with the ring-down's remainder, 1e-5 of the twist.

use super::SUITE;
use crate::{Case, Comparison, SuiteOptions};
use flowtank_sim::fish::{FishBody, FishBodyParams};

/// The couple [N m]: a twist of about 0.022 rad, small enough for the linear solution.
const TORQUE_N_M: f64 = 1e-4;
/// Relative tolerance: the Newton tolerance (1e-6) and the ring-down's remainder (below
/// 1e-12 rad per step when the loop stops), well under 1e-5 of the twist.
const TOLERANCE: f64 = 1e-5;
/// Most body steps of the ring-down (1 ms each).
const MAX_STEPS: usize = 20_000;

/// The case (the same in the quick suite: a few seconds).
pub fn cases(_options: SuiteOptions) -> Vec<Case> {
    const CASE: &str = "body-torsion-static";
    const QUANTITY: &str = "twist head clamp to tail under 1e-4 N m at the fin";
    const SOURCE: &str = "Saint-Venant torsion of the rod's elements in series, phi = T sum(l_k / GJ_k) from the clamp to the loaded element's midpoint, with the rod's own stiffnesses (the twist an asymmetric fin puts into the body, issue 20)";
    match measure() {
        Ok((measured, reference)) => vec![Case::new(
            SUITE,
            CASE,
            QUANTITY,
            reference,
            measured,
            TOLERANCE,
            "rad",
            Comparison::Relative,
            SOURCE,
        )],
        Err(why) => vec![Case::failed(SUITE, CASE, QUANTITY, f64::NAN, "rad", &why)],
    }
}

/// (measured twist, static reference) [rad].
fn measure() -> Result<(f64, f64), String> {
    let params = FishBodyParams {
        gravity_m_s2: 0.0,
        ..FishBodyParams::default()
    };
    let mut body = FishBody::new(params).map_err(|e| e.to_string())?;
    let n = body.rod().element_count();
    // a dead couple along world x: the tangent of the straight body, which stays straight
    body.rod_mut().loads_mut().couple_n_m[n - 1] = [TORQUE_N_M, 0.0, 0.0];
    let length = body.rod().length_m();
    let twist = |b: &FishBody| {
        b.rod()
            .integrated_curvature(0.0, length)
            .map(|k| k[2])
            .map_err(|e| e.to_string())
    };
    let mut last = 0.0;
    for step in 0..MAX_STEPS {
        body.step().map_err(|e| e.to_string())?;
        let now = twist(&body)?;
        if step > 100 && (now - last).abs() < 1e-12 {
            break;
        }
        last = now;
    }
    let rod = body.rod();
    let dl = rod.element_length_m();
    let gj = |k: usize| {
        rod.element_bending_stiffness_n_m2(k)
            .map(|s| s[2])
            .ok_or_else(|| format!("element {k} has no stiffness"))
    };
    let mut compliance = 0.0;
    for k in 0..n {
        compliance += dl / gj(k)?;
    }
    compliance -= 0.5 * dl / gj(n - 1)?;
    Ok((twist(&body)?, TORQUE_N_M * compliance))
}
