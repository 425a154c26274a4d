//! The lateral force on a prescribed body motion in the 2D and the 3D lattice tank (issue 19):
//! a thin body heaving broadside, `y(t) = A (1 - cos(omega t))`, its hydrodynamic force fitted
//! over the periods after the first as `F = -m dU/dt - c U` (added mass `m`, damping `c`).
//!
//! ```text
//! cargo run --release -p flowtank-fsi --example lateral_force_2d_3d -- strip A_CELLS
//! cargo run --release -p flowtank-fsi --example lateral_force_2d_3d -- quasi2d A_CELLS
//! cargo run --release -p flowtank-fsi --example lateral_force_2d_3d -- disk A_CELLS
//! cargo run --release -p flowtank-fsi --example lateral_force_2d_3d -- fish DX_MM [MARGIN_M]
//! ```
//!
//! An optional third argument sets the markers `INSET_CELLS` inside the plate's or disk's
//! edge (the diffuse interface reaches beyond its last marker), a fourth the relaxation time
//! (default 0.502).
//!
//! - `strip`: a flat plate of half-width `a` in the 2D lattice (exact potential-flow added
//!   mass `rho pi a^2` per unit depth); `quasi2d`: the same plate through the periodic depth
//!   of the 3D lattice (the same problem on the other code); `disk`: a disk of radius `a` in
//!   the 3D lattice (exact `8 rho a^3 / 3`, Lamb, Hydrodynamics, 1932, sec. 108). Lattice
//!   units; the box is `16 a` across with free-slip walls, the period `500 a` steps
//!   (`tau = 0.502`).
//! - `fish`: the default fish's side profile (body 0.13 m x 0.02 m, caudal fin 0.10 m x
//!   0.06 m) heaving 5 mm at 1 Hz in water (`MARGIN_M` of water around it, default 0.05 m),
//!   in the 3D tank and in the 2D mid-plane tank with
//!   the strip assumption (`crate::coupling::rod`: the force per unit depth times the local
//!   height), printed with the slender-body estimate `rho pi / 4 sum h^2 dx`.
//!
//! docs/ibm3d.md holds the measured tables.

use std::error::Error;
use std::f64::consts::{PI, TAU};

use flowtank_fsi::coupling::immersed3::{ImmersedSurface, step_with_surface};
use flowtank_fsi::coupling::{ImmersedBody, step_with_body};
use flowtank_fsi::ibm::{DeltaKernel, ForcingScheme, Markers};
use flowtank_fsi::ibm3d::Surface;
use flowtank_fsi::lbm::collision::Operator;
use flowtank_fsi::lbm::{Boundaries, Lbm};
use flowtank_fsi::lbm3d::{AxisBoundary, Lbm3, Operator3, Wall, Walls3};

const SLIP: AxisBoundary = AxisBoundary::Walls {
    low: Wall::FreeSlip,
    high: Wall::FreeSlip,
};

/// A prescribed heave: period in steps, velocity amplitude (lattice units).
#[derive(Clone, Copy)]
struct Heave {
    period: f64,
    u0: f64,
}

impl Heave {
    /// (displacement, velocity, acceleration) at time `t` (steps).
    fn at(self, t: f64) -> (f64, f64, f64) {
        let w = TAU / self.period;
        let (s, c) = (w * t).sin_cos();
        (self.u0 / w * (1.0 - c), self.u0 * s, self.u0 * w * c)
    }
}

/// Least-squares `F = -m a - c u` over the samples `(u, a, F)`: `(m, c)`.
fn fit(samples: &[(f64, f64, f64)]) -> (f64, f64) {
    let (mut saa, mut sau, mut suu, mut sfa, mut sfu) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(u, a, f) in samples {
        saa += a * a;
        sau += a * u;
        suu += u * u;
        sfa += f * a;
        sfu += f * u;
    }
    let det = saa * suu - sau * sau;
    (
        -(sfa * suu - sfu * sau) / det,
        -(sfu * saa - sfa * sau) / det,
    )
}

/// Runs `periods` periods of `heave`, calling `step(s, displacement, velocity)` for the
/// force; fits over the periods after the first.
fn run(
    heave: Heave,
    periods: usize,
    mut step: impl FnMut(f64, f64) -> Result<f64, Box<dyn Error>>,
) -> Result<(f64, f64), Box<dyn Error>> {
    let per = heave.period.round() as usize;
    let mut samples = Vec::with_capacity(per * periods);
    for s in 0..per * periods {
        // the marker velocity of the step taken at time s is the one at s + 1/2
        let (y, u, a) = heave.at(s as f64 + 0.5);
        let f = step(y, u)?;
        if s >= per {
            samples.push((u, a, f));
        }
    }
    Ok(fit(&samples))
}

