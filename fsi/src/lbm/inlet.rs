//! The velocity inlet: a mean profile (uniform, as in the tank's test section behind its
//! honeycomb, or the parabola of a laminar channel), a smooth start-up ramp, and an optional
//! seeded turbulent fluctuation.
//!
//! The fluctuation is a frozen field of random Fourier modes of a stream function (Kraichnan
//! 1970; the "stochastic noise generation" of Bailly & Juvé, AIAA 99-1872, 1999) with a von
//! Kármán energy spectrum `E(k) ~ (k/k_e)^4 / (1 + (k/k_e)^2)^(17/6)`, `k_e = 0.747 / L` for
//! the integral length scale `L`. Being the curl of a stream function it is divergence-free, so
//! it feeds no spurious mass into the channel; it is convected through the inlet at the mean
//! speed (Taylor's hypothesis: `u'(y, t) = g(-U t, y)`). The amplitudes are normalised so that
//! the mean of the two components' variances is exactly `(I U)^2` for the drawn modes.

use super::LbmError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Random Fourier modes of the inlet turbulence.
pub const TURBULENCE_MODES: usize = 64;

/// The mean inflow profile (lattice units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Profile {
    /// The same velocity in every row.
    Uniform {
        /// Velocity (lattice units).
        velocity: f64,
    },
    /// The laminar channel parabola `4 u_max y (H - y) / H^2` between the walls.
    Parabolic {
        /// Centreline velocity (lattice units).
        max_velocity: f64,
    },
}

impl Profile {
    /// The velocity at height `y` (lattice units, walls at 0 and `height`).
    #[must_use]
    pub fn at(&self, y: f64, height: f64) -> f64 {
        match *self {
            Self::Uniform { velocity } => velocity,
            Self::Parabolic { max_velocity } => {
                4.0 * max_velocity * y * (height - y) / (height * height)
            }
        }
    }

    /// The mean over the height.
    #[must_use]
    pub fn mean(&self) -> f64 {
        match *self {
            Self::Uniform { velocity } => velocity,
            Self::Parabolic { max_velocity } => 2.0 / 3.0 * max_velocity,
        }
    }

    /// The largest velocity in the profile.
    #[must_use]
    pub fn max(&self) -> f64 {
        match *self {
            Self::Uniform { velocity } => velocity,
            Self::Parabolic { max_velocity } => max_velocity,
        }
    }
}

/// The inflow turbulence (lattice units for the length scale).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Turbulence {
    /// Intensity `I = u'_rms / U` per component.
    pub intensity: f64,
    /// Integral length scale `L` (cells).
    pub length_scale: f64,
    /// Seed of the modes.
    pub seed: u64,
}

impl Turbulence {
    /// Checks the intensity (in [0, 0.5]) and the length scale (at least 2 cells), for the
    /// 2D and the 3D inlet alike.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] naming `turbulence.intensity` or
    /// `turbulence.length_scale (cells)`.
    pub fn validate(&self) -> Result<(), LbmError> {
        if !self.intensity.is_finite() || !(0.0..=0.5).contains(&self.intensity) {
            return Err(LbmError::InvalidParameter {
                name: "turbulence.intensity",
                value: self.intensity,
                expected: "in [0, 0.5]",
            });
        }
        if !self.length_scale.is_finite() || self.length_scale < 2.0 {
            return Err(LbmError::InvalidParameter {
                name: "turbulence.length_scale (cells)",
                value: self.length_scale,
                expected: "at least 2 cells (refine the grid or raise the length scale)",
            });
        }
        Ok(())
    }
}

/// The velocity inlet at the left edge of the channel.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inlet {
    /// Mean profile.
    pub profile: Profile,
    /// Steps over which the inflow rises smoothly from rest, `(1 - cos(pi t / T)) / 2`
    /// (0: start at full speed); a sudden start sends a pressure wave through the channel.
    pub ramp_steps: u64,
    /// Optional turbulent fluctuation.
    pub turbulence: Option<Turbulence>,
}

