//! [`Operator`]: the collision operators a run can choose, with their relaxation parameters,
//! their accepted ranges and the rates they derive.

use crate::lbm::LbmError;

/// Smallest BGK `tau - 1/2` accepted (closer to 1/2 BGK is unstable at any useful grid
/// Reynolds number; use TRT or a stabilised operator instead).
pub const BGK_TAU_MARGIN: f64 = 5e-3;

/// Smallest TRT `tau - 1/2` accepted (TRT with Lambda = 1/4 stays stable much closer to 1/2).
pub const TRT_TAU_MARGIN: f64 = 1e-4;

/// Largest `tau` accepted (beyond it the BGK/TRT wall and viscosity errors grow as `tau^2`).
pub const TAU_MAX: f64 = 5.0;

/// Default Smagorinsky constant `C_s` for [`Operator::SmagorinskyBgk`] (0.1: the usual value
/// for shear and channel flows; 0.17 is the isotropic-turbulence value, more dissipative).
pub const DEFAULT_SMAGORINSKY_CONSTANT: f64 = 0.1;
/// Largest Smagorinsky constant accepted: the literature's are 0.1-0.2 (Deardorff 1970; Lilly
/// 1967 derives 0.17); 0.5 already lets the eddy viscosity swamp the resolved flow.
pub const MAX_SMAGORINSKY_CONSTANT: f64 = 0.5;

/// The magic parameter `Lambda = (tau+ - 1/2)(tau- - 1/2)` that places the half-way
/// bounce-back wall exactly for Poiseuille flow.
pub const MAGIC_EXACT_WALL: f64 = 3.0 / 16.0;

