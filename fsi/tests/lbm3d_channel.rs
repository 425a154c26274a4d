//! The open x ends of the 3D lattice (`flowtank_fsi::lbm3d::open`): a velocity inlet and a
//! pressure outlet. A uniform stream between free-slip walls is an exact fixed point of both
//! rules; a duct fed by Schäfer & Turek's inflow carries, at steady state, the same mass flux
//! through every cross-section, the prescribed mean inflow (4/9 u_max, to the inlet's
//! discretisation), and develops the square duct's fully developed profile (peak over mean
//! 2.0962, Shah & London 1978) as the grid is refined; refusals name their key.
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm3d::{
    AxisBoundary, DEFAULT_MEMORY_LIMIT_BYTES, InletProfile3, Lbm3, OpenX, Operator3, Streaming,
    Walls3,
};

fn ops() -> [Operator3; 4] {
    [
        Operator3::Bgk { tau: 0.7 },
        Operator3::trt(0.6),
        Operator3::RegularizedBgk { tau: 0.55 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.52,
            smagorinsky_constant: 0.1,
        },
    ]
}

#[test]
fn a_uniform_stream_between_free_slip_walls_is_a_fixed_point_of_the_inlet_and_outlet() {
    // equilibrium at (1, u): the moving-wall bounce-back returns exactly its incoming
    // populations' partners plus 6 w rho c.u, the anti-bounce-back exactly 2 w f_eq-sum at
    // rho 1 with the (uniform) extrapolated velocity: nothing may change, to round-off
    let u = 0.05;
    for op in ops() {
        let walls = Walls3 {
            x: AxisBoundary::Periodic,
            y: AxisBoundary::FREE_SLIP,
            z: AxisBoundary::FREE_SLIP,
        };
        let mut lbm = Lbm3::<f64>::new(12, 6, 5, op, walls, [0.0; 3]).unwrap();
        lbm.set_open_x(OpenX {
            inlet: InletProfile3::Uniform { u },
            ramp_steps: 0,
            outlet: flowtank_fsi::lbm::Outlet::Pressure,
        })
        .unwrap();
        lbm.init_equilibrium(|_| (1.0, [u, 0.0, 0.0]));
        lbm.run(300);
        let f = lbm.macroscopic();
        let mut worst = 0.0_f64;
        for c in 0..lbm.cells() {
            let v = f.velocity(c);
            worst = worst
                .max((f.rho[c] - 1.0).abs())
                .max((v[0] - u).abs())
                .max(v[1].abs())
                .max(v[2].abs());
        }
        eprintln!("{}: deviation after 300 steps {worst:.2e}", op.name());
        assert!(worst < 1e-13, "{}: {worst:e}", op.name());
    }
}

/// A duct of `n` x `n` cells, `5 n` long, fed by Schäfer & Turek's inflow (u_max 0.03, TRT
/// tau 1, Re = u_mean H / nu = 0.08 n): at steady state, (the spread of the mass flux along x,
/// the mean velocity of the first layer over 4/9 u_max, the peak over the mean velocity of
/// the section 4 H downstream).
fn duct(n: usize) -> (f64, f64, f64) {
    let nx = 5 * n;
    let op = Operator3::trt(1.0);
    let walls = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::NO_SLIP,
        z: AxisBoundary::NO_SLIP,
    };
    let u_max = 0.03;
    let mut lbm = Lbm3::<f64>::new(nx, n, n, op, walls, [0.0; 3]).unwrap();
    lbm.set_open_x(OpenX {
        inlet: InletProfile3::Duct { u_max },
        ramp_steps: 200,
        outlet: flowtank_fsi::lbm::Outlet::Pressure,
    })
    .unwrap();
    // the slowest transients: cross-section diffusion, exp(-nu 2 pi^2 t / n^2), and the
    // acoustic waves between the ends, which the outlet only partly absorbs: 200 n^2 steps
    // (measured: the mass flux then varies by 1e-13 along an 11-cell duct)
    let steps = 200 * (n * n) as u64;
    lbm.run(steps);
    let f = lbm.macroscopic();
    let section = |x: usize| -> (f64, f64) {
        let (mut q, mut s) = (0.0, 0.0);
        for z in 0..n {
            for y in 0..n {
                let c = (z * n + y) * nx + x;
                q += f.rho[c] * f.velocity(c)[0];
                s += f.velocity(c)[0];
            }
        }
        (q, s / (n * n) as f64)
    };
    let q: Vec<f64> = (0..nx).map(|x| section(x).0).collect();
    let spread = q.iter().fold(0.0_f64, |m, v| m.max((v - q[nx / 2]).abs())) / q[nx / 2];
    let x = 4 * n;
    let centre = (n / 2 * n + n / 2) * nx + x;
    (
        spread,
        section(0).1 / (4.0 / 9.0 * u_max),
        f.velocity(centre)[0] / section(x).1,
    )
}

