//! `schafer-turek-3d-1z`: steady flow at Re = 20 around a circular cylinder spanning a square
//! channel (Schäfer, Turek et al., Notes Numer. Fluid Mech. 52, 547-566, 1996, case 3D-1Z):
//! channel 2.5 x 0.41 x 0.41 m, cylinder of diameter D = 0.1 m with its axis along z at
//! (x, y) = (0.5, 0.2) m (slightly below the centre line, hence a small lift), inflow
//! `16 U_m y z (H - y)(H - z) / H^4` with `U_m` = 0.45 m/s (mean 0.2), `nu` = 1e-3 m^2/s, no
//! slip on the four side walls and the cylinder, a pressure outlet. Quantities:
//! `c_d = 2 F_x / (rho U_mean^2 D H)`, `c_l = 2 F_y / (rho U_mean^2 D H)` and
//! `delta_p = p(0.45, 0.20, 0.205) - p(0.55, 0.20, 0.205)` (Pa, rho = 1), checked against the
//! published intervals.
//!
//! On the lattice: `D` cells per diameter, `dx = 0.1 / D` m, 25 D x 4.1 D x 4.1 D cells; the
//! inlet and outlet of [`flowtank_fsi::lbm3d::open`], the cylinder of
//! [`flowtank_fsi::lbm3d::obstacle`] with Bouzidi links and its momentum-exchange force, TRT
//! (Lambda = 3/16) at `tau = 3 nu + 1/2`; the pressures from the density, `p = c_s^2 (rho - 1)`,
//! at the two points on the cylinder's surface, each extrapolated linearly along x from the two
//! fluid cells in front of it and interpolated bilinearly in y and z. Steady when `c_d` changes
//! by less than 1e-4 of itself over five diameter transits, after at least forty.
//!
//! Measured (docs/lbm3d.md, "Schäfer-Turek 3D-1Z"): at 10 cells per diameter and u_max = 0.05,
//! c_d 6.262, c_l 0.00798 (both just outside the intervals), delta_p 0.1697 (inside); at
//! u_max = 0.1, c_d 6.376: the Mach number's bias is as large as the interval, so the lattice
//! velocity is kept at 0.05. The full suite runs 20 cells per diameter (3.4 million cells).

use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm3d::{
    AxisBoundary, InletProfile3, Lbm3, Lbm3Error, OpenX, Operator3, Shape3, Walls3,
};

use super::SUITE;
use crate::{Case, CaseBuilder, SuiteOptions};

/// The published intervals (Schäfer & Turek 1996, Table 4, case 3D-1Z): `(quantity, lower,
/// upper)`.
pub const BOUNDS_3D_1Z: [(&str, f64, f64); 3] = [
    ("c_d", 6.05, 6.25),
    ("c_l", 0.008, 0.010),
    ("delta_p", 0.165, 0.175),
];

const SOURCE: &str = "Schäfer, Turek et al., Notes Numer. Fluid Mech. 52, 547-566 (1996), case \
     3D-1Z: the published interval (reference = its centre, tolerance = half its width)";

/// The lattice set-up of the case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup3d1z {
    /// Cells per cylinder diameter.
    pub cells_per_diameter: usize,
    /// The inflow's peak velocity in lattice units (`U_m`).
    pub max_velocity_lattice: f64,
}

impl Setup3d1z {
    /// `[nx, ny, nz]`: 25 D x 4.1 D x 4.1 D.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `cells_per_diameter` unless it is a positive
    /// multiple of 10 (the channel is 4.1 diameters high: any other count misplaces the walls
    /// relative to the cylinder, and the lift follows that offset).
    pub fn dims(&self) -> Result<[usize; 3], Lbm3Error> {
        let d = self.cells_per_diameter;
        if d == 0 || !d.is_multiple_of(10) {
            return Err(Lbm3Error::InvalidParameter {
                name: "cells_per_diameter",
                value: d as f64,
                expected: "a positive multiple of 10 (the channel is 4.1 diameters high)",
            });
        }
        Ok([25 * d, 41 * d / 10, 41 * d / 10])
    }

    /// The mean inflow velocity (lattice units), `4/9 U_m`.
    #[must_use]
    pub fn mean_velocity(&self) -> f64 {
        4.0 / 9.0 * self.max_velocity_lattice
    }

    /// The relaxation time for Re = 20.
    #[must_use]
    pub fn tau(&self) -> f64 {
        3.0 * self.mean_velocity() * self.cells_per_diameter as f64 / 20.0 + 0.5
    }
}

/// What a steady run measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run3d1z {
    /// Drag coefficient.
    pub c_d: f64,
    /// Lift coefficient.
    pub c_l: f64,
    /// Pressure difference between the cylinder's front and back (Pa).
    pub delta_p_pa: f64,
    /// Steps taken.
    pub steps: u64,
}

