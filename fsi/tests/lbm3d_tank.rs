//! The 3D tank (`flowtank_fsi::lbm3d::channel`, `lbm3d::sponge`): the absorbing layers relax
//! exactly `sigma(x) (f_eq - f)` with the 2D tank's rate profile `strength s^2`, leave the
//! inflow's uniform stream untouched, and absorb a pressure pulse that the pressure outlet
//! alone reflects; the channel built from the scenario keys keeps a uniform stream between
//! free-slip walls, floor and surface, puts its planes and volume where they belong, and
//! refuses what the 3D tank does not have by key.
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::Water;
use flowtank_fsi::lbm::Precision;
use flowtank_fsi::lbm::channel_flow::{
    ChannelFlowParams, ObstacleSpec, OperatorChoice, OutletChoice, WallChoice,
};
use flowtank_fsi::lbm::domain::Sponge;
use flowtank_fsi::lbm3d::lattice::equilibrium;
use flowtank_fsi::lbm3d::{
    AxisBoundary, ChannelFlow3, DEFAULT_MEMORY_LIMIT_BYTES, InletProfile3, Lbm3, Lbm3Error, OpenX,
    Operator3, PLANE_FIELDS, Plane3, Walls3,
};

const U: f64 = 0.05;

fn open_box(nx: usize, op: Operator3) -> Lbm3<f64> {
    let walls = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::FREE_SLIP,
        z: AxisBoundary::FREE_SLIP,
    };
    let mut lbm = Lbm3::<f64>::new(nx, 6, 5, op, walls, [0.0; 3]).unwrap();
    lbm.set_open_x(OpenX {
        inlet: InletProfile3::Uniform { u: U },
        ramp_steps: 0,
        outlet: flowtank_fsi::lbm::Outlet::Pressure,
    })
    .unwrap();
    lbm
}

/// A stream at `U` with a density bump around x = `x0` (lattice units).
fn bump(lbm: &mut Lbm3<f64>, x0: f64, amplitude: f64) {
    lbm.init_equilibrium(|[x, _, _]| {
        let d = (x as f64 - x0) / 3.0;
        (1.0 + amplitude * (-d * d).exp(), [U, 0.0, 0.0])
    });
}

#[test]
fn the_layers_relax_each_population_by_strength_s_squared_towards_the_inflow_equilibrium() {
    let sponge = Sponge {
        inlet_cells: 4,
        outlet_cells: 6,
        strength: 0.3,
    };
    let nx = 24;
    let op = Operator3::Bgk { tau: 0.8 };
    let (mut plain, mut layered) = (open_box(nx, op), open_box(nx, op));
    layered.set_sponge(Some(sponge)).unwrap();
    for l in [&mut plain, &mut layered] {
        bump(l, 12.0, 0.02);
        l.run(3);
    }
    // one more step from the same state: the layered lattice's post-collision populations
    // are the plain one's relaxed by sigma(x) towards f_eq(1, (U, 0, 0))
    let mut reference = plain.clone();
    reference.step();
    layered = {
        let mut l = plain.clone();
        l.set_sponge(Some(sponge)).unwrap();
        l.step();
        l
    };
    let feq = equilibrium(1.0, [U, 0.0, 0.0]);
    let sigma = |x: usize| -> f64 {
        let (a, b) = (sponge.inlet_cells, sponge.outlet_cells);
        let s = if x < a {
            1.0 - (x as f64 + 0.5) / a as f64
        } else if x >= nx - b {
            (x as f64 + 0.5 - (nx - b) as f64) / b as f64
        } else {
            return 0.0;
        };
        sponge.strength * s * s
    };
    let (f0, f1) = (reference.populations(), layered.populations());
    let mut worst = 0.0_f64;
    let mut touched = 0;
    for z in 0..5 {
        for y in 0..6 {
            for x in 0..nx {
                let c = f0.index(x, y, z);
                for (i, &e) in feq.iter().enumerate() {
                    let (a, b) = (f0.get(i, c), f1.get(i, c));
                    let expected = a + sigma(x) * (e - a);
                    worst = worst.max((b - expected).abs());
                    if sigma(x) > 0.0 && (b - a).abs() > 0.0 {
                        touched += 1;
                    }
                    if sigma(x) == 0.0 {
                        assert_eq!(a.to_bits(), b.to_bits(), "x = {x} lies outside the layers");
                    }
                }
            }
        }
    }
    assert!(worst < 1e-16, "relaxation off by {worst:e}");
    assert!(touched > 0, "the layers changed nothing");
}

