//! An immersed cylinder in the Schäfer-Turek 2D-1 channel (Re 20, 20 cells per diameter): the
//! drag the coupled step reports against the benchmark's c_D (Schäfer & Turek 1996: 5.57-5.59),
//! the no-slip error the forcing leaves, and Newton's third law between fluid and body.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::coupling::{ImmersedBody, step_with_body};
use flowtank_fsi::ibm::{DeltaKernel, ForcingScheme, Markers};
use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::{Boundaries, Channel, Inlet, Lbm, Operator, Outlet, Profile};

#[test]
fn an_immersed_cylinder_has_the_benchmark_drag() {
    let d = 20.0;
    let (nx, ny) = (440, 82);
    let u_max = 0.1;
    let u_mean = 2.0 / 3.0 * u_max;
    let nu = u_mean * d / 20.0;
    let op = Operator::IncompressibleTrt {
        tau: 3.0 * nu + 0.5,
        magic: 0.25,
    };
    let profile = Profile::Parabolic {
        max_velocity: u_max,
    };
    let channel = Channel {
        walls: Boundaries::ChannelWalls,
        inlet: Some(Inlet {
            profile,
            ramp_steps: 0,
            turbulence: None,
        }),
        outlet: Outlet::Pressure,
        obstacles: vec![],
        sponge: None,
        wall_rule: WallRule::Bouzidi,
    };
    let mut lbm = Lbm::<f64>::channel(nx, ny, op, channel, [0.0; 2]).unwrap();
    lbm.init_equilibrium(|_, y| (1.0, profile.at(y as f64 + 0.5, ny as f64), 0.0));
    // the cylinder (0.2, 0.2) m, D = 0.1 m, at dx = D / 20: centre (40, 40) in cells
    let (cx, cy, r) = (40.0, 40.0, 0.5 * d);
    let circle: Vec<[f64; 2]> = (0..=400)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 400.0;
            [cx + r * a.cos(), cy + r * a.sin()]
        })
        .collect();
    let markers = Markers::from_polyline(&circle, 1.0).unwrap();
    let n = markers.len();
    let body = ImmersedBody {
        markers,
        kernel: DeltaKernel::FourPoint,
        iterations: 3,
        scheme: ForcingScheme::ConjugateResidual,
    };
    let still = vec![[0.0; 2]; n];
    let c_d = |f: [f64; 2]| f[0] / (0.5 * u_mean * u_mean * d);
    let mut history = Vec::new();
    let mut last = None;
    for _ in 0..9000 {
        let s = step_with_body(&mut lbm, &body, &still).unwrap();
        history.push(c_d(s.force_on_body));
        last = Some(s);
    }
    let last = last.unwrap();
    let now = history[history.len() - 1];
    let before = history[history.len() - 1001];
    eprintln!(
        "immersed cylinder, 20 cells/D, {n} markers: c_D {now:.4} (1000 steps before {before:.4}), \
         no-slip error {:.2e} of U_mean",
        last.no_slip_error / u_mean
    );
    assert!(
        (now - before).abs() / now < 5e-3,
        "not steady: {before} -> {now}"
    );
    // the diffuse interface thickens the cylinder by about a cell: a few per cent high at 20
    // cells (measured 5.88, +5.4 %; the Bouzidi cylinder gives 5.58 at the same resolution)
    assert!((now - 5.58).abs() / 5.58 < 0.08, "c_D {now}");
    assert!(last.no_slip_error < 1e-2 * u_mean, "{}", last.no_slip_error);
    // Newton's third law: the body's force is the markers' force per length times ds
    let ds = body.markers.ds();
    let from_markers: f64 = last.force_per_length.iter().map(|f| f[0] * ds).sum();
    assert!((from_markers - last.force_on_body[0]).abs() < 1e-10 * from_markers.abs());
    // and the lattice gained minus that momentum in the last step's forcing (its local forces)
    let spread: f64 = lbm.local_forces().iter().map(|(_, f)| f[0]).sum();
    assert!((spread + last.force_on_body[0]).abs() < 1e-12);
}
