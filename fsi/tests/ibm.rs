//! The immersed-boundary core against independent references: exact arc lengths of
//! resampled curves, direct sums of the regularised delta over the whole grid (minimum-image
//! distances for the periodic direction), conservation laws, the adjoint identity and the
//! closed-form convergence rate of direct forcing on a straight line of markers.
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::ibm::{
    DeltaKernel, Density, ForcingScheme, Grid, GridEdge, IbmError, Markers, Transfer,
    multi_direct_forcing,
};
use flowtank_fsi::lbm::Boundaries;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const KERNELS: [DeltaKernel; 2] = [DeltaKernel::ThreePoint, DeltaKernel::FourPoint];

/// Cell centre of row-major cell `c`.
fn centre(grid: &Grid, c: usize) -> [f64; 2] {
    [(c % grid.nx()) as f64 + 0.5, (c / grid.nx()) as f64 + 0.5]
}

/// The separation `a - b` along a direction: the minimum image when periodic (the reference
/// for the wrap), the plain difference otherwise (or when `wrap` is false: a deliberately wrong
/// periodic treatment).
fn separation(a: f64, b: f64, n: usize, edge: GridEdge, wrap: bool) -> f64 {
    let d = a - b;
    match edge {
        GridEdge::Periodic if wrap => d - (d / n as f64).round() * n as f64,
        _ => d,
    }
}

/// Spreading by the definition: a direct sum over every cell of the grid.
fn spread_reference(
    kernel: DeltaKernel,
    grid: &Grid,
    markers: &Markers,
    force: &[[f64; 2]],
    wrap: bool,
) -> Vec<[f64; 2]> {
    (0..grid.cells())
        .map(|c| {
            let x = centre(grid, c);
            markers
                .positions()
                .iter()
                .zip(force)
                .fold([0.0; 2], |acc, (p, f)| {
                    let w = kernel.delta_2d(
                        separation(x[0], p[0], grid.nx(), grid.x_edge(), wrap),
                        separation(x[1], p[1], grid.ny(), grid.y_edge(), wrap),
                    ) * markers.ds();
                    [acc[0] + w * f[0], acc[1] + w * f[1]]
                })
        })
        .collect()
}