/// One random Fourier mode of the stream function.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Mode {
    kx: f64,
    ky: f64,
    amplitude: f64,
    phase: f64,
}

/// The modes' parts that depend on the height only, at a fixed set of heights.
#[derive(Debug, Clone, PartialEq)]
pub struct FluctuationBasis {
    ys: Vec<f64>,
    /// `[mode * points + point]`: sin and cos of `k_y y + phase`, mode by mode and in two
    /// arrays so that a step's loop over the points of one mode is contiguous (and
    /// vectorises).
    sin: Vec<f64>,
    cos: Vec<f64>,
}

/// Fewest inflow points per parallel work item of [`InletState::velocities`].
const INFLOW_CHUNK: usize = 128;

/// The inlet with its drawn modes, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct InletState {
    inlet: Inlet,
    height: f64,
    modes: Vec<Mode>,
}

impl InletState {
    /// Checks the inlet and draws the turbulence modes.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] naming the field.
    pub fn new(inlet: Inlet, height: f64) -> Result<Self, LbmError> {
        let v = inlet.profile.max();
        if !v.is_finite() || v < 0.0 {
            return Err(LbmError::InvalidParameter {
                name: "inlet velocity",
                value: v,
                expected: "finite and >= 0 (the flow enters at the left edge)",
            });
        }
        let mut modes = Vec::new();
        if let Some(t) = inlet.turbulence {
            t.validate()?;
            modes = draw_modes(t, inlet.profile.mean());
        }
        Ok(Self {
            inlet,
            height,
            modes,
        })
    }

    /// The inlet specification.
    #[must_use]
    pub const fn inlet(&self) -> &Inlet {
        &self.inlet
    }

    /// The ramp factor at step `step`.
    #[must_use]
    pub fn ramp(&self, step: u64) -> f64 {
        let n = self.inlet.ramp_steps;
        if step >= n {
            1.0
        } else {
            0.5 * (1.0 - (core::f64::consts::PI * step as f64 / n as f64).cos())
        }
    }

    /// The inflow velocity `(ux, uy)` at height `y` (cell centre `row + 1/2`) and step `step`.
    #[must_use]
    pub fn velocity(&self, y: f64, step: u64) -> (f64, f64) {
        let ramp = self.ramp(step);
        let mut ux = self.inlet.profile.at(y, self.height);
        let mut uy = 0.0;
        if !self.modes.is_empty() {
            // frozen field convected at the mean speed: evaluate at x = -U t
            let x = -self.inlet.profile.mean() * step as f64;
            let (du, dv) = self.fluctuation(x, y);
            ux += du;
            uy += dv;
        }
        (ramp * ux, ramp * uy)
    }

    /// sin and cos of `k_y y + phase` of every mode at each of `ys`, for [`Self::velocities`].
    #[must_use]
    pub fn fluctuation_basis(&self, ys: &[f64]) -> FluctuationBasis {
        let n = ys.len() * self.modes.len();
        let (mut sin, mut cos) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for m in &self.modes {
            for &y in ys {
                let (s, c) = (m.ky * y + m.phase).sin_cos();
                sin.push(s);
                cos.push(c);
            }
        }
        FluctuationBasis {
            ys: ys.to_vec(),
            sin,
            cos,
        }
    }

