//! Validation of the CPU lattice-Boltzmann core against independent references.
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm::reference::{ShearLayer, TaylorGreen, taylor_green_error};
use flowtank_fsi::lbm::units::{MACH_MAX, OperatorKind};
use flowtank_fsi::lbm::{
    Boundaries, Lbm, LbmError, Operator, PhysicalChannel, Precision, bench_lbm,
};
use std::f64::consts::PI;

/// Steady Poiseuille flow between half-way bounce-back walls (at y = -1/2 and ny - 1/2),
/// driven by a Guo body force g: the lattice solution is the exact parabola
/// `u(y) = g/(2 nu) (y + 1/2)(ny - 1/2 - y)` plus a uniform slip
/// `u_s = g (16 Lambda - 3) / (24 nu)`, Lambda = (tau - 1/2)^2 for BGK, i.e.
/// `u_s = g (16 tau^2 - 16 tau + 1) / (24 nu)` (He, Zou, Luo & Dembo, J. Stat. Phys. 87, 1997;
/// Ginzburg & d'Humieres, PRE 68, 2003). Returns the largest error relative to the peak.
fn poiseuille_error(operator: Operator, ny: usize, with_slip: bool) -> f64 {
    let g = 1e-6;
    let nu = operator.viscosity();
    // the slowest transient decays as exp(-nu pi^2 t / ny^2): run 35 of its e-folding times
    let steps = (35.0 * (ny * ny) as f64 / (PI * PI * nu)) as u64;
    let mut lbm = Lbm::<f64>::new(4, ny, operator, Boundaries::ChannelWalls, [g, 0.0]).unwrap();
    lbm.run(steps);
    let fields = lbm.macroscopic();
    let slip = if with_slip {
        g * (16.0 * operator.magic() - 3.0) / (24.0 * nu)
    } else {
        0.0
    };
    let h = ny as f64;
    let peak = g * h * h / (8.0 * nu);
    let mut worst = 0.0_f64;
    let drho = fields
        .rho
        .iter()
        .map(|r| (r - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(drho < 1e-10, "density uniform: {drho:e}");
    for y in 0..ny {
        let yc = y as f64 + 0.5;
        let exact = g / (2.0 * nu) * yc * (h - yc) + slip;
        for x in 0..4 {
            let c = y * 4 + x;
            worst = worst.max((fields.ux[c] - exact).abs() / peak);
            worst = worst.max(fields.uy[c].abs() / peak);
        }
    }
    worst
}

#[test]
fn poiseuille_bgk_matches_parabola_with_known_slip() {
    for tau in [0.6, 0.8, 1.0, 1.5] {
        let e = poiseuille_error(Operator::Bgk { tau }, 20, true);
        eprintln!("Poiseuille BGK tau = {tau}: max error / peak = {e:.3e}");
        assert!(e < 1e-9, "tau = {tau}: error {e:e}");
    }
}

#[test]
fn poiseuille_bgk_slip_is_visible() {
    // the reference without its slip term misses by far more than 1e-9 away from tau = 0.933
    let e = poiseuille_error(Operator::Bgk { tau: 1.5 }, 20, false);
    eprintln!("Poiseuille BGK tau = 1.5 against the no-slip parabola: {e:.3e}");
    assert!(e > 1e-3, "{e:e}");
}

#[test]
fn poiseuille_trt_exact_wall_and_general_magic() {
    for (tau, magic) in [
        (0.7, MAGIC_EXACT_WALL),
        (1.2, MAGIC_EXACT_WALL),
        (0.8, 0.25),
    ] {
        let e = poiseuille_error(Operator::Trt { tau, magic }, 20, true);
        eprintln!("Poiseuille TRT tau = {tau}, Lambda = {magic}: max error / peak = {e:.3e}");
        assert!(e < 1e-9, "tau = {tau}, Lambda = {magic}: error {e:e}");
    }
}

fn check_second_order(operator: Operator) {
    let ns = [32, 64, 128];
    let errors: Vec<f64> = ns
        .iter()
        .map(|&n| taylor_green_error(n, operator).unwrap())
        .collect();
    for (i, w) in errors.windows(2).enumerate() {
        let order = (w[0] / w[1]).log2();
        eprintln!(
            "Taylor-Green {}: N = {} -> {}: errors {:.3e} -> {:.3e}, order {order:.3}",
            operator.name(),
            ns[i],
            ns[i + 1],
            w[0],
            w[1]
        );
        assert!((1.9..=2.1).contains(&order), "observed order {order}");
    }
}

#[test]
fn taylor_green_bgk_second_order() {
    check_second_order(Operator::Bgk { tau: 0.8 });
}

#[test]
fn taylor_green_trt_second_order() {
    check_second_order(Operator::Trt {
        tau: 0.8,
        magic: 0.25,
    });
}

fn wavy_start(lbm: &mut Lbm<f64>) {
    let (nx, ny) = (lbm.nx() as f64, lbm.ny() as f64);
    lbm.init_equilibrium(|x, y| {
        let (x, y) = (x as f64, y as f64);
        (
            1.0 + 0.01 * (2.0 * PI * (x / nx + 2.0 * y / ny)).sin(),
            0.05 * (2.0 * PI * 3.0 * y / ny).sin(),
            0.03 * (2.0 * PI * 2.0 * x / nx).cos(),
        )
    });
}

#[test]
fn mass_is_conserved_to_round_off() {
    let cases = [
        (Operator::Bgk { tau: 0.6 }, Boundaries::Periodic, [0.0, 0.0]),
        (
            Operator::Trt {
                tau: 0.55,
                magic: 0.25,
            },
            Boundaries::Periodic,
            [1e-5, -2e-5],
        ),
        (
            Operator::Bgk { tau: 0.9 },
            Boundaries::ChannelWalls,
            [1e-5, 0.0],
        ),
    ];
    for (op, b, force) in cases {
        let mut lbm = Lbm::<f64>::new(67, 45, op, b, force).unwrap();
        wavy_start(&mut lbm);
        let m0 = lbm.total_mass();
        lbm.run(500);
        let m1 = lbm.total_mass();
        let rel = (m1 - m0).abs() / m0;
        eprintln!(
            "mass {} {b:?}: relative drift {rel:.3e} after 500 steps",
            op.name()
        );
        assert!(rel < 1e-13, "{op:?} {b:?}: drift {rel:e}");
        assert!(lbm.is_finite());
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut lbm = Lbm::<f64>::new(
                64,
                40,
                Operator::Bgk { tau: 0.7 },
                Boundaries::Periodic,
                [0.0; 2],
            )
            .unwrap();
            wavy_start(&mut lbm);
            lbm.run(50);
            (lbm.total_mass().to_bits(), lbm.macroscopic())
        })
    };
    let (m1, f1) = run(1);
    let (m2, f2) = run(2);
    assert_eq!(m1, m2);
    assert_eq!(f1, f2);
}