/// A smooth random curve in the box [x0, x1] x [y0, y1] (lattice units).
fn random_curve(rng: &mut ChaCha8Rng, x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<[f64; 2]> {
    (0..12)
        .map(|_| [rng.random_range(x0..x1), rng.random_range(y0..y1)])
        .collect()
}

fn random_forces(rng: &mut ChaCha8Rng, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
        .collect()
}

fn total(field: &[[f64; 2]]) -> [f64; 2] {
    field
        .iter()
        .fold([0.0; 2], |a, f| [a[0] + f[0], a[1] + f[1]])
}

// ---------------------------------------------------------------------------------------------
// markers

#[test]
fn resampled_straight_midline_has_uniform_spacing_and_exact_length() {
    // a 3-4-5 segment: length 5
    let line = [[10.0, 20.0], [13.0, 24.0]];
    let m = Markers::from_polyline(&line, 1.0).unwrap();
    assert_eq!(m.len(), 5);
    assert!((m.length() - 5.0).abs() < 1e-14);
    assert!((m.spacing() - 1.0).abs() < 1e-14);
    for (k, p) in m.positions().iter().enumerate() {
        // midpoint rule: marker k at arc length (k + 1/2) ds along the unit direction (3, 4)/5
        let s = k as f64 + 0.5;
        assert!((p[0] - (10.0 + 0.6 * s)).abs() < 1e-13, "{k}: {p:?}");
        assert!((p[1] - (20.0 + 0.8 * s)).abs() < 1e-13, "{k}: {p:?}");
        assert!((m.arc_length()[k] - s).abs() < 1e-13);
    }
    // 0.8 does not divide 5: round(6.25) = 6 markers at 5/6
    let m = Markers::from_polyline(&line, 0.8).unwrap();
    assert_eq!(m.len(), 6);
    assert!((m.spacing() - 5.0 / 6.0).abs() < 1e-14);
    assert!((m.ds() * m.len() as f64 - 5.0).abs() < 1e-13);
    assert!(m.velocities().iter().all(|v| *v == [0.0, 0.0]));
}

#[test]
fn resampled_bent_midline_keeps_arc_length_spacing_on_its_segments() {
    // an L of legs 3 and 4 (length 7) with a repeated corner point (a zero-length segment)
    let line = [[5.0, 5.0], [8.0, 5.0], [8.0, 5.0], [8.0, 9.0]];
    let m = Markers::from_polyline(&line, 0.5).unwrap();
    assert_eq!(m.len(), 14);
    for (k, (p, s)) in m.positions().iter().zip(m.arc_length()).enumerate() {
        let expected = if *s <= 3.0 {
            [5.0 + s, 5.0]
        } else {
            [8.0, 5.0 + (s - 3.0)]
        };
        assert!(
            (p[0] - expected[0]).abs() < 1e-13 && (p[1] - expected[1]).abs() < 1e-13,
            "{k}: {p:?} vs {expected:?}"
        );
    }
    let m = Markers::from_polyline_count(&line, 3).unwrap();
    assert!((m.spacing() - 7.0 / 3.0).abs() < 1e-14);
    assert_eq!(m.len(), 3);
}

#[test]
fn markers_refuse_bad_midlines_with_the_cause() {
    let err = Markers::from_polyline(&[[0.0, 0.0], [1.0, f64::NAN], [2.0, 0.0]], 1.0).unwrap_err();
    assert!(
        matches!(err, IbmError::NonFinitePoint { index: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("not finite"));
    let err = Markers::from_polyline(&[[f64::INFINITY, 0.0]], 1.0).unwrap_err();
    assert!(matches!(err, IbmError::NonFinitePoint { index: 0, .. }));
    for degenerate in [&[][..], &[[1.0, 2.0]][..], &[[1.0, 2.0], [1.0, 2.0]][..]] {
        let err = Markers::from_polyline(degenerate, 1.0).unwrap_err();
        assert!(matches!(err, IbmError::DegenerateCurve { .. }), "{err}");
        assert!(err.to_string().contains("zero arc length"));
    }
    // coordinates whose lengths overflow f64
    let err = Markers::from_polyline(&[[-f64::MAX, 0.0], [f64::MAX, 0.0]], 1.0).unwrap_err();
    assert!(matches!(err, IbmError::DegenerateCurve { .. }), "{err}");
    let line = [[0.0, 0.0], [10.0, 0.0]];
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = Markers::from_polyline(&line, bad).unwrap_err();
        assert!(matches!(
            err,
            IbmError::InvalidParameter {
                name: "target_spacing",
                ..
            }
        ));
    }
    // a spacing in the wrong units (metres instead of cells, inverted) is refused, not allocated
    let err = Markers::from_polyline(&line, 1e-9).unwrap_err();
    assert!(matches!(err, IbmError::TooManyMarkers { .. }), "{err}");
    assert!(Markers::from_polyline_count(&line, 0).is_err());
    let mut m = Markers::from_polyline(&line, 1.0).unwrap();
    assert!(matches!(
        m.set_velocities(&[[0.0; 2]; 3]),
        Err(IbmError::LengthMismatch {
            expected: 10,
            actual: 3,
            ..
        })
    ));
    assert!(m.set_uniform_velocity([f64::NAN, 0.0]).is_err());
    m.set_uniform_velocity([0.1, -0.2]).unwrap();
    assert!(m.velocities().iter().all(|v| *v == [0.1, -0.2]));
}

// ---------------------------------------------------------------------------------------------
// transfer

#[test]
fn spreading_matches_the_direct_sum_and_a_wrong_wrap_does_not() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let grid = Grid::new(24, 20, GridEdge::Periodic, GridEdge::Closed).unwrap();
    // a curve across the periodic seam x = 0 = 24 (coordinates on both sides of it)
    let markers = Markers::from_polyline(&[[-2.7, 8.0], [0.4, 11.3], [3.1, 9.6]], 0.9).unwrap();
    for kernel in KERNELS {
        let t = Transfer::new(kernel, grid, &markers).unwrap();
        let force = random_forces(&mut rng, markers.len());
        let spread = t.spread(&force).unwrap();
        let reference = spread_reference(kernel, &grid, &markers, &force, true);
        let worst = spread
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
            .fold(0.0, f64::max);
        assert!(worst < 1e-14, "{kernel:?}: {worst}");
        // a reference without the periodic wrap disagrees by O(1): the comparison can fail
        let wrong = spread_reference(kernel, &grid, &markers, &force, false);
        let miss = spread
            .iter()
            .zip(&wrong)
            .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
            .fold(0.0, f64::max);
        assert!(miss > 1e-2, "{kernel:?}: {miss}");
    }
}

#[test]
fn spreading_conserves_total_force_and_torque_in_the_interior() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let grid = Grid::for_boundaries(48, 40, Boundaries::ChannelWalls).unwrap();
    for kernel in KERNELS {
        for _ in 0..5 {
            let curve = random_curve(&mut rng, 4.0, 44.0, 4.0, 36.0);
            let markers = Markers::from_polyline(&curve, 1.0).unwrap();
            let t = Transfer::new(kernel, grid, &markers).unwrap();
            let force = random_forces(&mut rng, markers.len());
            let field = t.spread(&force).unwrap();
            let (ds, n) = (markers.ds(), markers.len() as f64);
            let lagrangian = force
                .iter()
                .fold([0.0; 2], |a, f| [a[0] + f[0] * ds, a[1] + f[1] * ds]);
            let eulerian = total(&field);
            for a in 0..2 {
                assert!(
                    (lagrangian[a] - eulerian[a]).abs() < 1e-12 * n,
                    "{kernel:?}: {lagrangian:?} vs {eulerian:?}"
                );
            }
            // torque about the origin: sum x f_y - y f_x (zero first moment of the kernel)
            let torque_l: f64 = markers
                .positions()
                .iter()
                .zip(&force)
                .map(|(p, f)| (p[0] * f[1] - p[1] * f[0]) * ds)
                .sum();
            let torque_e: f64 = field
                .iter()
                .enumerate()
                .map(|(c, f)| {
                    let x = centre(&grid, c);
                    x[0] * f[1] - x[1] * f[0]
                })
                .sum();
            assert!(
                (torque_l - torque_e).abs() < 1e-11 * n,
                "{kernel:?}: {torque_l} vs {torque_e}"
            );
        }
    }
}

