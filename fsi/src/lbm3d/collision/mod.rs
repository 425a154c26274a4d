//! D3Q19 collision operators: BGK, TRT and the recursive-regularised BGK, each with or
//! without Guo body forcing (a const generic, so the unforced kernel carries no forcing
//! arithmetic), computed in the storage type `T` by opposite pairs as the 2D operators are
//! (`crate::lbm::collision`).
//!
//! The parts: [`operator`] (the run-time choice, [`Operator3`], and its checks); this file (the
//! [`Collide3`] interface and the one dispatch from an [`Operator3`] to its compiled kernel,
//! [`with_collider`]); one file per operator ([`bgk`], [`trt`], [`regularized`]); the pieces
//! they share (`common.rs`: constants, Guo force, pair sums).

pub mod bgk;
mod common;
pub mod operator;
pub mod regularized;
pub mod trt;

pub use bgk::Bgk3;
pub use operator::{MAGIC_EXACT_WALL, Operator3};
pub use regularized::RegularizedBgk3;
pub use trt::Trt3;

use crate::lbm::storage::Real;
use crate::lbm3d::lattice::Q;

/// A local collision: post-collision populations from pre-collision ones, in place.
pub trait Collide3<T: Real>: Sync {
    /// Collides one cell.
    fn collide(&self, f: &mut [T; Q]);
}

/// Something to do with the concrete (monomorphised) collision of an [`Operator3`]: the one
/// place where the run-time operator choice becomes a compile-time kernel.
pub trait WithCollider3<T: Real> {
    /// What the work returns.
    type Output;
    /// Does the work with the collision `c`.
    fn apply<C: Collide3<T>>(self, c: &C) -> Self::Output;
}