#[test]
fn the_inflow_stream_is_a_fixed_point_of_the_layers() {
    let mut lbm = open_box(20, Operator3::RegularizedBgk { tau: 0.55 });
    lbm.set_sponge(Some(Sponge {
        inlet_cells: 3,
        outlet_cells: 5,
        strength: 0.5,
    }))
    .unwrap();
    lbm.init_equilibrium(|_| (1.0, [U, 0.0, 0.0]));
    lbm.run(200);
    let f = lbm.macroscopic();
    let worst = (0..lbm.cells())
        .map(|c| (f.rho[c] - 1.0).abs().max((f.ux[c] - U).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-13, "{worst:e}");
}

/// The energy of the density fluctuations left after the pulse had time to cross to the
/// outlet and come back.
fn pulse_left(sponge: Option<Sponge>) -> f64 {
    let mut lbm = open_box(80, Operator3::Bgk { tau: 0.52 });
    lbm.set_sponge(sponge).unwrap();
    bump(&mut lbm, 40.0, 1e-3);
    // sound crosses 40 cells in 40 sqrt 3 = 69 steps: out, reflected and back through the
    // middle by 3 x 69
    lbm.run(210);
    let f = lbm.macroscopic();
    f.rho.iter().map(|r| (r - 1.0).powi(2)).sum()
}

#[test]
fn the_layers_absorb_a_pressure_pulse_that_the_open_ends_alone_reflect() {
    let start = {
        let mut lbm = open_box(80, Operator3::Bgk { tau: 0.52 });
        bump(&mut lbm, 40.0, 1e-3);
        let f = lbm.macroscopic();
        f.rho.iter().map(|r| (r - 1.0).powi(2)).sum::<f64>()
    };
    let bare = pulse_left(None);
    let layered = pulse_left(Some(Sponge {
        inlet_cells: 10,
        outlet_cells: 20,
        strength: 0.1,
    }));
    eprintln!("pulse energy: start {start:.3e}, open ends {bare:.3e}, with layers {layered:.3e}");
    // without layers the ends send a large part of it back (the pressure outlet fixes the
    // density: an acoustic reflection coefficient of -1 at normal incidence)
    assert!(bare > 0.1 * start, "{bare:e} of {start:e}");
    assert!(layered < 0.1 * bare, "{layered:e} against {bare:e}");
}

#[test]
fn the_layers_need_open_ends_and_a_strength_in_range() {
    let walls = Walls3::default();
    let mut closed =
        Lbm3::<f64>::new(20, 5, 5, Operator3::Bgk { tau: 0.8 }, walls, [0.0; 3]).unwrap();
    let s = Sponge {
        inlet_cells: 2,
        outlet_cells: 2,
        strength: 0.1,
    };
    let e = closed.set_sponge(Some(s)).unwrap_err();
    assert!(e.to_string().contains("`sponge`"), "{e}");
    let mut open = open_box(20, Operator3::Bgk { tau: 0.8 });
    let e = open
        .set_sponge(Some(Sponge { strength: 1.5, ..s }))
        .unwrap_err();
    assert!(e.to_string().contains("sponge.strength"), "{e}");
    let e = open
        .set_sponge(Some(Sponge {
            inlet_cells: 6,
            outlet_cells: 6,
            strength: 0.1,
        }))
        .unwrap_err();
    assert!(e.to_string().contains("sponge width"), "{e}");
}

/// A small 3D tank: 0.12 x 0.06 x 0.04 m at 5 mm cells, free-slip everywhere.
fn tank() -> ChannelFlowParams {
    ChannelFlowParams {
        length_m: 0.12,
        width_m: 0.06,
        cells_across: 12,
        lattice_velocity: 0.05,
        velocity_scale_m_s: 0.05,
        operator: OperatorChoice::RegularizedBgk,
        precision: Precision::F64,
        walls: WallChoice::FreeSlip,
        floor: WallChoice::FreeSlip,
        surface: WallChoice::FreeSlip,
        outlet: OutletChoice::Pressure,
        duration_s: 0.1,
        sponge_m: [0.01, 0.02],
        sponge_strength: 0.1,
        depth_m: Some(0.04),
        ..ChannelFlowParams::default()
    }
}

#[test]
fn the_tank_without_an_obstacle_between_free_slip_walls_keeps_its_uniform_stream() {
    let mut flow =
        ChannelFlow3::new(&tank(), 0.05, Water::default(), DEFAULT_MEMORY_LIMIT_BYTES).unwrap();
    assert_eq!(flow.dims(), [24, 12, 8]);
    let forces = flow.advance_recording_forces(100);
    assert!(forces.iter().all(|f| *f == [0.0; 3]));
    flow.check_finite().unwrap();
    let v = flow.volume();
    let worst = v.velocity_m_s[0]
        .iter()
        .map(|u| (u - 0.05).abs())
        .chain(v.pressure_pa.iter().map(|p| p.abs() * 1e-3))
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst:e}");
    assert!(v.q_criterion_1_s2.iter().all(|q| q.abs() < 1e-9));
}

