//! The D3Q19 device lattice (`flowtank_fsi::lbm3d::gpu`, `shaders/lbm3d_d3q19.wgsl`) against
//! its oracle, the CPU lattice: every operator, with and without Guo forcing, periodic and wall
//! boundaries on every axis, to f32 rounding (the bound of `fsi/tests/common/mod.rs`:
//! `max |f_gpu - f_cpu32| <= 3 max |f_cpu32 - f_cpu64|`); and f16 storage
//! (`DeviceStorage3::F16`, `shaders/lbm3d_storage_f16.wgsl`): one step against the f32 step
//! rounded once, and its cost in accuracy and mass against the analytic decay of a shear wave
//! and a Taylor-Green vortex, each bound derived from the f16 format.
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.

#![cfg(feature = "gpu")]
#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common;

use common::device;
use flowtank_fsi::lbm::Real;
use flowtank_fsi::lbm3d::gpu::{DeviceStorage3, GpuLbm3};
use flowtank_fsi::lbm3d::lattice::{C, Q, W};
use flowtank_fsi::lbm3d::reference::{ShearWave3, TaylorGreen3, wavy_state};
use flowtank_fsi::lbm3d::{AxisBoundary, Lbm3, Operator3, Wall, Walls3};

#[test]
fn the_kernel_validates_for_every_operator_forcing_and_storage() {
    // no device needed: naga parses and validates each composition the lattice builds
    for op in [
        Operator3::Bgk { tau: 0.6 },
        Operator3::trt(0.8),
        Operator3::RegularizedBgk { tau: 0.55 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.51,
            smagorinsky_constant: 0.15,
        },
    ] {
        for (forced, storage) in [false, true]
            .into_iter()
            .flat_map(|f| [DeviceStorage3::F32, DeviceStorage3::F16].map(|s| (f, s)))
        {
            let source = flowtank_fsi::lbm3d::gpu::compose(op, forced, storage);
            let module = naga::front::wgsl::parse_str(&source)
                .map_err(|e| e.emit_to_string(&source))
                .unwrap();
            // pack2x16float / unpack2x16float need this capability (wgpu grants it on the
            // Vulkan, Metal and DX12 adapters); the f32 kernel must validate without it
            let caps = match storage {
                DeviceStorage3::F32 => naga::valid::Capabilities::empty(),
                DeviceStorage3::F16 => naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32,
            };
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
                .validate(&module)
                .map_err(|e| e.emit_to_string(&source))
                .unwrap();
        }
    }
}

fn start<T: Real>(dims: [usize; 3], op: Operator3, walls: Walls3, force: [f64; 3]) -> Lbm3<T> {
    let mut lbm = Lbm3::<T>::new(dims[0], dims[1], dims[2], op, walls, force).unwrap();
    lbm.init_equilibrium(wavy_state(dims));
    lbm
}

/// Periodic, a channel (free-slip y, no-slip z) and mixed walls (no-slip x, no-slip below and
/// free-slip above in y, free-slip z): every branch of the pull rule.
fn wall_kinds() -> [Walls3; 3] {
    let channel = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::FREE_SLIP,
        z: AxisBoundary::NO_SLIP,
    };
    let mixed = Walls3 {
        x: AxisBoundary::NO_SLIP,
        y: AxisBoundary::Walls {
            low: Wall::NoSlip,
            high: Wall::FreeSlip,
        },
        z: AxisBoundary::FREE_SLIP,
    };
    [Walls3::PERIODIC, channel, mixed]
}

fn operators() -> [Operator3; 4] {
    [
        Operator3::Bgk { tau: 0.6 },
        Operator3::trt(0.8),
        Operator3::RegularizedBgk { tau: 0.55 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.51,
            smagorinsky_constant: 0.15,
        },
    ]
}