#[test]
fn f32_tracks_f64() {
    let op = Operator::Bgk { tau: 0.8 };
    let mut a = Lbm::<f64>::new(32, 32, op, Boundaries::Periodic, [0.0; 2]).unwrap();
    let mut b = Lbm::<f32>::new(32, 32, op, Boundaries::Periodic, [0.0; 2]).unwrap();
    let init = |x: usize, y: usize| {
        let k = 2.0 * PI / 32.0;
        (
            1.0,
            0.02 * (k * y as f64).sin(),
            0.02 * (k * x as f64).cos(),
        )
    };
    a.init_equilibrium(init);
    b.init_equilibrium(init);
    a.run(200);
    b.run(200);
    let (fa, fb) = (a.macroscopic(), b.macroscopic());
    let worst = fa
        .ux
        .iter()
        .zip(&fb.ux)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-5, "f32 vs f64: {worst:e}");
}

#[test]
fn plane_stride_is_padded() {
    let p = flowtank_fsi::lbm::Populations::<f32>::new(1024, 1024);
    assert_ne!(p.plane_stride(), 1024 * 1024);
    assert!(!p.plane_stride().is_power_of_two());
    assert_eq!(
        p.plane_stride() * 4 % 64,
        0,
        "planes stay cache-line aligned to each other"
    );
}

fn water_channel(cells: usize, lattice_velocity: f64) -> PhysicalChannel {
    PhysicalChannel {
        length_m: 2.0,
        height_m: 0.5,
        cells_across: cells,
        viscosity_m2_s: 1.0e-6,
        velocity_m_s: 0.2,
        lattice_velocity,
    }
}

