//! The moments read-out at a list of cells (`macroscopic_at`, what the immersed boundary reads
//! every step): on the device against the full download and the CPU (walls, forces, storage,
//! the channel's rules), its buffers and refusals; and the CPU lattice's own `macroscopic_at`,
//! bit for bit. What it reads back is counted in lbm_gpu_read_out_bytes.rs.
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.

#![cfg(feature = "gpu")]

mod common;

use common::{device, schafer_turek_channel, shear_wave};
use flowtank_fsi::lbm::domain::{Sponge, WallRule};
use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuError, GpuLbm};
use flowtank_fsi::lbm::{
    Boundaries, Channel, Inlet, LatticeSolver, Lbm, LbmError, Operator, Outlet, Profile, Shape,
    Turbulence,
};

/// A few hundred scattered cells of an `nx` x `ny` lattice (a fixed LCG), the four corners,
/// cells of the first and last rows and columns (next to the walls and the periodic seam), and
/// `extra`; sorted order is not assumed by the read-out, so they stay shuffled.
fn scattered_cells(nx: usize, ny: usize, count: usize, extra: &[usize]) -> Vec<usize> {
    let mut cells = Vec::with_capacity(count + extra.len() + 4 * 16);
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..count {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        cells.push((s >> 33) as usize % (nx * ny));
    }
    for k in 0..16 {
        let x = k * (nx - 1) / 15;
        let y = k * (ny - 1) / 15;
        cells.extend([x, (ny - 1) * nx + x, y * nx, y * nx + nx - 1]);
    }
    cells.extend_from_slice(extra);
    cells
}

/// `(max |rho_a - rho_b|, max |u_a - u_b|)` over the listed moments.
fn moment_gaps(a: &[[f64; 3]], b: &[[f64; 3]]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(dr, du), (p, q)| {
        (
            dr.max((p[0] - q[0]).abs()),
            du.max((p[1] - q[1]).abs()).max((p[2] - q[2]).abs()),
        )
    })
}

/// The moments of `fields` at `cells`.
fn fields_at(f: &flowtank_fsi::lbm::Fields, cells: &[usize]) -> Vec<[f64; 3]> {
    cells
        .iter()
        .map(|&c| [f.rho[c], f.ux[c], f.uy[c]])
        .collect()
}

/// The largest speed component of a field (the scale of the relative bound).
fn speed_scale(f: &flowtank_fsi::lbm::Fields) -> f64 {
    f.ux.iter()
        .chain(&f.uy)
        .fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// The read-out at a list of cells on the device against the full download of the same GPU
/// lattice and against the CPU f64 lattice of the same set-up: walls of each kind, a uniform
/// force and local forces, f32 and f16 storage. Bounds: against the same lattice's
/// `macroscopic()` (f64 sums of the same stored values) `|drho| <= 1e-6` and
/// `|du| <= 1e-6 max|u|` (f32 rounding of the device's sums and division); against the CPU f64
/// run (f32 storage) the gap may not exceed the full download's own gap to it plus that bound.
#[test]
fn macroscopic_at_matches_the_full_read_out_and_the_cpu() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (64, 40);
    let op = Operator::Trt {
        tau: 0.6,
        magic: 0.25,
    };
    let force = [2e-5, -3e-6];
    let local: Vec<((usize, usize), [f64; 2])> = (20..36)
        .flat_map(|x| (17..21).map(move |y| (x, y)))
        .map(|(x, y)| ((x, y), [-4e-5 * (x as f64 - 28.0) / 8.0, 3e-5]))
        .collect();
    let local_cells: Vec<usize> = local.iter().map(|&((x, y), _)| y * nx + x).collect();
    let cells = scattered_cells(nx, ny, 300, &local_cells);
    for walls in [
        Boundaries::Periodic,
        Boundaries::ChannelWalls,
        Boundaries::FreeSlipWalls,
    ] {
        let mut cpu64 = Lbm::<f64>::new(nx, ny, op, walls, force).expect("cpu");
        cpu64.init_equilibrium(shear_wave(nx));
        cpu64.set_local_forces(&local).expect("cpu forces");
        cpu64.run(40);
        let reference = cpu64.macroscopic_at(&cells).expect("cpu at");
        for storage in [DeviceStorage::F32, DeviceStorage::F16] {
            let mut gpu = GpuLbm::new(&ctx, nx, ny, op, walls, force, storage).expect("gpu");
            gpu.init_equilibrium(shear_wave(nx)).expect("init");
            gpu.set_local_forces(&local).expect("gpu forces");
            // recorded steps still pending: the read-out submits them first
            for _ in 0..40 {
                gpu.step().expect("step");
            }
            let at = gpu.macroscopic_at(&cells).expect("gpu at");
            let full = gpu.macroscopic().expect("fields");
            let scale = speed_scale(&full);
            let (dr, du) = moment_gaps(&at, &fields_at(&full, &cells));
            eprintln!(
                "macroscopic_at {walls:?} {}: vs macroscopic() |drho| {dr:.2e}, |du| {du:.2e} \
                 ({:.2e} of max|u| {scale:.2e})",
                storage.name(),
                du / scale
            );
            assert!(dr <= 1e-6, "{dr:e}");
            assert!(du <= 1e-6 * scale, "{du:e} vs {scale:e}");
            if storage == DeviceStorage::F32 {
                let (fr, fu) = moment_gaps(&fields_at(&full, &cells), &reference);
                let (ar, au) = moment_gaps(&at, &reference);
                eprintln!(
                    "  vs cpu f64: |drho| {ar:.2e} (full read-out {fr:.2e}), |du| {au:.2e} \
                     (full read-out {fu:.2e})"
                );
                assert!(ar <= fr + 1e-6 && au <= fu + 1e-6 * scale, "{ar:e} {au:e}");
                assert!(au < 1e-7, "{au:e}");
            }
        }
    }
}

