//! Seeded inflow turbulence for the 3D inlet: the 2D tank's generator (`lbm::inlet`) in three
//! dimensions. A frozen field of random Fourier modes (Kraichnan 1970; Bailly & Juvé, AIAA
//! 99-1872, 1999), `u'(x) = sum_n 2 a_n cos(k_n . x + psi_n) sigma_n`, with `k_n` uniform on
//! spheres of log-spaced radii over `[k_e / 5, 20 k_e]` (capped at a quarter of the lattice's
//! Nyquist wavenumber), `sigma_n` a random unit vector normal to `k_n` (so `div u' = 0`
//! exactly: the inflow feeds no spurious mass), amplitudes from the von Kármán spectrum
//! `E(k) ~ (k/k_e)^4 / (1 + (k/k_e)^2)^(17/6)`, `k_e = 0.747 / L`, normalised so that the mean of
//! the three components' variances is exactly `(I U)^2` for the drawn modes (as in 2D). The
//! field is convected through the inlet plane at the mean speed (Taylor's hypothesis:
//! `u'(y, z, t) = u'(-U t, y, z)`).
//!
//! Each step evaluates the plane with one sine and cosine per mode (the modes' `y, z` phases
//! are precomputed per cell: `cos(a + b) = cos a cos b - sin a sin b`), in parallel over
//! z-layers, each point's sum in mode order (the same bits for any thread count).

use super::Lbm3Error;
use crate::lbm::Turbulence;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Random Fourier modes of the 3D inflow turbulence (the 2D generator's count).
pub const TURBULENCE_MODES_3D: usize = crate::lbm::inlet::TURBULENCE_MODES;

/// One mode: wave vector, amplitude `2 a` along its direction `sigma`, phase.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Mode3 {
    k: [f64; 3],
    /// `2 a_n sigma_n`.
    amplitude: [f64; 3],
    phase: f64,
}

/// The drawn modes and their precomputed phases over an inlet plane.
#[derive(Debug, Clone, PartialEq)]
pub struct InflowTurbulence3 {
    turbulence: Turbulence,
    /// The convection speed (lattice units): the inflow's mean.
    mean_velocity: f64,
    modes: Vec<Mode3>,
    ny: usize,
    nz: usize,
    /// `[mode][z * ny + y]`: sin and cos of `k_y y + k_z z + psi` at the cell centres.
    sin: Vec<f64>,
    cos: Vec<f64>,
}

impl InflowTurbulence3 {
    /// Draws the modes for an `ny` x `nz` inlet plane (cell centres at integers) convected at
    /// `mean_velocity` (lattice units).
    ///
    /// # Errors
    /// [`Turbulence::validate`]'s (as [`Lbm3Error::Units`]): the 2D inlet's checks.
    pub fn new(
        turbulence: Turbulence,
        mean_velocity: f64,
        ny: usize,
        nz: usize,
    ) -> Result<Self, Lbm3Error> {
        let t = turbulence;
        t.validate()?;
        let modes = draw_modes(t, mean_velocity);
        let points = ny * nz;
        let (mut sin, mut cos) = (
            Vec::with_capacity(modes.len() * points),
            Vec::with_capacity(modes.len() * points),
        );
        for m in &modes {
            for z in 0..nz {
                for y in 0..ny {
                    let (s, c) = (m.k[1] * y as f64 + m.k[2] * z as f64 + m.phase).sin_cos();
                    sin.push(s);
                    cos.push(c);
                }
            }
        }
        Ok(Self {
            turbulence,
            mean_velocity,
            modes,
            ny,
            nz,
            sin,
            cos,
        })
    }

    /// The settings.
    #[must_use]
    pub const fn turbulence(&self) -> Turbulence {
        self.turbulence
    }

    /// The fluctuation at a point `(x, y, z)` (lattice units), mode by mode.
    #[must_use]
    pub fn fluctuation(&self, p: [f64; 3]) -> [f64; 3] {
        let mut u = [0.0; 3];
        for m in &self.modes {
            let c = (m.k[0] * p[0] + m.k[1] * p[1] + m.k[2] * p[2] + m.phase).cos();
            for (u, a) in u.iter_mut().zip(m.amplitude) {
                *u += a * c;
            }
        }
        u
    }

    /// The fluctuation on every cell of the inlet plane at `step`, `out[z * ny + y]`: the
    /// frozen field at `x = -U step`.
    ///
    /// # Panics
    /// If `out` is not `ny * nz` long.
    pub fn plane(&self, step: u64, out: &mut [[f64; 3]]) {
        let points = self.ny * self.nz;
        assert_eq!(out.len(), points, "the inlet plane has ny * nz cells");
        let x = -self.mean_velocity * step as f64;
        let along: Vec<(f64, f64)> = self.modes.iter().map(|m| (m.k[0] * x).sin_cos()).collect();
        let ny = self.ny;
        out.par_chunks_mut(ny).enumerate().for_each(|(z, row)| {
            row.fill([0.0; 3]);
            for (m, (mode, &(sb, cb))) in self.modes.iter().zip(&along).enumerate() {
                let at = m * points + z * ny..m * points + (z + 1) * ny;
                for ((o, &sa), &ca) in row.iter_mut().zip(&self.sin[at.clone()]).zip(&self.cos[at])
                {
                    let c = ca * cb - sa * sb;
                    for (o, a) in o.iter_mut().zip(mode.amplitude) {
                        *o += a * c;
                    }
                }
            }
        });
    }

