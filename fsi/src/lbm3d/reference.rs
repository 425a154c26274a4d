//! Analytic reference flows of the 3D tests: the Taylor-Green vortex and the shear wave in the
//! linear (low Reynolds number) regime, and plane Poiseuille flow between two half-way
//! bounce-back walls with its known lattice slip.

use super::lattice::{C, CS2, Q, W, equilibrium};
use core::f64::consts::PI;

/// The first-order Chapman-Enskog non-equilibrium populations of a velocity gradient,
/// `f_i^neq = -tau w_i rho / c_s^2 (c_i c_i - c_s^2 I) : S`, `S` the strain rate (Krüger et
/// al. 2017, ch. 4): starting a decay test from `f^eq + f^neq` avoids the initial layer that
/// otherwise spoils its convergence order.
#[must_use]
pub fn chapman_enskog_populations(
    rho: f64,
    u: [f64; 3],
    grad_u: [[f64; 3]; 3],
    tau: f64,
) -> [f64; Q] {
    let mut f = equilibrium(rho, u);
    for (i, fi) in f.iter_mut().enumerate() {
        let mut q_s = 0.0;
        for a in 0..3 {
            for b in 0..3 {
                let q = f64::from(C[i][a] * C[i][b]) - if a == b { CS2 } else { 0.0 };
                q_s += q * 0.5 * (grad_u[a][b] + grad_u[b][a]);
            }
        }
        *fi -= tau * W[i] * rho / CS2 * q_s;
    }
    f
}

/// The Taylor-Green vortex of amplitude `u0` on a periodic `n`³ lattice (Taylor & Green,
/// Proc. R. Soc. Lond. A 158, 499-521, 1937): `u = u0 (sin kx cos ky cos kz, -cos kx sin ky
/// cos kz, 0)`, `k = 2 pi / n`. In the linear regime (`u0 n / nu` small, the non-linear
/// transfer to the `2k` modes negligible) every component decays as `exp(-3 nu k^2 t)`
/// (`|k|^2 = 3 k^2`); the pressure is `p = rho0 u0^2 / 16 (cos 2kx + cos 2ky)(cos 2kz + 2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorGreen3 {
    /// Cells per side.
    pub n: usize,
    /// Velocity amplitude (lattice units).
    pub u0: f64,
}

impl TaylorGreen3 {
    /// The wavenumber `2 pi / n`.
    #[must_use]
    pub fn k(&self) -> f64 {
        2.0 * PI / self.n as f64
    }

    /// The velocity at time 0.
    #[must_use]
    pub fn velocity(&self, r: [usize; 3]) -> [f64; 3] {
        let k = self.k();
        let [sx, sy, _] = r.map(|v| (k * v as f64).sin());
        let [cx, cy, cz] = r.map(|v| (k * v as f64).cos());
        [self.u0 * sx * cy * cz, -self.u0 * cx * sy * cz, 0.0]
    }

    /// `(rho, u)` at time 0, the density carrying the pressure (`p = c_s^2 rho`).
    #[must_use]
    pub fn initial(&self, r: [usize; 3]) -> (f64, [f64; 3]) {
        let k = self.k();
        let [c2x, c2y, c2z] = r.map(|v| (2.0 * k * v as f64).cos());
        let p = self.u0 * self.u0 / 16.0 * (c2x + c2y) * (c2z + 2.0);
        (1.0 + p / CS2, self.velocity(r))
    }

    /// The velocity gradient `d u_a / d x_b` at time 0.
    #[must_use]
    pub fn gradient(&self, r: [usize; 3]) -> [[f64; 3]; 3] {
        let (k, u0) = (self.k(), self.u0);
        let [sx, sy, sz] = r.map(|v| (k * v as f64).sin());
        let [cx, cy, cz] = r.map(|v| (k * v as f64).cos());
        [
            [
                u0 * k * cx * cy * cz,
                -u0 * k * sx * sy * cz,
                -u0 * k * sx * cy * sz,
            ],
            [
                u0 * k * sx * sy * cz,
                -u0 * k * cx * cy * cz,
                u0 * k * cx * sy * sz,
            ],
            [0.0; 3],
        ]
    }