/// The channel's boundary cells (inlet, outlet of both kinds, obstacle links) and the cells
/// inside the obstacle: the read-out applies the same rules as the full download, and gives
/// rest (`[1, 0, 0]`) inside the obstacle, as `macroscopic()` does.
#[test]
fn macroscopic_at_follows_the_channel_rules() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (120, 48);
    let op = Operator::SmagorinskyBgk {
        tau: 0.52,
        smagorinsky_constant: 0.1,
    };
    let force = [1e-6, 0.0];
    for outlet in [Outlet::Pressure, Outlet::Convective] {
        let channel = Channel {
            walls: Boundaries::FreeSlipWalls,
            inlet: Some(Inlet {
                profile: Profile::Uniform { velocity: 0.05 },
                ramp_steps: 20,
                turbulence: Some(Turbulence {
                    intensity: 0.02,
                    length_scale: 8.0,
                    seed: 3,
                }),
            }),
            outlet,
            obstacles: vec![Shape::Circle {
                center: [40.0, 23.0],
                radius: 6.0,
            }],
            sponge: Some(Sponge {
                inlet_cells: 4,
                outlet_cells: 10,
                strength: 0.2,
            }),
            wall_rule: WallRule::Bouzidi,
        };
        let local: Vec<((usize, usize), [f64; 2])> = (70..80)
            .map(|x| ((x, 30), [0.0, 2e-5 * (x as f64 - 75.0) / 5.0]))
            .collect();
        let mut cpu64 = Lbm::<f64>::channel(nx, ny, op, channel.clone(), force).expect("cpu");
        let mut gpu =
            GpuLbm::channel(&ctx, nx, ny, op, channel, force, DeviceStorage::F32).expect("gpu");
        cpu64.set_local_forces(&local).expect("cpu forces");
        gpu.set_local_forces(&local).expect("gpu forces");
        cpu64.run(150);
        gpu.run(150).expect("run");
        let d = cpu64.domain().expect("channel");
        let (mut boundary, mut solid) = (Vec::new(), Vec::new());
        for y in 0..ny {
            for x in 0..nx {
                if d.is_solid(x, y) {
                    solid.push(y * nx + x);
                } else if d.is_boundary_cell(x, y) {
                    boundary.push(y * nx + x);
                }
            }
        }
        assert!(boundary.iter().any(|&c| c % nx == 0), "inlet cells");
        assert!(boundary.iter().any(|&c| c % nx == nx - 1), "outlet cells");
        assert!(
            boundary.iter().any(|&c| (c % nx).abs_diff(40) < 10),
            "obstacle cells"
        );
        let extra: Vec<usize> = boundary
            .iter()
            .chain(&solid)
            .copied()
            .chain(local.iter().map(|&((x, y), _)| y * nx + x))
            .collect();
        let cells = scattered_cells(nx, ny, 300, &extra);
        let at = gpu.macroscopic_at(&cells).expect("gpu at");
        let full = gpu.macroscopic().expect("fields");
        let scale = speed_scale(&full);
        let (dr, du) = moment_gaps(&at, &fields_at(&full, &cells));
        let reference = cpu64.macroscopic_at(&cells).expect("cpu at");
        let (fr, fu) = moment_gaps(&fields_at(&full, &cells), &reference);
        let (ar, au) = moment_gaps(&at, &reference);
        eprintln!(
            "macroscopic_at channel {outlet:?} ({} boundary, {} solid cells): vs macroscopic() \
             |drho| {dr:.2e}, |du| {du:.2e} ({:.2e} of max|u| {scale:.2e}); vs cpu f64 |drho| \
             {ar:.2e} (full {fr:.2e}), |du| {au:.2e} (full {fu:.2e})",
            boundary.len(),
            solid.len(),
            du / scale
        );
        assert!(dr <= 1e-6, "{dr:e}");
        assert!(du <= 1e-6 * scale, "{du:e} vs {scale:e}");
        assert!(ar <= fr + 1e-6 && au <= fu + 1e-6 * scale, "{ar:e} {au:e}");
        for (k, &c) in cells.iter().enumerate() {
            if d.is_solid(c % nx, c / nx) {
                assert_eq!(at[k], [1.0, 0.0, 0.0], "solid cell {c}");
            }
        }
    }
}

