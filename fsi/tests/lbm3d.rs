//! Validation of the D3Q19 CPU lattice (`flowtank_fsi::lbm3d`) against independent
//! references: analytic decay rates with a two-resolution convergence study, exact Poiseuille
//! solutions along every axis, conservation, symmetry of free-slip walls, thread-count
//! independence and refusals (the `.vti` output: lbm3d_vti.rs).
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm3d::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm3d::reference::{Poiseuille3, ShearWave3, TaylorGreen3, wavy_state};
use flowtank_fsi::lbm3d::{
    AxisBoundary, Lbm3, Lbm3Error, Operator3, Streaming, Wall, Walls3, lattice_bytes,
};
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// decay rates

/// Projection of the lattice velocity on the initial velocity field `shape`:
/// `sum u . shape / sum shape . shape` (the amplitude of that mode; the non-linear terms feed
/// only modes orthogonal to it at leading order).
fn amplitude(lbm: &Lbm3<f64>, shape: impl Fn([usize; 3]) -> [f64; 3]) -> f64 {
    let f = lbm.macroscopic();
    let [nx, ny, _] = lbm.dims();
    let (mut num, mut den) = (0.0, 0.0);
    for c in 0..lbm.cells() {
        let r = [c % nx, (c / nx) % ny, c / (nx * ny)];
        let s = shape(r);
        let u = f.velocity(c);
        for a in 0..3 {
            num += u[a] * s[a];
            den += s[a] * s[a];
        }
    }
    num / den
}

/// Relative error of the measured Taylor-Green decay rate against `3 nu k^2` on a periodic
/// `n`³ lattice, measured over the time `3 nu k^2 t = 1` (diffusive scaling: tau fixed, so
/// `t ~ n^2`; `u0 = 1e-4` keeps the flow linear: `u0 / (3 nu k) < 1e-3` at n = 32).
fn taylor_green_rate_error(n: usize, operator: Operator3) -> f64 {
    let tg = TaylorGreen3 { n, u0: 1e-4 };
    let nu = operator.viscosity();
    let mut lbm = Lbm3::<f64>::new(n, n, n, operator, Walls3::PERIODIC, [0.0; 3]).unwrap();
    lbm.init_populations(|r| tg.populations(r, operator.tau()));
    let a0 = amplitude(&lbm, |r| tg.velocity(r));
    let steps = (1.0 / tg.decay_rate(nu)).round() as u64;
    lbm.run(steps);
    let a1 = amplitude(&lbm, |r| tg.velocity(r));
    let rate = -(a1 / a0).ln() / steps as f64;
    (rate / tg.decay_rate(nu) - 1.0).abs()
}