#[test]
fn closed_edges_drop_force_and_a_seam_needs_the_periodic_wrap() {
    // markers within a cell of x = 0: periodic in x conserves, closed in x loses what falls
    // beyond the edge (a deliberately wrong wrap for a periodic box)
    let markers = Markers::from_polyline(&[[0.3, 5.0], [0.6, 15.0]], 1.0).unwrap();
    let force = vec![[1.0, 0.5]; markers.len()];
    let expected = [markers.length(), 0.5 * markers.length()];
    for kernel in KERNELS {
        let periodic = Grid::new(32, 20, GridEdge::Periodic, GridEdge::Closed).unwrap();
        let sum = total(
            &Transfer::new(kernel, periodic, &markers)
                .unwrap()
                .spread(&force)
                .unwrap(),
        );
        assert!((sum[0] - expected[0]).abs() < 1e-12 && (sum[1] - expected[1]).abs() < 1e-12);
        let closed = Grid::new(32, 20, GridEdge::Closed, GridEdge::Closed).unwrap();
        let t = Transfer::new(kernel, closed, &markers).unwrap();
        let sum = total(&t.spread(&force).unwrap());
        assert!(sum[0] < 0.9 * expected[0], "{kernel:?}: {sum:?}");
        // the loss is exactly the weight the closed edge dropped
        let kept: f64 = (0..t.len()).map(|k| t.kept_weight(k)).sum::<f64>() * markers.ds();
        assert!((sum[0] - kept).abs() < 1e-12, "{kernel:?}");
        assert!(t.kept_weight(0) < 1.0);
    }
}

