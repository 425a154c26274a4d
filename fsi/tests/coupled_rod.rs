//! A rod's midline immersed in the lattice (`coupling::ImmersedRod`): momentum conservation
//! between fluid and body over many sub-cycled steps (the fluid's momentum against the body's
//! impulse, in a periodic box where nothing else exchanges momentum), the strip scaling, and
//! the same forces on the CPU and GPU paths to f32 rounding.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::coupling::{ImmersedParams, ImmersedRod, LatticeFrame, Section};
use flowtank_fsi::flow::{BodyView, Vec3};
use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::{
    Boundaries, Channel, Inlet, LatticeSolver, Operator, Outlet, Placement, Precision, Profile,
};

const DX_M: f64 = 1e-3;
const DT_M: f64 = 1e-3;
const RHO: f64 = 1000.0;
const NODES: usize = 21;

/// A plate of 40 cells, heaving and pitching about its leading edge at (x0, y0) cells: node
/// positions [m] and velocities [m/s] at time `t` [s] (lattice velocity = m/s here).
fn plate(t: f64, x0: f64, y0: f64) -> (Vec<Vec3>, Vec<Vec3>) {
    let omega = 2.0 * std::f64::consts::PI / 0.4; // 400 lattice steps per period
    let (heave, pitch) = (3.0 * DX_M, 0.15);
    let y = y0 * DX_M + heave * (omega * t).sin();
    let vy = heave * omega * (omega * t).cos();
    let a = pitch * (omega * t).cos();
    let adot = -pitch * omega * (omega * t).sin();
    let len = 40.0 * DX_M;
    (0..NODES)
        .map(|i| {
            let s = len * i as f64 / (NODES - 1) as f64;
            let p = [x0 * DX_M + s * a.cos(), y + s * a.sin(), 0.0];
            let v = [-s * a.sin() * adot, vy + s * a.cos() * adot, 0.0];
            (p, v)
        })
        .unzip()
}

fn frame() -> LatticeFrame {
    LatticeFrame {
        origin_m: [0.0; 2],
        dx_m: DX_M,
        dt_s: DT_M,
        density_kg_m3: RHO,
    }
}

/// Runs `body_steps` body steps of `per_step` lattice steps; returns the body's impulse per
/// unit depth [N s / m], the last node forces, and the worst no-slip and balance errors.
fn run(
    lattice: &mut dyn LatticeSolver,
    body_steps: usize,
    per_step: u64,
    x0: f64,
    y0: f64,
    height_m: f64,
) -> ([f64; 2], Vec<Vec3>, f64, f64) {
    let mut rod =
        ImmersedRod::new(NODES, Section::Midline, ImmersedParams::default(), frame()).unwrap();
    let heights = vec![height_m; NODES];
    let mut impulse = [0.0; 2];
    let (mut slip, mut balance) = (0.0_f64, 0.0_f64);
    for k in 0..body_steps {
        let t = k as f64 * per_step as f64 * DT_M;
        let (p, v) = plate(t, x0, y0);
        let view = BodyView {
            time_s: t,
            positions_m: &p,
            velocities_m_s: &v,
            heights_m: &heights,
            frames: None,
        };
        let report = rod.advance(lattice, &view, per_step).unwrap();
        let interval = per_step as f64 * DT_M;
        impulse[0] += report.force_per_depth_n_m[0] * interval;
        impulse[1] += report.force_per_depth_n_m[1] * interval;
        slip = slip.max(report.no_slip_error);
        balance = balance.max(report.momentum_balance_error);
        // the strip scaling: the nodes' total is the 2D force times the height
        let total = rod.loads().total_force_n();
        for (&got, &per_depth) in total.iter().zip(&report.force_per_depth_n_m) {
            let want = per_depth * height_m;
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-9),
                "strip total {got} vs {want}"
            );
        }
    }
    (impulse, rod.loads().force_n.clone(), slip, balance)
}

#[test]
fn the_fluid_gains_the_momentum_the_body_loses() {
    // a periodic box at rest: the only momentum exchange is with the body
    let op = Operator::Bgk { tau: 0.8 };
    let mut lattice = Placement::Cpu(Precision::F64)
        .lattice(128, 96, op, Boundaries::Periodic, [0.0; 2])
        .unwrap();
    let (impulse, _, slip, balance) = run(lattice.as_mut(), 300, 2, 40.0, 48.0, 0.05);
    lattice.set_local_forces(&[]).unwrap();
    let f = lattice.macroscopic().unwrap();
    let mut p = [0.0; 2];
    for i in 0..f.rho.len() {
        p[0] += f.rho[i] * f.ux[i];
        p[1] += f.rho[i] * f.uy[i];
    }
    // lattice momentum per unit depth -> kg m/s per m of depth
    let scale = RHO * DX_M.powi(3) / DT_M;
    let fluid = [p[0] * scale, p[1] * scale];
    let size = impulse[0].hypot(impulse[1]);
    let gap = (fluid[0] + impulse[0]).hypot(fluid[1] + impulse[1]);
    println!(
        "body impulse {impulse:?} N s/m, fluid momentum {fluid:?}, gap {gap:.3e} ({:.3e} relative); worst no-slip {slip:.3e}, balance {balance:.3e}",
        gap / size
    );
    assert!(size > 1e-6, "the plate must push the fluid");
    assert!(gap <= 1e-9 * size, "momentum is not conserved: gap {gap:e}");
    assert!(balance <= 1e-12, "Newton's third law per step: {balance:e}");
    // the worst marker is at a tip of the finite plate, where the forcing system converges
    // slowest (3 conjugate-residual iterations; measured 0.088 of the fastest point's speed)
    assert!(slip < 0.1, "no-slip error {slip} of the fastest point");
}