    /// Populations at time 0 for relaxation time `tau` (equilibrium plus the Chapman-Enskog
    /// non-equilibrium part).
    #[must_use]
    pub fn populations(&self, r: [usize; 3], tau: f64) -> [f64; Q] {
        let (rho, u) = self.initial(r);
        chapman_enskog_populations(rho, u, self.gradient(r), tau)
    }

    /// The velocity decay rate `3 nu k^2` (per step) for viscosity `nu`.
    #[must_use]
    pub fn decay_rate(&self, nu: f64) -> f64 {
        3.0 * nu * self.k() * self.k()
    }
}

/// A shear wave on a periodic `n`³ lattice: velocity component `flow` equal to
/// `u0 sin(k x_across)`, `k = 2 pi / n`, along the perpendicular axis `across`. An exact
/// solution of the Navier-Stokes equations (the advection term vanishes): it decays as
/// `exp(-nu k^2 t)` at every amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearWave3 {
    /// Cells per side.
    pub n: usize,
    /// Velocity amplitude (lattice units).
    pub u0: f64,
    /// The velocity component (0, 1, 2 for x, y, z).
    pub flow: usize,
    /// The axis the velocity varies along (not `flow`).
    pub across: usize,
}

impl ShearWave3 {
    /// The wavenumber `2 pi / n`.
    #[must_use]
    pub fn k(&self) -> f64 {
        2.0 * PI / self.n as f64
    }

    /// The velocity at time 0.
    #[must_use]
    pub fn velocity(&self, r: [usize; 3]) -> [f64; 3] {
        let mut u = [0.0; 3];
        u[self.flow] = self.u0 * (self.k() * r[self.across] as f64).sin();
        u
    }

    /// Populations at time 0 for relaxation time `tau` (equilibrium plus the Chapman-Enskog
    /// non-equilibrium part).
    #[must_use]
    pub fn populations(&self, r: [usize; 3], tau: f64) -> [f64; Q] {
        let k = self.k();
        let mut g = [[0.0; 3]; 3];
        g[self.flow][self.across] = self.u0 * k * (k * r[self.across] as f64).cos();
        chapman_enskog_populations(1.0, self.velocity(r), g, tau)
    }

    /// The velocity decay rate `nu k^2` (per step).
    #[must_use]
    pub fn decay_rate(&self, nu: f64) -> f64 {
        nu * self.k() * self.k()
    }
}

/// Steady plane Poiseuille flow between two half-way bounce-back walls `width` cells apart
/// (cell centres at `0..width`, walls at `-1/2` and `width - 1/2`), driven by the body-force
/// density `force` along the walls, with viscosity `nu` (lattice units).
///
/// The lattice solution is the exact parabola `u(y) = g / (2 nu) (y + 1/2)(width - 1/2 - y)`
/// plus a uniform slip that depends on the magic parameter only (He, Zou, Luo & Dembo, J.
/// Stat. Phys. 87, 115-136, 1997; Ginzburg & d'Humières, PRE 68, 066614, 2003):
/// `u_s = g (16 Lambda - 3) / (24 nu)`; it vanishes for TRT with `Lambda = 3/16`, and for BGK
/// (`Lambda = (tau - 1/2)^2`) it is `g (16 tau^2 - 16 tau + 1) / (24 nu)`, zero only at
/// `tau = (2 + sqrt 3) / 4`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poiseuille3 {
    /// Cells between the walls.
    pub width: usize,
    /// Body-force density along the channel.
    pub force: f64,
    /// Kinematic viscosity.
    pub nu: f64,
}

impl Poiseuille3 {
    /// The slip velocity of the half-way bounce-back walls under magic parameter `magic`.
    #[must_use]
    pub fn slip(&self, magic: f64) -> f64 {
        self.force * (16.0 * magic - 3.0) / (24.0 * self.nu)
    }

    /// The peak of the no-slip parabola, `g H^2 / (8 nu)`.
    #[must_use]
    pub fn peak(&self) -> f64 {
        let h = self.width as f64;
        self.force * h * h / (8.0 * self.nu)
    }

