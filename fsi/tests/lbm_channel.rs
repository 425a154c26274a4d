//! The channel around the bulk sweep: free-slip walls, interpolated bounce-back on off-grid
//! obstacle walls with momentum-exchange forces, the velocity inlet against the pressure
//! outlet — each against an analytic solution or an exact balance.

#![allow(clippy::unwrap_used)]

use flowtank_fsi::lbm::boundaries::Boundaries;
use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::{Channel, Inlet, Lbm, Operator, Outlet, Profile, Shape};

/// Runs `work` on a one-thread pool: these lattices are a few hundred cells, less work per step
/// than a fork-join of the row-parallel kernel costs.
fn one_thread<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(work)
}

fn total_momentum_x(l: &Lbm<f64>) -> f64 {
    let f = l.macroscopic();
    f.rho.iter().zip(&f.ux).map(|(r, u)| r * u).sum()
}

#[test]
fn free_slip_walls_exert_no_friction() {
    // a uniform body force accelerates the whole fluid freely: momentum grows by F per cell and
    // step, exactly, and the profile stays flat; no-slip walls brake it
    let g = 1e-6;
    let op = Operator::Trt {
        tau: 0.8,
        magic: 0.25,
    };
    let mut free = Lbm::<f64>::new(16, 24, op, Boundaries::FreeSlipWalls, [g, 0.0]).unwrap();
    let mut walls = Lbm::<f64>::new(16, 24, op, Boundaries::ChannelWalls, [g, 0.0]).unwrap();
    let steps = 2000;
    free.run(steps);
    walls.run(steps);
    let cells = (16 * 24) as f64;
    // the Guo velocity includes half a step's force: momentum after n steps is g (n + 1/2)
    let expected = g * cells * (steps as f64 + 0.5);
    let p = total_momentum_x(&free);
    assert!(
        (p / expected - 1.0).abs() < 1e-9,
        "free-slip momentum {p} vs {expected}"
    );
    let f = free.macroscopic();
    let (lo, hi) =
        f.ux.iter()
            .fold((f64::MAX, f64::MIN), |a, &u| (a.0.min(u), a.1.max(u)));
    assert!(
        hi - lo < 1e-12 * hi.abs().max(1e-30) + 1e-15,
        "profile not flat: {lo} .. {hi}"
    );
    assert!(
        total_momentum_x(&walls) < 0.9 * expected,
        "no-slip walls must brake the flow"
    );
}

/// Poiseuille flow between two plate obstacles whose faces sit `q0` below the first and `q1`
/// above the last of `fluid_rows` fluid rows, driven by a body force: returns (max error
/// relative to the centreline speed, F_obstacles / (g x fluid cells): the force balance).
fn plate_channel(q0: f64, q1: f64, fluid_rows: usize, tau: f64, rule: WallRule) -> (f64, f64) {
    // the first fluid centre (5.5) is q0 above the lower wall, the last q1 below the upper
    let y0 = 5.5 - q0;
    let y1 = 5.5 + (fluid_rows - 1) as f64 + q1;
    let (nx, ny) = (8, fluid_rows + 10);
    let g = 1e-6;
    let plate = |yc: f64, t: f64| Shape::Plate {
        center: [nx as f64 / 2.0, yc],
        length: 1e3,
        thickness: t,
        angle_rad: 0.0,
    };
    // plates longer than the periodic box: walls along the whole channel
    // each plate reaches past the periodic edge, so there is no fluid outside the channel
    let t = 6.0;
    let obstacles = vec![plate(y0 - t / 2.0, t), plate(y1 + t / 2.0, t)];
    let channel = Channel {
        walls: Boundaries::Periodic,
        inlet: None,
        outlet: Outlet::Pressure,
        obstacles,
        sponge: None,
        wall_rule: rule,
    };
    let op = Operator::Trt {
        tau,
        magic: 3.0 / 16.0,
    };

    let mut l = Lbm::<f64>::channel(nx, ny, op, channel, [g, 0.0]).unwrap();
    let nu = op.viscosity();
    let h = y1 - y0;
    let t_diff = h * h / nu;
    l.run((12.0 * t_diff) as u64);
    let f = l.macroscopic();
    let d = l.domain().unwrap();
    let u_c = g * h * h / (8.0 * nu);
    let (mut err, mut fluid) = (0.0_f64, 0.0);
    for y in 0..ny {
        for x in 0..nx {
            if d.is_solid(x, y) {
                continue;
            }
            fluid += 1.0;
            assert!(
                (y0..y1).contains(&(y as f64 + 0.5)),
                "fluid outside the channel"
            );
            let yy = y as f64 + 0.5;
            let exact = g / (2.0 * nu) * (yy - y0) * (y1 - yy);
            err = err.max((f.ux[y * nx + x] - exact).abs() / u_c);
        }
    }
    let fx: f64 = l.obstacle_forces().iter().map(|f| f[0]).sum();
    (err, fx / (g * fluid))
}