/// Which collision operator, with its relaxation parameters (lattice units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Operator {
    /// Single relaxation time: `nu = (tau - 1/2) / 3`.
    Bgk {
        /// Relaxation time.
        tau: f64,
    },
    /// Two relaxation times: `tau` sets the viscosity (even moments), `magic` is
    /// `Lambda = (tau - 1/2)(tau_minus - 1/2)` and sets the odd relaxation time.
    Trt {
        /// Even (viscous) relaxation time.
        tau: f64,
        /// Magic parameter Lambda (1/4: stability optimum, 3/16: exact Poiseuille walls).
        magic: f64,
    },
    /// BGK with a Smagorinsky large-eddy eddy viscosity (Hou, Sterling, Chen & Doolen, "A
    /// lattice Boltzmann subgrid model for high Reynolds number flows", Fields Inst. Commun. 6,
    /// 151-166, 1996): each cell relaxes with its own
    /// `tau_eff = (tau + sqrt(tau^2 + 18 sqrt(2) C_s^2 |Pi_neq| / rho)) / 2` (lattice units,
    /// `c_s^2 = 1/3`, filter width one cell), where `Pi_neq = sum_i c_i c_i (f_i - f_i^eq)` and
    /// `|Pi_neq| = sqrt(Pi_neq : Pi_neq)` (Frobenius norm, the off-diagonal entry counted twice).
    /// `tau` sets the molecular viscosity `(tau - 1/2) / 3`; `tau_eff >= tau`, and equals it
    /// for `C_s = 0`. Accepts `tau` down to (not including) 1/2.
    SmagorinskyBgk {
        /// Molecular relaxation time.
        tau: f64,
        /// Smagorinsky constant `C_s` ([`DEFAULT_SMAGORINSKY_CONSTANT`] = 0.1), `>= 0`.
        smagorinsky_constant: f64,
    },
    /// Recursive-regularised BGK (Malaspinas, "Increasing stability and accuracy of the lattice
    /// Boltzmann scheme: recursivity and regularization", arXiv:1505.06900, 2015; Coreixas,
    /// Wissocq, Puigt, Boussuge & Sagaut, PRE 96, 033306, 2017), D2Q9 (`c_s^2 = 1/3`).
    ///
    /// With the Hermite polynomials `H2_ab = c_a c_b - c_s^2 delta_ab`,
    /// `H3_xxy = c_x^2 c_y - c_s^2 c_y`, `H3_xyy = c_x c_y^2 - c_s^2 c_x` (`H3_xxx`, `H3_yyy`
    /// vanish on D2Q9), the post-collision populations are
    /// `f_i = f_i^eq + (1 - 1/tau) f_i^neq,reg` with
    ///
    /// - `f_i^eq = w_i rho [1 + 3 c.u + 9/2 H2:(u u) + 27/2 (H3_xxy u_x^2 u_y + H3_xyy u_x u_y^2)]`:
    ///   the third-order Hermite equilibrium (Malaspinas eq. (8)/(23) truncated to what D2Q9
    ///   supports; Coreixas et al. sec. III), i.e. the usual second-order equilibrium plus
    ///   `a3_eq,xxy = rho u_x^2 u_y`, `a3_eq,xyy = rho u_x u_y^2`;
    /// - `f_i^neq,reg = w_i [9/2 H2:a2 + 27/2 (H3_xxy a3_xxy + H3_xyy a3_xyy)]`, where
    ///   `a2 = Pi_neq = sum_i c_i c_i (f_i - f_i^eq)` is the measured second-order
    ///   non-equilibrium moment and the third-order one is rebuilt from it by the recursion
    ///   `a3_abg = u_a a2_bg + u_b a2_ag + u_g a2_ab` (Malaspinas eq. (32); Coreixas et al.
    ///   eq. (30)): `a3_xxy = 2 u_x a2_xy + u_y a2_xx`, `a3_xyy = 2 u_y a2_xy + u_x a2_yy`.
    ///
    /// Everything above second order in the pre-collision populations (the "ghost" moments,
    /// e.g. `sum H4_xxyy f`) is discarded every step: that filtering is what stabilises the
    /// scheme at small `tau - 1/2` (Coreixas et al.: D2Q9 shear layer stable where BGK is not).
    /// Mass, momentum and the second-order moments relax exactly as with BGK; only the third-
    /// and fourth-order moments differ.
    ///
    /// Guo forcing: the Guo source is purely first and second order,
    /// `S_i = w_i [3 c.F + 9/2 H2:(u F + F u)]`; the operator regularises the shifted
    /// non-equilibrium `f - f^eq + S/2` (whose first moment is zero, so nothing is lost by the
    /// projection) and adds `S/2`: `f_i = f_i^eq + (1 - 1/tau) R[f - f^eq + S/2]_i + S_i/2`.
    /// On the second-order moments this is exactly BGK's `(1 - omega/2) S` and the momentum
    /// gains exactly `F` per step. (Applying `(1 - omega/2) S` on top of a regularised `f^neq`,
    /// as in BGK, would be wrong: the projection drops the `-F/2` first moment of `f - f^eq`,
    /// and the momentum would gain `(3 - omega) F / 2`.) The regularised second moment is
    /// therefore `Pi_neq + (u F + F u)/2`, as for the Smagorinsky strain estimate.
    ///
    /// Accepts `tau` down to (not including) 1/2, like Smagorinsky-BGK.
    RegularizedBgk {
        /// Relaxation time (`nu = (tau - 1/2) / 3`).
        tau: f64,
    },
    /// The recursive-regularised BGK of [`Operator::RegularizedBgk`] with the Smagorinsky eddy
    /// viscosity of [`Operator::SmagorinskyBgk`] (Hou et al. 1996), evaluated from the same
    /// (force-corrected) `Pi_neq` the operator regularises: `1/tau` is replaced per cell by
    /// `1/tau_eff`, `tau_eff = (tau + sqrt(tau^2 + 18 sqrt(2) C_s^2 |Pi_neq| / rho)) / 2`.
    /// `C_s = 0` is [`Operator::RegularizedBgk`]. Accepts `tau` down to (not including) 1/2.
    RegularizedSmagorinskyBgk {
        /// Molecular relaxation time.
        tau: f64,
        /// Smagorinsky constant `C_s` (`>= 0`, 0.1 typical).
        smagorinsky_constant: f64,
    },
    /// TRT towards He & Luo's incompressible equilibrium (J. Stat. Phys. 88, 927, 1997; the
    /// `INCOMPRESSIBLE` form of [`Trt`](super::Trt)): the momentum is `rho_0 u` with
    /// `rho_0 = 1`, so the density carries only the pressure. For channel benchmarks driven by a
    /// velocity inlet against a pressure outlet (Schäfer-Turek), where the weakly compressible
    /// equilibrium's `Ma^2` density gradient biases the forces.
    IncompressibleTrt {
        /// Even (viscous) relaxation time.
        tau: f64,
        /// Magic parameter Lambda.
        magic: f64,
    },
}

impl Operator {
    /// The viscous relaxation time.
    #[must_use]
    pub const fn tau(&self) -> f64 {
        match *self {
            Self::Bgk { tau }
            | Self::Trt { tau, .. }
            | Self::SmagorinskyBgk { tau, .. }
            | Self::RegularizedBgk { tau }
            | Self::RegularizedSmagorinskyBgk { tau, .. }
            | Self::IncompressibleTrt { tau, .. } => tau,
        }
    }

    /// Kinematic viscosity in lattice units.
    #[must_use]
    pub fn viscosity(&self) -> f64 {
        (self.tau() - 0.5) / 3.0
    }