#[test]
fn interpolation_of_a_linear_field_is_exact_in_the_interior() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let grid = Grid::new(40, 30, GridEdge::Periodic, GridEdge::Closed).unwrap();
    let (ux, uy): (Vec<f64>, Vec<f64>) = (0..grid.cells())
        .map(|c| {
            let [x, y] = centre(&grid, c);
            (0.03 + 0.002 * x - 0.001 * y, -0.01 + 0.0005 * x + 0.003 * y)
        })
        .unzip();
    for kernel in KERNELS {
        let curve = random_curve(&mut rng, 5.0, 35.0, 5.0, 25.0);
        let markers = Markers::from_polyline(&curve, 0.7).unwrap();
        let u = Transfer::new(kernel, grid, &markers)
            .unwrap()
            .interpolate(&ux, &uy)
            .unwrap();
        for (p, v) in markers.positions().iter().zip(&u) {
            let exact = [
                0.03 + 0.002 * p[0] - 0.001 * p[1],
                -0.01 + 0.0005 * p[0] + 0.003 * p[1],
            ];
            assert!((v[0] - exact[0]).abs() < 1e-14, "{kernel:?} {p:?}");
            assert!((v[1] - exact[1]).abs() < 1e-14, "{kernel:?} {p:?}");
        }
        // next to a closed wall the dropped cells make it inexact (documented), and a
        // quadratic field is not reproduced even in the interior: the check is not vacuous
        let near_wall = Markers::from_polyline(&[[10.0, 0.4], [20.0, 0.4]], 1.0).unwrap();
        let u = Transfer::new(kernel, grid, &near_wall)
            .unwrap()
            .interpolate(&ux, &uy)
            .unwrap();
        let p = near_wall.positions()[0];
        assert!((u[0][0] - (0.03 + 0.002 * p[0] - 0.001 * p[1])).abs() > 1e-3);
        let quadratic: Vec<f64> = (0..grid.cells())
            .map(|c| centre(&grid, c)[1].powi(2))
            .collect();
        let u = Transfer::new(kernel, grid, &markers)
            .unwrap()
            .interpolate(&quadratic, &quadratic)
            .unwrap();
        let p = markers.positions()[0];
        assert!((u[0][0] - p[1] * p[1]).abs() > 1e-3, "{kernel:?}");
    }
}

#[test]
fn interpolation_and_spreading_are_adjoint() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for (kernel, y_edge) in [
        (DeltaKernel::FourPoint, GridEdge::Closed),
        (DeltaKernel::ThreePoint, GridEdge::Closed),
        (DeltaKernel::FourPoint, GridEdge::Periodic),
    ] {
        let grid = Grid::new(30, 22, GridEdge::Periodic, y_edge).unwrap();
        // through the periodic seam and within the kernel's reach of the walls
        let curve = random_curve(&mut rng, -3.0, 33.0, 0.1, 21.9);
        let markers = Markers::from_polyline(&curve, 1.1).unwrap();
        let t = Transfer::new(kernel, grid, &markers).unwrap();
        let ux: Vec<f64> = (0..grid.cells())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let uy: Vec<f64> = (0..grid.cells())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let force = random_forces(&mut rng, markers.len());
        let iu = t.interpolate(&ux, &uy).unwrap();
        let lagrangian: f64 = iu
            .iter()
            .zip(&force)
            .map(|(u, f)| (u[0] * f[0] + u[1] * f[1]) * markers.ds())
            .sum();
        let sf = t.spread(&force).unwrap();
        let eulerian: f64 = sf
            .iter()
            .enumerate()
            .map(|(c, f)| ux[c] * f[0] + uy[c] * f[1])
            .sum();
        assert!(
            (lagrangian - eulerian).abs() < 1e-12,
            "{kernel:?} {y_edge:?}: {lagrangian} vs {eulerian}"
        );
        assert!(lagrangian.abs() > 1e-2); // not trivially zero
    }
}

