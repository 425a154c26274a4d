//! Fixed obstacles in the 3D lattice (`flowtank_fsi::lbm3d::obstacle`): the force by momentum
//! exchange against the drag of a simple cubic array of spheres in Stokes flow (Hasimoto 1959;
//! Sangani & Acrivos, Int. J. Multiphase Flow 8, 343, 1982), which the periodic box with one
//! sphere is, converging with the resolution; the momentum balance at steady state (the body
//! force on the fluid carried by the sphere); refusals by name.
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm3d::{DEFAULT_MEMORY_LIMIT_BYTES, Lbm3, Operator3, Shape3, Streaming, Walls3};
use std::f64::consts::PI;

/// Sangani & Acrivos (1982) eq. (4.7) with their Table 1 coefficients for the simple cubic
/// array: the drag on each sphere over Stokes' `6 pi mu a U` (`U` the superficial velocity),
/// `1 / (1 - 1.7601 c^(1/3) + c - 1.5593 c^2 + 3.9799 c^(8/3) - 3.0734 c^(10/3))` at volume
/// fraction `c` (accurate to 1e-3 below c = 0.2, their Table 2).
fn simple_cubic_drag(c: f64) -> f64 {
    1.0 / (1.0 - 1.7601 * c.cbrt() + c - 1.5593 * c * c + 3.9799 * c.powf(8.0 / 3.0)
        - 3.0734 * c.powf(10.0 / 3.0))
}

/// A sphere of radius `0.2 l` in a periodic `l`³ box under a body force along x, TRT (the wall
/// position of its bounce-back independent of the viscosity), to steady Stokes flow:
/// (measured drag over the Sangani-Acrivos drag at the measured superficial velocity, the
/// momentum balance `|F_x - g N_fluid| / (g N_fluid)`).
fn sphere_array(l: usize, rule: WallRule) -> (f64, f64) {
    let op = Operator3::trt(0.8);
    let nu = op.viscosity();
    let g = 1e-7;
    let mut lbm = Lbm3::<f64>::new(l, l, l, op, Walls3::PERIODIC, [g, 0.0, 0.0]).unwrap();
    let a = 0.2 * l as f64;
    // off the lattice's symmetry points, so that the links are cut at every fraction
    let centre = [
        0.5 * l as f64 + 0.31,
        0.5 * l as f64 - 0.17,
        0.5 * l as f64 + 0.07,
    ];
    lbm.set_obstacles(&[Shape3::Sphere { centre, radius: a }], rule)
        .unwrap();
    // the slowest viscous mode of the box decays as exp(-nu (2 pi / l)^2 t): 40 e-folds
    let steps = (40.0 / (nu * (2.0 * PI / l as f64).powi(2))).ceil() as u64;
    lbm.run(steps);
    let f = lbm.macroscopic();
    let t = lbm.obstacles().unwrap();
    let cells = lbm.cells();
    let fluid = t.fluid_cells() as f64;
    let u_sup: f64 = (0..cells)
        .filter(|&c| !t.is_solid(c))
        .map(|c| f.rho[c] * f.velocity(c)[0])
        .sum::<f64>()
        / cells as f64;
    let fx = lbm.obstacle_forces()[0][0];
    let phi = 4.0 / 3.0 * PI * a.powi(3) / cells as f64;
    // Sangani & Acrivos drive the array by a mean pressure gradient G, which pushes on the
    // spheres' volume too: their drag is G l^3, where the same flow driven by a body force on
    // the fluid alone transmits g (1 - phi) l^3 to the sphere
    let drag = fx / (1.0 - phi);
    let stokes = 6.0 * PI * nu * a * u_sup * simple_cubic_drag(phi);
    let balance = (fx - g * fluid).abs() / (g * fluid);
    eprintln!(
        "l = {l} {rule:?}: {} cut links, phi {phi:.4}, drag {fx:.4e} vs Sangani-Acrivos \
         {stokes:.4e} (ratio {:.4}), momentum balance {balance:.2e}",
        t.link_count(),
        drag / stokes
    );
    (drag / stokes, balance)
}

#[test]
fn the_drag_of_a_periodic_sphere_array_converges_to_sangani_and_acrivos() {
    // measured here: Bouzidi 2.45 % low at 16 cells, 1.53 % at 24, 0.49 % at 32; central
    // linear 0.96 %, 0.78 %, 0.01 % (the cut fractions change irregularly with the radius, so
    // the order between neighbouring grids scatters)
    for rule in [WallRule::Bouzidi, WallRule::CentralLinear] {
        let (coarse, b0) = sphere_array(16, rule);
        let (fine, b1) = sphere_array(32, rule);
        let (e0, e1) = ((coarse - 1.0).abs(), (fine - 1.0).abs());
        let order = (e0 / e1).ln() / 2.0_f64.ln();
        eprintln!("{rule:?}: errors {e0:.2e}, {e1:.2e}, observed order {order:.2}");
        // at least first order over the doubling (the interpolated walls are second order)
        assert!(order >= 1.0, "{rule:?}: {e0} -> {e1}");
        // interpolated bounce-back does not conserve momentum exactly (it leaks mass); at
        // steady state the sphere must still carry the body force on the fluid to better than
        // the coarse grid's drag error, or the comparison above would measure the leak
        assert!(
            b0 < e0 && b1 < e0,
            "{rule:?}: balance {b0:e} {b1:e} vs {e0:e}"
        );
    }
}

#[test]
fn obstacles_are_refused_in_place_and_degenerate_shapes_by_name() {
    let op = Operator3::Bgk { tau: 0.8 };
    let mut one = Lbm3::<f32>::with_streaming(
        [8, 8, 8],
        op,
        Walls3::PERIODIC,
        [0.0; 3],
        Streaming::InPlace,
        DEFAULT_MEMORY_LIMIT_BYTES,
    )
    .unwrap();
    let sphere = Shape3::Sphere {
        centre: [4.0; 3],
        radius: 2.0,
    };
    let e = one.set_obstacles(&[sphere], WallRule::Bouzidi).unwrap_err();
    assert!(e.to_string().contains("streaming"), "{e}");
    let mut lbm = Lbm3::<f64>::new(8, 8, 8, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    for bad in [
        Shape3::Sphere {
            centre: [4.0; 3],
            radius: 0.0,
        },
        Shape3::Cuboid {
            min: [1.0; 3],
            max: [1.0, 5.0, 5.0],
        },
        Shape3::Cuboid {
            min: [-1.0; 3],
            max: [9.0; 3],
        },
    ] {
        let e = lbm
            .set_obstacles(&[sphere, bad], WallRule::Bouzidi)
            .unwrap_err();
        assert!(e.to_string().contains("obstacle"), "{e}");
    }
    assert!(lbm.obstacles().is_none());
}