    /// The mean of the three components' variances of the drawn field (over all space):
    /// `sum_n |2 a_n|^2 / 6`, equal to `(I U)^2` by construction.
    #[must_use]
    pub fn component_variance(&self) -> f64 {
        self.modes
            .iter()
            .map(|m| m.amplitude.iter().map(|a| a * a).sum::<f64>() / 6.0)
            .sum()
    }

    /// The wave vectors and amplitude vectors (for tests: `k . amplitude = 0`).
    #[must_use]
    pub fn modes(&self) -> Vec<([f64; 3], [f64; 3])> {
        self.modes.iter().map(|m| (m.k, m.amplitude)).collect()
    }
}

/// Draws the modes (module documentation).
fn draw_modes(t: Turbulence, mean_velocity: f64) -> Vec<Mode3> {
    let mut rng = ChaCha8Rng::seed_from_u64(t.seed);
    let k_e = 0.747 / t.length_scale;
    let k_min = 0.2 * k_e;
    let k_max = (20.0 * k_e)
        .min(0.25 * core::f64::consts::PI)
        .max(2.0 * k_min);
    let n = TURBULENCE_MODES_3D;
    let ratio = (k_max / k_min).ln() / (n - 1) as f64;
    let mut modes: Vec<Mode3> = (0..n)
        .map(|m| {
            let k = k_min * (ratio * m as f64).exp();
            let dk = k * ratio;
            let r = k / k_e;
            let energy = r.powi(4) / (1.0 + r * r).powf(17.0 / 6.0) * dk;
            // a direction uniform on the sphere, and sigma uniform on the circle normal to it
            let cos_theta: f64 = 2.0 * rng.random::<f64>() - 1.0;
            let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
            let phi = rng.random::<f64>() * core::f64::consts::TAU;
            let kh = [sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta];
            let e1 = [cos_theta * phi.cos(), cos_theta * phi.sin(), -sin_theta];
            let e2 = [-phi.sin(), phi.cos(), 0.0];
            let alpha = rng.random::<f64>() * core::f64::consts::TAU;
            let sigma: [f64; 3] =
                core::array::from_fn(|a| alpha.cos() * e1[a] + alpha.sin() * e2[a]);
            let phase = rng.random::<f64>() * core::f64::consts::TAU;
            // the mode's kinetic energy |2 a sigma|^2 / 4 is E(k) dk
            let a2 = 2.0 * energy.sqrt();
            Mode3 {
                k: kh.map(|v| k * v),
                amplitude: sigma.map(|s| a2 * s),
                phase,
            }
        })
        .collect();
    let variance: f64 = modes
        .iter()
        .map(|m| m.amplitude.iter().map(|a| a * a).sum::<f64>() / 6.0)
        .sum();
    let target = t.intensity * mean_velocity;
    let scale = if variance > 0.0 {
        target / variance.sqrt()
    } else {
        0.0
    };
    for m in &mut modes {
        m.amplitude = m.amplitude.map(|a| a * scale);
    }
    modes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> InflowTurbulence3 {
        InflowTurbulence3::new(
            Turbulence {
                intensity: 0.05,
                length_scale: 6.0,
                seed: 3,
            },
            0.05,
            17,
            11,
        )
        .unwrap()
    }

    #[test]
    fn the_field_is_solenoidal_and_has_the_requested_variance() {
        let s = state();
        for (k, a) in s.modes() {
            let dot: f64 = (0..3).map(|i| k[i] * a[i]).sum();
            let norm = k.iter().map(|v| v * v).sum::<f64>().sqrt()
                * a.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(dot.abs() <= 1e-15 * norm, "k . sigma = {dot:e}");
        }
        assert!((s.component_variance() - (0.05_f64 * 0.05).powi(2)).abs() < 1e-20);
        // divergence by central differences at a few points: O(h^2 k^3 |u|)
        let h = 1e-4;
        for p in [[0.3, 2.1, 4.7], [-13.0, 5.5, 0.2], [40.0, 9.9, 7.3]] {
            let mut div = 0.0;
            for a in 0..3 {
                let (mut lo, mut hi) = (p, p);
                lo[a] -= h;
                hi[a] += h;
                div += (s.fluctuation(hi)[a] - s.fluctuation(lo)[a]) / (2.0 * h);
            }
            assert!(div.abs() < 1e-9, "div u' = {div:e}");
        }
    }

    #[test]
    fn the_plane_is_the_pointwise_field_convected_at_the_mean_speed() {
        let s = state();
        let mut plane = vec![[0.0; 3]; 17 * 11];
        for step in [0_u64, 7, 1234] {
            s.plane(step, &mut plane);
            for z in 0..11 {
                for y in 0..17 {
                    let p = s.fluctuation([-0.05 * step as f64, y as f64, z as f64]);
                    for a in 0..3 {
                        assert!(
                            (plane[z * 17 + y][a] - p[a]).abs() < 1e-15,
                            "{step} {y} {z}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn out_of_range_turbulence_is_refused_by_name() {
        let bad = |intensity, length_scale| {
            InflowTurbulence3::new(
                Turbulence {
                    intensity,
                    length_scale,
                    seed: 0,
                },
                0.05,
                4,
                4,
            )
            .unwrap_err()
            .to_string()
        };
        assert!(bad(0.6, 6.0).contains("turbulence.intensity"));
        assert!(bad(0.05, 1.0).contains("turbulence.length_scale"));
    }
}
