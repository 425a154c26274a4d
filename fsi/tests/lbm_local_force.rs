//! Local force densities on the CPU lattice (`Lbm::set_local_forces`, the entry point of the
//! immersed boundary's spread forces): the same answer as a uniform force where they are the
//! same force, exact momentum gain, and refusals that name the cause.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::lattice::{CX, CY};
use flowtank_fsi::lbm::{Boundaries, Channel, Lbm, LbmError, Operator, Outlet, Shape};

fn momentum(l: &Lbm<f64>) -> [f64; 2] {
    let planes = l.populations().planes();
    let mut j = [0.0; 2];
    for (i, p) in planes.iter().enumerate() {
        let s: f64 = p.iter().sum();
        j[0] += f64::from(CX[i]) * s;
        j[1] += f64::from(CY[i]) * s;
    }
    j
}

/// A 40 x 20 channel with a Bouzidi cylinder of radius 4 about (20, 10), closed walls, no
/// inlet: cell (24, 9) is next to the cylinder (a boundary-pass cell), (20, 10) inside it.
fn cylinder_channel() -> Channel {
    Channel {
        walls: Boundaries::ChannelWalls,
        inlet: None,
        outlet: Outlet::Pressure,
        obstacles: vec![Shape::Circle {
            center: [20.0, 10.0],
            radius: 4.0,
        }],
        sponge: None,
        wall_rule: WallRule::Bouzidi,
    }
}

#[test]
fn a_local_force_everywhere_is_the_uniform_force_bit_for_bit() {
    let (nx, ny) = (24, 16);
    for op in [
        Operator::Bgk { tau: 0.8 },
        Operator::Trt {
            tau: 0.7,
            magic: 0.25,
        },
        Operator::SmagorinskyBgk {
            tau: 0.52,
            smagorinsky_constant: 0.1,
        },
    ] {
        let g = [2e-5, -1e-5];
        let init = |x: usize, y: usize| {
            (
                1.0,
                0.01 * (y as f64 * 0.4).sin(),
                0.02 * (x as f64 * 0.3).cos(),
            )
        };
        let mut uniform = Lbm::<f64>::new(nx, ny, op, Boundaries::ChannelWalls, g).unwrap();
        uniform.init_equilibrium(init);
        let mut local = Lbm::<f64>::new(nx, ny, op, Boundaries::ChannelWalls, [0.0; 2]).unwrap();
        local.init_equilibrium(init);
        let all: Vec<((usize, usize), [f64; 2])> = (0..ny)
            .flat_map(|y| (0..nx).map(move |x| ((x, y), g)))
            .collect();
        local.set_local_forces(&all).unwrap();
        uniform.run(100);
        local.run(100);
        assert_eq!(
            uniform.populations().planes(),
            local.populations().planes(),
            "{}",
            op.name()
        );
        // the Guo half force enters u as (j + F/2)/rho there and j/rho + (F/2)/rho here
        let (a, b) = (uniform.macroscopic(), local.macroscopic());
        for (p, q) in a.ux.iter().zip(&b.ux).chain(a.uy.iter().zip(&b.uy)) {
            assert!((p - q).abs() < 1e-15, "{p} vs {q}");
        }
    }
}

#[test]
fn the_lattice_gains_exactly_the_local_force_per_step() {
    let n = 32;
    let mut l = Lbm::<f64>::new(
        n,
        n,
        Operator::Bgk { tau: 0.8 },
        Boundaries::Periodic,
        [0.0; 2],
    )
    .unwrap();
    let forces = [
        ((3, 4), [1e-5, -2e-5]),
        ((20, 17), [-3e-6, 4e-6]),
        ((20, 17), [1e-6, 0.0]), // two entries on one cell add up
    ];
    l.set_local_forces(&forces).unwrap();
    assert_eq!(l.local_forces().len(), 2);
    let total = [1e-5 - 3e-6 + 1e-6, -2e-5 + 4e-6];
    let m0 = l.total_mass();
    let steps = 200;
    l.run(steps);
    let j = momentum(&l);
    for k in 0..2 {
        let expected = steps as f64 * total[k];
        // f64 round-off of summing 9 x 1024 populations of ~0.1: ~1e-13
        assert!(
            (j[k] - expected).abs() < 2e-12,
            "component {k}: {} vs {expected}",
            j[k]
        );
    }
    // and the mass is untouched
    let mass = l.total_mass();
    assert!((mass - m0).abs() < 1e-11 * m0, "{mass} vs {m0}");
}

#[test]
fn bad_local_forces_are_refused_by_cause_and_change_nothing() {
    let channel = cylinder_channel();
    let mut l = Lbm::<f64>::channel(40, 20, Operator::Bgk { tau: 0.8 }, channel, [0.0; 2]).unwrap();
    l.set_local_forces(&[((5, 5), [1e-5, 0.0])]).unwrap();
    let refuse = |l: &mut Lbm<f64>, cell: (usize, usize), f: [f64; 2], what: &str| match l
        .set_local_forces(&[cell, (5, 6)].map(|c| (c, f)))
    {
        Err(LbmError::InvalidParameter { name, expected, .. }) => {
            let msg = format!("{name}: {expected}");
            assert!(msg.contains(what), "{msg}");
        }
        other => panic!("{cell:?} {f:?}: expected a refusal, got {other:?}"),
    };
    refuse(&mut l, (40, 3), [1e-5, 0.0], "inside the lattice");
    refuse(&mut l, (7, 3), [f64::NAN, 0.0], "finite");
    refuse(&mut l, (20, 10), [1e-5, 0.0], "not inside an obstacle");
    // the earlier set stays
    assert_eq!(l.local_forces(), &[(5 * 40 + 5, [1e-5, 0.0])]);
}

/// A cell next to a Bouzidi cylinder takes its local force in the boundary pass (what keeps a
/// beam clamped to the cylinder closed): one step from rest, the forced lattice's momentum
/// exceeds the unforced twin's by exactly the force (the obstacle's exchange of that step reads
/// the same pre-step populations in both), and its mass is the same.
#[test]
fn a_boundary_cell_gains_exactly_its_local_force() {
    let channel = cylinder_channel();
    let op = Operator::Trt {
        tau: 0.6,
        magic: 0.25,
    };
    let mut plain = Lbm::<f64>::channel(40, 20, op, channel.clone(), [0.0; 2]).unwrap();
    let mut forced = Lbm::<f64>::channel(40, 20, op, channel, [0.0; 2]).unwrap();
    // the cell just outside the cylinder (radius 4 about (20, 10)): a boundary-pass cell
    let cell = (24, 9);
    assert!(forced.domain().unwrap().is_boundary_cell(cell.0, cell.1));
    let f = [3e-5, -2e-5];
    forced.set_local_forces(&[(cell, f)]).unwrap();
    plain.step();
    forced.step();
    let (a, b) = (momentum(&plain), momentum(&forced));
    for k in 0..2 {
        let gained = b[k] - a[k];
        // f64 round-off of summing 9 x 800 populations of ~0.1: ~1e-14
        assert!(
            (gained - f[k]).abs() < 1e-13,
            "component {k}: {gained:e} vs {:e}",
            f[k]
        );
    }
    let dm = forced.total_mass() - plain.total_mass();
    assert!(dm.abs() < 1e-15 * plain.total_mass(), "mass {dm:e}");
}
