//! The immersed boundary in 3D (issue 19): the transfer operator's exactness properties, the
//! surfaces' area weights, the lattice's local forces (momentum budget, thread independence,
//! refusals) and the coupled step against analytic solutions: the forcing's convergence rate
//! on a sheet and a sheet that drives the whole fluid of a periodic box (the inertia of the
//! fluid column with its acoustic correction, exact).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use flowtank_fsi::coupling::immersed3::{ImmersedSurface, step_with_surface};
use flowtank_fsi::ibm::{DeltaKernel, GridEdge};
use flowtank_fsi::ibm3d::{Grid3, Surface, Transfer3, multi_direct_forcing3};
use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm3d::{
    AxisBoundary, Lbm3, Lbm3Error, Operator3, Shape3, Streaming, Wall, Walls3,
};

const PERIODIC: Walls3 = Walls3 {
    x: AxisBoundary::Periodic,
    y: AxisBoundary::Periodic,
    z: AxisBoundary::Periodic,
};

/// A deterministic scatter of `n` points inside `[lo, hi)^3`.
fn scatter(n: usize, lo: f64, hi: f64) -> Vec<[f64; 3]> {
    let mut s = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        lo + (hi - lo) * (s >> 11) as f64 / (1_u64 << 53) as f64
    };
    (0..n).map(|_| [next(), next(), next()]).collect()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[test]
fn spreading_conserves_force_and_torque_and_interpolation_is_exact_for_linear_fields() {
    let dims = [20, 18, 22];
    let grid = Grid3::new(dims, [GridEdge::Closed; 3]).unwrap();
    // markers at least the kernel's support away from the closed faces
    let points = scatter(40, 3.0, 15.0);
    let areas: Vec<f64> = (0..points.len()).map(|k| 0.3 + 0.01 * k as f64).collect();
    let surface = Surface::new(points.clone(), areas.clone()).unwrap();
    for kernel in [DeltaKernel::ThreePoint, DeltaKernel::FourPoint] {
        let t = Transfer3::new(kernel, grid, &surface).unwrap();
        let forces: Vec<[f64; 3]> = scatter(points.len(), -1.0, 1.0);
        let spread = t.spread(&forces).unwrap();
        let centre = |c: usize| {
            [
                (c % dims[0]) as f64 + 0.5,
                ((c / dims[0]) % dims[1]) as f64 + 0.5,
                (c / (dims[0] * dims[1])) as f64 + 0.5,
            ]
        };
        let (mut total, mut torque) = ([0.0; 3], [0.0; 3]);
        for (&c, f) in t.cells().iter().zip(&spread) {
            let m = cross(centre(c), *f);
            for a in 0..3 {
                total[a] += f[a];
                torque[a] += m[a];
            }
        }
        let (mut want, mut want_torque) = ([0.0; 3], [0.0; 3]);
        for ((p, f), a) in points.iter().zip(&forces).zip(&areas) {
            let m = cross(*p, *f);
            for d in 0..3 {
                want[d] += f[d] * a;
                want_torque[d] += m[d] * a;
            }
        }
        for a in 0..3 {
            assert!((total[a] - want[a]).abs() < 1e-12, "{kernel:?} force {a}");
            assert!(
                (torque[a] - want_torque[a]).abs() < 1e-11,
                "{kernel:?} torque {a}: {} vs {}",
                torque[a],
                want_torque[a]
            );
        }
        // a linear field u = A r + b, interpolated exactly
        let mat = [[0.3, -0.2, 0.5], [0.1, 0.7, -0.4], [-0.6, 0.2, 0.05]];
        let b = [0.01, -0.02, 0.03];
        let field: Vec<[f64; 3]> = (0..grid.cells())
            .map(|c| {
                let r = centre(c);
                core::array::from_fn(|i| b[i] + (0..3).map(|j| mat[i][j] * r[j]).sum::<f64>())
            })
            .collect();
        let at = t.interpolate(&field).unwrap();
        for (p, u) in points.iter().zip(&at) {
            for i in 0..3 {
                let exact = b[i] + (0..3).map(|j| mat[i][j] * p[j]).sum::<f64>();
                assert!(
                    (u[i] - exact).abs() < 1e-12,
                    "{kernel:?}: {} vs {exact}",
                    u[i]
                );
            }
        }
        // adjoint: sum_k dA U.F = sum_x u.f
        let lhs: f64 = at
            .iter()
            .zip(&forces)
            .zip(&areas)
            .map(|((u, f), a)| a * (u[0] * f[0] + u[1] * f[1] + u[2] * f[2]))
            .sum();
        let rhs: f64 = t
            .cells()
            .iter()
            .zip(&spread)
            .map(|(&c, f)| field[c][0] * f[0] + field[c][1] * f[1] + field[c][2] * f[2])
            .sum();
        assert!(
            (lhs - rhs).abs() < 1e-11 * lhs.abs().max(1.0),
            "{lhs} vs {rhs}"
        );
    }
}