#[test]
fn units_round_trip_and_checks() {
    let u = water_channel(256, 0.05)
        .lattice_units(OperatorKind::Trt { magic: 0.25 })
        .unwrap();
    assert_eq!((u.nx, u.ny), (1024, 256));
    assert!((u.velocity_to_lattice(0.2) - 0.05).abs() < 1e-15);
    assert!((u.velocity_to_physical(u.velocity_to_lattice(0.13)) - 0.13).abs() < 1e-15);
    assert!((u.reynolds - 1e5).abs() < 1e-6);
    assert!(!u.mach_warning);
    let tau = u.operator.tau();
    assert!((tau - (0.5 + 3.0 * u.nu_lattice)).abs() < 1e-15);
    // Mach: warning above 0.1, refused above 0.3
    let w = water_channel(256, 0.1)
        .lattice_units(OperatorKind::Trt { magic: 0.25 })
        .unwrap();
    assert!(w.mach_warning);
    let e = water_channel(256, 0.2)
        .lattice_units(OperatorKind::Bgk)
        .unwrap_err();
    assert!(matches!(e, LbmError::Mach { limit, .. } if limit == MACH_MAX));
    assert!(e.to_string().contains("lattice_velocity"));
    // water at Re 1e5 on 256 cells: tau - 1/2 ~ 4e-4, too close for BGK, fine for TRT
    let e = water_channel(256, 0.05)
        .lattice_units(OperatorKind::Bgk)
        .unwrap_err();
    assert!(
        matches!(
            e,
            LbmError::Tau {
                operator: "bgk",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("resolution"));
    let e = water_channel(4, 0.05)
        .lattice_units(OperatorKind::Bgk)
        .unwrap_err();
    assert!(matches!(
        e,
        LbmError::Resolution {
            name: "cells_across",
            ..
        }
    ));
    let mut bad = water_channel(64, 0.05);
    bad.viscosity_m2_s = -1.0;
    let e = bad.lattice_units(OperatorKind::Bgk).unwrap_err();
    assert!(e.to_string().contains("viscosity_m2_s"));
    assert!(Operator::Bgk { tau: 0.5 }.validate().is_err());
    assert!(
        Lbm::<f32>::new(
            2,
            8,
            Operator::Bgk { tau: 0.6 },
            Boundaries::Periodic,
            [0.0; 2]
        )
        .is_err()
    );
}

#[test]
fn bench_reports_consistent_numbers() {
    let b = bench_lbm(128, 64, 1, Operator::Bgk { tau: 0.6 }, Precision::F32, 4).unwrap();
    assert_eq!(b.bytes_per_update, 72);
    assert!(b.mlups > 0.0 && b.copy_gb_s > 0.0);
    assert!((b.roofline_fraction - b.effective_gb_s / b.copy_gb_s).abs() < 1e-12);
    assert!(bench_lbm(128, 64, 0, Operator::Bgk { tau: 0.6 }, Precision::F32, 4).is_err());
    // two lattices of 9 f32 planes of 128 x 64 cells plus a 192-byte pad each; in place one
    let pads = 9.0 * 192.0 / (128.0 * 64.0);
    assert!(
        (b.bytes_per_cell - 2.0 * (36.0 + pads)).abs() < 1e-9,
        "{b:?}"
    );
    let one = flowtank_fsi::lbm::bench::bench_lbm_streaming(
        128,
        64,
        1,
        Operator::Bgk { tau: 0.6 },
        Precision::F32,
        flowtank_fsi::lbm::Streaming::InPlace,
        4,
    )
    .unwrap();
    assert_eq!(one.bytes_per_update, 72);
    assert!((one.bytes_per_cell - (36.0 + pads)).abs() < 1e-9, "{one:?}");
}

#[test]
fn smagorinsky_with_zero_constant_is_bgk() {
    let n = 32;
    let tau = 0.8;
    for force in [[0.0, 0.0], [1e-5, -2e-5]] {
        let run = |op: Operator| {
            let mut lbm = Lbm::<f64>::new(n, n, op, Boundaries::Periodic, force).unwrap();
            let tg = TaylorGreen { n, u0: 0.05 };
            lbm.init_equilibrium(|x, y| tg.initial(x, y));
            lbm.run(200);
            lbm
        };
        let bgk = run(Operator::Bgk { tau });
        let les = run(Operator::SmagorinskyBgk {
            tau,
            smagorinsky_constant: 0.0,
        });
        let mut worst = 0.0_f64;
        for (a, b) in bgk
            .populations()
            .planes()
            .iter()
            .zip(les.populations().planes().iter())
        {
            for (x, y) in a.iter().zip(b.iter()) {
                worst = worst.max((x - y).abs());
            }
        }
        assert!(
            worst <= 1e-14,
            "force {force:?}: max |f_bgk - f_les| = {worst:e}"
        );
    }
    // a positive constant adds dissipation: the flow decays faster than with BGK
    let energy = |op: Operator| {
        let mut lbm = Lbm::<f64>::new(n, n, op, Boundaries::Periodic, [0.0, 0.0]).unwrap();
        let tg = TaylorGreen { n, u0: 0.05 };
        lbm.init_equilibrium(|x, y| tg.initial(x, y));
        lbm.run(200);
        kinetic_energy(&lbm)
    };
    let e_bgk = energy(Operator::Bgk { tau });
    let e_les = energy(Operator::SmagorinskyBgk {
        tau,
        smagorinsky_constant: 0.1,
    });
    assert!(e_les < e_bgk, "LES energy {e_les} vs BGK {e_bgk}");
    // tau bounds: strictly above 1/2, and a valid constant
    let les = |tau: f64, c: f64| Operator::SmagorinskyBgk {
        tau,
        smagorinsky_constant: c,
    };
    assert!(les(0.5001, 0.1).validate().is_ok());
    assert!(matches!(
        les(0.5, 0.1).validate(),
        Err(LbmError::Tau { .. })
    ));
    assert!(les(0.6, -0.1).validate().is_err());
    assert!(les(0.6, f64::NAN).validate().is_err());
    assert!(Operator::Bgk { tau: 0.5005 }.validate().is_err());
}

/// `sum_cells rho |u|^2 / 2`, or infinity when the state is not finite.
fn kinetic_energy(lbm: &Lbm<f64>) -> f64 {
    if !lbm.is_finite() {
        return f64::INFINITY;
    }
    let f = lbm.macroscopic();
    let e: f64 = (0..f.rho.len())
        .map(|c| 0.5 * f.rho[c] * (f.ux[c] * f.ux[c] + f.uy[c] * f.uy[c]))
        .sum();
    if e.is_finite() { e } else { f64::INFINITY }
}

/// Doubly periodic shear layer (Minion & Brown, J. Comput. Phys. 138, 1997: thickness
/// parameter 80, perturbation 0.05) on 64 x 64 at tau = 0.5005 (grid Reynolds number
/// u0 / nu = 600), u0 = 0.1. Plain BGK (here Smagorinsky with C_s = 0, bit-for-bit BGK as
/// checked above, because `Operator::Bgk` refuses tau this close to 1/2) blows up or gains
/// energy; Smagorinsky with C_s = 0.1 stays finite and its kinetic energy never exceeds the
/// initial value.
#[test]
fn smagorinsky_stabilises_under_resolved_shear_layer() {
    let n = 64;
    let (tau, u0, steps) = (0.5005, 0.1, 5000);
    let run = |c: f64| -> (f64, f64, u64) {
        let op = Operator::SmagorinskyBgk {
            tau,
            smagorinsky_constant: c,
        };
        let mut lbm = Lbm::<f64>::new(n, n, op, Boundaries::Periodic, [0.0, 0.0]).unwrap();
        let layer = ShearLayer { n, u0 };
        lbm.init_equilibrium(|x, y| layer.initial(x, y));
        let e0 = kinetic_energy(&lbm);
        let mut e_max = 0.0_f64;
        for s in 1..=steps {
            lbm.step();
            let e = kinetic_energy(&lbm);
            e_max = e_max.max(e);
            if !e.is_finite() {
                return (e0, e_max, s);
            }
        }
        (e0, e_max, steps)
    };
    let (e0, bgk_max, bgk_steps) = run(0.0);
    assert!(
        !bgk_max.is_finite() || bgk_max > e0,
        "plain BGK stayed stable: max energy {bgk_max} vs initial {e0}"
    );
    let (e0, les_max, les_steps) = run(0.1);
    assert_eq!(les_steps, steps, "Smagorinsky diverged at step {les_steps}");
    assert!(
        les_max.is_finite() && les_max <= e0,
        "Smagorinsky energy grew: max {les_max} vs initial {e0}"
    );
    eprintln!(
        "BGK: max energy {bgk_max:e} (stopped at step {bgk_steps}); LES max {les_max:e} <= {e0:e}"
    );
}
