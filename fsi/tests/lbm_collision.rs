#![allow(clippy::unwrap_used)] // tests may panic on what they check
//! The high-Re collision operators: the recursive-regularised BGK (Malaspinas 2015, Coreixas et
//! al. 2017) and the single-precision, pair-factored Smagorinsky-BGK.

use flowtank_fsi::lbm::collision::{
    Bgk, Collide, RegularizedBgk, RegularizedSmagorinskyBgk, SmagorinskyBgk,
};
use flowtank_fsi::lbm::lattice::{CX, CY, Q, W, equilibrium};
use flowtank_fsi::lbm::reference::{ShearLayer, taylor_green_error};
use flowtank_fsi::lbm::units::OperatorKind;
use flowtank_fsi::lbm::{Boundaries, Lbm, LbmError, Operator, PhysicalChannel};
use std::f64::consts::PI;

const CS2: f64 = 1.0 / 3.0;

fn rr(tau: f64) -> Operator {
    Operator::RegularizedBgk { tau }
}

/// A tiny deterministic generator (64-bit LCG), uniform in [-1, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// The D2Q9 Hermite moments of `f`: `[rho, j_x, j_y, H_xx, H_yy, H_xy, H_xxy, H_xyy, H_xxyy]`
/// with `H_xx = c_x^2 - c_s^2`, `H_xxy = (c_x^2 - c_s^2) c_y`, `H_xxyy = (c_x^2 - c_s^2)(c_y^2 -
/// c_s^2)` (the nine moments span D2Q9).
fn hermite_moments(f: &[f64; Q]) -> [f64; Q] {
    let mut m = [0.0; Q];
    for i in 0..Q {
        let (x, y) = (f64::from(CX[i]), f64::from(CY[i]));
        let (hxx, hyy) = (x * x - CS2, y * y - CS2);
        let h = [1.0, x, y, hxx, hyy, x * y, hxx * y, x * hyy, hxx * hyy];
        for k in 0..Q {
            m[k] += h[k] * f[i];
        }
    }
    m
}

/// Populations near equilibrium with velocity up to 0.1 and every moment (ghosts included)
/// perturbed by up to `amplitude`.
fn random_cell(rng: &mut Lcg, amplitude: f64) -> [f64; Q] {
    let rho = 1.0 + 0.05 * rng.next();
    let (ux, uy) = (0.1 * rng.next(), 0.1 * rng.next());
    let mut f = equilibrium(rho, ux, uy);
    for fi in &mut f {
        *fi += amplitude * rng.next() * 0.1;
    }
    f
}