#[test]
fn planes_are_the_volume_s_layers_and_rows_with_x_fastest() {
    let mut p = tank();
    p.floor = WallChoice::NoSlip;
    p.obstacle = Some(ObstacleSpec::Sphere {
        center_m: [0.05, 0.03, 0.02],
        diameter_m: 0.015,
    });
    let mut flow =
        ChannelFlow3::new(&p, 0.05, Water::default(), DEFAULT_MEMORY_LIMIT_BYTES).unwrap();
    flow.advance_recording_forces(20);
    let v = flow.volume();
    let [nx, ny, nz] = v.dims;
    assert_eq!(flow.layer_of(0.02), Some(4));
    assert_eq!(flow.row_of(0.03), Some(6));
    assert_eq!(flow.layer_of(0.04), None);
    let xy = v.plane_fields(Plane3::Xy { z: 4 }).unwrap();
    let xz = v.plane_fields(Plane3::Xz { y: 6 }).unwrap();
    assert_eq!(xy.len(), PLANE_FIELDS.len());
    let scalars = [
        &v.velocity_m_s[0],
        &v.velocity_m_s[1],
        &v.velocity_m_s[2],
        &v.pressure_pa,
        &v.vorticity_1_s[0],
        &v.vorticity_1_s[1],
        &v.vorticity_1_s[2],
        &v.q_criterion_1_s2,
    ];
    for (k, field) in scalars.iter().enumerate() {
        assert_eq!(xy[k].len(), nx * ny);
        assert_eq!(xz[k].len(), nx * nz);
        for x in 0..nx {
            for y in 0..ny {
                assert_eq!(xy[k][y * nx + x], field[(4 * ny + y) * nx + x] as f32);
            }
            for z in 0..nz {
                assert_eq!(xz[k][z * nx + x], field[(z * ny + 6) * nx + x] as f32);
            }
        }
    }
    // the sphere's centre cell is solid: zero there
    assert_eq!(xy[0][6 * nx + 9], 0.0);
    assert!(v.plane_fields(Plane3::Xy { z: nz }).is_err());
}