fn strip_2d(a: f64, inset: f64, tau: f64) -> Result<(f64, f64), Box<dyn Error>> {
    let n = (16.0 * a).round() as usize;
    let op = Operator::RegularizedBgk { tau };
    let mut lbm = Lbm::<f32>::new(n, n, op, Boundaries::FreeSlipWalls, [0.0; 2])?;
    let c = n as f64 / 2.0;
    let heave = Heave {
        period: 500.0 * a,
        u0: 0.004,
    };
    run(heave, 3, |y, u| {
        let half = a - inset;
        let mut markers = Markers::from_polyline(&[[c - half, c + y], [c + half, c + y]], 1.0)?;
        markers.set_uniform_velocity([0.0, u])?;
        let velocities = vec![[0.0, u]; markers.len()];
        let body = ImmersedBody {
            markers,
            kernel: DeltaKernel::FourPoint,
            iterations: 5,
            scheme: ForcingScheme::MultiDirect { relaxation: 1.0 },
        };
        Ok(step_with_body(&mut lbm, &body, &velocities)?.force_on_body[1])
    })
}

fn sheet_3d(a: f64, disk: bool, inset: f64, tau: f64) -> Result<(f64, f64), Box<dyn Error>> {
    let n = (16.0 * a).round() as usize;
    let nz = if disk { n } else { 4 };
    let walls = Walls3 {
        x: SLIP,
        y: SLIP,
        z: if disk { SLIP } else { AxisBoundary::Periodic },
    };
    let op = Operator3::RegularizedBgk { tau };
    let mut lbm = Lbm3::<f32>::new(n, n, nz, op, walls, [0.0; 3])?;
    let centre = [n as f64 / 2.0, n as f64 / 2.0, nz as f64 / 2.0];
    let base = if disk {
        Surface::disk(centre, [0.0, 1.0, 0.0], a - inset, 0.7)?
    } else {
        Surface::rectangle(
            centre,
            [a - inset, 0.0, 0.0],
            [0.0, 0.0, nz as f64 / 2.0],
            1.0,
        )?
    };
    let heave = Heave {
        period: 500.0 * a,
        u0: 0.004,
    };
    let (m, c) = run(heave, 3, |y, u| {
        let body = ImmersedSurface {
            surface: base.translated([0.0, y, 0.0], [0.0, u, 0.0])?,
            kernel: DeltaKernel::FourPoint,
            iterations: 5,
            relaxation: 1.0,
        };
        Ok(step_with_surface(&mut lbm, &body)?.force_on_body[1])
    })?;
    // the quasi-2D plate's force per unit depth
    let depth = if disk { 1.0 } else { nz as f64 };
    Ok((m / depth, c / depth))
}

/// The fish's side profile: (x from the head, length, height) of its parts, metres.
const PROFILE: [(f64, f64, f64); 2] = [(0.0, 0.13, 0.02), (0.13, 0.10, 0.06)];

