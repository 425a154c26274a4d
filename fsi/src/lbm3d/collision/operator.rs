//! [`Operator3`]: the D3Q19 collision operators a run can choose, with their relaxation
//! parameters, their accepted ranges and the rates they derive.

use crate::lbm3d::Lbm3Error;

pub use crate::lbm::collision::operator::MAX_SMAGORINSKY_CONSTANT;
pub use crate::lbm::collision::{BGK_TAU_MARGIN, MAGIC_EXACT_WALL, TAU_MAX, TRT_TAU_MARGIN};

/// Which collision operator, with its relaxation parameters (lattice units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Operator3 {
    /// Single relaxation time: `nu = (tau - 1/2) / 3`.
    Bgk {
        /// Relaxation time.
        tau: f64,
    },
    /// Two relaxation times (Ginzburg et al. 2008): `tau` sets the viscosity (even moments),
    /// `magic` is `Lambda = (tau - 1/2)(tau_minus - 1/2)` and sets the odd relaxation time.
    Trt {
        /// Even (viscous) relaxation time.
        tau: f64,
        /// Magic parameter Lambda ([`MAGIC_EXACT_WALL`] = 3/16: the half-way bounce-back wall
        /// exact for Poiseuille flow; 1/4: the stability optimum).
        magic: f64,
    },
    /// Recursive-regularised BGK with the D3Q19 third-order projection (see
    /// [`RegularizedBgk3`](super::RegularizedBgk3)): `nu = (tau - 1/2) / 3`, accepts `tau`
    /// down to (not including) 1/2.
    RegularizedBgk {
        /// Relaxation time.
        tau: f64,
    },
    /// The recursive-regularised BGK with the Smagorinsky eddy viscosity (Hou, Sterling, Chen
    /// & Doolen 1996), the 2D lattice's high-Reynolds operator: `1/tau` replaced per cell by
    /// `1/tau_eff`, `tau_eff = (tau + sqrt(tau^2 + 18 sqrt(2) C_s^2 |Q| / rho)) / 2`, `Q` the
    /// (force-corrected) non-equilibrium second moment the operator regularises,
    /// `|Q| = sqrt(Q:Q)`. `C_s = 0` is [`Self::RegularizedBgk`].
    RegularizedSmagorinskyBgk {
        /// Molecular relaxation time.
        tau: f64,
        /// Smagorinsky constant `C_s` (in [0, 0.5]; 0.1 typical).
        smagorinsky_constant: f64,
    },
}

impl Operator3 {
    /// TRT with the magic parameter that places the half-way wall exactly
    /// ([`MAGIC_EXACT_WALL`] = 3/16), the default TRT of the 3D lattice.
    #[must_use]
    pub const fn trt(tau: f64) -> Self {
        Self::Trt {
            tau,
            magic: MAGIC_EXACT_WALL,
        }
    }

    /// The viscous relaxation time.
    #[must_use]
    pub const fn tau(&self) -> f64 {
        match *self {
            Self::Bgk { tau }
            | Self::Trt { tau, .. }
            | Self::RegularizedBgk { tau }
            | Self::RegularizedSmagorinskyBgk { tau, .. } => tau,
        }
    }

    /// Kinematic viscosity in lattice units, `(tau - 1/2) c_s^2`.
    #[must_use]
    pub fn viscosity(&self) -> f64 {
        (self.tau() - 0.5) / 3.0
    }

    /// Short name (`"bgk"`, `"trt"`, `"regularized-bgk"`, `"regularized-smagorinsky-bgk"`).
    #[must_use]
    pub const fn name(&self) -> &'static str {
        match self {
            Self::Bgk { .. } => "bgk",
            Self::Trt { .. } => "trt",
            Self::RegularizedBgk { .. } => "regularized-bgk",
            Self::RegularizedSmagorinskyBgk { .. } => "regularized-smagorinsky-bgk",
        }
    }

    /// The magic parameter Lambda this operator runs with: `(tau - 1/2)^2` for BGK (both
    /// rates equal); for the regularised operator `(tau - 1/2) / 2`, as in 2D: in a parallel
    /// shear flow the recursive third-order moment that sets the bounce-back slip is reset to
    /// its equilibrium every step, i.e. relaxed with `tau_odd = 1` (checked against the
    /// Poiseuille slip in `fsi/tests/lbm3d.rs`).
    #[must_use]
    pub fn magic(&self) -> f64 {
        match *self {
            Self::Bgk { tau } => (tau - 0.5) * (tau - 0.5),
            Self::Trt { magic, .. } => magic,
            Self::RegularizedBgk { tau } | Self::RegularizedSmagorinskyBgk { tau, .. } => {
                0.5 * (tau - 0.5)
            }
        }
    }

    /// Smallest accepted relaxation time (exclusive): `1/2` plus the 2D lattice's margins for
    /// BGK and TRT; 1/2 itself for the regularised operator, which filters the
    /// non-hydrodynamic moments.
    #[must_use]
    pub const fn tau_min(&self) -> f64 {
        match self {
            Self::Bgk { .. } => 0.5 + BGK_TAU_MARGIN,
            Self::Trt { .. } => 0.5 + TRT_TAU_MARGIN,
            Self::RegularizedBgk { .. } | Self::RegularizedSmagorinskyBgk { .. } => 0.5,
        }
    }

    /// Checks the relaxation parameters.
    ///
    /// # Errors
    /// [`Lbm3Error::Tau`] when `tau` is not finite or outside `(tau_min, TAU_MAX]`;
    /// [`Lbm3Error::InvalidParameter`] (`magic`) for a non-positive or non-finite TRT magic
    /// parameter, (`smagorinsky_constant`) for a constant outside [0,
    /// [`MAX_SMAGORINSKY_CONSTANT`]].
    pub fn validate(&self) -> Result<(), Lbm3Error> {
        let tau = self.tau();
        if !tau.is_finite() || tau <= self.tau_min() || tau > TAU_MAX {
            return Err(Lbm3Error::Tau {
                operator: self.name(),
                tau,
                min: self.tau_min(),
                max: TAU_MAX,
            });
        }
        if let Self::Trt { magic, .. } = *self
            && (!magic.is_finite() || magic <= 0.0)
        {
            return Err(Lbm3Error::InvalidParameter {
                name: "magic",
                value: magic,
                expected: "a finite Lambda > 0 (3/16 for exact walls, 1/4 for stability)",
            });
        }
        if let Self::RegularizedSmagorinskyBgk {
            smagorinsky_constant: c,
            ..
        } = *self
            && !(c.is_finite() && (0.0..=MAX_SMAGORINSKY_CONSTANT).contains(&c))
        {
            return Err(Lbm3Error::InvalidParameter {
                name: "smagorinsky_constant",
                value: c,
                expected: "a C_s in [0, 0.5] (0.1-0.2 in the literature, Deardorff 1970)",
            });
        }
        Ok(())
    }

    /// `(omega+, omega-)`: the even and odd relaxation rates (BGK: equal; the regularised
    /// operator: `(1/tau, 1)`, the odd rate of [`Self::magic`]).
    #[must_use]
    pub fn omegas(&self) -> (f64, f64) {
        match *self {
            Self::Bgk { tau } => (1.0 / tau, 1.0 / tau),
            Self::Trt { tau, magic } => {
                let tau_minus = magic / (tau - 0.5) + 0.5;
                (1.0 / tau, 1.0 / tau_minus)
            }
            Self::RegularizedBgk { tau } | Self::RegularizedSmagorinskyBgk { tau, .. } => {
                (1.0 / tau, 1.0)
            }
        }
    }
}