#[test]
fn taylor_green_decay_rate_converges_to_3_nu_k2_at_second_order() {
    // the scheme is second order in space and (diffusive scaling) time: the decay-rate error
    // must fall by 4x from n = 16 to n = 32 (observed order within 0.2 of 2); the bound on the
    // n = 32 error is the measured study's worst (6.2e-3, BGK) with a margin of 1.6x
    let mut failures = Vec::new();
    for operator in [
        Operator3::Bgk { tau: 0.8 },
        Operator3::trt(0.8),
        Operator3::RegularizedBgk { tau: 0.8 },
    ] {
        let e16 = taylor_green_rate_error(16, operator);
        let e32 = taylor_green_rate_error(32, operator);
        let order = (e16 / e32).log2();
        eprintln!(
            "Taylor-Green 3D {}: rate error n=16 {e16:.3e}, n=32 {e32:.3e}, order {order:.3}",
            operator.name()
        );
        if !(1.8..=2.2).contains(&order) || e32 >= 1e-2 {
            failures.push((operator, e16, e32, order));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Relative error of the shear-wave decay rate against `nu k^2`, measured over `nu k^2 t = 1`.
fn shear_wave_rate_error(wave: ShearWave3, operator: Operator3) -> f64 {
    let n = wave.n;
    let nu = operator.viscosity();
    let mut lbm = Lbm3::<f64>::new(n, n, n, operator, Walls3::PERIODIC, [0.0; 3]).unwrap();
    lbm.init_populations(|r| wave.populations(r, operator.tau()));
    let a0 = amplitude(&lbm, |r| wave.velocity(r));
    let steps = (1.0 / wave.decay_rate(nu)).round() as u64;
    lbm.run(steps);
    let a1 = amplitude(&lbm, |r| wave.velocity(r));
    let rate = -(a1 / a0).ln() / steps as f64;
    (rate / wave.decay_rate(nu) - 1.0).abs()
}

#[test]
fn shear_wave_decays_at_nu_k2_in_every_orientation_at_second_order() {
    // D3Q19 is cubic-symmetric: the six (flow, across) orientations must decay alike (to
    // round-off), and the rate error must converge at second order (two resolutions)
    let operator = Operator3::Bgk { tau: 0.9 };
    let mut at16 = Vec::new();
    for flow in 0..3 {
        for across in 0..3 {
            if flow == across {
                continue;
            }
            let wave = ShearWave3 {
                n: 16,
                u0: 0.01,
                flow,
                across,
            };
            at16.push(shear_wave_rate_error(wave, operator));
        }
    }
    let spread = at16.iter().fold(0.0_f64, |m, e| m.max((e - at16[0]).abs()));
    eprintln!("shear wave 3D bgk n = 16: spread over the six orientations {spread:.3e}");
    assert!(
        spread < 1e-10,
        "orientations differ by {spread:e}: {at16:?}"
    );
    let wave32 = ShearWave3 {
        n: 32,
        u0: 0.01,
        flow: 2,
        across: 0,
    };
    let e32 = shear_wave_rate_error(wave32, operator);
    let order = (at16[0] / e32).log2();
    eprintln!(
        "shear wave 3D bgk: rate error n=16 {:.3e}, n=32 {e32:.3e}, order {order:.3}",
        at16[0]
    );
    assert!((1.8..=2.2).contains(&order), "order {order}");
}

// ---------------------------------------------------------------------------------------------
// Poiseuille along each axis

/// Body-force-driven Poiseuille flow between no-slip walls normal to `wall_axis`, flowing
/// along `flow_axis` (the third axis periodic), against the parabola with the slip of the
/// operator's magic parameter ([`Poiseuille3`]). Returns the largest velocity error relative
/// to the peak, every component and cell counted.
fn poiseuille_error(
    operator: Operator3,
    flow_axis: usize,
    wall_axis: usize,
    with_slip: bool,
) -> f64 {
    let width = 12;
    let g = 1e-6;
    let mut dims = [4; 3];
    dims[wall_axis] = width;
    let mut axes = [AxisBoundary::Periodic; 3];
    axes[wall_axis] = AxisBoundary::NO_SLIP;
    let walls = Walls3 {
        x: axes[0],
        y: axes[1],
        z: axes[2],
    };
    let mut force = [0.0; 3];
    force[flow_axis] = g;
    let reference = Poiseuille3 {
        width,
        force: g,
        nu: operator.viscosity(),
    };
    let mut lbm = Lbm3::<f64>::new(dims[0], dims[1], dims[2], operator, walls, force).unwrap();
    // the slowest transient has decayed by e^-30 = 1e-13 of the peak
    lbm.run(reference.settling_steps(30.0));
    let f = lbm.macroscopic();
    let magic = if with_slip {
        operator.magic()
    } else {
        3.0 / 16.0
    };
    let mut worst = 0.0_f64;
    for c in 0..lbm.cells() {
        let r = [
            c % dims[0],
            (c / dims[0]) % dims[1],
            c / (dims[0] * dims[1]),
        ];
        let u = f.velocity(c);
        for (a, ua) in u.iter().enumerate() {
            let exact = if a == flow_axis {
                reference.velocity(r[wall_axis], magic)
            } else {
                0.0
            };
            worst = worst.max((ua - exact).abs() / reference.peak());
        }
        assert!((f.rho[c] - 1.0).abs() < 1e-12, "density uniform");
    }
    worst
}

/// (flow, wall-normal) axis pairs that put a wall pair on each of x, y and z.
const CHANNELS: [(usize, usize); 3] = [(0, 1), (1, 2), (2, 0)];

#[test]
fn poiseuille_trt_magic_3_16_is_exact_between_walls_on_every_axis() {
    // Lambda = 3/16 makes the half-way wall exact for the parabola (Ginzburg & d'Humières
    // 2003): what remains is round-off accumulated over ~10^4 steps on a velocity of ~1e-4
    // carried by populations of ~1/18 (measured 1.5e-12 to 1e-11 of the peak)
    for (flow, wall) in CHANNELS {
        for tau in [0.7, 1.2] {
            let e = poiseuille_error(Operator3::trt(tau), flow, wall, true);
            eprintln!("Poiseuille TRT 3/16 tau = {tau}, flow {flow} walls {wall}: {e:.3e}");
            assert!(e < 1e-9, "tau = {tau}, flow {flow}, walls {wall}: {e:e}");
        }
    }
    assert_eq!(Operator3::trt(1.0).magic(), MAGIC_EXACT_WALL);
}

#[test]
fn poiseuille_bgk_matches_parabola_with_known_tau_slip_on_every_axis() {
    // BGK: Lambda = (tau - 1/2)^2, slip g (16 Lambda - 3) / (24 nu); exact with it, up to
    // round-off (measured 1e-11 to 3.5e-11 of the peak)
    for (flow, wall) in CHANNELS {
        for tau in [0.8, 1.4] {
            let op = Operator3::Bgk { tau };
            let e = poiseuille_error(op, flow, wall, true);
            eprintln!("Poiseuille BGK tau = {tau}, flow {flow} walls {wall}: {e:.3e}");
            assert!(e < 1e-9, "tau = {tau}, flow {flow}, walls {wall}: {e:e}");
        }
    }
    // the slip is real: without it the reference misses by far more than round-off
    let miss = poiseuille_error(Operator3::Bgk { tau: 1.4 }, 0, 1, false);
    eprintln!("Poiseuille BGK tau = 1.4 against the slip-free parabola: {miss:.3e}");
    assert!(miss > 1e-3, "{miss:e}");
}

#[test]
fn poiseuille_regularised_has_the_slip_of_lambda_tau_minus_half_over_two() {
    // the recursive third-order moment of a parallel shear flow is reset to equilibrium every
    // step (odd rate 1): Lambda = (tau - 1/2)/2, as for the 2D operator
    for (flow, wall) in CHANNELS {
        let op = Operator3::RegularizedBgk { tau: 0.9 };
        let e = poiseuille_error(op, flow, wall, true);
        eprintln!("Poiseuille regularised tau = 0.9, flow {flow} walls {wall}: {e:.3e}");
        assert!(e < 1e-9, "flow {flow}, walls {wall}: {e:e}");
    }
}

// ---------------------------------------------------------------------------------------------
// conservation, symmetry, determinism

fn wavy_start(lbm: &mut Lbm3<f64>) {
    // cells next to no-slip walls move too: the pull-map initialisation handles walls
    lbm.init_equilibrium(wavy_state(lbm.dims()));
}

fn mixed_walls() -> Walls3 {
    Walls3 {
        x: AxisBoundary::NO_SLIP,
        y: AxisBoundary::Walls {
            low: Wall::NoSlip,
            high: Wall::FreeSlip,
        },
        z: AxisBoundary::FREE_SLIP,
    }
}

#[test]
fn mass_is_conserved_to_round_off_with_periodic_and_wall_boundaries() {
    // every population is pulled exactly once (a bijection, unit-tested in boundaries.rs) and
    // every collision conserves mass: the drift is f64 round-off, 1e-16 per operation
    let box_walls = Walls3 {
        x: AxisBoundary::NO_SLIP,
        y: AxisBoundary::NO_SLIP,
        z: AxisBoundary::NO_SLIP,
    };
    let cases = [
        (Operator3::Bgk { tau: 0.6 }, Walls3::PERIODIC, [0.0; 3]),
        (Operator3::trt(0.55), Walls3::PERIODIC, [1e-5, -2e-5, 3e-6]),
        (Operator3::Bgk { tau: 0.9 }, box_walls, [1e-5, 0.0, 0.0]),
        (
            Operator3::RegularizedBgk { tau: 0.52 },
            mixed_walls(),
            [0.0, 2e-5, -1e-5],
        ),
        (
            Operator3::Trt {
                tau: 0.7,
                magic: 0.25,
            },
            Walls3 {
                x: AxisBoundary::Periodic,
                y: AxisBoundary::FREE_SLIP,
                z: AxisBoundary::NO_SLIP,
            },
            [0.0; 3],
        ),
    ];
    for (op, walls, force) in cases {
        let mut lbm = Lbm3::<f64>::new(13, 10, 11, op, walls, force).unwrap();
        wavy_start(&mut lbm);
        let m0 = lbm.total_mass();
        lbm.run(200);
        let rel = (lbm.total_mass() - m0).abs() / m0;
        eprintln!(
            "mass {} {walls:?}: relative drift {rel:.3e} after 200 steps",
            op.name()
        );
        assert!(rel < 1e-13, "{op:?} {walls:?}: drift {rel:e}");
        assert!(lbm.is_finite());
    }
}

#[test]
fn free_slip_walls_keep_a_parallel_uniform_flow_uniform() {
    // the mirror of an equilibrium with no wall-normal velocity is the same equilibrium: the
    // flow must stay uniform to round-off, with no boundary layer
    let cases = [
        (
            Walls3 {
                x: AxisBoundary::Periodic,
                y: AxisBoundary::FREE_SLIP,
                z: AxisBoundary::FREE_SLIP,
            },
            [0.05, 0.0, 0.0],
        ),
        (
            Walls3 {
                x: AxisBoundary::Periodic,
                y: AxisBoundary::Periodic,
                z: AxisBoundary::FREE_SLIP,
            },
            [0.03, -0.02, 0.0],
        ),
        (
            Walls3 {
                x: AxisBoundary::FREE_SLIP,
                y: AxisBoundary::FREE_SLIP,
                z: AxisBoundary::Periodic,
            },
            [0.0, 0.0, 0.04],
        ),
    ];
    for operator in [
        Operator3::Bgk { tau: 0.6 },
        Operator3::trt(0.8),
        Operator3::RegularizedBgk { tau: 0.55 },
    ] {
        for (walls, u0) in cases {
            let mut lbm = Lbm3::<f64>::new(6, 7, 8, operator, walls, [0.0; 3]).unwrap();
            lbm.init_equilibrium(|_| (1.0, u0));
            lbm.run(100);
            let f = lbm.macroscopic();
            let mut worst = 0.0_f64;
            for c in 0..lbm.cells() {
                worst = worst.max((f.rho[c] - 1.0).abs());
                for (a, ua) in f.velocity(c).iter().enumerate() {
                    worst = worst.max((ua - u0[a]).abs());
                }
            }
            eprintln!(
                "free slip {} {walls:?}: deviation {worst:.3e}",
                operator.name()
            );
            assert!(worst < 1e-13, "{operator:?} {walls:?}: deviation {worst:e}");
        }
    }
}

#[test]
fn results_are_bit_identical_for_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let op = Operator3::RegularizedBgk { tau: 0.7 };
            let mut lbm =
                Lbm3::<f64>::new(17, 9, 12, op, mixed_walls(), [1e-5, 0.0, 2e-5]).unwrap();
            wavy_start(&mut lbm);
            lbm.run(30);
            let bits: Vec<u64> = lbm
                .populations()
                .planes()
                .iter()
                .flat_map(|p| p.iter().map(|v| v.to_bits()))
                .collect();
            (lbm.total_mass().to_bits(), bits, lbm.macroscopic())
        })
    };
    let (m1, p1, f1) = run(1);
    let (m2, p2, f2) = run(2);
    assert_eq!(m1, m2);
    assert!(p1 == p2, "populations differ");
    assert_eq!(f1, f2);
}