fn fish(dx_mm: f64, margin_m: f64) -> Result<(), Box<dyn Error>> {
    let dx = dx_mm * 1e-3;
    let (rho, nu) = (1000.0, 1.0e-6);
    let (amplitude_m, freq_hz) = (0.005, 1.0);
    let speed_m_s = TAU * amplitude_m * freq_hz;
    // a low lattice speed keeps the box's acoustic period well below the heave's
    let u0 = 0.002;
    let dt = u0 * dx / speed_m_s;
    let tau = 0.5 + 3.0 * nu * dt / (dx * dx);
    let heave = Heave {
        period: 1.0 / (freq_hz * dt),
        u0,
    };
    let length_m = 0.23;
    let cells = |m: f64| (m / dx).round() as usize;
    let (nx, ny, nz) = (
        cells(length_m + 2.0 * margin_m),
        cells(2.0 * margin_m),
        cells(0.06 + 2.0 * margin_m),
    );
    let x0 = margin_m / dx;
    let (yc, zc) = (ny as f64 / 2.0, nz as f64 / 2.0);
    // lattice added mass and damping to kg and kg/s
    let (mass_unit, damping_unit) = (rho * dx.powi(3), rho * dx.powi(3) / dt);
    println!(
        "fish profile at dx = {dx_mm} mm, {margin_m} m of water around it: 3D box {nx} x {ny} x {nz}, dt = {dt:.3e} s, \
         {:.0} steps per period, tau = {tau:.5}",
        heave.period
    );
    let op3 = Operator3::RegularizedSmagorinskyBgk {
        tau,
        smagorinsky_constant: 0.1,
    };
    let walls = Walls3 {
        x: AxisBoundary::Periodic,
        y: SLIP,
        z: SLIP,
    };
    let mut lbm3 = Lbm3::<f32>::new(nx, ny, nz, op3, walls, [0.0; 3])?;
    let mut positions = Vec::new();
    let mut areas = Vec::new();
    for (start, len, h) in PROFILE {
        let part = Surface::rectangle(
            [x0 + (start + len / 2.0) / dx, yc, zc],
            [len / (2.0 * dx), 0.0, 0.0],
            [0.0, 0.0, h / (2.0 * dx)],
            0.7,
        )?;
        positions.extend_from_slice(part.positions());
        areas.extend_from_slice(part.areas());
    }
    let base = Surface::new(positions, areas)?;
    let (m3, c3) = run(heave, 3, |y, u| {
        let body = ImmersedSurface {
            surface: base.translated([0.0, y, 0.0], [0.0, u, 0.0])?,
            kernel: DeltaKernel::FourPoint,
            iterations: 5,
            relaxation: 1.0,
        };
        Ok(step_with_surface(&mut lbm3, &body)?.force_on_body[1])
    })?;
    let op2 = Operator::RegularizedSmagorinskyBgk {
        tau,
        smagorinsky_constant: 0.1,
    };
    let mut lbm2 = Lbm::<f32>::new(nx, ny, op2, Boundaries::FreeSlipWalls, [0.0; 2])?;
    let height_at = |x_cells: f64| {
        let s = (x_cells - x0) * dx;
        PROFILE
            .iter()
            .find(|(start, len, _)| s >= *start && s <= start + len)
            .map_or(0.0, |p| p.2)
    };
    let (m2, c2) = run(heave, 3, |y, u| {
        let line = [[x0, yc + y], [x0 + length_m / dx, yc + y]];
        let mut markers = Markers::from_polyline(&line, 1.0)?;
        markers.set_uniform_velocity([0.0, u])?;
        let velocities = vec![[0.0, u]; markers.len()];
        let ds = markers.ds();
        let xs: Vec<f64> = markers.positions().iter().map(|p| p[0]).collect();
        let body = ImmersedBody {
            markers,
            kernel: DeltaKernel::FourPoint,
            iterations: 5,
            scheme: ForcingScheme::MultiDirect { relaxation: 1.0 },
        };
        let r = step_with_body(&mut lbm2, &body, &velocities)?;
        // the strip assumption: each slice's force per unit depth times its height (cells)
        Ok(r.force_per_length
            .iter()
            .zip(&xs)
            .map(|(f, &x)| f[1] * ds * height_at(x) / dx)
            .sum())
    })?;
    let slender = rho * PI / 4.0 * PROFILE.iter().map(|p| p.1 * p.2 * p.2).sum::<f64>();
    let (m3, c3, m2, c2) = (
        m3 * mass_unit,
        c3 * damping_unit,
        m2 * mass_unit,
        c2 * damping_unit,
    );
    println!(
        "added mass: 3D {m3:.4} kg, 2D strip model {m2:.4} kg (ratio {:.2}); slender-body \
         estimate {slender:.4} kg",
        m2 / m3
    );
    println!(
        "damping: 3D {c3:.4} kg/s, 2D strip model {c2:.4} kg/s (ratio {:.2})",
        c2 / c3
    );
    let amplitude = |m: f64, c: f64| {
        let w = TAU * freq_hz;
        let (a, u) = (speed_m_s * w, speed_m_s);
        (m * a).hypot(c * u)
    };
    println!(
        "lateral force amplitude: 3D {:.4} N, 2D strip model {:.4} N",
        amplitude(m3, c3),
        amplitude(m2, c2)
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |s: &String| s.parse::<f64>();
    let (case, value, inset, tau) = match args.as_slice() {
        [case, value] => (case.as_str(), number(value)?, 0.0, 0.502),
        [case, value, inset] => (case.as_str(), number(value)?, number(inset)?, 0.502),
        [case, value, inset, tau] => (case.as_str(), number(value)?, number(inset)?, number(tau)?),
        _ => {
            return Err(
                "usage: lateral_force_2d_3d strip|quasi2d|disk A_CELLS [INSET_CELLS [TAU]] | fish DX_MM [MARGIN_M]"
                    .into(),
            );
        }
    };
    let (m, c, exact) = match case {
        "strip" => {
            let (m, c) = strip_2d(value, inset, tau)?;
            (m, c, PI * value * value)
        }
        "quasi2d" => {
            let (m, c) = sheet_3d(value, false, inset, tau)?;
            (m, c, PI * value * value)
        }
        "disk" => {
            let (m, c) = sheet_3d(value, true, inset, tau)?;
            (m, c, 8.0 / 3.0 * value.powi(3))
        }
        "fish" => return fish(value, if args.len() == 3 { inset } else { 0.05 }),
        other => return Err(format!("unknown case `{other}`").into()),
    };
    println!(
        "{case} a = {value}, markers inset {inset} cells, tau {tau}: added mass {m:.3} (lattice units), exact {exact:.3}, ratio {:.4}; \
         damping {c:.4}",
        m / exact
    );
    Ok(())
}