/// The read-out's buffers grow for a longer list and are reused for shorter ones; an empty
/// list reads nothing; an index outside the lattice is refused with the CPU's error.
#[test]
fn macroscopic_at_reuses_its_buffers_and_refuses_bad_indices() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (48, 32);
    let op = Operator::Bgk { tau: 0.8 };
    let mut gpu = GpuLbm::new(
        &ctx,
        nx,
        ny,
        op,
        Boundaries::ChannelWalls,
        [1e-5, 0.0],
        DeviceStorage::F32,
    )
    .expect("gpu");
    gpu.init_equilibrium(shear_wave(nx)).expect("init");
    gpu.run(20).expect("run");
    let all: Vec<usize> = (0..nx * ny).rev().collect();
    let full = gpu.macroscopic().expect("fields");
    let scale = speed_scale(&full);
    for n in [7, nx * ny, 3, 300] {
        let cells = &all[..n];
        let at = gpu.macroscopic_at(cells).expect("at");
        assert_eq!(at.len(), n);
        let (dr, du) = moment_gaps(&at, &fields_at(&full, cells));
        assert!(dr <= 1e-6 && du <= 1e-6 * scale, "{n} cells: {dr:e} {du:e}");
    }
    assert!(gpu.macroscopic_at(&[]).expect("empty").is_empty());
    let cpu = Lbm::<f64>::new(nx, ny, op, Boundaries::ChannelWalls, [1e-5, 0.0]).expect("cpu");
    let bad = [5, nx * ny, 7];
    let cpu_err = cpu.macroscopic_at(&bad).expect_err("cpu refuses");
    match gpu.macroscopic_at(&bad) {
        Err(GpuError::Lbm(e)) => assert_eq!(e, cpu_err),
        other => panic!("expected the CPU's refusal, got {other:?}"),
    }
    let solver: &mut dyn LatticeSolver = &mut gpu;
    assert_eq!(solver.macroscopic_at(&bad), Err(cpu_err));
    // the lattice is untouched and still reads
    assert!(solver.macroscopic_at(&[0, nx * ny - 1]).is_ok());
}

/// The CPU lattice's `macroscopic_at` is `macroscopic()` at those cells, bit for bit (a box
/// with local forces and a channel with inlet, outlet, obstacle), through the trait too, and
/// refuses an index outside the lattice. Needs no device.
#[test]
fn cpu_macroscopic_at_is_the_full_read_out_bit_for_bit() {
    let (nx, ny) = (40, 24);
    let op = Operator::Trt {
        tau: 0.6,
        magic: 0.25,
    };
    let local: Vec<((usize, usize), [f64; 2])> = (10..20)
        .map(|x| ((x, 12), [1e-5, -2e-5 * (x as f64 - 15.0) / 5.0]))
        .collect();
    let mut boxed =
        Lbm::<f32>::new(nx, ny, op, Boundaries::ChannelWalls, [1e-5, 0.0]).expect("box");
    boxed.init_equilibrium(shear_wave(nx));
    boxed.set_local_forces(&local).expect("forces");
    boxed.run(30);
    let (schafer_nx, schafer_ny, st_op, channel, _) = schafer_turek_channel();
    let mut channel =
        Lbm::<f64>::channel(schafer_nx, schafer_ny, st_op, channel, [0.0; 2]).expect("channel");
    channel
        .set_local_forces(&[((60, 20), [1e-5, 1e-5])])
        .expect("forces");
    channel.run(50);
    let lattices: [&mut dyn LatticeSolver; 2] = [&mut boxed, &mut channel];
    for solver in lattices {
        let n = solver.nx() * solver.ny();
        let cells: Vec<usize> = (0..n).rev().chain([0, n - 1, 17]).collect();
        let full = solver.macroscopic().expect("full");
        let at = solver.macroscopic_at(&cells).expect("at");
        for (k, &c) in cells.iter().enumerate() {
            let want = [full.rho[c], full.ux[c], full.uy[c]];
            assert!(
                at[k]
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{} cell {c}: {:?} vs {want:?}",
                solver.describe(),
                at[k]
            );
        }
        assert!(solver.macroscopic_at(&[]).expect("empty").is_empty());
        match solver.macroscopic_at(&[3, n]) {
            Err(LbmError::InvalidParameter { name, value, .. }) => {
                assert_eq!(name, "cell index");
                assert_eq!(value, n as f64);
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }
}