#[test]
fn interpolated_bounce_back_converges_on_off_grid_walls_and_forces_balance() {
    // walls off the lattice, at fractions q of a link from the nearest fluid centres (both
    // branches of Bouzidi's rule), channels of 15, 30 and 60 fluid rows with the same q; the
    // links of the edge columns cross the periodic boundary. Measured (tau = 1.1): Bouzidi
    // orders 1.91-2.05 (max error 3e-5..9e-4 of the centreline speed at 60 rows), central
    // linear 1.93-2.05; half-way walls (q = 1/2) are exact.
    for (q0, q1) in [(0.5, 0.5), (0.3, 0.2), (0.8, 0.65), (0.05, 0.95)] {
        for rule in [WallRule::Bouzidi, WallRule::CentralLinear] {
            let e: Vec<(f64, f64)> = [15, 30, 60]
                .iter()
                .map(|&n| one_thread(|| plate_channel(q0, q1, n, 1.1, rule)))
                .collect();
            for (err, balance) in &e {
                // the steady force on the walls balances the body force on the fluid
                assert!(
                    (balance - 1.0).abs() < 1e-6,
                    "{rule:?} q {q0}/{q1}: balance {balance}"
                );
                assert!(err.is_finite());
            }
            if q0 == 0.5 && q1 == 0.5 {
                // half-way walls: TRT with Lambda = 3/16 is exact for Poiseuille
                assert!(
                    e.iter().all(|e| e.0 < 1e-9),
                    "half-way walls not exact: {e:?}"
                );
                continue;
            }
            let order = |a: f64, b: f64| (a / b).log2();
            let (o1, o2) = (order(e[0].0, e[1].0), order(e[1].0, e[2].0));
            assert!(
                (1.8..2.2).contains(&o1) && (1.8..2.2).contains(&o2),
                "{rule:?} q {q0}/{q1}: orders {o1} {o2}, errors {e:?}"
            );
            assert!(
                e[2].0 < 1.5e-3,
                "{rule:?} q {q0}/{q1}: error {} at 60 rows",
                e[2].0
            );
        }
    }
}