#[test]
fn a_duct_fed_by_the_schafer_turek_inflow_conserves_mass_and_converges_to_the_developed_duct_profile()
 {
    // developed square duct: peak over mean 2.0962 (Shah & London 1978, Table 38)
    const DEVELOPED: f64 = 2.0962;
    let (mut errors, mut peaks) = (Vec::new(), Vec::new());
    for n in [9, 15] {
        let (spread, inflow, peak) = duct(n);
        let e = (peak / DEVELOPED - 1.0).abs();
        eprintln!(
            "n = {n}: mass flux spread {spread:.2e}, inflow mean / (4/9 u_max) {inflow:.5}, \
             peak / mean {peak:.4} (error {e:.2e})"
        );
        // steady and conservative: the same mass flux through every section (the density
        // falls along the duct with the pressure, so the volume flux does not stay)
        assert!(spread < 1e-6, "{spread:e}");
        // the prescribed inflow, to the inlet's discretisation (the profile evaluated at the
        // link crossings, a midpoint rule: O(1/n^2))
        assert!((inflow - 1.0).abs() < 1.0 / (n * n) as f64, "{inflow}");
        errors.push(e);
        peaks.push(peak);
    }
    // second order towards the developed duct (the project's band: at least 1.8), and the
    // Richardson extrapolation of the two grids closer to it than the fine grid's own
    // estimated error (the difference between the fine value and the extrapolation)
    let r = 15.0_f64 / 9.0;
    let order = (errors[0] / errors[1]).ln() / r.ln();
    let extrapolated = peaks[1] + (peaks[1] - peaks[0]) / (r * r - 1.0);
    eprintln!(
        "observed order of the peak-over-mean error: {order:.2}; extrapolated {extrapolated:.5}"
    );
    assert!(order >= 1.8, "order {order}: {errors:?}");
    assert!(
        (extrapolated - DEVELOPED).abs() <= (peaks[1] - extrapolated).abs(),
        "{extrapolated} vs {DEVELOPED}"
    );
}

#[test]
fn open_ends_are_refused_in_place_on_short_lattices_and_beyond_the_mach_limit_by_name() {
    let op = Operator3::Bgk { tau: 0.8 };
    let open = OpenX {
        inlet: InletProfile3::Uniform { u: 0.05 },
        ramp_steps: 0,
        outlet: flowtank_fsi::lbm::Outlet::Pressure,
    };
    let mut one = Lbm3::<f32>::with_streaming(
        [8, 6, 6],
        op,
        Walls3::PERIODIC,
        [0.0; 3],
        Streaming::InPlace,
        DEFAULT_MEMORY_LIMIT_BYTES,
    )
    .unwrap();
    let e = one.set_open_x(open).unwrap_err();
    assert!(e.to_string().contains("streaming"), "{e}");
    let mut short = Lbm3::<f64>::new(3, 6, 6, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    assert!(
        short
            .set_open_x(open)
            .unwrap_err()
            .to_string()
            .contains("nx")
    );
    let mut lbm = Lbm3::<f64>::new(8, 6, 6, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    for (inlet, key) in [
        (InletProfile3::Uniform { u: 0.3 }, "inlet.u"),
        (InletProfile3::Duct { u_max: f64::NAN }, "inlet.u_max"),
    ] {
        let e = lbm
            .set_open_x(OpenX {
                inlet,
                ramp_steps: 0,
                outlet: flowtank_fsi::lbm::Outlet::Pressure,
            })
            .unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
    assert!(lbm.open_x().is_none());
}