#[test]
fn the_3d_tank_refuses_what_it_does_not_have_by_key() {
    let water = Water::default();
    let refused = |p: ChannelFlowParams, key: &str| {
        let e = ChannelFlow3::new(&p, 0.05, water, DEFAULT_MEMORY_LIMIT_BYTES).unwrap_err();
        assert!(e.to_string().contains(&format!("`{key}`")), "{key}: {e}");
    };
    refused(
        ChannelFlowParams {
            operator: OperatorChoice::SmagorinskyBgk,
            ..tank()
        },
        "operator",
    );
    refused(
        ChannelFlowParams {
            precision: Precision::F16,
            ..tank()
        },
        "precision",
    );
    refused(
        ChannelFlowParams {
            floor: WallChoice::Periodic,
            ..tank()
        },
        "floor",
    );
    refused(
        ChannelFlowParams {
            depth_m: Some(-1.0),
            ..tank()
        },
        "depth_m",
    );
    refused(
        ChannelFlowParams {
            obstacle: Some(ObstacleSpec::Plate {
                center_m: [0.05, 0.03],
                length_m: 0.02,
                thickness_m: 0.005,
                angle_deg: 10.0,
            }),
            ..tank()
        },
        "obstacle.angle_deg",
    );
    refused(
        ChannelFlowParams {
            obstacle: Some(ObstacleSpec::Sphere {
                center_m: [0.05, 0.03, 0.035],
                diameter_m: 0.015,
            }),
            ..tank()
        },
        "obstacle.center_m",
    );
    // memory: the two lattices of 24 x 12 x 8 f64 cells do not fit 100 kB
    let e = ChannelFlow3::new(&tank(), 0.05, water, 100_000).unwrap_err();
    assert!(matches!(e, Lbm3Error::TooLarge { .. }), "{e}");
    // the 2D channel refuses a depth and a sphere by key
    let e = flowtank_fsi::lbm::ChannelFlow::new(&tank(), 0.05, water).unwrap_err();
    assert!(e.to_string().contains("`depth_m`"), "{e}");
}

#[test]
fn the_inflow_turbulence_enters_with_its_requested_intensity_and_the_same_seed_repeats() {
    // a 12-cell box open in x, periodic across, fed with I = 0.1 at L = 4 cells: the cross
    // components' rms in the first layer (half a cell behind the inlet plane, BGK tau 0.52 so
    // that viscosity barely damps the modes on the way) is I U. Its sampling error: 32 x 32
    // cells of plane hold ~16 patches of (2 L)^2, the field passes 0.05 x 1800 = 90 cells
    // (~11 L) of itself, ~180 independent samples per seed: the variance to sqrt(2/180) =
    // 11 %, the rms to ~5 %, the mean over three seeds to ~3 %; the bound is three of those.
    let run = |seed: u64| {
        let walls = Walls3 {
            x: AxisBoundary::Periodic,
            y: AxisBoundary::Periodic,
            z: AxisBoundary::Periodic,
        };
        let mut lbm =
            Lbm3::<f64>::new(12, 32, 32, Operator3::Bgk { tau: 0.52 }, walls, [0.0; 3]).unwrap();
        lbm.set_open_x(OpenX {
            inlet: InletProfile3::Uniform { u: U },
            ramp_steps: 0,
            outlet: flowtank_fsi::lbm::Outlet::Pressure,
        })
        .unwrap();
        lbm.set_inflow_turbulence(Some(flowtank_fsi::lbm::Turbulence {
            intensity: 0.1,
            length_scale: 4.0,
            seed,
        }))
        .unwrap();
        lbm.init_equilibrium(|_| (1.0, [U, 0.0, 0.0]));
        lbm.run(200);
        let (mut sum2, mut n) = (0.0, 0);
        let mut first = Vec::new();
        for k in 0..180 {
            lbm.run(10);
            let f = lbm.macroscopic();
            for z in 0..32 {
                for y in 0..32 {
                    let c = f.index(0, y, z);
                    sum2 += f.uy[c] * f.uy[c] + f.uz[c] * f.uz[c];
                    n += 2;
                    if k == 0 {
                        first.push(f.uy[c]);
                    }
                }
            }
        }
        ((sum2 / f64::from(n)).sqrt(), first)
    };
    let (r5, a) = run(5);
    let (_, b) = run(5);
    let (r6, c) = run(6);
    let (r7, _) = run(7);
    let rms = (r5 + r6 + r7) / 3.0;
    eprintln!(
        "cross-stream rms in the first layer: seeds 5, 6, 7: {r5:.5}, {r6:.5}, {r7:.5}, mean \
         {rms:.5}; requested 0.1 U = {:.5}",
        0.1 * U
    );
    assert!((rms / (0.1 * U) - 1.0).abs() < 0.09, "{rms}");
    assert_eq!(a, b, "the same seed gives the same inflow");
    assert_ne!(a, c, "another seed another");
    // without open ends there is no inlet to feed
    let mut closed = Lbm3::<f64>::new(
        8,
        5,
        5,
        Operator3::Bgk { tau: 0.8 },
        Walls3::default(),
        [0.0; 3],
    )
    .unwrap();
    let e = closed
        .set_inflow_turbulence(Some(flowtank_fsi::lbm::Turbulence {
            intensity: 0.1,
            length_scale: 4.0,
            seed: 0,
        }))
        .unwrap_err();
    assert!(e.to_string().contains("`turbulence`"), "{e}");
}