#[test]
fn a_marker_outside_a_closed_face_is_refused_and_a_periodic_axis_wraps() {
    let closed = Grid3::new([8, 8, 8], [GridEdge::Closed; 3]).unwrap();
    let outside = Surface::new(vec![[4.0, 4.0, 8.5]], vec![1.0]).unwrap();
    let err = Transfer3::new(DeltaKernel::FourPoint, closed, &outside).unwrap_err();
    assert!(err.to_string().contains("outside the fluid"), "{err}");
    let periodic = Grid3::new([8, 8, 8], [GridEdge::Periodic; 3]).unwrap();
    let t = Transfer3::new(DeltaKernel::FourPoint, periodic, &outside).unwrap();
    // the whole 4 x 4 x 4 stencil kept, wrapped through z = 0
    assert_eq!(t.cells().len(), 64);
    assert!((t.kept_weight(0) - 1.0).abs() < 1e-14);
}

#[test]
fn rectangle_and_disk_patches_add_up_to_their_areas() {
    let r = Surface::rectangle([10.0, 10.0, 10.0], [3.2, 0.0, 0.0], [0.0, 0.0, 1.7], 0.8).unwrap();
    assert!((r.area() - 4.0 * 3.2 * 1.7).abs() < 1e-12);
    // every marker inside the rectangle
    assert!(
        r.positions()
            .iter()
            .all(|p| (p[0] - 10.0).abs() < 3.2 && (p[2] - 10.0).abs() < 1.7 && p[1] == 10.0)
    );
    let d = Surface::disk([10.0, 10.0, 10.0], [0.0, 2.0, 0.0], 5.5, 0.7).unwrap();
    assert!((d.area() - core::f64::consts::PI * 5.5 * 5.5).abs() < 1e-10);
    assert!(d.positions().iter().all(|p| {
        let rr = ((p[0] - 10.0).powi(2) + (p[2] - 10.0).powi(2)).sqrt();
        rr < 5.5 && (p[1] - 10.0).abs() < 1e-12
    }));
    // the patches' mean spacing is about the one asked for
    let spacing = (d.area() / d.len() as f64).sqrt();
    assert!((0.55..=0.75).contains(&spacing), "{spacing}");
    for bad in [
        Surface::rectangle([0.0; 3], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], 0.5),
        Surface::rectangle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.0),
        Surface::disk([0.0; 3], [0.0; 3], 1.0, 0.5),
        Surface::disk([0.0; 3], [1.0, 0.0, 0.0], f64::NAN, 0.5),
        Surface::new(vec![[0.0; 3]], vec![-1.0]),
    ] {
        assert!(bad.is_err());
    }
}

#[test]
fn a_quadrilaterals_patches_add_up_to_its_area() {
    // a trapezoid (a swept fin lobe) tilted out of the axes' planes: area from the shoelace
    // formula in its own plane, (root + tip) / 2 x height
    let (root, tip, height, sweep) = (9.0, 3.0, 7.0, 4.0);
    let (e1, e2) = ([0.8, 0.6, 0.0], [0.0, 0.0, 1.0]);
    let point =
        |x: f64, z: f64| -> [f64; 3] { core::array::from_fn(|k| 20.0 + x * e1[k] + z * e2[k]) };
    let corners = [
        point(0.0, 0.0),
        point(root, 0.0),
        point(sweep + tip, height),
        point(sweep, height),
    ];
    let q = Surface::quadrilateral(corners, 0.7).unwrap();
    let exact = 0.5 * (root + tip) * height;
    assert!(
        (q.area() - exact).abs() < 1e-12 * exact,
        "{} vs {exact}",
        q.area()
    );
    // every marker on the trapezoid: in its plane, between its edges
    for p in q.positions() {
        let r: [f64; 3] = core::array::from_fn(|k| p[k] - 20.0);
        let (x, z) = (r[0] * 0.8 + r[1] * 0.6, r[2]);
        assert!((r[0] * 0.6 - r[1] * 0.8).abs() < 1e-12);
        assert!(z > 0.0 && z < height);
        let (lead, trail) = (sweep * z / height, root + (sweep + tip - root) * z / height);
        assert!(
            x > lead && x < trail,
            "{x} outside [{lead}, {trail}] at z {z}"
        );
    }
    // a bow-tie (corners out of order) is refused
    let bow_tie = [corners[0], corners[2], corners[1], corners[3]];
    assert!(Surface::quadrilateral(bow_tie, 0.7).is_err());
}

