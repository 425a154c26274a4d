//! Open ends of the 3D channel along x ([`OpenX`]): a velocity inlet below the first layer
//! (`x = -1/2`) and a pressure outlet above the last (`x = nx - 1/2`), the 3D form of the 2D
//! tank's inlet and pressure outlet (`crate::lbm::domain`, the same rules and the same
//! extrapolation).
//!
//! For the pull map the two ends are no-slip walls (a population entering through an end is
//! first bounced back from the cell itself, [`Walls3::source`]); the rules then correct that
//! bounced value `b = f*_opp(i)(r)`:
//!
//! - inlet (moving-wall bounce-back, Ladd 1994; Krüger et al. 2017, eq. 5.26):
//!   `f_i = b + 6 w_i rho (c_i . u_in)`, `rho` the cell's density (the sum of its
//!   post-collision populations), `u_in` the inflow at the point where the link crosses the
//!   inlet plane;
//! - pressure outlet (anti-bounce-back, Krüger et al. 2017, eq. 5.53, at `rho_out = 1`):
//!   `f_i = -b + 2 w_i [1 + 9/2 (c_i . u_w)^2 - 3/2 u_w^2]`, with the wall velocity
//!   `u_w = 3/2 u(x) - 1/2 u(x - 1)` extrapolated from the last two layers' post-collision
//!   moments.
//!
//! A population crossing an end and a no-slip side wall at once (an edge of the inlet face)
//! takes the same correction: the inflow at a no-slip wall is the wall's, 0 for the profiles
//! here. A uniform flow with free-slip side walls is an exact fixed point of both rules (tested
//! in `fsi/tests/lbm3d_channel.rs`).
//!
//! [`Walls3::source`]: super::Walls3::source

use super::Lbm3Error;
use super::lattice::{C, Q, W};
use crate::lbm::Outlet;
use crate::lbm::storage::Real;

/// The inflow's profile over the inlet plane (lattice units; `y` and `z` measured in cells
/// from the wall planes at `-1/2`, the duct `ny` x `nz` cells).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum InletProfile3 {
    /// The same velocity `u` (along x) everywhere on the plane.
    Uniform {
        /// Inflow velocity (lattice units).
        u: f64,
    },
    /// The product of two parabolas, `u = 16 u_max y z (H_y - y)(H_z - z) / (H_y^2 H_z^2)`:
    /// the inflow of Schäfer & Turek's 3D benchmarks (1996), zero on the four side walls, mean
    /// `4/9 u_max`.
    Duct {
        /// The velocity on the duct's axis (lattice units).
        u_max: f64,
    },
}

impl InletProfile3 {
    /// The largest inflow speed.
    #[must_use]
    pub const fn max_speed(&self) -> f64 {
        match *self {
            Self::Uniform { u } => u.abs(),
            Self::Duct { u_max } => u_max.abs(),
        }
    }

    /// The inflow velocity along x at (`y`, `z`) of an `ny` x `nz` duct (cell coordinates,
    /// cell centres at integers, walls at `-1/2` and `n - 1/2`).
    #[must_use]
    pub fn at(&self, y: f64, z: f64, ny: usize, nz: usize) -> f64 {
        match *self {
            Self::Uniform { u } => u,
            Self::Duct { u_max } => {
                let (hy, hz) = (ny as f64, nz as f64);
                let (yy, zz) = (y + 0.5, z + 0.5);
                16.0 * u_max * yy * zz * (hy - yy) * (hz - zz) / (hy * hy * hz * hz)
            }
        }
    }
}

/// A velocity inlet at the low x end and an outlet (pressure or convective) at the high one.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OpenX {
    /// The inflow.
    pub inlet: InletProfile3,
    /// Steps over which the inflow ramps up from rest (`1 - cos`, 0 for none): an impulsive
    /// start sends a pressure wave the outlet reflects.
    pub ramp_steps: u64,
    /// The outlet's rule: anti-bounce-back at density 1 (`Pressure`), or the 2D tank's
    /// convective outflow at the mean inflow speed (`Convective`: the incoming populations
    /// obey `df/dt + U df/dx = 0`, implicit upwind, so that vortices leave with less
    /// reflection while the pressure level floats).
    #[serde(default)]
    pub outlet: Outlet,
}

/// The D3Q19 directions entering through the outlet plane (`c_x < 0`), in index order.
pub const INCOMING_AT_OUTLET: [usize; 5] = incoming_at_outlet();

const fn incoming_at_outlet() -> [usize; 5] {
    let mut out = [0; 5];
    let (mut i, mut k) = (0, 0);
    while i < Q {
        if C[i][0] < 0 {
            out[k] = i;
            k += 1;
        }
        i += 1;
    }
    out
}

/// The largest inflow speed accepted (lattice units): Mach `0.2 / c_s` = 0.35, where the
/// weakly compressible lattice's `Ma^2` errors are still a few per cent.
pub const MAX_INFLOW_SPEED: f64 = 0.2;