fn collide<C: Collide<f64>>(c: &C, f: &[f64; Q]) -> [f64; Q] {
    let mut g = *f;
    c.collide(&mut g);
    g
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// (d) What the recursive regularisation really does to one cell, for arbitrary populations
/// (ghost moments included), with and without a Guo force:
/// - density, momentum and the three second-order moments come out exactly as with BGK
///   (the regularised operator differs from BGK only above second order);
/// - the third-order Hermite moments are the equilibrium `rho u_x^2 u_y`, `rho u_x u_y^2` plus
///   `(1 - 1/tau)` times the recursive `2 u_x a2_xy + u_y a2_xx`, `2 u_y a2_xy + u_x a2_yy`
///   built from the (force-corrected) measured `a2 = Pi_neq`;
/// - the fourth-order (ghost) moment `H_xxyy` is zero: it is not carried over at all.
///   BGK, by contrast, keeps `(1 - 1/tau)` of the pre-collision ghost moment (checked, so the
///   test cannot pass because the moment was zero to begin with).
#[test]
fn regularized_equals_bgk_to_second_order_and_rebuilds_the_rest() {
    let mut rng = Lcg(12345);
    for tau in [0.5005, 0.6, 1.0, 1.7] {
        let omega = 1.0 / tau;
        for force in [[0.0, 0.0], [2e-4, -3e-4]] {
            let forced = force != [0.0, 0.0];
            for _ in 0..200 {
                let f = random_cell(&mut rng, 1e-3);
                let (a, b) = if forced {
                    (
                        collide(&RegularizedBgk::<f64, true>::new(tau, force), &f),
                        collide(&Bgk::<f64, true>::new(tau, force), &f),
                    )
                } else {
                    (
                        collide(&RegularizedBgk::<f64, false>::new(tau, force), &f),
                        collide(&Bgk::<f64, false>::new(tau, force), &f),
                    )
                };
                let (ma, mb, m0) = (
                    hermite_moments(&a),
                    hermite_moments(&b),
                    hermite_moments(&f),
                );
                assert!(
                    max_diff(&ma[..6], &mb[..6]) < 1e-15,
                    "tau {tau} force {force:?}: moments to 2nd order RR {ma:?} BGK {mb:?}"
                );
                // pre-collision macroscopics, Guo velocity
                let rho = m0[0];
                let ux = (m0[1] + 0.5 * force[0]) / rho;
                let uy = (m0[2] + 0.5 * force[1]) / rho;
                let (fx, fy) = (force[0], force[1]);
                // shifted non-equilibrium second-order Hermite moments
                let axx = m0[3] - rho * ux * ux + ux * fx;
                let ayy = m0[4] - rho * uy * uy + uy * fy;
                let axy = m0[5] - rho * ux * uy + 0.5 * (ux * fy + uy * fx);
                let bxxy = rho * ux * ux * uy + (1.0 - omega) * (2.0 * ux * axy + uy * axx);
                let bxyy = rho * ux * uy * uy + (1.0 - omega) * (2.0 * uy * axy + ux * ayy);
                assert!(
                    (ma[6] - bxxy).abs() < 1e-15 && (ma[7] - bxyy).abs() < 1e-15,
                    "tau {tau}: third order {:?} vs recursive ({bxxy}, {bxyy})",
                    &ma[6..8]
                );
                assert!(ma[8].abs() < 1e-15, "ghost moment survived: {}", ma[8]);
                if (1.0 - omega).abs() > 0.1 {
                    // BGK keeps (1 - omega) of a non-zero ghost: the check above is not vacuous
                    assert!(mb[8].abs() > 1e-8, "BGK ghost {}", mb[8]);
                }
            }
        }
    }
}

/// (d) Where the regularised operator and BGK must agree population by population: fluid at
/// rest whose non-equilibrium part lies in the second-order Hermite subspace,
/// `f = f_eq(rho, 0) + w_i 9/2 a2:H2` (the recursive third-order terms vanish with `u`, so one
/// step of either operator gives `f_eq + (1 - 1/tau) f_neq`). With a fourth-order ghost added,
/// the regularised operator returns exactly `f_eq` and BGK does not.
#[test]
fn regularized_equals_bgk_at_rest_on_the_second_order_subspace() {
    let mut rng = Lcg(777);
    for tau in [0.51, 0.8, 1.3] {
        let rr_op = RegularizedBgk::<f64, false>::new(tau, [0.0; 2]);
        let bgk = Bgk::<f64, false>::new(tau, [0.0; 2]);
        for _ in 0..50 {
            let rho = 1.0 + 0.1 * rng.next();
            let (axx, ayy, axy) = (1e-3 * rng.next(), 1e-3 * rng.next(), 1e-3 * rng.next());
            let eq = equilibrium(rho, 0.0, 0.0);
            let f: [f64; Q] = core::array::from_fn(|i| {
                let (x, y) = (f64::from(CX[i]), f64::from(CY[i]));
                let h2 = axx * (x * x - CS2) + ayy * (y * y - CS2) + 2.0 * axy * x * y;
                eq[i] + W[i] * 4.5 * h2
            });
            let (a, b) = (collide(&rr_op, &f), collide(&bgk, &f));
            assert!(max_diff(&a, &b) < 1e-15, "tau {tau}: {a:?} vs {b:?}");
            let expected: [f64; Q] =
                core::array::from_fn(|i| eq[i] + (1.0 - 1.0 / tau) * (f[i] - eq[i]));
            assert!(max_diff(&a, &expected) < 1e-15);
            // a pure ghost is removed in one collision by RR only
            let ghost: [f64; Q] = core::array::from_fn(|i| {
                let (x, y) = (f64::from(CX[i]), f64::from(CY[i]));
                eq[i] + 1e-3 * W[i] * (x * x - CS2) * (y * y - CS2)
            });
            let (a, b) = (collide(&rr_op, &ghost), collide(&bgk, &ghost));
            assert!(max_diff(&a, &eq) < 1e-15, "RR kept the ghost: {a:?}");
            assert!(max_diff(&b, &eq) > 1e-6, "BGK lost the ghost");
        }
    }
}

/// (d) At `tau = 1` the regularised operator returns its equilibrium whatever the input, so one
/// collision exposes the equilibrium: the third-order Hermite one,
/// `w rho [1 + 3 c.u + 9/2 H2:uu + 27/2 (H3_xxy u_x^2 u_y + H3_xyy u_x u_y^2)]`, not BGK's
/// second-order one (they differ by `O(u^3)`, visible here).
#[test]
fn regularized_equilibrium_is_third_order_hermite() {
    let mut rng = Lcg(99);
    let op = RegularizedBgk::<f64, false>::new(1.0, [0.0; 2]);
    for _ in 0..100 {
        let f = random_cell(&mut rng, 1e-3);
        let m = hermite_moments(&f);
        let (rho, ux, uy) = (m[0], m[1] / m[0], m[2] / m[0]);
        let eq3: [f64; Q] = core::array::from_fn(|i| {
            let (x, y) = (f64::from(CX[i]), f64::from(CY[i]));
            let cu = x * ux + y * uy;
            let h2uu = cu * cu - CS2 * (ux * ux + uy * uy);
            let h3 = (x * x - CS2) * y * ux * ux * uy + x * (y * y - CS2) * ux * uy * uy;
            W[i] * rho * (1.0 + 3.0 * cu + 4.5 * h2uu + 13.5 * h3)
        });
        let post = collide(&op, &f);
        assert!(max_diff(&post, &eq3) < 1e-15, "{post:?} vs {eq3:?}");
        let eq2 = equilibrium(rho, ux, uy);
        if (ux * ux * uy).abs() > 1e-5 {
            assert!(max_diff(&post, &eq2) > 1e-7);
        }
    }
}

fn observed_orders(operator: Operator) -> Vec<f64> {
    let ns = [32, 64, 128];
    let errors: Vec<f64> = ns
        .iter()
        .map(|&n| taylor_green_error(n, operator).unwrap())
        .collect();
    errors
        .windows(2)
        .enumerate()
        .map(|(i, w)| {
            let order = (w[0] / w[1]).log2();
            eprintln!(
                "Taylor-Green {}: N = {} -> {}: errors {:.3e} -> {:.3e}, order {order:.3}",
                operator.name(),
                ns[i],
                ns[i + 1],
                w[0],
                w[1]
            );
            order
        })
        .collect()
}

/// (a) The regularised operator converges at second order on the Taylor-Green vortex.
///
/// Its error is 2.5-3x smaller than BGK's (N = 32, tau = 0.8: 4.3e-4 vs 1.2e-3), so the
/// remainder of the approximate initial state (acoustic waves, whose phase at the final step
/// depends on tau) weighs more in the observed order: tau = 0.55, 0.6, 0.7, 1.0 give 1.94-2.01,
/// tau = 0.8 gives 1.99 then 2.115 (measured; not asserted).
#[test]
fn taylor_green_regularized_second_order() {
    for tau in [0.6, 1.0] {
        for order in observed_orders(rr(tau)) {
            assert!(
                (1.9..=2.1).contains(&order),
                "tau {tau}: observed order {order}"
            );
        }
    }
}

fn wavy_start(lbm: &mut Lbm<f64>) {
    let (nx, ny) = (lbm.nx() as f64, lbm.ny() as f64);
    lbm.init_equilibrium(|x, y| {
        let (x, y) = (x as f64, y as f64);
        (
            1.0 + 0.01 * (2.0 * PI * (x / nx + 2.0 * y / ny)).sin(),
            0.05 * (2.0 * PI * 3.0 * y / ny).sin(),
            0.03 * (2.0 * PI * 2.0 * x / nx).cos(),
        )
    });
}

/// Total mass and momentum of the stored populations, summed in f64.
fn totals(lbm: &Lbm<f64>) -> [f64; 3] {
    let planes = lbm.populations().planes();
    let mut t = [0.0; 3];
    for i in 0..Q {
        let s: f64 = planes[i].iter().sum();
        t[0] += s;
        t[1] += f64::from(CX[i]) * s;
        t[2] += f64::from(CY[i]) * s;
    }
    t
}

/// (b) Periodic box, f64: mass is conserved and momentum changes by exactly `F` per cell and
/// step (zero without a force) to round-off, for the regularised operators and the rewritten
/// Smagorinsky-BGK.
#[test]
fn regularized_conserves_mass_and_momentum() {
    let (nx, ny, steps) = (67, 45, 400);
    for op in [
        rr(0.6),
        rr(0.5005),
        Operator::RegularizedSmagorinskyBgk {
            tau: 0.52,
            smagorinsky_constant: 0.15,
        },
        Operator::SmagorinskyBgk {
            tau: 0.52,
            smagorinsky_constant: 0.15,
        },
    ] {
        for force in [[0.0, 0.0], [1e-5, -2e-5]] {
            let mut lbm = Lbm::<f64>::new(nx, ny, op, Boundaries::Periodic, force).unwrap();
            wavy_start(&mut lbm);
            let t0 = totals(&lbm);
            lbm.run(steps);
            let t1 = totals(&lbm);
            let cells = (nx * ny) as f64;
            let drift = (t1[0] - t0[0]).abs() / t0[0];
            // momentum, per cell (the wavy start carries |j| ~ 0.05 per cell)
            let px = ((t1[1] - t0[1]) - cells * steps as f64 * force[0]).abs() / cells;
            let py = ((t1[2] - t0[2]) - cells * steps as f64 * force[1]).abs() / cells;
            eprintln!(
                "{} force {force:?}: mass drift {drift:.2e}, momentum error per cell ({px:.2e}, {py:.2e})",
                op.name()
            );
            assert!(drift < 1e-13, "{op:?}: mass drift {drift:e}");
            assert!(px < 1e-13 && py < 1e-13, "{op:?}: momentum {px:e} {py:e}");
            assert!(lbm.is_finite());
        }
    }
}

/// `sum_cells rho |u|^2 / 2`, or infinity when the state is not finite.
fn kinetic_energy(lbm: &Lbm<f64>) -> f64 {
    if !lbm.is_finite() {
        return f64::INFINITY;
    }
    let f = lbm.macroscopic();
    let e: f64 = (0..f.rho.len())
        .map(|c| 0.5 * f.rho[c] * (f.ux[c] * f.ux[c] + f.uy[c] * f.uy[c]))
        .sum();
    if e.is_finite() { e } else { f64::INFINITY }
}

/// The doubly periodic shear layer of `smagorinsky_stabilises_under_resolved_shear_layer`
/// (Minion & Brown 1997: thickness parameter 80, perturbation 0.05, u0 = 0.1) on 64 x 64:
/// returns (initial energy, largest energy, steps survived).
fn shear_layer(op: Operator, u0: f64, steps: u64) -> (f64, f64, u64) {
    let n = 64;
    let mut lbm = Lbm::<f64>::new(n, n, op, Boundaries::Periodic, [0.0, 0.0]).unwrap();
    let layer = ShearLayer { n, u0 };
    lbm.init_equilibrium(|x, y| layer.initial(x, y));
    let e0 = kinetic_energy(&lbm);
    let mut e_max = 0.0_f64;
    for s in 1..=steps {
        lbm.step();
        let e = kinetic_energy(&lbm);
        e_max = e_max.max(e);
        if !e.is_finite() {
            return (e0, e_max, s);
        }
    }
    (e0, e_max, steps)
}

/// (c) The under-resolved shear layer at tau = 0.5005 on 64 x 64.
///
/// At u0 = 0.05 (lattice Mach 0.087, grid Reynolds number u0/nu = 300): plain BGK (Smagorinsky
/// with C_s = 0, which is BGK bit for bit) blows up (step ~1200); the regularised operator,
/// with no eddy viscosity, stays finite for 5000 steps and never exceeds the initial kinetic
/// energy.
///
/// At u0 = 0.1 (Mach 0.17, grid Re 600, the set-up of the Smagorinsky test in
/// `fsi/tests/lbm.rs`) the regularised operator alone is *not* enough: it outlives BGK (step
/// ~1250 against ~620) but diverges, as do the plain projection-regularised variants (measured
/// with the second-order equilibrium and/or without the recursive third-order terms: steps
/// 1300-4900); on 128 x 128 it lasts ~3000 steps at tau = 0.5005 and is stable at tau = 0.501
/// where BGK is not. D2Q9 cannot represent the third-order moments `xxx`, `yyy`, whose error
/// grows like Ma^3. With the Smagorinsky eddy viscosity on top
/// ([`Operator::RegularizedSmagorinskyBgk`], C_s = 0.1) it is stable there too (asserted).
#[test]
fn regularized_stabilises_under_resolved_shear_layer() {
    let (tau, steps) = (0.5005, 5000);
    let bgk = Operator::SmagorinskyBgk {
        tau,
        smagorinsky_constant: 0.0,
    };
    let les = Operator::RegularizedSmagorinskyBgk {
        tau,
        smagorinsky_constant: 0.1,
    };
    for (u0, stable) in [(0.05, rr(tau)), (0.1, les)] {
        let (e0, bgk_max, bgk_steps) = shear_layer(bgk, u0, steps);
        assert!(
            !bgk_max.is_finite() || bgk_max > e0,
            "u0 = {u0}: plain BGK stayed stable: max energy {bgk_max} vs initial {e0}"
        );
        let (e0, max, survived) = shear_layer(stable, u0, steps);
        eprintln!(
            "u0 = {u0}: {} max energy {max:e} <= {e0:e} over {survived} steps (BGK stopped at {bgk_steps}, max {bgk_max:e})",
            stable.name()
        );
        assert_eq!(
            survived,
            steps,
            "{} diverged at step {survived}",
            stable.name()
        );
        assert!(
            max.is_finite() && max <= e0,
            "{}: energy grew: max {max} vs initial {e0}",
            stable.name()
        );
    }
}

/// Steady Poiseuille flow between half-way bounce-back walls driven by a Guo force (see
/// `poiseuille_error` in `fsi/tests/lbm.rs`): the exact parabola plus the uniform slip
/// `g (16 Lambda - 3) / (24 nu)`; returns the largest error relative to the peak.
fn poiseuille_error(operator: Operator, ny: usize, magic: f64) -> f64 {
    let g = 1e-6;
    let nu = operator.viscosity();
    let steps = (35.0 * (ny * ny) as f64 / (PI * PI * nu)) as u64;
    let mut lbm = Lbm::<f64>::new(4, ny, operator, Boundaries::ChannelWalls, [g, 0.0]).unwrap();
    lbm.run(steps);
    let fields = lbm.macroscopic();
    let slip = g * (16.0 * magic - 3.0) / (24.0 * nu);
    let h = ny as f64;
    let peak = g * h * h / (8.0 * nu);
    let mut worst = 0.0_f64;
    for y in 0..ny {
        let yc = y as f64 + 0.5;
        let exact = g / (2.0 * nu) * yc * (h - yc) + slip;
        for x in 0..4 {
            let c = y * 4 + x;
            worst = worst.max((fields.ux[c] - exact).abs() / peak);
            worst = worst.max(fields.uy[c].abs() / peak);
        }
    }
    worst
}

/// The regularised operator in a forced channel: the parabola with the slip of
/// `Lambda = Operator::magic() = (tau - 1/2)/2` (the odd moment reset every step), and not with
/// BGK's `(tau - 1/2)^2`.
#[test]
fn poiseuille_regularized_slip_follows_its_magic_parameter() {
    for tau in [0.6, 0.8, 1.5] {
        let op = rr(tau);
        let e = poiseuille_error(op, 20, op.magic());
        let e_bgk = poiseuille_error(op, 20, (tau - 0.5) * (tau - 0.5));
        eprintln!("Poiseuille RR tau = {tau}: error {e:.3e} (with BGK's slip {e_bgk:.3e})");
        assert!(e < 1e-9, "tau = {tau}: error {e:e}");
        assert!(
            e_bgk > 10.0 * e,
            "tau = {tau}: BGK slip fits as well ({e_bgk:e})"
        );
    }
}

/// f32 storage (f32 arithmetic, f32 square root) tracks f64 for every high-Re operator.
#[test]
fn f32_tracks_f64_high_re_operators() {
    for op in [
        rr(0.55),
        Operator::SmagorinskyBgk {
            tau: 0.55,
            smagorinsky_constant: 0.1,
        },
        Operator::RegularizedSmagorinskyBgk {
            tau: 0.55,
            smagorinsky_constant: 0.1,
        },
    ] {
        for force in [[0.0, 0.0], [1e-5, 2e-5]] {
            let mut a = Lbm::<f64>::new(32, 32, op, Boundaries::Periodic, force).unwrap();
            let mut b = Lbm::<f32>::new(32, 32, op, Boundaries::Periodic, force).unwrap();
            let init = |x: usize, y: usize| {
                let k = 2.0 * PI / 32.0;
                (
                    1.0,
                    0.05 * (k * y as f64).sin(),
                    0.05 * (k * x as f64).cos(),
                )
            };
            a.init_equilibrium(init);
            b.init_equilibrium(init);
            a.run(200);
            b.run(200);
            let (fa, fb) = (a.macroscopic(), b.macroscopic());
            let worst = max_diff(&fa.ux, &fb.ux).max(max_diff(&fa.uy, &fb.uy));
            eprintln!("{} f32 vs f64 (force {force:?}): {worst:.2e}", op.name());
            assert!(worst < 2e-5, "{}: f32 vs f64: {worst:e}", op.name());
        }
    }
}

/// The pair-factored Smagorinsky kernel (computed in `T`) relaxes with the reference
/// `tau_eff(rho, |Pi_neq|)` of Hou et al.: one collision equals BGK at that tau.
#[test]
fn smagorinsky_kernel_uses_the_reference_tau_eff() {
    let mut rng = Lcg(4242);
    let (tau, c) = (0.52, 0.17);
    let les = SmagorinskyBgk::<f64, false>::new(tau, c, [0.0; 2]);
    for _ in 0..100 {
        let f = random_cell(&mut rng, 3e-3);
        let m = hermite_moments(&f);
        let (rho, ux, uy) = (m[0], m[1] / m[0], m[2] / m[0]);
        let (qxx, qyy, qxy) = (
            m[3] - rho * ux * ux,
            m[4] - rho * uy * uy,
            m[5] - rho * ux * uy,
        );
        let pi = (qxx * qxx + qyy * qyy + 2.0 * qxy * qxy).sqrt();
        let tau_eff = les.tau_eff(rho, pi);
        assert!(tau_eff > tau);
        let reference = collide(&Bgk::<f64, false>::new(tau_eff, [0.0; 2]), &f);
        let post = collide(&les, &f);
        assert!(
            max_diff(&post, &reference) < 1e-15,
            "{post:?} vs {reference:?}"
        );
        // the regularised variant uses the same rate: its second-order moments match too
        let rr_les = RegularizedSmagorinskyBgk::<f64, false>::new(tau, c, [0.0; 2]);
        let mr = hermite_moments(&collide(&rr_les, &f));
        let mb = hermite_moments(&reference);
        assert!(max_diff(&mr[..6], &mb[..6]) < 1e-15);
    }
}

/// Names, tau bounds and the units conversion of the new operators.
#[test]
fn regularized_operator_bounds_and_units() {
    assert_eq!(rr(0.6).name(), "regularized-bgk");
    assert!(rr(0.5001).validate().is_ok());
    assert!(matches!(rr(0.5).validate(), Err(LbmError::Tau { .. })));
    assert!(rr(f64::NAN).validate().is_err());
    assert!(rr(5.5).validate().is_err());
    let les = |tau: f64, c: f64| Operator::RegularizedSmagorinskyBgk {
        tau,
        smagorinsky_constant: c,
    };
    assert_eq!(les(0.6, 0.1).name(), "regularized-smagorinsky-bgk");
    assert!(les(0.5001, 0.1).validate().is_ok());
    assert!(les(0.5, 0.1).validate().is_err());
    assert!(les(0.6, -0.1).validate().is_err());
    assert!(les(0.6, f64::INFINITY).validate().is_err());
    assert!((rr(0.8).viscosity() - 0.1).abs() < 1e-15);
    let channel = PhysicalChannel {
        length_m: 1.0,
        height_m: 0.25,
        cells_across: 64,
        viscosity_m2_s: 1.0e-6,
        velocity_m_s: 0.3,
        lattice_velocity: 0.05,
    };
    let u = channel.lattice_units(OperatorKind::RegularizedBgk).unwrap();
    let tau = u.nu_lattice * 3.0 + 0.5;
    assert_eq!(u.operator, Operator::RegularizedBgk { tau });
    // this channel is far below BGK's tau margin, but fine for the regularised operators
    assert!(tau - 0.5 < 5e-3);
    assert!(channel.lattice_units(OperatorKind::Bgk).is_err());
    let u = channel
        .lattice_units(OperatorKind::RegularizedSmagorinskyBgk {
            smagorinsky_constant: 0.1,
        })
        .unwrap();
    assert_eq!(u.operator, les(tau, 0.1));
}