/// The perimeter of an ellipse by the complete elliptic integral, `4 a E(e)`, integrated
/// with 20 000 midpoint steps (independent of the swept surface's closed form).
fn ellipse_perimeter_by_quadrature(a: f64, b: f64) -> f64 {
    let e2 = 1.0 - (b / a).powi(2);
    let n = 20_000;
    let h = core::f64::consts::FRAC_PI_2 / n as f64;
    4.0 * a
        * (0..n)
            .map(|k| (1.0 - e2 * ((k as f64 + 0.5) * h).sin().powi(2)).sqrt() * h)
            .sum::<f64>()
}

#[test]
fn a_swept_body_lies_on_its_sections_and_moves_with_them() {
    use flowtank_fsi::ibm3d::BodySection;
    let (a, b, length) = (3.0, 1.2, 20.0);
    let omega = 0.01;
    let sections: Vec<BodySection> = (0..11)
        .map(|k| BodySection {
            centre: [10.0 + 2.0 * k as f64, 15.0, 15.0],
            frame: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            half_width: a,
            half_height: b,
            velocity: [0.0, 0.02, 0.0],
            angular_velocity: [omega, 0.0, 0.0],
        })
        .collect();
    let s = Surface::swept(&sections, 0.7).unwrap();
    let exact = ellipse_perimeter_by_quadrature(a, b) * length;
    assert!(
        (s.area() / exact - 1.0).abs() < 4e-5,
        "{} vs {exact}",
        s.area()
    );
    for (p, v) in s.positions().iter().zip(s.velocities()) {
        let (y, z) = (p[1] - 15.0, p[2] - 15.0);
        assert!(((y / a).powi(2) + (z / b).powi(2) - 1.0).abs() < 1e-12);
        // a rigid section spinning about the tangent: v = v_c + omega x r
        assert!((v[1] - (0.02 - omega * z)).abs() < 1e-15 && (v[2] - omega * y).abs() < 1e-15);
    }
    // about `spacing` apart around each ring
    let rings = 10.0;
    let per_ring = s.len() as f64 / rings;
    let perimeter = ellipse_perimeter_by_quadrature(a, b);
    assert!(per_ring >= perimeter / 0.7 && per_ring < perimeter / 0.7 + 1.0);
    // refusals
    let mut skew = sections.clone();
    skew[3].frame[1] = [0.1, 1.0, 0.0];
    assert!(Surface::swept(&skew, 0.7).is_err());
    assert!(Surface::swept(&sections[..1], 0.7).is_err());
    let mut same = sections.clone();
    same[1].centre = same[0].centre;
    assert!(Surface::swept(&same, 0.7).is_err());
    let mut flat = sections;
    flat[2].half_height = 0.0;
    assert!(Surface::swept(&flat, 0.7).is_err());
}

/// Total momentum `sum f_i c_i` of the populations (f64).
fn momentum(lbm: &Lbm3<f64>) -> [f64; 3] {
    use flowtank_fsi::lbm3d::lattice::C;
    let planes = lbm.populations().planes();
    let mut j = [0.0; 3];
    for (i, p) in planes.iter().enumerate() {
        let s: f64 = p.iter().sum();
        for a in 0..3 {
            j[a] += s * f64::from(C[i][a]);
        }
    }
    j
}