    /// The lattice velocity at cell `y` (`0..width`) under magic parameter `magic`.
    #[must_use]
    pub fn velocity(&self, y: usize, magic: f64) -> f64 {
        let (h, yc) = (self.width as f64, y as f64 + 0.5);
        self.force / (2.0 * self.nu) * yc * (h - yc) + self.slip(magic)
    }

    /// Steps after which the slowest transient, `exp(-nu pi^2 t / H^2)`, has decayed by
    /// `e-folds` e-folding times.
    #[must_use]
    pub fn settling_steps(&self, e_folds: f64) -> u64 {
        let h = self.width as f64;
        (e_folds * h * h / (PI * PI * self.nu)).ceil() as u64
    }
}

/// A non-uniform state on a lattice of `dims` cells, `(rho, u)` at cell `[x, y, z]`: density
/// `1 +- 0.01` and every velocity component varying (up to 0.04), non-zero next to the walls,
/// so that no branch of a boundary rule or a collision is idle. The start of the tests that
/// compare two implementations of the same step.
pub fn wavy_state(dims: [usize; 3]) -> impl Fn([usize; 3]) -> (f64, [f64; 3]) {
    let [nx, ny, nz] = dims.map(|n| n as f64);
    move |[x, y, z]| {
        let (x, y, z) = (x as f64 / nx, y as f64 / ny, z as f64 / nz);
        (
            1.0 + 0.01 * (2.0 * PI * (x + 2.0 * y - z)).sin(),
            [
                0.04 * (2.0 * PI * 3.0 * y).sin() * (2.0 * PI * z).cos(),
                0.03 * (2.0 * PI * 2.0 * x).cos(),
                -0.02 * (2.0 * PI * (x - y)).sin(),
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::needless_range_loop)] // tensor components read clearer by index
    use super::*;

    #[test]
    fn taylor_green_gradient_matches_finite_differences() {
        let tg = TaylorGreen3 { n: 4096, u0: 1.0 };
        let r = [700, 1300, 2100];
        let g = tg.gradient(r);
        for b in 0..3 {
            let (mut p, mut m) = (r, r);
            p[b] += 1;
            m[b] -= 1;
            for a in 0..3 {
                let fd = 0.5 * (tg.velocity(p)[a] - tg.velocity(m)[a]);
                assert!((fd - g[a][b]).abs() < 1e-8, "({a}, {b})");
            }
        }
    }

    #[test]
    fn chapman_enskog_part_has_the_navier_stokes_stress() {
        // sum_i c c f^neq = -2 rho c_s^2 tau S, no mass or momentum
        let g = [[0.1, 0.2, -0.3], [0.05, -0.2, 0.1], [0.0, 0.3, 0.1]];
        let (rho, tau) = (1.1, 0.7);
        let f = chapman_enskog_populations(rho, [0.0; 3], g, tau);
        let feq = equilibrium(rho, [0.0; 3]);
        let neq: Vec<f64> = (0..Q).map(|i| f[i] - feq[i]).collect();
        assert!(neq.iter().sum::<f64>().abs() < 1e-15);
        for a in 0..3 {
            for b in 0..3 {
                let pi: f64 = (0..Q).map(|i| neq[i] * f64::from(C[i][a] * C[i][b])).sum();
                let s = 0.5 * (g[a][b] + g[b][a]);
                assert!((pi + 2.0 * rho * CS2 * tau * s).abs() < 1e-15, "({a}, {b})");
            }
        }
    }

    #[test]
    fn bgk_slip_vanishes_at_its_known_tau() {
        let tau = (2.0 + 3.0_f64.sqrt()) / 4.0;
        let p = Poiseuille3 {
            width: 10,
            force: 1e-6,
            nu: (tau - 0.5) / 3.0,
        };
        assert!(p.slip((tau - 0.5) * (tau - 0.5)).abs() < 1e-20);
        assert!(p.slip(3.0 / 16.0).abs() < 1e-20);
    }
}