#[test]
fn the_device_step_matches_the_cpu_for_every_operator_force_and_wall_kind() {
    let Some(ctx) = device() else { return };
    // 70 cells along x: two workgroups per row, the second partly idle
    let dims = [70, 12, 10];
    let steps = 30;
    for walls in wall_kinds() {
        for op in operators() {
            for force in [[0.0; 3], [2e-5, -1e-5, 5e-6]] {
                let mut cpu = start::<f32>(dims, op, walls, force);
                let mut cpu64 = start::<f64>(dims, op, walls, force);
                let mut gpu = GpuLbm3::from_cpu(&ctx, &cpu).unwrap();
                cpu.run(steps);
                cpu64.run(steps);
                gpu.run(steps).unwrap();
                let mut host = start::<f32>(dims, op, walls, force);
                gpu.to_cpu(&mut host).unwrap();
                assert_eq!(host.steps(), steps);
                let (d_gpu, d_round) = (
                    cpu.max_population_difference(&host),
                    cpu.max_population_difference(&cpu64),
                );
                eprintln!(
                    "{} {walls:?} force {force:?}: max |f_gpu - f_cpu32| = {d_gpu:.2e}, f32 \
                     rounding {d_round:.2e} (ratio {:.2})",
                    op.name(),
                    d_gpu / d_round
                );
                assert!(d_round > 0.0);
                assert!(d_gpu <= 3.0 * d_round, "{d_gpu:e} vs {d_round:e}");
                // the fields through the CPU's read-out agree as well, and the flow moved
                let (fc, fg) = (cpu.macroscopic(), host.macroscopic());
                let worst = fc
                    .ux
                    .iter()
                    .zip(&fg.ux)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(worst < 1e-5, "{worst:e}");
            }
        }
    }
}

#[test]
fn the_device_lattice_hands_back_only_into_a_matching_cpu_lattice() {
    let Some(ctx) = device() else { return };
    let op = Operator3::Bgk { tau: 0.7 };
    let cpu = start::<f32>([8, 8, 8], op, Walls3::PERIODIC, [0.0; 3]);
    let gpu = GpuLbm3::from_cpu(&ctx, &cpu).unwrap();
    let mut other = start::<f32>([8, 8, 9], op, Walls3::PERIODIC, [0.0; 3]);
    let e = gpu.to_cpu(&mut other).unwrap_err();
    assert!(e.to_string().contains("cells"), "{e}");
    let mut other = start::<f32>([8, 8, 8], Operator3::trt(0.7), Walls3::PERIODIC, [0.0; 3]);
    assert!(gpu.to_cpu(&mut other).is_err());
}

// ---------------------------------------------------------------------------------------------
// f16 storage: 2^15 (f_i - w_i) as IEEE half, the collision in f32

/// The spacing of an f16 relative to its value, 2^-10 (10 explicit mantissa bits). WGSL's
/// `pack2x16float` rounds a value to one of its two neighbours, not necessarily the nearest
/// (WGSL spec, floating-point conversion), so a stored half is within one spacing of the f32
/// it came from; round to nearest would give half of it, the unit roundoff 2^-11.
const ULP16: f64 = 1.0 / 1024.0;

/// The spacing of the scaled f16's subnormals, 2^-24 / 2^15: its absolute rounding floor.
const FLOOR16: f64 = 1.0 / (1_u64 << 39) as f64;

/// f32's unit roundoff (round to nearest, which WGSL requires of f32 arithmetic).
const U32: f64 = 1.0 / (1_u64 << 24) as f64;

/// f32 roundings of a population's size in one step of either path: the load (the f16 path's
/// `2^-15 h + w`), at most five in the collision (BGK: `keep f + orho w (sym + anti) + ...`)
/// and the store (`f - w`, exact where Sterbenz's lemma applies, counted anyway).
const F32_ROUNDINGS: f64 = 8.0;

/// `f_i - w_i` with the device's shift (`w_i` rounded to f32).
fn shifted(f: f64, i: usize) -> f64 {
    f - f64::from(W[i] as f32)
}

