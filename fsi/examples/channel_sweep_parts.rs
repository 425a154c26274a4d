//! What each part of the 2D tank's channel adds to the lattice sweep (issue 18): the
//! `paper-flow-sweep-lbm` grid (600 x 300, f32, regularised Smagorinsky BGK) as a bare box with
//! free-slip walls, then with the inlet and the pressure outlet, the absorbing layers (25 and
//! 100 columns), seeded inflow turbulence, and local forces on 805 cells (a body's band of
//! immersed-boundary cells), each its own lattice, stepped in turns in batches of 20 steps so
//! that the machine's drift hits all alike; per lattice step, the fastest and the median batch.
//!
//! ```text
//! cargo run --release -p flowtank-fsi --example channel_sweep_parts
//! ```

use std::error::Error;
use std::time::Instant;

use flowtank_fsi::lbm::Lbm;
use flowtank_fsi::lbm::boundaries::Boundaries;
use flowtank_fsi::lbm::collision::Operator;
use flowtank_fsi::lbm::domain::{Channel, Outlet, Sponge, WallRule};
use flowtank_fsi::lbm::inlet::{Inlet, Profile, Turbulence};

/// The parts a set-up has.
#[derive(Clone, Copy)]
struct Parts {
    open_ends: bool,
    layers: bool,
    turbulence: bool,
    local_forces: bool,
}

fn build(p: Parts) -> Result<Lbm<f32>, Box<dyn Error>> {
    let (nx, ny) = (600, 300);
    let op = Operator::RegularizedSmagorinskyBgk {
        tau: 0.5001,
        smagorinsky_constant: 0.17,
    };
    let walls = Boundaries::FreeSlipWalls;
    let mut lbm = if p.open_ends {
        let channel = Channel {
            walls,
            inlet: Some(Inlet {
                profile: Profile::Uniform { velocity: 0.05 },
                ramp_steps: 0,
                turbulence: p.turbulence.then_some(Turbulence {
                    intensity: 0.02,
                    length_scale: 20.0,
                    seed: 1,
                }),
            }),
            outlet: Outlet::Pressure,
            obstacles: vec![],
            sponge: p.layers.then_some(Sponge {
                inlet_cells: 25,
                outlet_cells: 100,
                strength: 0.1,
            }),
            wall_rule: WallRule::Bouzidi,
        };
        Lbm::<f32>::channel(nx, ny, op, channel, [0.0; 2])?
    } else {
        Lbm::<f32>::new(nx, ny, op, walls, [0.0; 2])?
    };
    if p.local_forces {
        let cells: Vec<((usize, usize), [f64; 2])> = (150..265)
            .flat_map(|x| (145..152).map(move |y| ((x, y), [1e-6, 1e-6])))
            .collect();
        lbm.set_local_forces(&cells)?;
    }
    lbm.run(20);
    Ok(lbm)
}

fn main() -> Result<(), Box<dyn Error>> {
    let none = Parts {
        open_ends: false,
        layers: false,
        turbulence: false,
        local_forces: false,
    };
    let setups = [
        ("bare box, free-slip walls", none),
        (
            "+ inlet and pressure outlet",
            Parts {
                open_ends: true,
                ..none
            },
        ),
        (
            "+ absorbing layers",
            Parts {
                open_ends: true,
                layers: true,
                ..none
            },
        ),
        (
            "+ inflow turbulence",
            Parts {
                open_ends: true,
                layers: true,
                turbulence: true,
                ..none
            },
        ),
        (
            "+ local forces on 805 cells",
            Parts {
                open_ends: true,
                layers: true,
                turbulence: true,
                local_forces: true,
            },
        ),
    ];
    let mut lattices = setups
        .iter()
        .map(|(_, p)| build(*p))
        .collect::<Result<Vec<_>, _>>()?;
    let mut times = vec![Vec::new(); setups.len()];
    for _ in 0..30 {
        for (lbm, t) in lattices.iter_mut().zip(&mut times) {
            let start = Instant::now();
            lbm.run(20);
            t.push(start.elapsed().as_secs_f64() / 20.0 * 1e3);
        }
    }
    for ((name, _), t) in setups.iter().zip(&mut times) {
        t.sort_by(f64::total_cmp);
        println!(
            "{name:30} fastest {:.3} ms, median {:.3} ms per lattice step",
            t[0],
            t[t.len() / 2]
        );
    }
    Ok(())
}
