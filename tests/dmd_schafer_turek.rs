//! The DMD of a wake flowtank's own lattice computes: Schäfer–Turek 2D-2 (the cylinder in the
//! channel at Re 100, its vortex street), the cross-stream velocity behind the cylinder
//! sampled as snapshots. The leading oscillatory pair of DMD modes must sit at the shedding
//! frequency that the lift's zero crossings give in the same run, the next at twice it (the
//! street's first harmonic), and the Strouhal number within the benchmark's interval. 20
//! cells per diameter (440 x 82 cells, u_max 0.1 in lattice units), 8 s to a developed
//! street, then u_y over 0.3 <= x < 1.2 m every 40 steps (25 frames a period) for 120 frames
//! (4.8 periods): about 10 s on one core. Measured: DMD 2.97805 Hz, the lift 2.97808 Hz, the
//! next pair at 5.95611 Hz, St 0.2978.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank::analysis::dmd::{DmdOptions, dmd};
use flowtank_fsi::lbm::{Outlet, Placement, Precision};
use flowtank_validation::lbm::schafer_turek::{DIAMETER_M, Setup};

#[test]
fn the_wake_of_schafer_turek_2d_2_has_its_leading_modes_at_the_shedding_frequency_and_twice_it() {
    let setup = Setup {
        cells_per_diameter: 20,
        max_velocity_lattice: 0.1,
        trt_magic: Some(0.25),
        reynolds: 100.0,
        outlet: Outlet::Convective,
    };
    let mut lbm = setup.build(&Placement::Cpu(Precision::F64)).unwrap();
    let dt_s = setup.dt_s();
    let (nx, ny) = (lbm.nx(), lbm.ny());
    let developed = (8.0 / dt_s).round() as u64;
    lbm.run(developed).unwrap();
    let every = 40u64;
    let frames = 120;
    let x0 = (0.3 / setup.dx_m()) as usize;
    let x1 = ((1.2 / setup.dx_m()) as usize).min(nx);
    let mut snapshots: Vec<Vec<f64>> = Vec::new();
    let mut lift = Vec::new();
    for _ in 0..frames {
        let f = lbm.macroscopic().unwrap();
        snapshots.push(
            (0..ny)
                .flat_map(|j| (x0..x1).map(move |i| (i, j)))
                .map(|(i, j)| f.uy[j * nx + i])
                .collect(),
        );
        for forces in lbm.run_recording_forces(every).unwrap() {
            lift.push(forces[0][1]);
        }
    }
    let mean = lift.iter().sum::<f64>() / lift.len() as f64;
    let crossings: Vec<f64> = lift
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] < mean && w[1] >= mean)
        .map(|(k, w)| k as f64 + (mean - w[0]) / (w[1] - w[0]))
        .collect();
    assert!(
        crossings.len() >= 4,
        "no developed shedding: {} crossings",
        crossings.len()
    );
    let period_steps =
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let f_lift_hz = 1.0 / (period_steps * dt_s);
    let views: Vec<&[f64]> = snapshots.iter().map(Vec::as_slice).collect();
    let d = dmd(&views, every as f64 * dt_s, &DmdOptions::default()).unwrap();
    // the oscillatory groups (positive frequency) in the order of their energy
    let mut oscillatory: Vec<_> = d.modes.iter().filter(|m| m.frequency_hz > 0.0).collect();
    oscillatory.sort_by_key(|m| m.energy_rank);
    let (first, second) = (oscillatory[0], oscillatory[1]);
    // the crossing estimate's error: linear interpolation of a sampled sine over ~5 periods,
    // well under 1e-4 of the period; 1e-3 bounds both estimators' differences
    assert!(
        (first.frequency_hz - f_lift_hz).abs() < 1e-3 * f_lift_hz,
        "leading pair at {} Hz, the lift sheds at {f_lift_hz} Hz",
        first.frequency_hz
    );
    assert!(
        (second.frequency_hz - 2.0 * first.frequency_hz).abs() < 1e-3 * first.frequency_hz,
        "the next pair at {} Hz, not twice {} Hz",
        second.frequency_hz,
        first.frequency_hz
    );
    // a limit cycle: neither grows nor decays (1 % over a second)
    for m in [first, second] {
        assert!(m.growth_rate_1_s.abs() < 0.01, "{m:?}");
    }
    // St = f D / U_mean, U_mean = 1 m/s at Re 100: the benchmark's interval (Schäfer & Turek
    // 1996, 0.295-0.305), which this grid's shedding meets
    let st = first.frequency_hz * DIAMETER_M / 1.0;
    assert!((0.295..=0.305).contains(&st), "St {st}");
}