    /// Short name (`"bgk"`, `"trt"`, `"smagorinsky-bgk"`, `"regularized-bgk"`,
    /// `"regularized-smagorinsky-bgk"`).
    #[must_use]
    pub const fn name(&self) -> &'static str {
        match self {
            Self::Bgk { .. } => "bgk",
            Self::Trt { .. } => "trt",
            Self::SmagorinskyBgk { .. } => "smagorinsky-bgk",
            Self::RegularizedBgk { .. } => "regularized-bgk",
            Self::RegularizedSmagorinskyBgk { .. } => "regularized-smagorinsky-bgk",
            Self::IncompressibleTrt { .. } => "incompressible-trt",
        }
    }

    /// The magic parameter Lambda this operator runs with (`(tau - 1/2)^2` for BGK; for
    /// Smagorinsky-BGK with the molecular `tau`, i.e. where the eddy viscosity vanishes).
    ///
    /// For the regularised operators, `(tau - 1/2) / 2`: in a parallel shear flow
    /// (`u = (u_x(y), 0)`) the recursive `a3_xyy = 2 u_y a2_xy + u_x a2_yy` vanishes, so the odd
    /// moment `sum H3_xyy f` that sets the bounce-back slip is reset to its equilibrium every
    /// step, i.e. relaxed with `tau_odd = 1`: `Lambda = (tau - 1/2)(1 - 1/2)` (checked against
    /// the Poiseuille slip in `fsi/tests/lbm_collision.rs`).
    #[must_use]
    pub fn magic(&self) -> f64 {
        match *self {
            Self::Bgk { tau } | Self::SmagorinskyBgk { tau, .. } => (tau - 0.5) * (tau - 0.5),
            Self::Trt { magic, .. } | Self::IncompressibleTrt { magic, .. } => magic,
            Self::RegularizedBgk { tau } | Self::RegularizedSmagorinskyBgk { tau, .. } => {
                0.5 * (tau - 0.5)
            }
        }
    }

    /// Smallest accepted relaxation time for this operator (exclusive; 1/2 itself for
    /// Smagorinsky-BGK, whose eddy viscosity keeps the effective tau above it, and for the
    /// regularised operators, which filter the non-hydrodynamic moments).
    #[must_use]
    pub const fn tau_min(&self) -> f64 {
        match self {
            Self::Bgk { .. } => 0.5 + BGK_TAU_MARGIN,
            Self::Trt { .. } | Self::IncompressibleTrt { .. } => 0.5 + TRT_TAU_MARGIN,
            Self::SmagorinskyBgk { .. }
            | Self::RegularizedBgk { .. }
            | Self::RegularizedSmagorinskyBgk { .. } => 0.5,
        }
    }

    /// Checks the relaxation parameters.
    ///
    /// # Errors
    /// [`LbmError::Tau`] when `tau` is outside `(tau_min, TAU_MAX]`;
    /// [`LbmError::InvalidParameter`] for a non-positive or non-finite `magic`, or a negative or
    /// non-finite Smagorinsky constant.
    pub fn validate(&self) -> Result<(), LbmError> {
        let tau = self.tau();
        if !tau.is_finite() || tau <= self.tau_min() || tau > TAU_MAX {
            return Err(LbmError::Tau {
                operator: self.name(),
                tau,
                min: self.tau_min(),
                max: TAU_MAX,
            });
        }
        if let Self::Trt { magic, .. } | Self::IncompressibleTrt { magic, .. } = *self
            && (!magic.is_finite() || magic <= 0.0)
        {
            return Err(LbmError::InvalidParameter {
                name: "magic",
                value: magic,
                expected: "a finite Lambda > 0 (1/4 for stability, 3/16 for exact walls)",
            });
        }
        if let Self::SmagorinskyBgk {
            smagorinsky_constant: c,
            ..
        }
        | Self::RegularizedSmagorinskyBgk {
            smagorinsky_constant: c,
            ..
        } = *self
            && !(c.is_finite() && (0.0..=MAX_SMAGORINSKY_CONSTANT).contains(&c))
        {
            return Err(LbmError::InvalidParameter {
                name: "smagorinsky_constant",
                value: c,
                expected: "a C_s in [0, 0.5] (0.1-0.2 in the literature, Deardorff 1970)",
            });
        }
        Ok(())
    }

    /// `(omega+, omega-)` (Smagorinsky-BGK: of the molecular `tau`; the regularised operators:
    /// `(1/tau, 1)`, the odd rate of [`Self::magic`]).
    #[must_use]
    pub fn omegas(&self) -> (f64, f64) {
        match *self {
            Self::Bgk { tau } | Self::SmagorinskyBgk { tau, .. } => (1.0 / tau, 1.0 / tau),
            Self::Trt { tau, magic } | Self::IncompressibleTrt { tau, magic } => {
                let tau_minus = magic / (tau - 0.5) + 0.5;
                (1.0 / tau, 1.0 / tau_minus)
            }
            Self::RegularizedBgk { tau } | Self::RegularizedSmagorinskyBgk { tau, .. } => {
                (1.0 / tau, 1.0)
            }
        }
    }
}

impl Operator {
    /// Whether the equilibrium is He & Luo's incompressible one (momentum `rho_0 u`, `u` not
    /// divided by the density).
    #[must_use]
    pub const fn is_incompressible(&self) -> bool {
        matches!(self, Self::IncompressibleTrt { .. })
    }
}