#[test]
fn transfer_refuses_markers_outside_the_fluid_and_wrong_fields() {
    let grid = Grid::new(16, 16, GridEdge::Periodic, GridEdge::Closed).unwrap();
    // a body in metres placed at y = -0.5 m -> outside the walls at y = 0 and 16
    let markers = Markers::from_polyline(&[[2.0, -0.5], [6.0, -0.5]], 1.0).unwrap();
    let err = Transfer::new(DeltaKernel::FourPoint, grid, &markers).unwrap_err();
    assert!(
        matches!(err, IbmError::MarkerOutsideGrid { index: 0, .. }),
        "{err}"
    );
    // far along the periodic direction is fine
    let markers = Markers::from_polyline(&[[1e6, 4.0], [1e6 + 4.0, 4.0]], 1.0).unwrap();
    let t = Transfer::new(DeltaKernel::FourPoint, grid, &markers).unwrap();
    assert!((t.kept_weight(1) - 1.0).abs() < 1e-12);
    assert!(matches!(
        t.interpolate(&[0.0; 10], &[0.0; 256]),
        Err(IbmError::LengthMismatch { what: "ux", .. })
    ));
    assert!(t.spread(&[[0.0; 2]; 2]).is_err());
    assert!(Grid::new(0, 4, GridEdge::Periodic, GridEdge::Periodic).is_err());
}

// ---------------------------------------------------------------------------------------------
// multi-direct forcing

/// A straight line of markers one cell apart spanning the periodic x direction, in a uniform
/// flow: the no-slip error is a uniform slip, M's eigenvector of eigenvalue C (the kernel's sum
/// of squares), so each plain multi-direct iteration multiplies it by exactly 1 - omega C.
#[test]
fn periodic_line_slip_falls_by_one_minus_the_kernels_sum_of_squares() {
    let nx = 32;
    let grid = Grid::new(nx, 24, GridEdge::Periodic, GridEdge::Closed).unwrap();
    let line = [[0.27, 11.6], [0.27 + nx as f64, 11.6]];
    let markers = Markers::from_polyline_count(&line, nx).unwrap();
    let flow: [f64; 2] = [0.05, -0.02];
    let speed = flow[0].hypot(flow[1]);
    let ux = vec![flow[0]; grid.cells()];
    let uy = vec![flow[1]; grid.cells()];
    let at_rest = vec![[0.0; 2]; markers.len()];
    for kernel in KERNELS {
        let t = Transfer::new(kernel, grid, &markers).unwrap();
        for relaxation in [1.0, 2.0] {
            let scheme = ForcingScheme::MultiDirect { relaxation };
            let r = multi_direct_forcing(&t, &ux, &uy, Density::Uniform(1.0), &at_rest, 6, scheme)
                .unwrap();
            let factor = 1.0 - relaxation * kernel.sum_of_squares();
            assert!((r.initial_no_slip_error - speed).abs() < 1e-15);
            for (l, e) in r.no_slip_error.iter().enumerate() {
                let expected = speed * factor.abs().powi(l as i32 + 1);
                assert!(
                    (e - expected).abs() < 1e-12 * speed,
                    "{kernel:?} omega {relaxation} iteration {}: {e} vs {expected}",
                    l + 1
                );
            }
            println!("{kernel:?} omega {relaxation}: {:?}", r.no_slip_error);
        }
        // over-relaxed by 2 the 4-point scheme meets no-slip to 1e-3 of the speed in 5
        // iterations ((1 - 2 * 3/8)^5 = 9.8e-4); the plain one does not ((5/8)^5 = 0.095)
        let r = multi_direct_forcing(
            &t,
            &ux,
            &uy,
            Density::Uniform(1.0),
            &at_rest,
            5,
            ForcingScheme::MultiDirect { relaxation: 2.0 },
        )
        .unwrap();
        assert!(r.no_slip_error[4] < 1e-3 * speed, "{kernel:?}");
        // conjugate residuals remove the uniform slip in one iteration
        let r = multi_direct_forcing(
            &t,
            &ux,
            &uy,
            Density::Uniform(1.0),
            &at_rest,
            3,
            ForcingScheme::ConjugateResidual,
        )
        .unwrap();
        assert!(
            r.no_slip_error.iter().all(|e| *e < 1e-12 * speed),
            "{:?}",
            r.no_slip_error
        );
        // the fluid receives exactly the opposite of the body's force, which drags the body
        // along the flow
        let fluid = total(&r.fluid_force_density);
        let body = r.body_force_per_length.iter().fold([0.0; 2], |a, f| {
            [a[0] + f[0] * markers.ds(), a[1] + f[1] * markers.ds()]
        });
        for a in 0..2 {
            assert!((fluid[a] + body[a]).abs() < 1e-12, "{fluid:?} vs {body:?}");
            assert!(
                body[a] * flow[a] > 0.0,
                "the body is dragged along the flow"
            );
        }
        // the uniform slip needs F = 2 rho U / C per unit length (M's eigenvalue C)
        let per_length = 2.0 * flow[0] / kernel.sum_of_squares();
        assert!((r.body_force_per_length[7][0] - per_length).abs() < 1e-12);
    }
}