impl OpenX {
    /// Checks the inflow.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `inlet.u` / `inlet.u_max` for a non-finite speed
    /// or one above [`MAX_INFLOW_SPEED`] (the lattice's Mach limit).
    pub fn validate(&self) -> Result<(), Lbm3Error> {
        let (name, v) = match self.inlet {
            InletProfile3::Uniform { u } => ("inlet.u", u),
            InletProfile3::Duct { u_max } => ("inlet.u_max", u_max),
        };
        if !v.is_finite() || v.abs() > MAX_INFLOW_SPEED {
            return Err(Lbm3Error::InvalidParameter {
                name,
                value: v,
                expected: "a finite inflow speed of at most 0.2 (lattice units: Mach 0.35)",
            });
        }
        Ok(())
    }

    /// The ramp factor at `step` (1 after the ramp).
    #[must_use]
    pub fn ramp(&self, step: u64) -> f64 {
        if step >= self.ramp_steps {
            1.0
        } else {
            0.5 * (1.0 - (core::f64::consts::PI * step as f64 / self.ramp_steps as f64).cos())
        }
    }

    /// The inflow along x on population `i`'s link into cell (`y`, `z`) of the first layer:
    /// at the point where it crosses the inlet plane.
    fn inflow_on_link(&self, i: usize, y: usize, z: usize, dims: [usize; 3], step: u64) -> f64 {
        let (cy, cz) = (f64::from(C[i][1]), f64::from(C[i][2]));
        self.ramp(step)
            * self
                .inlet
                .at(y as f64 - 0.5 * cy, z as f64 - 0.5 * cz, dims[1], dims[2])
    }
}

/// The open ends at the step being taken, with the inflow's turbulent fluctuation on the
/// inlet plane at that step (`[z * ny + y]`, lattice units, before the ramp), if any.
#[derive(Debug, Clone, Copy)]
pub struct OpenStep<'a> {
    /// The ends.
    pub open: &'a OpenX,
    /// The step being taken.
    pub step: u64,
    /// The fluctuation on the inlet plane ([`super::turbulence`]).
    pub fluctuation: Option<&'a [[f64; 3]]>,
    /// The convective outlet's incoming populations at the step's end, `[z * ny + y][k]` for
    /// direction [`INCOMING_AT_OUTLET`]`[k]` (a pressure outlet has none).
    pub outlet_memory: Option<&'a [[f64; 5]]>,
}

/// Post-collision moments `(rho, j)` of cell index `c` of `src`.
fn moments<T: Real>(src: &[&[T]; Q], c: usize) -> (f64, [f64; 3]) {
    let (mut rho, mut j) = (0.0, [0.0; 3]);
    for (i, plane) in src.iter().enumerate() {
        let v = plane[c].to_f64();
        rho += v;
        for a in 0..3 {
            j[a] += v * f64::from(C[i][a]);
        }
    }
    (rho, j)
}

/// The populations entering cell `r` (at `x = 0` or `x = nx - 1`) through an open end,
/// corrected in `pre` from their bounced-back values (module documentation). `src` holds the
/// post-collision populations of the step before, `step` the step being taken.
pub(super) fn correct_ends<T: Real>(
    at: OpenStep<'_>,
    src: &[&[T]; Q],
    pre: &mut [f64; Q],
    r: [usize; 3],
    dims: [usize; 3],
) {
    let [nx, ny, _] = dims;
    let (open, step) = (at.open, at.step);
    let index = |x: usize| (r[2] * ny + r[1]) * nx + x;
    if r[0] == 0 {
        let (rho, _) = moments(src, index(0));
        // the moving wall's velocity: the mean profile where the link crosses the plane,
        // plus the cell's fluctuation (both ramped)
        let du = at.fluctuation.map_or([0.0; 3], |f| {
            f[r[2] * ny + r[1]].map(|v| v * open.ramp(step))
        });
        for i in (0..Q).filter(|&i| C[i][0] > 0) {
            let u = open.inflow_on_link(i, r[1], r[2], dims, step);
            let cu = f64::from(C[i][0]) * (u + du[0])
                + f64::from(C[i][1]) * du[1]
                + f64::from(C[i][2]) * du[2];
            pre[i] += 6.0 * W[i] * rho * cu;
        }
    }
    if r[0] == nx - 1
        && let Some(memory) = at.outlet_memory
    {
        let m = memory[r[2] * ny + r[1]];
        for (k, &i) in INCOMING_AT_OUTLET.iter().enumerate() {
            pre[i] = m[k];
        }
    } else if r[0] == nx - 1 {
        let (rho_a, ja) = moments(src, index(nx - 1));
        let (rho_b, jb) = moments(src, index(nx - 2));
        let u: [f64; 3] = core::array::from_fn(|a| 1.5 * ja[a] / rho_a - 0.5 * jb[a] / rho_b);
        let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        for i in (0..Q).filter(|&i| C[i][0] < 0) {
            let cu = (0..3).map(|a| f64::from(C[i][a]) * u[a]).sum::<f64>();
            pre[i] = -pre[i] + 2.0 * W[i] * (1.0 + 4.5 * cu * cu - 1.5 * usq);
        }
    }
}