/// The largest `|a - b| / (ULP16 |g_b| + FLOOR16 + U32 |f_b|)` over every population: at most
/// 1 where `a` is `b` rounded once to the scaled f16 (the `U32` term: the f32 subtraction of
/// the shift before the rounding).
fn worst_f16_ratio(a: &Lbm3<f64>, b: &Lbm3<f64>) -> f64 {
    let (pa, pb) = (a.populations().planes(), b.populations().planes());
    let mut worst = 0.0_f64;
    for i in 0..Q {
        for (x, y) in pa[i].iter().zip(pb[i]) {
            let allowed = ULP16 * shifted(*y, i).abs() + FLOOR16 + U32 * y.abs();
            worst = worst.max((x - y).abs() / allowed);
        }
    }
    worst
}

/// The device state of `gpu` in an f64 copy of `like`.
fn download(gpu: &GpuLbm3, like: &Lbm3<f64>) -> Lbm3<f64> {
    let mut host = like.clone();
    gpu.to_cpu(&mut host).unwrap();
    host
}

#[test]
fn an_f16_step_is_the_f32_step_rounded_once_for_every_operator_force_and_wall_kind() {
    // Both paths collide in f32 the same code; the f16 path's input 2^-15 h + w_i (both exact
    // f32, one correctly rounded addition) is the f32 of the stored value, which is what the
    // f32 path gets from the same stored start. So the two inputs agree bit for bit, the
    // outputs too, and the f16 path then rounds 2^15 (f - w_i) once: every population within
    // one f16 spacing (`worst_f16_ratio` <= 1), through every pull branch and the pairing of
    // the ten word planes. The upload is checked to the same bound against the f64 start.
    let Some(ctx) = device() else { return };
    let dims = [70, 12, 10];
    let mut worst = (0.0_f64, 0.0_f64);
    for walls in wall_kinds() {
        for op in operators() {
            for force in [[0.0; 3], [2e-5, -1e-5, 5e-6]] {
                let exact = start::<f64>(dims, op, walls, force);
                let mut gpu16 =
                    GpuLbm3::from_cpu_with_storage(&ctx, &exact, DeviceStorage3::F16).unwrap();
                assert_eq!(gpu16.bytes_per_cell(), 80);
                let stored = download(&gpu16, &exact);
                let upload = worst_f16_ratio(&stored, &exact);
                let mut gpu32 = GpuLbm3::from_cpu(&ctx, &stored).unwrap();
                assert_eq!(gpu32.bytes_per_cell(), 152);
                gpu16.run(1).unwrap();
                gpu32.run(1).unwrap();
                let (h16, h32) = (download(&gpu16, &exact), download(&gpu32, &exact));
                let step = worst_f16_ratio(&h16, &h32);
                eprintln!(
                    "f16 {} {walls:?} force {force:?}: upload {upload:.3}, one step {step:.3} \
                     of one f16 spacing",
                    op.name()
                );
                assert!(upload <= 1.0 && step <= 1.0, "upload {upload}, step {step}");
                assert!(h16.max_population_difference(&h32) > 0.0, "f16 must round");
                worst = (worst.0.max(upload), worst.1.max(step));
            }
        }
    }
    // round to nearest would keep both at or below 1/2 (plus the f32 term)
    eprintln!(
        "f16 storage: worst upload {:.3}, worst step {:.3} of one f16 spacing",
        worst.0, worst.1
    );
}

/// The least-squares amplitude of `shape` in the velocity: `sum u . s / sum s . s`.
fn amplitude(lbm: &Lbm3<f64>, shape: impl Fn([usize; 3]) -> [f64; 3]) -> f64 {
    let f = lbm.macroscopic();
    let [nx, ny, _] = lbm.dims();
    let (mut num, mut den) = (0.0, 0.0);
    for c in 0..lbm.cells() {
        let s = shape([c % nx, (c / nx) % ny, c / (nx * ny)]);
        let u = f.velocity(c);
        for a in 0..3 {
            num += u[a] * s[a];
            den += s[a] * s[a];
        }
    }
    num / den
}