#[test]
fn inlet_and_pressure_outlet_give_the_developed_channel_flow() {
    // parabolic inflow into walls: the developed profile and Poiseuille's pressure gradient
    // dp/dx = 12 nu U_mean / H^2 (lattice units, p = rho / 3)
    let (nx, ny) = (240, 24);
    let u_max = 0.05;
    // the incompressible equilibrium: with rho u as momentum, the channel's 5 % density drop
    // from inlet to outlet would speed the flow up by as much
    let op = Operator::IncompressibleTrt {
        tau: 0.8,
        magic: 3.0 / 16.0,
    };
    let channel = Channel {
        walls: Boundaries::ChannelWalls,
        inlet: Some(Inlet {
            profile: Profile::Parabolic {
                max_velocity: u_max,
            },
            ramp_steps: 0,
            turbulence: None,
        }),
        outlet: Outlet::Pressure,
        obstacles: vec![],
        sponge: None,
        wall_rule: WallRule::Bouzidi,
    };
    let mut l = Lbm::<f64>::channel(nx, ny, op, channel, [0.0; 2]).unwrap();
    let h = ny as f64;
    l.init_equilibrium(|_, y| {
        let yy = y as f64 + 0.5;
        (1.0, 4.0 * u_max * yy * (h - yy) / (h * h), 0.0)
    });
    l.run(20_000);
    let f = l.macroscopic();
    let x = nx / 2;
    for y in 0..ny {
        let yy = y as f64 + 0.5;
        let exact = 4.0 * u_max * yy * (h - yy) / (h * h);
        let u = f.ux[y * nx + x];
        assert!((u - exact).abs() < 2e-3 * u_max, "row {y}: {u} vs {exact}");
    }
    let nu = op.viscosity();
    let u_mean = 2.0 / 3.0 * u_max;
    let expected = 12.0 * nu * u_mean / (h * h);
    let p = |x: usize| f.rho[(ny / 2) * nx + x] / 3.0;
    let measured = (p(60) - p(180)) / 120.0;
    assert!(
        (measured / expected - 1.0).abs() < 0.02,
        "dp/dx {measured} vs {expected}"
    );
}

#[test]
fn the_tank_channel_with_local_forces_is_bit_identical_for_any_thread_count() {
    // every part of a coupled step that runs in parallel (the bulk sweep, the cells with a
    // local force, the boundary cells, the absorbing layers) over the tank's kind of channel:
    // turbulent inlet, convective outlet, an obstacle, sponges, and local forces on fluid,
    // boundary and sponge cells
    use flowtank_fsi::lbm::Turbulence;
    use flowtank_fsi::lbm::domain::Sponge;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let channel = Channel {
                walls: Boundaries::FreeSlipWalls,
                inlet: Some(Inlet {
                    profile: Profile::Uniform { velocity: 0.05 },
                    ramp_steps: 50,
                    turbulence: Some(Turbulence {
                        intensity: 0.02,
                        length_scale: 8.0,
                        seed: 7,
                    }),
                }),
                outlet: Outlet::Convective,
                obstacles: vec![Shape::Plate {
                    center: [50.0, 30.0],
                    length: 24.0,
                    thickness: 3.0,
                    angle_rad: 0.2,
                }],
                sponge: Some(Sponge {
                    inlet_cells: 6,
                    outlet_cells: 12,
                    strength: 0.2,
                }),
                wall_rule: WallRule::Bouzidi,
            };
            let op = Operator::SmagorinskyBgk {
                tau: 0.502,
                smagorinsky_constant: 0.1,
            };
            let mut lbm = Lbm::<f32>::channel(160, 60, op, channel, [0.0; 2]).unwrap();
            // a body's spread forces: a column of cells behind the plate, one at the inlet,
            // two in the outlet's sponge and the whole first fluid row
            let mut forces: Vec<((usize, usize), [f64; 2])> = (10..50)
                .map(|y| ((90, y), [1e-5, -2e-6 * y as f64 / 50.0]))
                .collect();
            forces.push(((0, 20), [1e-5, 0.0]));
            forces.extend([((155, 10), [0.0, 1e-5]), ((150, 40), [-1e-5, 0.0])]);
            forces.extend((0..160).map(|x| ((x, 0), [2e-6, 0.0])));
            lbm.set_local_forces(&forces).unwrap();
            lbm.run(300);
            let f = lbm.macroscopic();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (
                bits(&f.rho),
                bits(&f.ux),
                bits(&f.uy),
                lbm.obstacle_forces().to_vec(),
                lbm.domain().unwrap().outlet_memory().to_vec(),
                lbm.total_mass().to_bits(),
            )
        })
    };
    let one = run(1);
    assert_eq!(one, run(2), "1 against 2 threads");
    assert_eq!(one, run(3), "1 against 3 threads");
    // and the run did something: the plate feels the flow
    assert!(one.3[0][0].abs() > 0.0);
}
