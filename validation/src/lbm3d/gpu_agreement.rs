//! `gpu-equals-cpu-3d` (with `--backend gpu` only): the device lattice
//! (`flowtank_fsi::lbm3d::gpu`) against its oracle, the CPU lattice, on the set-ups of the
//! suite's quick cases (the square duct at its middle quick resolution under its force, the
//! Taylor-Green vortex at 32³ for each of its operators, the mixed-wall box of the mass cases
//! under its oblique force for every operator). The suite's physics runs in f64 on the CPU
//! (WGSL has no f64); here the same set-up runs a fixed number of steps in f32 on the device,
//! in f32 and f64 on the CPU, and the measure is
//! `max |f_gpu - f_cpu32| / max |f_cpu32 - f_cpu64|` over every population, at most 3: the
//! device is as close to the CPU as the CPU's own f32 rounding (the bound of the 2D GPU path,
//! fsi/tests/common/mod.rs).

use std::f64::consts::PI;

use flowtank_fsi::lbm::Real;
use flowtank_fsi::lbm3d::gpu::GpuLbm3;
use flowtank_fsi::lbm3d::reference::chapman_enskog_populations;
use flowtank_fsi::lbm3d::{AxisBoundary, Lbm3, Operator3, Wall, Walls3};

use super::taylor_green::{TG_AMPLITUDE, TG_OPERATORS, tg_field};
use super::{SUITE, label};
use crate::{Case, CaseBuilder, SuiteOptions};

/// The agreement bound: 3 times the CPU's own f32 rounding.
pub const ROUNDING_FACTOR: f64 = 3.0;

const CASE: &str = "gpu-equals-cpu-3d";

/// One set-up: size, operator, walls, force, initial populations, steps.
struct Setup {
    name: String,
    dims: [usize; 3],
    operator: Operator3,
    walls: Walls3,
    force: [f64; 3],
    init: Box<dyn Fn([usize; 3]) -> [f64; 19]>,
    steps: u64,
}

impl Setup {
    fn lattice<T: Real>(&self) -> Result<Lbm3<T>, String> {
        let [nx, ny, nz] = self.dims;
        let mut lbm = Lbm3::<T>::new(nx, ny, nz, self.operator, self.walls, self.force)
            .map_err(|e| e.to_string())?;
        lbm.init_populations(&self.init);
        Ok(lbm)
    }

    /// `max |f_gpu - f_cpu32| / max |f_cpu32 - f_cpu64|` after the set-up's steps.
    fn ratio(&self) -> Result<f64, String> {
        let ctx = crate::lbm::device().map_err(|e| e.to_string())?;
        let mut cpu = self.lattice::<f32>()?;
        let mut cpu64 = self.lattice::<f64>()?;
        let mut gpu = GpuLbm3::from_cpu(&ctx, &cpu).map_err(|e| e.to_string())?;
        cpu.run(self.steps);
        cpu64.run(self.steps);
        gpu.run(self.steps).map_err(|e| e.to_string())?;
        let mut host = self.lattice::<f32>()?;
        gpu.to_cpu(&mut host).map_err(|e| e.to_string())?;
        let d_gpu = cpu.max_population_difference(&host);
        let d_round = cpu.max_population_difference(&cpu64);
        if d_round > 0.0 {
            Ok(d_gpu / d_round)
        } else {
            Err("the f64 run did not differ from the f32 one".into())
        }
    }
}

fn setups(options: SuiteOptions) -> Vec<Setup> {
    let mut out = Vec::new();
    // the duct: the middle quick resolution, from rest under its force
    let n = super::duct::duct_resolutions(options)[1];
    let op = super::duct::DUCT_OPERATOR;
    let g = 0.01 * 8.0 * op.viscosity() / (n * n) as f64;
    out.push(Setup {
        name: format!("duct n={n} {}", label(op)),
        dims: [3, n, n],
        operator: op,
        walls: Walls3 {
            x: AxisBoundary::Periodic,
            y: AxisBoundary::NO_SLIP,
            z: AxisBoundary::NO_SLIP,
        },
        force: [g, 0.0, 0.0],
        init: Box::new(|_| flowtank_fsi::lbm3d::lattice::equilibrium(1.0, [0.0; 3])),
        steps: 400,
    });
    // the Taylor-Green vortex at 32³, each operator, started as the suite starts it
    for op in TG_OPERATORS {
        let n = 32;
        out.push(Setup {
            name: format!("taylor-green n={n} {}", label(op)),
            dims: [n; 3],
            operator: op,
            walls: Walls3::PERIODIC,
            force: [0.0; 3],
            init: Box::new(move |r| {
                let (u, grad) = tg_field(n, TG_AMPLITUDE, r);
                chapman_enskog_populations(1.0, u, grad, op.tau())
            }),
            steps: 200,
        });
    }
    // the mass cases' box under mixed walls and an oblique force, every operator
    let mixed = Walls3 {
        x: AxisBoundary::NO_SLIP,
        y: AxisBoundary::Walls {
            low: Wall::NoSlip,
            high: Wall::FreeSlip,
        },
        z: AxisBoundary::FREE_SLIP,
    };
    let ops = [
        Operator3::Bgk { tau: 0.6 },
        Operator3::trt(0.55),
        Operator3::RegularizedBgk { tau: 0.52 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.51,
            smagorinsky_constant: 0.1,
        },
    ];
    for op in ops {
        let dims = [9, 7, 6];
        let l = dims.map(|v| v as f64);
        out.push(Setup {
            name: format!("mixed walls 9x7x6 {}", label(op)),
            dims,
            operator: op,
            walls: mixed,
            force: [1e-5, -2e-5, 1.5e-5],
            init: Box::new(move |r| {
                let [x, y, z] = [0, 1, 2].map(|a| r[a] as f64 / l[a]);
                flowtank_fsi::lbm3d::lattice::equilibrium(
                    1.0 + 0.01 * (2.0 * PI * (x + 2.0 * y - z)).sin(),
                    [
                        0.05 * (2.0 * PI * 3.0 * y).sin(),
                        0.03 * (2.0 * PI * (2.0 * x + z)).cos(),
                        0.04 * (2.0 * PI * y).cos() * (2.0 * PI * x).sin(),
                    ],
                )
            }),
            steps: 300,
        });
    }
    out
}

/// The cases (none without `--backend gpu`).
pub(super) fn cases(options: SuiteOptions) -> Vec<Case> {
    if !options.gpu {
        return Vec::new();
    }
    let source = "the CPU lattice (fsi/src/lbm3d), the device's oracle, in f32 and f64 on the \
                  same set-up; bound: 3 x the CPU's own f32 rounding (fsi/tests/common/mod.rs)";
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source,
    };
    setups(options)
        .iter()
        .map(|s| {
            let quantity = format!(
                "{}, {} steps: max |f_gpu - f_cpu32| / max |f_cpu32 - f_cpu64|",
                s.name, s.steps
            );
            match s.ratio() {
                Ok(r) => b.at_most(&quantity, ROUNDING_FACTOR, r, "-"),
                Err(e) => Case::failed(SUITE, CASE, &quantity, ROUNDING_FACTOR, "-", &e),
            }
        })
        .collect()
}