#[test]
fn a_local_force_adds_exactly_its_momentum_per_step() {
    for op in [
        Operator3::Bgk { tau: 0.8 },
        Operator3::Trt {
            tau: 0.7,
            magic: 0.25,
        },
        Operator3::RegularizedBgk { tau: 0.6 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.55,
            smagorinsky_constant: 0.17,
        },
    ] {
        let mut lbm = Lbm3::<f64>::new(10, 9, 8, op, PERIODIC, [1e-6, 0.0, 0.0]).unwrap();
        let forces = [
            ([2, 3, 4], [1e-4, -2e-4, 3e-4]),
            ([7, 1, 0], [-5e-5, 1e-4, 0.0]),
            ([2, 3, 4], [1e-5, 0.0, 0.0]),
        ];
        lbm.set_local_forces(&forces).unwrap();
        // the duplicate cell's forces added up
        assert_eq!(lbm.local_forces().len(), 2);
        let mass = lbm.total_mass();
        // the start is at rest in the Guo velocity, so its populations carry -F/2 per cell
        let j0 = momentum(&lbm);
        let steps = 5;
        lbm.run(steps);
        let j1 = momentum(&lbm);
        let j: [f64; 3] = core::array::from_fn(|a| j1[a] - j0[a]);
        let cells = (10 * 9 * 8) as f64;
        let per_step = [1e-6 * cells + 1e-4 - 5e-5 + 1e-5, -2e-4 + 1e-4, 3e-4];
        // round-off of the sums over cells x 19 populations of order 1/3
        let bound = cells * 19.0 * f64::EPSILON;
        for a in 0..3 {
            let want = per_step[a] * steps as f64;
            assert!(
                (j[a] - want).abs() < bound,
                "{op:?} axis {a}: {} vs {want}",
                j[a]
            );
        }
        assert!((lbm.total_mass() - mass).abs() < 1e-11 * mass);
        // the read-out adds half the local force at its cells; moments_at leaves it out
        let fields = lbm.macroscopic();
        let c = (4 * 9 + 3) * 10 + 2;
        let star = lbm.moments_at(&[c]).unwrap()[0];
        let half = [1.1e-4, -2e-4, 3e-4].map(|f| f / (2.0 * fields.rho[c]));
        for (a, (&u, h)) in [fields.ux[c], fields.uy[c], fields.uz[c]]
            .iter()
            .zip(half)
            .enumerate()
        {
            assert!((u - star[a + 1] - h).abs() < 1e-16, "{op:?} axis {a}");
        }
    }
}

#[test]
fn local_forces_give_bit_identical_results_for_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let walls = Walls3 {
                x: AxisBoundary::Periodic,
                y: AxisBoundary::NO_SLIP,
                z: AxisBoundary::Walls {
                    low: Wall::NoSlip,
                    high: Wall::FreeSlip,
                },
            };
            let mut lbm = Lbm3::<f32>::new(
                16,
                12,
                10,
                Operator3::RegularizedBgk { tau: 0.6 },
                walls,
                [0.0; 3],
            )
            .unwrap();
            let forces: Vec<([usize; 3], [f64; 3])> = (0..200)
                .map(|k| {
                    (
                        [k % 16, (k / 16) % 12, k % 10],
                        [1e-5 * (k % 7) as f64, -1e-5, 2e-6],
                    )
                })
                .collect();
            lbm.set_local_forces(&forces).unwrap();
            lbm.run(12);
            lbm.populations()
                .planes()
                .iter()
                .flat_map(|p| p.iter().map(|v| v.to_bits()))
                .collect::<Vec<u32>>()
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn local_forces_are_refused_by_name() {
    let op = Operator3::Bgk { tau: 0.8 };
    let mut lbm = Lbm3::<f64>::new(12, 12, 12, op, PERIODIC, [0.0; 3]).unwrap();
    let name = |e: Lbm3Error| match e {
        Lbm3Error::InvalidParameter { name, .. } => name,
        other => panic!("unexpected {other}"),
    };
    assert_eq!(
        name(lbm.set_local_forces(&[([12, 0, 0], [0.0; 3])]).unwrap_err()),
        "local force cell"
    );
    assert_eq!(
        name(
            lbm.set_local_forces(&[([1, 0, 0], [0.0, f64::NAN, 0.0])])
                .unwrap_err()
        ),
        "local force y"
    );
    lbm.set_obstacles(
        &[Shape3::Sphere {
            centre: [6.0, 6.0, 6.0],
            radius: 3.0,
        }],
        WallRule::Bouzidi,
    )
    .unwrap();
    assert_eq!(
        name(
            lbm.set_local_forces(&[([6, 6, 6], [1e-5, 0.0, 0.0])])
                .unwrap_err()
        ),
        "local force cell"
    );
    assert_eq!(name(lbm.moments_at(&[12 * 12 * 12]).unwrap_err()), "cell");
    let mut in_place = Lbm3::<f64>::with_streaming(
        [12, 12, 12],
        op,
        PERIODIC,
        [0.0; 3],
        Streaming::InPlace,
        u64::MAX,
    )
    .unwrap();
    assert_eq!(
        name(
            in_place
                .set_local_forces(&[([1, 1, 1], [1e-5, 0.0, 0.0])])
                .unwrap_err()
        ),
        "streaming"
    );
}