#[test]
fn finite_plate_no_slip_error_decreases_monotonically_and_momentum_balances() {
    let grid = Grid::for_boundaries(64, 48, Boundaries::ChannelWalls).unwrap();
    let plate = Markers::from_polyline(&[[20.3, 31.7], [40.3, 31.7]], 1.0).unwrap();
    let speed = 0.05;
    let ux = vec![0.0; grid.cells()];
    let uy = vec![speed; grid.cells()]; // normal to the plate
    let at_rest = vec![[0.0; 2]; plate.len()];
    let t = Transfer::new(DeltaKernel::FourPoint, grid, &plate).unwrap();
    let mut at_five = Vec::new();
    for scheme in [
        ForcingScheme::MultiDirect { relaxation: 1.0 },
        ForcingScheme::MultiDirect { relaxation: 2.0 },
        ForcingScheme::ConjugateResidual,
    ] {
        let r = multi_direct_forcing(&t, &ux, &uy, Density::Uniform(1.0), &at_rest, 10, scheme)
            .unwrap();
        println!(
            "{scheme:?}: max {:?}\n  rms {:?}",
            r.no_slip_error
                .iter()
                .map(|e| e / speed)
                .collect::<Vec<_>>(),
            r.no_slip_error_rms
                .iter()
                .map(|e| e / speed)
                .collect::<Vec<_>>()
        );
        let mut previous = r.initial_no_slip_error;
        for (l, e) in r.no_slip_error.iter().enumerate() {
            assert!(
                *e < previous,
                "{scheme:?} iteration {}: {e} >= {previous}",
                l + 1
            );
            previous = *e;
        }
        at_five.push(r.no_slip_error[4]);
        let fluid = total(&r.fluid_force_density);
        let body = r.body_force_per_length.iter().fold([0.0; 2], |a, f| {
            [a[0] + f[0] * plate.ds(), a[1] + f[1] * plate.ds()]
        });
        assert!((fluid[0] + body[0]).abs() < 1e-12 && (fluid[1] + body[1]).abs() < 1e-12);
        assert!(body[1] > 0.0, "drag along the flow");
        assert!(
            body[0].abs() < 1e-12,
            "no lift on a plate normal to the flow"
        );
    }
    // conjugate residuals beat the plain scheme at equal cost
    assert!(at_five[2] < 0.5 * at_five[0], "{at_five:?}");
}

