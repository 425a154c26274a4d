//! Modal realisation of LC(s), each mode discretised by Tustin, in f64 (the stepped form).
//!
//! LC(s) = D + sum_i r_i / (s - p_i). Per mode, Tustin gives
//!   z_k = lambda z_{k-1} + g (F_k + F_{k-1}),  lambda = (1 + p dt/2)/(1 - p dt/2),
//!   g = (dt/2)/(1 - p dt/2),  and the output D F_k + sum_i c_i Re(r_i z_i)
//! with c_i = 2 for one representative of a conjugate pair and 1 for a real pole.
//! |lambda| < 1 exactly when Re p < 0, so stability is decided mode by mode and never by the
//! eigenvalues of an ill-conditioned companion matrix; a single degree-21 difference equation
//! would have roots at |z| ~ 1.35 in f64 (docs/controller.md §7). f32 coefficients are not
//! enough either (13 % response error), hence f64 throughout.

use crate::error::{ControllerError, check_range};
use alloc::vec::Vec;
use num_complex::Complex64;

/// One continuous mode r / (s - p) of LC(s).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct LcMode {
    /// Pole p [rad/s]; for a pair, the member with positive imaginary part.
    pub pole: Complex64Parts,
    /// Residue r at that pole.
    pub residue: Complex64Parts,
}

/// A complex number as (re, im), serialisable for modal tables.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct Complex64Parts {
    pub re: f64,
    pub im: f64,
}

impl From<Complex64> for Complex64Parts {
    fn from(c: Complex64) -> Self {
        Self { re: c.re, im: c.im }
    }
}

impl From<Complex64Parts> for Complex64 {
    fn from(c: Complex64Parts) -> Self {
        Complex64::new(c.re, c.im)
    }
}

impl LcMode {
    /// A mode from a pole and residue; a pole with Im > 0 stands for its conjugate pair.
    pub fn new(pole: Complex64, residue: Complex64) -> Self {
        Self {
            pole: pole.into(),
            residue: residue.into(),
        }
    }

    fn is_pair(&self) -> bool {
        self.pole.im != 0.0
    }
}

#[derive(Debug, Clone, Copy)]
struct DiscreteMode {
    lambda: Complex64,
    gain: Complex64,
    residue: Complex64,
    weight: f64,
}

/// LC(z): the discretised learning filter, stepped once per control tick.
#[derive(Debug, Clone)]
pub struct ModalLc {
    modes: Vec<DiscreteMode>,
    states: Vec<Complex64>,
    feedthrough: f64,
    previous_input: f64,
    dt_s: f64,
}

impl ModalLc {
    /// Discretises `modes` plus the direct term `feedthrough` at step `dt_s`.
    /// Rejects a pole with Re p >= 0 (an unstable learning filter).
    pub fn new(modes: &[LcMode], feedthrough: f64, dt_s: f64) -> Result<Self, ControllerError> {
        check_range("dt_s", dt_s, dt_s > 0.0, "> 0 s")?;
        check_range("feedthrough", feedthrough, true, "finite")?;
        let mut discrete = Vec::with_capacity(modes.len());
        for mode in modes {
            let p: Complex64 = mode.pole.into();
            if p.re.is_nan() || p.re >= 0.0 || !p.im.is_finite() {
                return Err(ControllerError::UnstableLearningFilter {
                    max_real_root: p.re,
                });
            }
            let half = p * (0.5 * dt_s);
            let denom = Complex64::new(1.0, 0.0) - half;
            discrete.push(DiscreteMode {
                lambda: (Complex64::new(1.0, 0.0) + half) / denom,
                gain: Complex64::new(0.5 * dt_s, 0.0) / denom,
                residue: mode.residue.into(),
                weight: if mode.is_pair() { 2.0 } else { 1.0 },
            });
        }
        let radius = discrete.iter().map(|m| m.lambda.norm()).fold(0.0, f64::max);
        if radius >= 1.0 {
            return Err(ControllerError::DiscreteUnstable { radius, dt_s });
        }
        let states = alloc::vec![Complex64::new(0.0, 0.0); discrete.len()];
        Ok(Self {
            modes: discrete,
            states,
            feedthrough,
            previous_input: 0.0,
            dt_s,
        })
    }

    /// Number of real states (1 per real mode, 2 per pair).
    pub fn state_count(&self) -> usize {
        self.modes.iter().map(|m| m.weight as usize).sum()
    }

    /// Largest |lambda|: the discrete pole radius.
    pub fn pole_radius(&self) -> f64 {
        self.modes
            .iter()
            .map(|m| m.lambda.norm())
            .fold(0.0, f64::max)
    }

    /// Control step [s].
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Clears the memory.
    pub fn reset(&mut self) {
        self.states
            .iter_mut()
            .for_each(|z| *z = Complex64::new(0.0, 0.0));
        self.previous_input = 0.0;
    }

    /// Output xi_k for input F_k with the modes advanced (nothing committed).
    pub fn output_advanced(&self, input: f64) -> f64 {
        let drive = input + self.previous_input;
        let mut y = self.feedthrough * input;
        for (m, z) in self.modes.iter().zip(&self.states) {
            let next = m.lambda * z + m.gain * drive;
            y += m.weight * (m.residue * next).re;
        }
        y
    }

    /// Output with the modes held (used while the command is saturated).
    pub fn output_held(&self, input: f64) -> f64 {
        let mut y = self.feedthrough * input;
        for (m, z) in self.modes.iter().zip(&self.states) {
            y += m.weight * (m.residue * z).re;
        }
        y
    }

    /// Ends the tick: advances the modes if `advance`, and remembers F_k either way.
    pub fn commit(&mut self, input: f64, advance: bool) {
        if advance {
            let drive = input + self.previous_input;
            for (m, z) in self.modes.iter().zip(self.states.iter_mut()) {
                *z = m.lambda * *z + m.gain * drive;
            }
        }
        self.previous_input = input;
    }

    /// One unconstrained step: xi_k = LC(z) F_k.
    pub fn step(&mut self, input: f64) -> f64 {
        let y = self.output_advanced(input);
        self.commit(input, true);
        y
    }

    /// Discrete frequency response at w: H(e^{j w dt}).
    pub fn frequency_response(&self, omega_rad_s: f64) -> Complex64 {
        let z = Complex64::new(0.0, omega_rad_s * self.dt_s).exp();
        let mut h = Complex64::new(self.feedthrough, 0.0);
        for m in &self.modes {
            // r g (z + 1) / (z - lambda), plus its conjugate for a pair.
            let term = m.residue * m.gain * (z + 1.0) / (z - m.lambda);
            if m.weight > 1.0 {
                let conj = m.residue.conj() * m.gain.conj() * (z + 1.0) / (z - m.lambda.conj());
                h += term + conj;
            } else {
                h += term;
            }
        }
        h
    }
}