#[test]
fn f16_storage_costs_little_accuracy_on_the_analytic_decay_of_a_shear_wave() {
    // A shear wave u_x = u0 sin(k y) on a periodic 16^3 lattice, BGK tau = 0.6, two e-folds
    // of its analytic decay exp(-nu k^2 t) (an exact Navier-Stokes solution), run on the
    // device in f16 and f32 and on the CPU in f64, all from the same f64 start.
    //
    // The bound on |A16 - A32| / A(t), from the formats alone: every step the f16 path rounds
    // each stored g_i within ULP16 |g_i| + FLOOR16, and each path's f32 arithmetic adds at most
    // F32_ROUNDINGS U32 |f_i| per population. A perturbation d_i of the populations moves the
    // measured amplitude (the projection of u_x = j_x / rho on s = sin(k y)) by at most
    // sum_r |s| sum_i (|c_ix| + |u_x|) |d_i| / rho / sum_r s^2, and to first order stays in the
    // shear mode, decaying with it: the shear mode's left eigenvector is that momentum
    // functional plus a stress part of relative size k tau (first order in k), hence the factor
    // (1 + k tau); the non-hydrodynamic part relaxes within a few steps (omega = 1.67). The g
    // part scales with the decaying wave (linear regime: relative to A(t) it is the same every
    // step), the f part does not (taken relative to the final A); N steps plus the upload:
    // (N + 1) (e_g + e_f / A(N)) (1 + k tau). This is the worst case of every rounding adding
    // up; rounding errors of a changing state largely cancel (a random walk grows as sqrt(N)),
    // so the measured cost sits far below it.
    let Some(ctx) = device() else { return };
    let n = 16;
    let op = Operator3::Bgk { tau: 0.6 };
    let wave = ShearWave3 {
        n,
        u0: 0.01,
        flow: 0,
        across: 1,
    };
    let (nu, k, tau) = (op.viscosity(), wave.k(), op.tau());
    let steps = (2.0 / wave.decay_rate(nu)).round() as u64;
    let mut exact = Lbm3::<f64>::new(n, n, n, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    exact.init_populations(|r| wave.populations(r, tau));
    let shape = |r: [usize; 3]| {
        let mut s = [0.0; 3];
        s[wave.flow] = (k * r[wave.across] as f64).sin();
        s
    };
    let a0 = amplitude(&exact, shape);
    // the per-step bounds e_g (relative to the amplitude) and e_f (absolute)
    let fields = exact.macroscopic();
    let planes = exact.populations().planes();
    let (mut e_g, mut e_f, mut ss) = (0.0, 0.0, 0.0);
    for c in 0..exact.cells() {
        let s = shape([c % n, (c / n) % n, c / (n * n)])[wave.flow];
        let (rho, u) = (fields.rho[c], fields.velocity(c)[wave.flow]);
        for (i, (plane, ci)) in planes.iter().zip(C).enumerate() {
            let weight = s.abs() * (f64::from(ci[wave.flow].abs()) + u.abs()) / rho;
            let f = plane[c];
            e_g += weight * ULP16 * shifted(f, i).abs();
            e_f += weight * (FLOOR16 + 2.0 * F32_ROUNDINGS * U32 * f.abs());
        }
        ss += s * s;
    }
    let (e_g, e_f) = (e_g / ss / a0, e_f / ss);
    let mut gpu16 = GpuLbm3::from_cpu_with_storage(&ctx, &exact, DeviceStorage3::F16).unwrap();
    let mut gpu32 = GpuLbm3::from_cpu(&ctx, &exact).unwrap();
    gpu16.run(steps).unwrap();
    gpu32.run(steps).unwrap();
    let (h16, h32) = (download(&gpu16, &exact), download(&gpu32, &exact));
    exact.run(steps);
    let analytic = a0 * (-wave.decay_rate(nu) * steps as f64).exp();
    let (a16, a32, a64) = (
        amplitude(&h16, shape),
        amplitude(&h32, shape),
        amplitude(&exact, shape),
    );
    let err = |a: f64| (a / analytic - 1.0).abs();
    let cost = (a16 - a32).abs() / analytic;
    let bound = (steps + 1) as f64 * (e_g + e_f / analytic) * (1.0 + k * tau);
    eprintln!(
        "shear wave 16^3, BGK tau 0.6, u0 0.01, {steps} steps (2 e-folds): amplitude error \
         against the analytic decay f16 {:.3e}, f32 {:.3e}, CPU f64 {:.3e}; f16 cost |A16 - \
         A32| / A = {cost:.3e} (|A16 - A64| / A = {:.3e}), bound {bound:.3e} (per step: g part \
         {e_g:.2e}, f part {:.2e})",
        err(a16),
        err(a32),
        err(a64),
        (a16 - a64).abs() / analytic,
        e_f / analytic,
    );
    assert!(cost > 0.0, "f16 storage must differ from f32");
    assert!(cost <= bound, "{cost:e} > {bound:e}");
}

#[test]
fn f16_storage_keeps_mass_within_its_rounding_over_hundreds_of_steps() {
    // A Taylor-Green vortex (its density carries the pressure) on a periodic 16^3 lattice, BGK
    // tau = 0.6, 300 steps. The scheme conserves mass exactly in exact arithmetic; each step
    // the f16 rounding of the stored g_i changes the total by at most
    // sum (ULP16 |g_i| + FLOOR16), and the f32 arithmetic by at most F32_ROUNDINGS U32 sum |f_i|
    // (the collision's mass, computed in f32). The vortex decays, so the start's sums bound
    // every step's: |M(N) - M(0)| <= (N + 1) (ULP16 G + 19 cells FLOOR16 + F32_ROUNDINGS U32
    // M) with G = sum |g_i| at the start (N steps plus the upload). Worst case again: the
    // errors of opposite populations (g_i ~ -g_opp) largely cancel.
    let Some(ctx) = device() else { return };
    let n = 16;
    let steps = 300;
    let op = Operator3::Bgk { tau: 0.6 };
    let tg = TaylorGreen3 { n, u0: 0.02 };
    let mut exact = Lbm3::<f64>::new(n, n, n, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    exact.init_populations(|r| tg.populations(r, op.tau()));
    let m0 = exact.total_mass();
    let planes = exact.populations().planes();
    let g: f64 = (0..Q)
        .map(|i| planes[i].iter().map(|f| shifted(*f, i).abs()).sum::<f64>())
        .sum();
    let cells = exact.cells() as f64;
    let per_step = ULP16 * g + 19.0 * cells * FLOOR16 + F32_ROUNDINGS * U32 * m0;
    let bound = (steps + 1) as f64 * per_step / m0;
    let mut gpu16 = GpuLbm3::from_cpu_with_storage(&ctx, &exact, DeviceStorage3::F16).unwrap();
    let mut gpu32 = GpuLbm3::from_cpu(&ctx, &exact).unwrap();
    gpu16.run(steps).unwrap();
    gpu32.run(steps).unwrap();
    let (h16, h32) = (download(&gpu16, &exact), download(&gpu32, &exact));
    exact.run(steps);
    let drift = |l: &Lbm3<f64>| (l.total_mass() - m0).abs() / m0;
    let (d16, d32, d64) = (drift(&h16), drift(&h32), drift(&exact));
    // the storage's own share: the f32 arithmetic's drift is common to both device runs
    let storage_share = (h16.total_mass() - h32.total_mass()).abs() / m0;
    eprintln!(
        "Taylor-Green 16^3, BGK tau 0.6, u0 0.02, {steps} steps: relative mass drift f16 \
         {d16:.3e}, f32 {d32:.3e}, CPU f64 {d64:.3e}; |M16 - M32| / M0 = {storage_share:.3e}; \
         f16 bound {bound:.3e} (mean sum |g_i| per cell {:.3e})",
        g / cells
    );
    assert!(d16 <= bound, "{d16:e} > {bound:e}");
}