/// Runs the case to steady state (at most `max_steps`).
///
/// # Errors
/// The lattice's refusals; [`Lbm3Error::InvalidParameter`] naming `steps` when it is not
/// steady within `max_steps` or diverges.
pub fn run_3d_1z(setup: Setup3d1z, max_steps: u64) -> Result<Run3d1z, Lbm3Error> {
    let d = setup.cells_per_diameter as f64;
    let [nx, ny, nz] = setup.dims()?;
    let walls = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::NO_SLIP,
        z: AxisBoundary::NO_SLIP,
    };
    let mut lbm = Lbm3::<f32>::new(nx, ny, nz, Operator3::trt(setup.tau()), walls, [0.0; 3])?;
    let u_mean = setup.mean_velocity();
    // one diameter's transit, in steps: the ramp and the convergence check
    let transit = (d / u_mean).ceil() as u64;
    lbm.set_open_x(OpenX {
        inlet: InletProfile3::Duct {
            u_max: setup.max_velocity_lattice,
        },
        ramp_steps: 10 * transit,
        outlet: flowtank_fsi::lbm::Outlet::Pressure,
    })?;
    // physical x, y of the cylinder's axis at 5 D and 2 D from the inlet and bottom walls
    // (the walls half a cell below the first cells)
    let cylinder = Shape3::CylinderZ {
        centre: [5.0 * d - 0.5, 2.0 * d - 0.5],
        radius: 0.5 * d,
    };
    lbm.set_obstacles(&[cylinder], WallRule::Bouzidi)?;
    let scale = 0.5 * u_mean * u_mean * d * nz as f64;
    let mut last = f64::NAN;
    let check = 5 * transit;
    while lbm.steps() < max_steps {
        lbm.run(check);
        let c_d = lbm.obstacle_forces()[0][0] / scale;
        if !c_d.is_finite() || !lbm.is_finite() {
            break;
        }
        if lbm.steps() >= 8 * check && (c_d - last).abs() < 1e-4 * c_d.abs() {
            let c_l = lbm.obstacle_forces()[0][1] / scale;
            return Ok(Run3d1z {
                c_d,
                c_l,
                delta_p_pa: delta_p(&lbm, d) / (u_mean * u_mean) * 0.2 * 0.2,
                steps: lbm.steps(),
            });
        }
        last = c_d;
    }
    Err(Lbm3Error::InvalidParameter {
        name: "steps",
        value: lbm.steps() as f64,
        expected: "a steady state within the step budget (c_d steady to 1e-4)",
    })
}

/// `p(front) - p(back)` in lattice units on the cylinder of `d` cells (module documentation).
fn delta_p(lbm: &Lbm3<f32>, d: f64) -> f64 {
    let [nx, ny, _] = lbm.dims();
    let f = lbm.macroscopic();
    let (yc, zc) = (2.0 * d - 0.5, 2.05 * d - 0.5);
    let (y0, z0) = (yc.floor() as usize, zc.floor() as usize);
    let (wy, wz) = (yc - y0 as f64, zc - z0 as f64);
    let section = |x: usize| {
        let mut s = 0.0;
        for (dy, cy) in [(0, 1.0 - wy), (1, wy)] {
            for (dz, cz) in [(0, 1.0 - wz), (1, wz)] {
                s += cy * cz * f.rho[((z0 + dz) * ny + y0 + dy) * nx + x];
            }
        }
        (s - 1.0) / 3.0
    };
    // the surface point, and the two fluid cells before it along x
    let at = |x: f64, towards_inlet: bool| {
        let (a, b) = if towards_inlet {
            let a = x.floor() as usize;
            (a, a - 1)
        } else {
            let a = x.ceil() as usize;
            (a, a + 1)
        };
        let (pa, pb) = (section(a), section(b));
        pa + (x - a as f64).abs() * (pa - pb)
    };
    at(4.5 * d - 0.5, true) - at(5.5 * d - 0.5, false)
}

/// The full suite's resolution (the quick suite has no 3D-1Z case: at the 10 cells per
/// diameter it could afford, c_d and c_l land just outside their intervals).
pub const SETUP_FULL: Setup3d1z = Setup3d1z {
    cells_per_diameter: 20,
    max_velocity_lattice: 0.05,
};

/// The cases (full suite only).
pub(super) fn cases(options: SuiteOptions) -> Vec<Case> {
    if options.quick {
        return Vec::new();
    }
    let case = "schafer-turek-3d-1z";
    let b = CaseBuilder {
        suite: SUITE,
        case,
        source: SOURCE,
    };
    match run_3d_1z(SETUP_FULL, 400_000) {
        Ok(r) => BOUNDS_3D_1Z
            .iter()
            .zip([r.c_d, r.c_l, r.delta_p_pa])
            .zip(["1", "1", "Pa"])
            .map(|((&(q, lo, hi), v), unit)| {
                b.absolute(q, 0.5 * (lo + hi), v, 0.5 * (hi - lo), unit)
            })
            .collect(),
        Err(e) => vec![Case::failed(SUITE, case, "c_d", 6.15, "1", &e.to_string())],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_channel_is_four_point_one_diameters_high_and_other_resolutions_are_refused() {
        let s = Setup3d1z {
            cells_per_diameter: 20,
            max_velocity_lattice: 0.05,
        };
        assert_eq!(s.dims().ok(), Some([500, 82, 82]));
        // Re = U_mean D / nu = 20 with U_mean = 4/9 U_m
        let nu = (s.tau() - 0.5) / 3.0;
        assert!((s.mean_velocity() * 20.0 / nu - 20.0).abs() < 1e-12);
        let e = Setup3d1z {
            cells_per_diameter: 15,
            ..s
        }
        .dims()
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
        assert!(e.contains("cells_per_diameter"), "{e}");
    }
}