/// A box open in x (80 x 40 x 4 cells, free-slip across, periodic in z) in a stream at U with
/// the outlet `outlet`, started with a Gaussian vortex (axis along z, peak speed 0.2 U) at
/// x = 50; returns the disturbance energy `sum |u - (U, 0, 0)|^2` at the start, and after
/// `steps` upstream of x = 60 (where only what the outlet sent back can be once the vortex
/// has left).
fn vortex_left(outlet: flowtank_fsi::lbm::Outlet, steps: u64) -> (f64, f64) {
    let walls = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::FREE_SLIP,
        z: AxisBoundary::Periodic,
    };
    let mut lbm = Lbm3::<f64>::new(
        80,
        40,
        4,
        Operator3::RegularizedBgk { tau: 0.52 },
        walls,
        [0.0; 3],
    )
    .unwrap();
    lbm.set_open_x(OpenX {
        inlet: InletProfile3::Uniform { u: U },
        ramp_steps: 0,
        outlet,
    })
    .unwrap();
    let (x0, y0, r) = (50.0, 19.5, 5.0);
    // stream function A exp(-d^2 / 2 r^2): peak speed A / (r sqrt e)
    let a = 0.2 * U * r * 1.0_f64.exp().sqrt();
    lbm.init_equilibrium(|[x, y, _]| {
        let (dx, dy) = (x as f64 - x0, y as f64 - y0);
        let e = a * (-(dx * dx + dy * dy) / (2.0 * r * r)).exp() / (r * r);
        (1.0, [U - dy * e, dx * e, 0.0])
    });
    let energy = |lbm: &Lbm3<f64>, below_x: usize| {
        let f = lbm.macroscopic();
        (0..lbm.cells())
            .filter(|c| c % 80 < below_x)
            .map(|c| (f.ux[c] - U).powi(2) + f.uy[c].powi(2) + f.uz[c].powi(2))
            .sum::<f64>()
    };
    let start = energy(&lbm, 80);
    lbm.run(steps);
    (start, energy(&lbm, 60))
}

#[test]
fn a_vortex_leaves_through_the_convective_outlet_sending_back_far_less_than_the_pressure_outlet() {
    use flowtank_fsi::lbm::Outlet;
    // the vortex's centre reaches the outlet after 600 steps and is 45 cells past its start
    // after 900: what is left upstream then is what the outlet reflected (measured: 1.1e-5
    // with the pressure outlet, 1.6e-7 convective, of a start of 8.5e-2)
    let (start, pressure) = vortex_left(Outlet::Pressure, 900);
    let (_, convective) = vortex_left(Outlet::Convective, 900);
    eprintln!(
        "disturbance energy upstream after 900 steps, of {start:.3e} at the start: pressure \
         outlet {pressure:.3e}, convective {convective:.3e}"
    );
    assert!(pressure < 1e-3 * start, "the vortex left");
    assert!(
        convective < 0.1 * pressure,
        "{convective:e} against {pressure:e}"
    );
}

#[test]
fn a_uniform_stream_is_a_fixed_point_of_the_convective_outlet() {
    let walls = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::FREE_SLIP,
        z: AxisBoundary::FREE_SLIP,
    };
    let mut lbm = Lbm3::<f64>::new(12, 6, 5, Operator3::trt(0.6), walls, [0.0; 3]).unwrap();
    lbm.set_open_x(OpenX {
        inlet: InletProfile3::Uniform { u: U },
        ramp_steps: 0,
        outlet: flowtank_fsi::lbm::Outlet::Convective,
    })
    .unwrap();
    lbm.init_equilibrium(|_| (1.0, [U, 0.0, 0.0]));
    lbm.run(300);
    let f = lbm.macroscopic();
    let worst = (0..lbm.cells())
        .map(|c| {
            (f.rho[c] - 1.0)
                .abs()
                .max((f.ux[c] - U).abs())
                .max(f.uy[c].abs())
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-13, "{worst:e}");
}