/// Calls `work` with the collision of `operator` under the uniform force density `force`
/// (the unforced kernel when the force is zero).
pub fn with_collider<T: Real, V: WithCollider3<T>>(
    operator: Operator3,
    force: [f64; 3],
    work: V,
) -> V::Output {
    let forced = force != [0.0; 3];
    match (operator, forced) {
        (Operator3::Bgk { tau }, false) => work.apply(&Bgk3::<T, false>::new(tau, force)),
        (Operator3::Bgk { tau }, true) => work.apply(&Bgk3::<T, true>::new(tau, force)),
        (Operator3::Trt { .. }, false) => {
            work.apply(&Trt3::<T, false>::new(operator.omegas(), force))
        }
        (Operator3::Trt { .. }, true) => {
            work.apply(&Trt3::<T, true>::new(operator.omegas(), force))
        }
        (Operator3::RegularizedBgk { tau }, false) => {
            work.apply(&RegularizedBgk3::<T, false>::new(tau, force))
        }
        (Operator3::RegularizedBgk { tau }, true) => {
            work.apply(&RegularizedBgk3::<T, true>::new(tau, force))
        }
        (
            Operator3::RegularizedSmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            false,
        ) => work.apply(&RegularizedBgk3::<T, false, true>::with_smagorinsky(
            tau, c, force,
        )),
        (
            Operator3::RegularizedSmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            true,
        ) => work.apply(&RegularizedBgk3::<T, true, true>::with_smagorinsky(
            tau, c, force,
        )),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::needless_range_loop)] // tensor components read clearer by index
    use super::*;
    use crate::lbm3d::lattice::{C, CS2, W, equilibrium};

    /// Collides `f` with `operator` under `force`, in f64.
    fn collide(operator: Operator3, force: [f64; 3], f: [f64; Q]) -> [f64; Q] {
        struct Once([f64; Q]);
        impl WithCollider3<f64> for Once {
            type Output = [f64; Q];
            fn apply<C: Collide3<f64>>(self, c: &C) -> [f64; Q] {
                let mut f = self.0;
                c.collide(&mut f);
                f
            }
        }
        with_collider(operator, force, Once(f))
    }

    fn c(i: usize, a: usize) -> f64 {
        f64::from(C[i][a])
    }

    /// A non-equilibrium cell: the equilibrium of (rho, u) plus a deterministic perturbation
    /// with non-zero moments of every order.
    fn perturbed() -> [f64; Q] {
        let mut f = equilibrium(1.02, [0.03, -0.02, 0.015]);
        for (i, fi) in f.iter_mut().enumerate() {
            *fi += 1e-3 * W[i] * ((i as f64 * 1.7).sin() + 0.3 * c(i, 0) * c(i, 2));
        }
        f
    }

    fn moment(f: &[f64; Q], p: impl Fn(usize) -> f64) -> f64 {
        (0..Q).map(|i| f[i] * p(i)).sum()
    }

    fn operators() -> [Operator3; 4] {
        [
            Operator3::Bgk { tau: 0.7 },
            Operator3::trt(0.9),
            Operator3::Trt {
                tau: 0.6,
                magic: 0.25,
            },
            Operator3::RegularizedBgk { tau: 0.8 },
        ]
    }

    #[test]
    fn collisions_conserve_mass_and_gain_exactly_the_force_in_momentum() {
        let f = perturbed();
        for op in operators() {
            for force in [[0.0; 3], [1e-4, -2e-4, 3e-4]] {
                let g = collide(op, force, f);
                let dm = moment(&g, |_| 1.0) - moment(&f, |_| 1.0);
                assert!(dm.abs() < 1e-15, "{op:?}: mass {dm:e}");
                for a in 0..3 {
                    let dj = moment(&g, |i| c(i, a)) - moment(&f, |i| c(i, a));
                    assert!((dj - force[a]).abs() < 1e-15, "{op:?} {a}: {dj:e}");
                }
            }
        }
    }

    #[test]
    fn second_moments_relax_at_the_viscous_rate() {
        // Pi' - Pi_eq = (1 - omega) (Pi - Pi_eq) for every operator (the rate that sets
        // nu = (tau - 1/2) c_s^2), unforced
        let f = perturbed();
        for op in operators() {
            let g = collide(op, [0.0; 3], f);
            let rho = moment(&f, |_| 1.0);
            let u: [f64; 3] = core::array::from_fn(|a| moment(&f, |i| c(i, a)) / rho);
            let omega = 1.0 / op.tau();
            for a in 0..3 {
                for b in 0..3 {
                    let eq = rho * (u[a] * u[b] + if a == b { CS2 } else { 0.0 });
                    let before = moment(&f, |i| c(i, a) * c(i, b)) - eq;
                    let after = moment(&g, |i| c(i, a) * c(i, b)) - eq;
                    assert!(
                        (after - (1.0 - omega) * before).abs() < 1e-15,
                        "{op:?} ({a}, {b}): {after:e} vs {:e}",
                        (1.0 - omega) * before
                    );
                }
            }
        }
    }

    #[test]
    fn equilibrium_is_a_fixed_point_of_bgk_and_trt() {
        let f = equilibrium(0.97, [0.04, 0.01, -0.03]);
        for op in &operators()[..3] {
            let g = collide(*op, [0.0; 3], f);
            for i in 0..Q {
                assert!((g[i] - f[i]).abs() < 1e-16, "{op:?} {i}");
            }
        }
    }

    #[test]
    fn trt_with_equal_rates_is_bgk() {
        let tau = 0.83;
        let f = perturbed();
        let force = [2e-4, 0.0, -1e-4];
        let bgk = collide(Operator3::Bgk { tau }, force, f);
        let trt = collide(
            Operator3::Trt {
                tau,
                magic: (tau - 0.5) * (tau - 0.5),
            },
            force,
            f,
        );
        for i in 0..Q {
            assert!((bgk[i] - trt[i]).abs() < 1e-15, "{i}");
        }
    }

    /// `c_a c_b^2 - c_a / 3`, the third-order Hermite polynomial `H3_abb` (`a != b`).
    fn h3(i: usize, a: usize, b: usize) -> f64 {
        c(i, a) * c(i, b) * c(i, b) - c(i, a) * CS2
    }

    #[test]
    fn d3q19_third_order_basis_is_orthogonal_with_the_stated_norms() {
        // the projection of the regularised operator rests on these lattice norms
        let combos = |i: usize| {
            [
                h3(i, 1, 0) + h3(i, 1, 2),
                h3(i, 1, 0) - h3(i, 1, 2),
                h3(i, 0, 2) + h3(i, 0, 1),
                h3(i, 0, 2) - h3(i, 0, 1),
                h3(i, 2, 1) + h3(i, 2, 0),
                h3(i, 2, 1) - h3(i, 2, 0),
            ]
        };
        let lower = |i: usize| {
            [
                1.0,
                c(i, 0),
                c(i, 1),
                c(i, 2),
                c(i, 0) * c(i, 0) - CS2,
                c(i, 1) * c(i, 1) - CS2,
                c(i, 2) * c(i, 2) - CS2,
                c(i, 0) * c(i, 1),
                c(i, 0) * c(i, 2),
                c(i, 1) * c(i, 2),
            ]
        };
        for m in 0..6 {
            for n in 0..6 {
                let dot: f64 = (0..Q).map(|i| W[i] * combos(i)[m] * combos(i)[n]).sum();
                let expected = match (m == n, m % 2) {
                    (false, _) => 0.0,
                    (true, 0) => 2.0 / 27.0,
                    (true, _) => 6.0 / 27.0,
                };
                assert!((dot - expected).abs() < 1e-15, "({m}, {n}): {dot}");
            }
            for l in 0..10 {
                let dot: f64 = (0..Q).map(|i| W[i] * combos(i)[m] * lower(i)[l]).sum();
                assert!(dot.abs() < 1e-15, "({m}, lower {l}): {dot}");
            }
        }
    }

    #[test]
    fn regularised_populations_carry_the_recursive_third_order_moments() {
        // sum_i f'_i H3_abb = rho u_a u_b^2 + (1 - omega)(2 u_b a2_ab + u_a a2_bb), with a2 the
        // pre-collision Pi_neq: Malaspinas' recursion, evaluated here independently in f64
        let f = perturbed();
        let tau = 0.8;
        let g = collide(Operator3::RegularizedBgk { tau }, [0.0; 3], f);
        let rho = moment(&f, |_| 1.0);
        let u: [f64; 3] = core::array::from_fn(|a| moment(&f, |i| c(i, a)) / rho);
        let a2 = |a: usize, b: usize| {
            moment(&f, |i| c(i, a) * c(i, b)) - rho * (u[a] * u[b] + if a == b { CS2 } else { 0.0 })
        };
        let keep = 1.0 - 1.0 / tau;
        for a in 0..3 {
            for b in 0..3 {
                if a == b {
                    continue;
                }
                let expected =
                    rho * u[a] * u[b] * u[b] + keep * (2.0 * u[b] * a2(a, b) + u[a] * a2(b, b));
                let got = moment(&g, |i| h3(i, a, b));
                assert!(
                    (got - expected).abs() < 1e-15,
                    "H3_{a}{b}{b}: {got:e} vs {expected:e}"
                );
            }
        }
    }

    #[test]
    fn operator_validation_names_the_parameter() {
        for op in [
            Operator3::Bgk { tau: 0.5 },
            Operator3::Bgk { tau: 0.501 },
            Operator3::trt(0.5),
            Operator3::RegularizedBgk { tau: 0.5 },
            Operator3::Bgk { tau: f64::NAN },
            Operator3::Bgk { tau: 6.0 },
        ] {
            let e = op
                .validate()
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(e.contains("tau"), "{op:?}: {e}");
        }
        let e = Operator3::Trt {
            tau: 0.8,
            magic: f64::INFINITY,
        }
        .validate()
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
        assert!(e.contains("magic"), "{e}");
        for c in [-0.1, 0.6, f64::NAN] {
            let e = Operator3::RegularizedSmagorinskyBgk {
                tau: 0.6,
                smagorinsky_constant: c,
            }
            .validate()
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
            assert!(e.contains("smagorinsky_constant"), "{c}: {e}");
        }
        assert!(Operator3::RegularizedBgk { tau: 0.5001 }.validate().is_ok());
        assert!(Operator3::trt(0.6).validate().is_ok());
    }

    #[test]
    fn regularised_smagorinsky_with_zero_constant_is_the_regularised_operator() {
        for force in [[0.0; 3], [1e-4, -2e-4, 5e-5]] {
            let a = collide(Operator3::RegularizedBgk { tau: 0.52 }, force, perturbed());
            let b = collide(
                Operator3::RegularizedSmagorinskyBgk {
                    tau: 0.52,
                    smagorinsky_constant: 0.0,
                },
                force,
                perturbed(),
            );
            assert_eq!(a, b);
        }
    }

    #[test]
    fn regularised_smagorinsky_relaxes_with_the_eddy_viscosity_of_its_strain_rate() {
        // Smagorinsky (Hou et al. 1996): nu_t = (C_s dx)^2 |S|, |S| = sqrt(2 S:S), with the
        // strain rate of the relaxed flux, Q = -2 rho c_s^2 tau_eff S (Krueger et al. 2017,
        // eq. 4.15). The rate is measured from the collided populations (their
        // non-equilibrium second moment is (1 - 1/tau_eff) Q) and the relation checked,
        // independently of the closed form the operator solves; a strongly sheared cell (50
        // times `perturbed`'s non-equilibrium), so that the eddy viscosity is not negligible
        let f: [f64; Q] = {
            let (e, p) = (equilibrium(1.02, [0.03, -0.02, 0.015]), perturbed());
            core::array::from_fn(|i| e[i] + 50.0 * (p[i] - e[i]))
        };
        let (tau, cs) = (0.51, 0.17);
        let g = collide(
            Operator3::RegularizedSmagorinskyBgk {
                tau,
                smagorinsky_constant: cs,
            },
            [0.0; 3],
            f,
        );
        let rho = moment(&f, |_| 1.0);
        let u: [f64; 3] = core::array::from_fn(|a| moment(&f, |i| c(i, a)) / rho);
        let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
        let neq = |h: &[f64; Q], (a, b): (usize, usize)| {
            moment(h, |i| c(i, a) * c(i, b))
                - rho * u[a] * u[b]
                - if a == b { rho * CS2 } else { 0.0 }
        };
        let q: Vec<f64> = pairs.iter().map(|&p| neq(&f, p)).collect();
        let after: Vec<f64> = pairs.iter().map(|&p| neq(&g, p)).collect();
        // one relaxation factor for all six components
        let keep = after[3] / q[3];
        for (a, b) in after.iter().zip(&q) {
            assert!((a - keep * b).abs() < 1e-14, "{a} vs {keep} x {b}");
        }
        let tau_eff = 1.0 / (1.0 - keep);
        let qq: f64 = pairs
            .iter()
            .zip(&q)
            .map(|(&(a, b), v)| if a == b { v * v } else { 2.0 * v * v })
            .sum();
        let strain = qq.sqrt() * 2.0_f64.sqrt() / (2.0 * rho * CS2 * tau_eff);
        let nu_t = (tau_eff - tau) * CS2;
        assert!(
            nu_t > 0.1 * (tau - 0.5) * CS2,
            "the eddy viscosity matters here: {nu_t}"
        );
        assert!(
            (nu_t - cs * cs * strain).abs() < 1e-12 * nu_t,
            "nu_t {nu_t} vs C^2 |S| {}",
            cs * cs * strain
        );
    }
}