#[test]
fn forcing_depends_only_on_the_slip_and_scales_with_density() {
    // a plate moving at -U in fluid at rest gets the force of a plate at rest in a flow U
    // (the forcing is linear in U_body - u*), and a density rho scales the force by rho
    let grid = Grid::for_boundaries(40, 40, Boundaries::Periodic).unwrap();
    let markers = Markers::from_polyline(&[[12.2, 14.0], [25.0, 23.5]], 1.0).unwrap();
    let t = Transfer::new(DeltaKernel::ThreePoint, grid, &markers).unwrap();
    let flow = vec![0.04; grid.cells()];
    let rest = vec![0.0; grid.cells()];
    let scheme = ForcingScheme::MultiDirect { relaxation: 1.0 };
    let a = multi_direct_forcing(
        &t,
        &flow,
        &rest,
        Density::Uniform(1.0),
        &vec![[0.0; 2]; markers.len()],
        4,
        scheme,
    )
    .unwrap();
    let b = multi_direct_forcing(
        &t,
        &rest,
        &rest,
        Density::Uniform(1.0),
        &vec![[-0.04, 0.0]; markers.len()],
        4,
        scheme,
    )
    .unwrap();
    let rho = vec![1.3; grid.cells()];
    let c = multi_direct_forcing(
        &t,
        &flow,
        &rest,
        Density::Field(&rho),
        &vec![[0.0; 2]; markers.len()],
        4,
        scheme,
    )
    .unwrap();
    for k in 0..markers.len() {
        for d in 0..2 {
            let (fa, fb, fc) = (
                a.body_force_per_length[k][d],
                b.body_force_per_length[k][d],
                c.body_force_per_length[k][d],
            );
            assert!((fa - fb).abs() < 1e-15, "{k}");
            assert!((fc - 1.3 * fa).abs() < 1e-14, "{k}");
        }
    }
    // the slip is the same field, so the errors agree to rounding
    for (ea, ec) in a.no_slip_error.iter().zip(&c.no_slip_error) {
        assert!((ea - ec).abs() < 1e-15, "{ea} vs {ec}");
    }
}

#[test]
fn forcing_refuses_bad_parameters() {
    let grid = Grid::for_boundaries(16, 16, Boundaries::Periodic).unwrap();
    let markers = Markers::from_polyline(&[[4.0, 4.0], [10.0, 4.0]], 1.0).unwrap();
    let t = Transfer::new(DeltaKernel::FourPoint, grid, &markers).unwrap();
    let u = vec![0.0; grid.cells()];
    let rest = vec![[0.0; 2]; markers.len()];
    let run = |density, body: &[[f64; 2]], iterations, scheme| {
        multi_direct_forcing(&t, &u, &u, density, body, iterations, scheme)
    };
    let plain = ForcingScheme::default();
    // beyond the stability bound 2 / C = 16/3 the iteration would diverge: refused
    let err = run(
        Density::Uniform(1.0),
        &rest,
        3,
        ForcingScheme::MultiDirect { relaxation: 5.5 },
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            IbmError::InvalidParameter {
                name: "relaxation",
                ..
            }
        ),
        "{err}"
    );
    assert!(run(Density::Uniform(0.0), &rest, 3, plain).is_err());
    assert!(run(Density::Uniform(f64::NAN), &rest, 3, plain).is_err());
    let mut rho = vec![1.0; grid.cells()];
    rho[4 * 16 + 6] = -1.0; // a touched cell
    assert!(run(Density::Field(&rho), &rest, 3, plain).is_err());
    assert!(run(Density::Field(&rho[1..]), &rest, 3, plain).is_err());
    assert!(run(Density::Uniform(1.0), &rest[1..], 3, plain).is_err());
    assert!(run(Density::Uniform(1.0), &[[f64::NAN, 0.0]; 6], 3, plain).is_err());
    assert!(run(Density::Uniform(1.0), &rest, usize::MAX, plain).is_err());
    // zero iterations: no force, the initial error reported
    let r = run(
        Density::Uniform(1.0),
        &vec![[0.1, 0.0]; markers.len()],
        0,
        plain,
    )
    .unwrap();
    assert!(r.no_slip_error.is_empty());
    assert!((r.initial_no_slip_error - 0.1).abs() < 1e-15);
    assert!(r.fluid_force_density.iter().all(|f| *f == [0.0, 0.0]));
}