/// A sheet of markers one cell apart tiling the periodic y-z plane at `x`.
fn periodic_sheet(n: usize, nz: usize, x: f64) -> Surface {
    Surface::rectangle(
        [x, n as f64 / 2.0, nz as f64 / 2.0],
        [0.0, n as f64 / 2.0, 0.0],
        [0.0, 0.0, nz as f64 / 2.0],
        1.0,
    )
    .unwrap()
}

#[test]
fn a_uniform_slip_on_a_sheet_falls_by_one_minus_c_per_iteration() {
    // markers one cell apart tiling a periodic plane: the in-plane kernel sums are 1, so a
    // uniform slip is an eigenvector of the forcing's matrix with eigenvalue C (3/8 for the
    // 4-point kernel, 1/2 for the 3-point one) wherever the sheet lies
    for (kernel, x) in [
        (DeltaKernel::FourPoint, 8.0),
        (DeltaKernel::FourPoint, 8.37),
        (DeltaKernel::ThreePoint, 8.81),
    ] {
        let (n, nz) = (12, 6);
        let grid = Grid3::new([20, n, nz], [GridEdge::Periodic; 3]).unwrap();
        let mut sheet = periodic_sheet(n, nz, x);
        let v = [0.01, -0.003, 0.002];
        sheet.set_velocities(&vec![v; sheet.len()]).unwrap();
        let t = Transfer3::new(kernel, grid, &sheet).unwrap();
        let moments = vec![[1.0, 0.0, 0.0, 0.0]; t.cells().len()];
        let f = multi_direct_forcing3(&t, &moments, sheet.velocities(), 6, 1.0).unwrap();
        let e0 = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((f.initial_no_slip_error - e0).abs() < 1e-15);
        let c = kernel.sum_of_squares();
        for (k, e) in f.no_slip_error.iter().enumerate() {
            let want = e0 * (1.0 - c).powi(k as i32 + 1);
            assert!(
                (e - want).abs() < 1e-12 * e0,
                "{kernel:?} x {x} it {k}: {e} vs {want}"
            );
        }
    }
}

#[test]
fn a_sheet_across_a_periodic_box_carries_the_whole_fluid_column() {
    // A sheet spanning the periodic y-z plane, oscillating along x, drives the fluid between
    // it and its periodic image as a piston does a closed tube: the linear acoustic solution
    // u = U cos(k (x - L/2)) / cos(k L / 2) (k = omega / c_s) gives the force on the sheet
    // -rho A L (tan(theta) / theta) dU/dt with theta = k L / 2: the inertia of the whole
    // column rho V, raised by compressibility by tan(theta)/theta - 1 (2.5e-3 here). The
    // bound 1e-3 resolves that correction (a test of the incompressible mass alone would pass
    // with it 2.5 times over); what remains is the Stokes layers' share (zero for a uniform
    // column) and the start's acoustic ringing, which the fit over whole periods averages out.
    let (nx, n, nz) = (32, 8, 4);
    let tau = 0.52;
    let mut lbm = Lbm3::<f64>::new(
        nx,
        n,
        nz,
        Operator3::RegularizedBgk { tau },
        PERIODIC,
        [0.0; 3],
    )
    .unwrap();
    let base = periodic_sheet(n, nz, nx as f64 / 2.0);
    let period = 2000.0;
    let omega = core::f64::consts::TAU / period;
    let u0 = 0.004;
    let (mut saa, mut sau, mut suu, mut sfa, mut sfu) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let steps = (3.0 * period) as usize;
    for s in 0..steps {
        let t = s as f64 + 0.5;
        // the velocity at the step's middle time; the first period (the start's ringing)
        // is left out of the fit
        let (sin, cos) = (omega * t).sin_cos();
        let u = u0 * sin;
        let x = u0 / omega * (1.0 - cos);
        let body = ImmersedSurface {
            surface: base.translated([x, 0.0, 0.0], [u, 0.0, 0.0]).unwrap(),
            kernel: DeltaKernel::FourPoint,
            iterations: 8,
            relaxation: 1.0,
        };
        let r = step_with_surface(&mut lbm, &body).unwrap();
        if s >= period as usize {
            let acc = u0 * omega * cos;
            let f = r.force_on_body[0];
            saa += acc * acc;
            sau += acc * u;
            suu += u * u;
            sfa += f * acc;
            sfu += f * u;
        }
    }
    let det = saa * suu - sau * sau;
    let mass = -(sfa * suu - sfu * sau) / det;
    let c_s = (1.0_f64 / 3.0).sqrt();
    let theta = omega * nx as f64 / (2.0 * c_s);
    let want = (nx * n * nz) as f64 * theta.tan() / theta;
    eprintln!(
        "column mass {mass:.4}, rho V tan(theta)/theta {want:.4}, ratio {:.6}",
        mass / want
    );
    assert!(
        (mass / want - 1.0).abs() < 1e-3,
        "mass {mass} vs rho V tan(theta)/theta = {want} (rho V = {})",
        nx * n * nz
    );
}