fn channel() -> Channel {
    Channel {
        walls: Boundaries::FreeSlipWalls,
        inlet: Some(Inlet {
            profile: Profile::Uniform { velocity: 0.03 },
            ramp_steps: 0,
            turbulence: None,
        }),
        outlet: Outlet::Pressure,
        obstacles: vec![],
        sponge: None,
        wall_rule: WallRule::Bouzidi,
    }
}

fn channel_run(placement: &Placement) -> Option<Vec<Vec3>> {
    let op = Operator::Trt {
        tau: 0.56,
        magic: 0.25,
    };
    let mut lattice = match placement.channel(192, 80, op, channel(), [0.0; 2]) {
        Ok(l) => l,
        Err(e) => panic!("{e}"),
    };
    lattice
        .init_populations(&|_, _| flowtank_fsi::lbm::lattice::equilibrium(1.0, 0.03, 0.0))
        .unwrap();
    let (_, forces, _, _) = run(lattice.as_mut(), 120, 2, 50.0, 40.0, 1.0);
    Some(forces)
}

#[cfg(feature = "gpu")]
#[test]
fn the_coupled_forces_agree_on_the_cpu_and_the_gpu() {
    use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuContext};
    let ctx = match GpuContext::new() {
        Ok(c) => c,
        Err(e) => {
            assert!(
                std::env::var("FLOWTANK_REQUIRE_GPU").as_deref() != Ok("1"),
                "FLOWTANK_REQUIRE_GPU=1 but no GPU adapter: {e}"
            );
            eprintln!("skipping the GPU test: {e}");
            return;
        }
    };
    let f64_forces = channel_run(&Placement::Cpu(Precision::F64)).unwrap();
    let f32_forces = channel_run(&Placement::Cpu(Precision::F32)).unwrap();
    let gpu_forces = channel_run(&Placement::Gpu(ctx, DeviceStorage::F32)).unwrap();
    let gap = |a: &[Vec3], b: &[Vec3]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
            .fold(0.0, f64::max)
    };
    let size = f64_forces
        .iter()
        .map(|f| f[0].hypot(f[1]))
        .fold(0.0, f64::max);
    let (cpu_rounding, gpu_cpu32, gpu_cpu64) = (
        gap(&f32_forces, &f64_forces),
        gap(&gpu_forces, &f32_forces),
        gap(&gpu_forces, &f64_forces),
    );
    println!(
        "largest node force {size:.3e} N; cpu f32 vs f64 {cpu_rounding:.3e}, gpu vs cpu f32 {gpu_cpu32:.3e}, gpu vs cpu f64 {gpu_cpu64:.3e}"
    );
    assert!(size > 0.0);
    // the GPU is as close to the CPU as the CPU's own f32 rounding
    assert!(gpu_cpu32 <= 3.0 * cpu_rounding + 1e-6 * size);
    assert!(gpu_cpu64 <= 3.0 * cpu_rounding + 1e-6 * size);
}

/// A contour's retraction must leave the faces apart; a bad one is refused by key.
#[test]
fn a_contour_retracted_through_itself_is_refused_by_key() {
    let section = |retraction_cells: f64| Section::Contour {
        thickness_m: 6.0 * DX_M,
        retraction_cells,
    };
    for ok in [0.0, 0.3, 2.9] {
        ImmersedRod::new(NODES, section(ok), ImmersedParams::default(), frame()).unwrap();
    }
    for bad in [3.0, -0.1, f64::NAN] {
        match ImmersedRod::new(NODES, section(bad), ImmersedParams::default(), frame()) {
            Err(e) => assert!(e.to_string().contains("section.retraction_cells"), "{e}"),
            Ok(_) => panic!("retraction {bad} accepted"),
        }
    }
    // the default is Breugem's 0.3 cells
    assert_eq!(
        Section::contour(0.02),
        Section::Contour {
            thickness_m: 0.02,
            retraction_cells: 0.3
        }
    );
}