    /// [`Self::velocity`] at every point of `basis` at step `step`, into `out`: the same
    /// field with one sine and cosine per mode per step (sin(a + b) = sin a cos b + cos a sin
    /// b, a = k_y y + phase from the basis, b = k_x x), where the point-by-point evaluation
    /// takes one sine per mode per point (two thirds of a coupled lattice step's serial time
    /// on the paper's 300-row tank before, docs/lbm.md). Equal to it to round-off.
    pub fn velocities(&self, basis: &FluctuationBasis, step: u64, out: &mut [(f64, f64)]) {
        use rayon::prelude::*;
        let ramp = self.ramp(step);
        let x = -self.inlet.profile.mean() * step as f64;
        // per mode: sin and cos of k_x x, and the amplitudes of u' and v'
        let along: Vec<(f64, f64, f64, f64)> = self
            .modes
            .iter()
            .map(|m| {
                let (sb, cb) = (m.kx * x).sin_cos();
                (sb, cb, m.amplitude * m.ky, m.amplitude * m.kx)
            })
            .collect();
        let points = basis.ys.len();
        // chunks of points in parallel; within a chunk the modes in order, each point's sum
        // taken in the same order as a point-by-point loop would (the same bits)
        out.par_chunks_mut(INFLOW_CHUNK)
            .zip(basis.ys.par_chunks(INFLOW_CHUNK))
            .enumerate()
            .for_each(|(k, (out, ys))| {
                let (p0, len) = (k * INFLOW_CHUNK, out.len());
                let mut u = [0.0; INFLOW_CHUNK];
                let mut v = [0.0; INFLOW_CHUNK];
                let (u, v) = (&mut u[..len], &mut v[..len]);
                for (u, &y) in u.iter_mut().zip(ys) {
                    *u = self.inlet.profile.at(y, self.height);
                }
                for (m, &(sb, cb, au, av)) in along.iter().enumerate() {
                    let at = m * points + p0..m * points + p0 + len;
                    let (sa, ca) = (&basis.sin[at.clone()], &basis.cos[at]);
                    for p in 0..len {
                        let s = sa[p] * cb + ca[p] * sb;
                        u[p] -= au * s;
                        v[p] += av * s;
                    }
                }
                for (o, (u, v)) in out.iter_mut().zip(u.iter().zip(v.iter())) {
                    *o = (ramp * u, ramp * v);
                }
            });
    }

    /// The fluctuation `(u', v') = (d psi / dy, -d psi / dx)` at `(x, y)`.
    #[must_use]
    pub fn fluctuation(&self, x: f64, y: f64) -> (f64, f64) {
        let (mut u, mut v) = (0.0, 0.0);
        for m in &self.modes {
            let s = (m.kx * x + m.ky * y + m.phase).sin();
            u -= m.amplitude * m.ky * s;
            v += m.amplitude * m.kx * s;
        }
        (u, v)
    }
}