#[test]
fn f32_agrees_with_f64_to_f32_precision_on_a_decaying_wave() {
    // f32 populations (~w_i) carry the velocity in deviations of ~3 w_i u: each step rounds
    // them by ~6e-8 relative; over 200 steps the velocity may drift by a few 1e-7 (measured
    // 3e-7); the bound 2e-6 is 1e-4 of the amplitude and far below any modelling error
    let op = Operator3::Bgk { tau: 0.8 };
    let wave = ShearWave3 {
        n: 16,
        u0: 0.02,
        flow: 0,
        across: 2,
    };
    let mut a = Lbm3::<f64>::new(16, 16, 16, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    let mut b = Lbm3::<f32>::new(16, 16, 16, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    a.init_populations(|r| wave.populations(r, op.tau()));
    b.init_populations(|r| wave.populations(r, op.tau()));
    a.run(65);
    b.run(65);
    let (fa, fb) = (a.macroscopic(), b.macroscopic());
    let worst = (0..a.cells())
        .flat_map(|c| {
            let (ua, ub) = (fa.velocity(c), fb.velocity(c));
            (0..3).map(move |k| (ua[k] - ub[k]).abs())
        })
        .fold(0.0, f64::max);
    eprintln!("f32 vs f64 after 65 steps: max velocity difference {worst:.3e}");
    assert!(worst < 2e-6, "f32 vs f64: {worst:e}");
    // and the wave did decay (the comparison is not between two fields at rest)
    let amp = fa.ux.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(amp > 0.2 * wave.u0 && amp < 0.6 * wave.u0, "{amp}");
}

#[test]
fn macroscopic_returns_the_initial_fields_exactly() {
    // the initialisation inverts the pull map (walls included) and shifts the equilibrium by
    // the Guo half-force: time 0 reads back what was set, to round-off
    let force = [1e-4, -2e-4, 5e-5];
    let mut lbm = Lbm3::<f64>::new(7, 5, 6, Operator3::trt(0.8), mixed_walls(), force).unwrap();
    let init = |[x, y, z]: [usize; 3]| {
        let s = (x + 2 * y + 3 * z) as f64;
        (
            1.0 + 1e-3 * s.sin(),
            [0.01 * s.cos(), -0.02 * s.sin(), 0.005],
        )
    };
    lbm.init_equilibrium(init);
    let f = lbm.macroscopic();
    for c in 0..lbm.cells() {
        let (rho, u) = init([c % 7, (c / 7) % 5, c / 35]);
        assert!((f.rho[c] - rho).abs() < 1e-15);
        for (got, set) in f.velocity(c).iter().zip(u) {
            assert!((got - set).abs() < 1e-15);
        }
    }
}

#[test]
fn quasi_two_dimensional_flow_reproduces_the_d2q9_lattice() {
    // a D3Q19 flow uniform along y with no y velocity is a D2Q9 flow: summing D3Q19 over c_y
    // gives D2Q9's velocities and weights, and BGK/TRT act on the sums. So the 3D lattice
    // (x, y, z) must reproduce the independent 2D solver (x, y2 = z) cell for cell, walls,
    // force and all, up to round-off (measured 1.3e-15 to 2.2e-15: the density's last bits)
    use flowtank_fsi::lbm::{Boundaries, Lbm, Operator};
    let (nx, nz) = (12, 10);
    // at rest next to the walls (rows 0 and nz - 1), where the 2D initialisation wraps
    let init = |x: usize, z: usize| {
        let (xs, zs) = (x as f64 / nx as f64, z as f64 / (nz - 1) as f64);
        let bump = (PI * zs).sin();
        (
            1.0 + 0.01 * bump * (2.0 * PI * xs).cos(),
            0.04 * bump * (2.0 * PI * xs).sin(),
            0.02 * bump * bump * (4.0 * PI * xs).cos(),
        )
    };
    let force = [2e-5, -1e-5];
    for (op2, op3) in [
        (Operator::Bgk { tau: 0.7 }, Operator3::Bgk { tau: 0.7 }),
        (
            Operator::Trt {
                tau: 0.6,
                magic: 0.25,
            },
            Operator3::Trt {
                tau: 0.6,
                magic: 0.25,
            },
        ),
    ] {
        for (walls2, wall3) in [
            (Boundaries::ChannelWalls, AxisBoundary::NO_SLIP),
            (Boundaries::FreeSlipWalls, AxisBoundary::FREE_SLIP),
        ] {
            let mut two = Lbm::<f64>::new(nx, nz, op2, walls2, [0.0; 2]).unwrap();
            two.init_equilibrium(init);
            two.set_force(force).unwrap();
            let walls = Walls3 {
                x: AxisBoundary::Periodic,
                y: AxisBoundary::Periodic,
                z: wall3,
            };
            let mut three = Lbm3::<f64>::new(nx, 3, nz, op3, walls, [0.0; 3]).unwrap();
            three.init_equilibrium(|[x, _, z]| {
                let (rho, ux, uz) = init(x, z);
                (rho, [ux, 0.0, uz])
            });
            three.set_force([force[0], 0.0, force[1]]).unwrap();
            two.run(150);
            three.run(150);
            let (f2, f3) = (two.macroscopic(), three.macroscopic());
            let mut worst = 0.0_f64;
            for z in 0..nz {
                for x in 0..nx {
                    let c2 = z * nx + x;
                    for y in 0..3 {
                        let c3 = f3.index(x, y, z);
                        worst = worst
                            .max((f3.rho[c3] - f2.rho[c2]).abs())
                            .max((f3.ux[c3] - f2.ux[c2]).abs())
                            .max(f3.uy[c3].abs())
                            .max((f3.uz[c3] - f2.uy[c2]).abs());
                    }
                }
            }
            eprintln!(
                "quasi-2D {} {walls2:?}: max difference to D2Q9 {worst:.3e}",
                op3.name()
            );
            assert!(worst < 1e-13, "{op3:?} {walls2:?}: {worst:e}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// refusals and footprint

#[test]
fn operator_validation_refuses_tau_at_or_below_one_half_and_a_non_finite_force_by_name() {
    let walls = Walls3::PERIODIC;
    for op in [
        Operator3::Bgk { tau: 0.5 },
        Operator3::Bgk { tau: 0.4 },
        Operator3::trt(0.5),
        Operator3::RegularizedBgk { tau: 0.5 },
        Operator3::Bgk { tau: f64::INFINITY },
    ] {
        let e = Lbm3::<f32>::new(4, 4, 4, op, walls, [0.0; 3]).unwrap_err();
        assert!(matches!(e, Lbm3Error::Tau { .. }), "{op:?}: {e}");
        assert!(e.to_string().contains("tau"), "{e}");
    }
    let e =
        Lbm3::<f32>::new(4, 4, 4, Operator3::trt(0.8), walls, [0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(e.to_string().contains("force_y"), "{e}");
    let e = Lbm3::<f32>::new(4, 2, 4, Operator3::trt(0.8), walls, [0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("`ny` = 2"), "{e}");
    let mut lbm = Lbm3::<f32>::new(4, 4, 4, Operator3::trt(0.8), walls, [0.0; 3]).unwrap();
    assert!(lbm.set_force([f64::NEG_INFINITY, 0.0, 0.0]).is_err());
    assert_eq!(lbm.force(), [0.0; 3]);
}

#[test]
fn oversized_lattice_is_refused_with_its_bytes_never_an_allocation_abort() {
    let op = Operator3::Bgk { tau: 0.8 };
    let walls = Walls3::PERIODIC;
    // above the caller's limit: 2048^3 f32 needs 2 * 19 * (2^33 + 48) * 4 bytes
    let bytes = lattice_bytes::<f32>(2048, 2048, 2048, Streaming::TwoLattices).unwrap();
    assert_eq!(bytes, 2 * 19 * ((1u128 << 33) + 48) * 4);
    let e =
        Lbm3::<f32>::with_memory_limit(2048, 2048, 2048, op, walls, [0.0; 3], 1 << 30).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Lbm3Error::TooLarge { .. }), "{msg}");
    assert!(
        msg.contains(&bytes.to_string()) && msg.contains("2048 x 2048 x 2048"),
        "{msg}"
    );
    // the default limit (16 GiB) refuses the same lattice
    assert!(matches!(
        Lbm3::<f32>::new(2048, 2048, 2048, op, walls, [0.0; 3]),
        Err(Lbm3Error::TooLarge { .. })
    ));
    // nx * ny * nz * 19 overflowing usize
    let e = Lbm3::<f64>::new(1 << 22, 1 << 21, 1 << 21, op, walls, [0.0; 3]).unwrap_err();
    assert!(matches!(e, Lbm3Error::SizeOverflow { .. }), "{e}");
    // within the (lifted) limit but beyond any address space (1.4 EB): the allocator's
    // refusal comes back as an error
    let e =
        Lbm3::<f32>::with_memory_limit(1 << 18, 1 << 18, 1 << 18, op, walls, [0.0; 3], u64::MAX)
            .unwrap_err();
    assert!(matches!(e, Lbm3Error::Allocation { .. }), "{e}");
    assert!(e.to_string().contains("bytes"), "{e}");
}

#[test]
fn bytes_per_cell_is_two_lattices_of_nineteen_populations_plus_pads() {
    for (lbm_bytes, size) in [
        (
            Lbm3::<f32>::new(16, 16, 16, Operator3::trt(0.8), Walls3::PERIODIC, [0.0; 3])
                .unwrap()
                .bytes_per_cell(),
            4.0,
        ),
        (
            Lbm3::<f64>::new(16, 16, 16, Operator3::trt(0.8), Walls3::PERIODIC, [0.0; 3])
                .unwrap()
                .bytes_per_cell(),
            8.0,
        ),
    ] {
        let nominal = 2.0 * 19.0 * size;
        // the pads: 2 lattices x 19 planes x 192 bytes over 4096 cells
        let pads = 2.0 * 19.0 * 192.0 / 4096.0;
        eprintln!("bytes per cell ({size}-byte reals): {lbm_bytes}");
        assert!((lbm_bytes - nominal - pads).abs() < 1e-9, "{lbm_bytes}");
    }
}

#[test]
fn bench_counts_two_lattices_of_nineteen_populations_and_refuses_bad_settings_first() {
    use flowtank_fsi::lbm::storage::Precision;
    use flowtank_fsi::lbm3d::bench::bench_lbm3;
    let limit = 1 << 30;
    let b = bench_lbm3(
        [12, 10, 8],
        1,
        Operator3::trt(0.6),
        Precision::F32,
        Streaming::TwoLattices,
        3,
        limit,
    )
    .unwrap();
    // the 2D bench's convention: 19 reads + 19 writes of 4 bytes, judged against the STREAM
    // copy (which likewise leaves the write-allocate uncounted)
    assert_eq!(b.bytes_per_update, 2 * 19 * 4);
    assert_eq!([b.nx, b.ny, b.nz, b.threads], [12, 10, 8, 1]);
    assert!(b.mlups > 0.0 && b.copy_gb_s > 0.0, "{b:?}");
    let cells = (12 * 10 * 8) as f64;
    assert!((b.mlups - cells * 3.0 / b.seconds / 1e6).abs() <= 1e-9 * b.mlups);
    assert!((b.effective_gb_s - b.mlups * 152.0 / 1e3).abs() <= 1e-12 * b.effective_gb_s);
    assert!((b.roofline_fraction - b.effective_gb_s / b.copy_gb_s).abs() < 1e-12);
    assert!(b.mlups_best_step >= b.mlups_median_step);
    assert!(
        b.bytes_per_cell > 152.0 && b.bytes_per_cell < 160.0,
        "{b:?}"
    );
    // in place: the same bytes per update, one lattice
    let one = bench_lbm3(
        [12, 10, 8],
        1,
        Operator3::trt(0.6),
        Precision::F32,
        Streaming::InPlace,
        2,
        limit,
    )
    .unwrap();
    assert_eq!(one.bytes_per_update, 2 * 19 * 4);
    assert!(
        (one.bytes_per_cell - b.bytes_per_cell / 2.0).abs() < 1e-9,
        "{one:?}"
    );
    // refused before anything runs: zero steps or threads, f16, a bad tau, too little memory,
    // too few cells
    let bgk = Operator3::Bgk { tau: 0.6 };
    const TWO: Streaming = Streaming::TwoLattices;
    let refusals = [
        bench_lbm3([8; 3], 1, bgk, Precision::F32, TWO, 0, limit),
        bench_lbm3([8; 3], 0, bgk, Precision::F32, TWO, 1, limit),
        bench_lbm3([8; 3], 1, bgk, Precision::F16, TWO, 1, limit),
        bench_lbm3(
            [8; 3],
            1,
            Operator3::Bgk { tau: 0.5 },
            Precision::F32,
            TWO,
            1,
            limit,
        ),
        bench_lbm3([128; 3], 1, bgk, Precision::F32, TWO, 1, 1 << 20),
        bench_lbm3([2, 8, 8], 1, bgk, Precision::F32, TWO, 1, limit),
    ];
    let names: Vec<String> = refusals
        .into_iter()
        .map(|r| r.unwrap_err().to_string())
        .collect();
    for (msg, word) in names
        .iter()
        .zip(["steps", "threads", "precision", "tau", "bytes", "nx"])
    {
        assert!(msg.contains(word), "`{word}` not in: {msg}");
    }
}
