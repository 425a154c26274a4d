//! What the GPU-against-CPU test files (`fsi/tests/lbm_gpu_*.rs`) share: the device, the
//! population differences and their agreement bound, the initial shear wave, the coarse
//! Schäfer-Turek channel.
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.
//!
//! Agreement bound ("to f32 rounding"): both paths collide in f32 in the same operation order,
//! but the GPU compiler may fuse multiply-adds and the CPU compiler vectorises differently, so
//! the two f32 runs drift apart by rounding. Each case therefore also runs the CPU path in f64,
//! and the bound is `max |f_gpu - f_cpu32| <= 3 max |f_cpu32 - f_cpu64|`: the GPU is as close
//! to the CPU as the CPU's own f32 rounding (measured ratios 0.5-2, see the printed lines).

// each test file uses part of these helpers
#![allow(dead_code)]

use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::gpu::{GpuContext, GpuError, GpuLbm};
use flowtank_fsi::lbm::{Boundaries, Channel, Inlet, Lbm, Operator, Outlet, Profile, Real, Shape};
use std::sync::{Arc, OnceLock};

/// The shared device, or `None` (skip) where there is no adapter and CI does not require one.
pub fn device() -> Option<Arc<GpuContext>> {
    static CTX: OnceLock<Result<Arc<GpuContext>, GpuError>> = OnceLock::new();
    match CTX.get_or_init(GpuContext::new) {
        Ok(c) => Some(Arc::clone(c)),
        Err(e) => {
            assert!(
                std::env::var("FLOWTANK_REQUIRE_GPU").as_deref() != Ok("1"),
                "FLOWTANK_REQUIRE_GPU=1 but no GPU adapter: {e}"
            );
            eprintln!("skipping the GPU test: {e}");
            None
        }
    }
}

pub fn max_difference<A: Real, B: Real>(a: &Lbm<A>, b: &Lbm<B>) -> f64 {
    let (a, b) = (a.populations().planes(), b.populations().planes());
    a.iter()
        .zip(b.iter())
        .flat_map(|(p, q)| p.iter().zip(q.iter()))
        .map(|(x, y)| (x.to_f64() - y.to_f64()).abs())
        .fold(0.0, f64::max)
}

/// `(max |gpu - cpu32|, max |cpu32 - cpu64|)` over the populations; also checks that the GPU,
/// which stores `f - w` (see `shaders/lbm_collision.wgsl`), is closer to the f64 run than the
/// CPU's f32 path: `max |gpu - cpu64| <= max |cpu32 - cpu64| / 2` (measured: 0.01-0.2 of it;
/// the host copy of the GPU state is itself rounded to f32 once).
pub fn differences(cpu: &Lbm<f32>, cpu64: &Lbm<f64>, gpu: &mut GpuLbm) -> (f64, f64) {
    let host = gpu.download().expect("download");
    let (d_gpu, d_round) = (max_difference(cpu, host), max_difference(cpu, cpu64));
    let d_exact = max_difference(host, cpu64);
    eprintln!("  max |f_gpu - f_cpu64| = {d_exact:.2e}");
    assert!(d_exact <= 0.5 * d_round, "{d_exact:e} vs {d_round:e}");
    (d_gpu, d_round)
}

/// The agreement bound of the module docs.
pub fn assert_within_rounding(case: &str, (d_gpu, d_round): (f64, f64)) {
    eprintln!(
        "{case}: max |f_gpu - f_cpu32| = {d_gpu:.2e}, f32 rounding max |f_cpu32 - f_cpu64| = \
         {d_round:.2e} (ratio {:.2})",
        d_gpu / d_round
    );
    assert!(
        d_round > 0.0,
        "{case}: the f64 run must differ from the f32 one"
    );
    assert!(
        d_gpu <= 3.0 * d_round,
        "{case}: {d_gpu:e} vs rounding {d_round:e}"
    );
}

pub fn shear_wave(n: usize) -> impl Fn(usize, usize) -> (f64, f64, f64) {
    move |x, y| {
        let k = 2.0 * std::f64::consts::PI / n as f64;
        (
            1.0 + 0.001 * (k * (x + y) as f64).cos(),
            0.03 * (k * y as f64).sin(),
            0.02 * (k * x as f64).sin(),
        )
    }
}

/// Schäfer-Turek 2D-1 geometry at 10 cells per diameter (220 x 41): parabolic inlet, pressure
/// outlet, Bouzidi cylinder, incompressible TRT.
pub fn schafer_turek_channel() -> (usize, usize, Operator, Channel, Profile) {
    let d = 10.0;
    let (nx, ny) = (220, 41);
    let u_max = 0.1;
    let nu = 2.0 / 3.0 * u_max * d / 20.0;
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
        obstacles: vec![Shape::Circle {
            center: [20.0, 20.0],
            radius: 5.0,
        }],
        sponge: None,
        wall_rule: WallRule::Bouzidi,
    };
    (nx, ny, op, channel, profile)
}