/// Draws [`TURBULENCE_MODES`] modes with log-spaced wavenumbers over `[k_e / 5, 20 k_e]`
/// (capped at a quarter of the lattice Nyquist wavenumber), uniform random directions and
/// phases, amplitudes from the von Kármán spectrum, normalised to the intensity.
fn draw_modes(t: Turbulence, mean_velocity: f64) -> Vec<Mode> {
    let mut rng = ChaCha8Rng::seed_from_u64(t.seed);
    let k_e = 0.747 / t.length_scale;
    let k_min = 0.2 * k_e;
    let k_max = (20.0 * k_e)
        .min(0.25 * core::f64::consts::PI)
        .max(2.0 * k_min);
    let n = TURBULENCE_MODES;
    let ratio = (k_max / k_min).ln() / (n - 1) as f64;
    let mut modes: Vec<Mode> = (0..n)
        .map(|m| {
            let k = k_min * (ratio * m as f64).exp();
            let dk = k * ratio; // log spacing: dk = k d(ln k)
            let r = k / k_e;
            let energy = r.powi(4) / (1.0 + r * r).powf(17.0 / 6.0) * dk;
            let theta = rng.random::<f64>() * core::f64::consts::TAU;
            let phase = rng.random::<f64>() * core::f64::consts::TAU;
            // mode energy a^2 k^2 / 2 (both components) proportional to E(k) dk
            Mode {
                kx: k * theta.cos(),
                ky: k * theta.sin(),
                amplitude: (2.0 * energy).sqrt() / k,
                phase,
            }
        })
        .collect();
    // mean of the two component variances: sum a^2 (kx^2 + ky^2) / 4
    let variance: f64 = modes
        .iter()
        .map(|m| m.amplitude * m.amplitude * (m.kx * m.kx + m.ky * m.ky) / 4.0)
        .sum();
    let target = t.intensity * mean_velocity;
    let scale = if variance > 0.0 {
        target / variance.sqrt()
    } else {
        0.0
    };
    for m in &mut modes {
        m.amplitude *= scale;
    }
    modes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn turbulent(intensity: f64) -> InletState {
        InletState::new(
            Inlet {
                profile: Profile::Uniform { velocity: 0.05 },
                ramp_steps: 0,
                turbulence: Some(Turbulence {
                    intensity,
                    length_scale: 20.0,
                    seed: 7,
                }),
            },
            200.0,
        )
        .unwrap()
    }

    #[test]
    fn fluctuation_has_the_requested_intensity_and_no_divergence() {
        let s = turbulent(0.04);
        // spatial average over a large window approximates the ensemble variance
        let (mut su, mut sv, mut n) = (0.0, 0.0, 0.0);
        for ix in 0..400 {
            for iy in 0..400 {
                let (u, v) = s.fluctuation(f64::from(ix) * 3.0, f64::from(iy) * 3.0);
                su += u * u;
                sv += v * v;
                n += 1.0;
            }
        }
        let rms = (0.5 * (su + sv) / n).sqrt();
        assert!((rms / (0.04 * 0.05) - 1.0).abs() < 0.1, "rms {rms}");
        // divergence by central differences vanishes to truncation error
        let h = 1e-4;
        let (x, y) = (13.7, 41.2);
        let div = (s.fluctuation(x + h, y).0 - s.fluctuation(x - h, y).0
            + s.fluctuation(x, y + h).1
            - s.fluctuation(x, y - h).1)
            / (2.0 * h);
        let scale = s.fluctuation(x, y).0.abs() + s.fluctuation(x, y).1.abs();
        assert!(div.abs() < 1e-6 * scale.max(1e-6), "div {div}");
    }

    #[test]
    fn the_basis_gives_the_pointwise_inflow_to_round_off() {
        let s = turbulent(0.04);
        let ys: Vec<f64> = (0..=400).map(|i| 0.5 * f64::from(i)).collect();
        let basis = s.fluctuation_basis(&ys);
        let mut out = vec![(0.0, 0.0); ys.len()];
        for step in [0_u64, 1, 977, 40_000, 2_000_000] {
            s.velocities(&basis, step, &mut out);
            for (&y, &(u, v)) in ys.iter().zip(&out) {
                let (u0, v0) = s.velocity(y, step);
                // 64 modes, each summand's angle-addition error a few ulps of the phase
                // k_x x (up to 1e5 rad at the last step): 1e-16 x 1e5 x 64 of the 2e-3 rms
                let tolerance = 64.0 * 1e5 * f64::EPSILON * 2e-3;
                assert!(
                    (u - u0).abs() <= tolerance,
                    "step {step}, y {y}: {u} vs {u0}"
                );
                assert!(
                    (v - v0).abs() <= tolerance,
                    "step {step}, y {y}: {v} vs {v0}"
                );
            }
        }
    }

    #[test]
    fn same_seed_same_inflow_and_ramp_is_smooth() {
        let (a, b) = (turbulent(0.03), turbulent(0.03));
        assert_eq!(a.velocity(50.5, 123), b.velocity(50.5, 123));
        let r = InletState::new(
            Inlet {
                profile: Profile::Parabolic { max_velocity: 0.1 },
                ramp_steps: 100,
                turbulence: None,
            },
            10.0,
        )
        .unwrap();
        assert_eq!(r.velocity(5.0, 0), (0.0, 0.0));
        assert!((r.velocity(5.0, 50).0 - 0.05).abs() < 1e-15);
        assert!((r.velocity(5.0, 100).0 - 0.1).abs() < 1e-15);
        assert!((r.velocity(2.5, 1000).0 - 0.075).abs() < 1e-15);
    }

    #[test]
    fn out_of_range_turbulence_is_refused_by_name() {
        let e = InletState::new(
            Inlet {
                profile: Profile::Uniform { velocity: 0.05 },
                ramp_steps: 0,
                turbulence: Some(Turbulence {
                    intensity: 0.9,
                    length_scale: 20.0,
                    seed: 1,
                }),
            },
            100.0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("turbulence.intensity"), "{e}");
    }
}