/// The added mass per unit depth of a plate of half-width `a` (cells) heaving broadside through
/// the periodic depth of a closed box `16 a` across (free-slip walls), fitted as
/// `F = -m dU/dt - c U` over the two periods after the first (`tau = 0.502`, period `500 a`).
fn quasi_2d_plate_added_mass(a: usize) -> f64 {
    let slip = AxisBoundary::Walls {
        low: Wall::FreeSlip,
        high: Wall::FreeSlip,
    };
    let (n, nz) = (16 * a, 4);
    let walls = Walls3 {
        x: slip,
        y: slip,
        z: AxisBoundary::Periodic,
    };
    let op = Operator3::RegularizedBgk { tau: 0.502 };
    let mut lbm = Lbm3::<f32>::new(n, n, nz, op, walls, [0.0; 3]).unwrap();
    let c = [n as f64 / 2.0, n as f64 / 2.0, nz as f64 / 2.0];
    let base =
        Surface::rectangle(c, [a as f64, 0.0, 0.0], [0.0, 0.0, nz as f64 / 2.0], 1.0).unwrap();
    let period = 500 * a;
    let omega = core::f64::consts::TAU / period as f64;
    let u0 = 0.004;
    let (mut saa, mut sau, mut suu, mut sfa, mut sfu) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for s in 0..3 * period {
        let (sin, cos) = (omega * (s as f64 + 0.5)).sin_cos();
        let (y, u, acc) = (u0 / omega * (1.0 - cos), u0 * sin, u0 * omega * cos);
        let body = ImmersedSurface {
            surface: base.translated([0.0, y, 0.0], [0.0, u, 0.0]).unwrap(),
            kernel: DeltaKernel::FourPoint,
            iterations: 5,
            relaxation: 1.0,
        };
        let f = step_with_surface(&mut lbm, &body).unwrap().force_on_body[1] / nz as f64;
        if s >= period {
            saa += acc * acc;
            sau += acc * u;
            suu += u * u;
            sfa += f * acc;
            sfu += f * u;
        }
    }
    -(sfa * suu - sfu * sau) / (saa * suu - sau * sau)
}

#[test]
fn a_plates_added_mass_converges_at_first_order_to_the_potential_flow_value() {
    // potential flow: rho pi a^2 per unit depth (a flat plate of width 2a broadside). The
    // diffuse interface extends the plate beyond its last markers, so the immersed plate's
    // added mass lies above it by O(1/a) (docs/ibm3d.md §3): the excess must be positive and
    // fall at an observed order between 0.75 and 1.5, i.e. nearer first order than the
    // Stokes layer's a^(-1/2) or second order.
    let excess = |a: usize| {
        let exact = core::f64::consts::PI * (a * a) as f64;
        quasi_2d_plate_added_mass(a) / exact - 1.0
    };
    let (e4, e8) = (excess(4), excess(8));
    let order = (e4 / e8).log2();
    eprintln!("excess over rho pi a^2: a = 4: {e4:.4}, a = 8: {e8:.4}, observed order {order:.3}");
    assert!(e4 > 0.0 && e8 > 0.0, "{e4} {e8}");
    assert!((0.75..=1.5).contains(&order), "observed order {order}");
}
