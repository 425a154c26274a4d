//! Collision operators: BGK (single relaxation time), TRT (two relaxation times), the
//! Smagorinsky LES-BGK and the recursive-regularised BGK (plain or with the Smagorinsky eddy
//! viscosity), each with or without Guo body forcing (the forcing flag is a const generic so the
//! unforced kernel carries no forcing arithmetic).
//!
//! Guo forcing (Guo, Zheng & Shi, PRE 65, 046308, 2002): the velocity is
//! `u = (sum_i f_i c_i + F/2) / rho` and the source
//! `S_i = w_i [3 (c_i - u).F + 9 (c_i.u)(c_i.F)]` is added with the factor `(1 - omega/2)`;
//! for TRT the even part of `S_i` relaxes with `omega+`, the odd part (`3 w_i c_i.F`) with
//! `omega-`. The regularised operators apply the same source in its equivalent Hermite form (see
//! [`Operator::RegularizedBgk`]).
//!
//! Every operator computes in the storage type `T` (f32 storage: f32 arithmetic and an f32
//! square root; f64 storage: f64 throughout) and treats the populations by opposite pairs
//! (`i`, `opp(i)`: one symmetric and one antisymmetric part per pair), so that the row kernel
//! vectorises with little arithmetic (notes/lbm.md section 2.4: Smagorinsky-BGK is compute-bound
//! on this CPU when it is not).

use super::LbmError;
use super::lattice::{OPP, Q, W};
use super::storage::{Precision, Real};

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
    /// `INCOMPRESSIBLE` form of [`Trt`]): the momentum is `rho_0 u` with `rho_0 = 1`, so the density
    /// carries only the pressure. For channel benchmarks driven by a velocity inlet against a
    /// pressure outlet (Schäfer-Turek), where the weakly compressible equilibrium's `Ma^2`
    /// density gradient biases the forces.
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
            && (!c.is_finite() || c < 0.0)
        {
            return Err(LbmError::InvalidParameter {
                name: "smagorinsky_constant",
                value: c,
                expected: "a finite C_s >= 0 (0.1 typical)",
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

/// A local collision: post-collision populations from pre-collision ones, in place.
pub trait Collide<T: Real>: Sync {
    /// Collides one cell.
    fn collide(&self, f: &mut [T; Q]);
}

/// Something to do with the concrete (monomorphised) collision of an [`Operator`]: the one
/// place where the run-time operator choice becomes a compile-time kernel.
pub trait WithCollider<T: Real> {
    /// What the work returns.
    type Output;
    /// Does the work with the collision `c`.
    fn apply<C: Collide<T>>(self, c: &C) -> Self::Output;
}

/// Calls `work` with the collision of `operator` under the uniform force density `force`
/// (the unforced kernel when the force is zero).
pub fn with_collider<T: Real, V: WithCollider<T>>(
    operator: Operator,
    force: [f64; 2],
    work: V,
) -> V::Output {
    let forced = force != [0.0, 0.0];
    match (operator, forced) {
        (Operator::Bgk { tau }, false) => work.apply(&Bgk::<T, false>::new(tau, force)),
        (Operator::Bgk { tau }, true) => work.apply(&Bgk::<T, true>::new(tau, force)),
        (Operator::Trt { .. }, false) => {
            work.apply(&Trt::<T, false>::new(operator.omegas(), force))
        }
        (Operator::Trt { .. }, true) => work.apply(&Trt::<T, true>::new(operator.omegas(), force)),
        (
            Operator::SmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            false,
        ) => work.apply(&SmagorinskyBgk::<T, false>::new(tau, c, force)),
        (
            Operator::SmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            true,
        ) => work.apply(&SmagorinskyBgk::<T, true>::new(tau, c, force)),
        (Operator::RegularizedBgk { tau }, false) => {
            work.apply(&RegularizedBgk::<T, false>::new(tau, force))
        }
        (Operator::RegularizedBgk { tau }, true) => {
            work.apply(&RegularizedBgk::<T, true>::new(tau, force))
        }
        (
            Operator::RegularizedSmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            false,
        ) => work.apply(&RegularizedSmagorinskyBgk::<T, false>::new(tau, c, force)),
        (
            Operator::RegularizedSmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            true,
        ) => work.apply(&RegularizedSmagorinskyBgk::<T, true>::new(tau, c, force)),
        (Operator::IncompressibleTrt { .. }, false) => {
            work.apply(&Trt::<T, false, true>::new(operator.omegas(), force))
        }
        (Operator::IncompressibleTrt { .. }, true) => {
            work.apply(&Trt::<T, true, true>::new(operator.omegas(), force))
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

/// Density, and velocity with the Guo half-force shift when `FORCED`.
#[inline(always)]
fn moments<T: Real, const FORCED: bool>(f: &[T; Q], half_fx: T, half_fy: T) -> (T, T, T) {
    let rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
    let jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
    let jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
    let inv = T::ONE / rho;
    if FORCED {
        (rho, (jx + half_fx) * inv, (jy + half_fy) * inv)
    } else {
        (rho, jx * inv, jy * inv)
    }
}

/// `c_i . v` for the nine directions.
#[inline(always)]
fn dots<T: Real>(vx: T, vy: T) -> [T; Q] {
    let z = T::ZERO;
    [z, vx, vy, -vx, -vy, vx + vy, vy - vx, -vx - vy, vx - vy]
}

/// Constants shared by the operators, converted to `T` once.
#[derive(Debug, Clone, Copy)]
struct Consts<T> {
    w: [T; Q],
    quarter: T,
    half: T,
    third: T,
    two: T,
    three: T,
    four_half: T,
    one_half: T,
    nine: T,
}

impl<T: Real> Consts<T> {
    fn new() -> Self {
        Self {
            w: core::array::from_fn(|i| T::from_f64(W[i])),
            quarter: T::from_f64(0.25),
            half: T::from_f64(0.5),
            third: T::from_f64(1.0 / 3.0),
            two: T::from_f64(2.0),
            three: T::from_f64(3.0),
            four_half: T::from_f64(4.5),
            one_half: T::from_f64(1.5),
            nine: T::from_f64(9.0),
        }
    }
}

/// The square root in the storage precision (f32 `sqrt` for f32 storage, f64 for f64: the
/// conversions through f64 fold away, so the row kernel keeps a packed single-precision
/// square root).
#[inline(always)]
fn sqrt_t<T: Real>(x: T) -> T {
    match T::PRECISION {
        #[allow(clippy::cast_possible_truncation)]
        Precision::F32 | Precision::F16 => T::from_f64(f64::from((x.to_f64() as f32).sqrt())),
        Precision::F64 => T::from_f64(x.to_f64().sqrt()),
    }
}

/// The uniform Guo force density in `T`, with its half.
#[derive(Debug, Clone, Copy)]
struct GuoForce<T> {
    fx: T,
    fy: T,
    half_fx: T,
    half_fy: T,
}

impl<T: Real> GuoForce<T> {
    fn new(force: [f64; 2]) -> Self {
        Self {
            fx: T::from_f64(force[0]),
            fy: T::from_f64(force[1]),
            half_fx: T::from_f64(0.5 * force[0]),
            half_fy: T::from_f64(0.5 * force[1]),
        }
    }
}

/// Sums and differences of the opposite pairs `(1, 3)`, `(2, 4)`, `(5, 7)`, `(6, 8)`: every
/// moment up to second order is a short combination of them.
#[derive(Clone, Copy)]
struct PairSums<T> {
    s13: T,
    s24: T,
    s57: T,
    s68: T,
    /// `f_5 + f_6 + f_7 + f_8`.
    diag: T,
    rho: T,
    jx: T,
    jy: T,
}

#[inline(always)]
fn pair_sums<T: Real>(f: &[T; Q]) -> PairSums<T> {
    let (s13, d13) = (f[1] + f[3], f[1] - f[3]);
    let (s24, d24) = (f[2] + f[4], f[2] - f[4]);
    let (s57, d57) = (f[5] + f[7], f[5] - f[7]);
    let (s68, d68) = (f[6] + f[8], f[6] - f[8]);
    let diag = s57 + s68;
    PairSums {
        s13,
        s24,
        s57,
        s68,
        diag,
        rho: f[0] + ((s13 + s24) + diag),
        // c_5 = (1, 1), c_7 = (-1, -1), c_6 = (-1, 1), c_8 = (1, -1)
        jx: d13 + (d57 - d68),
        jy: d24 + (d57 + d68),
    }
}

/// `(rho, j_x, j_y)` of one cell.
#[inline(always)]
fn density_flux<T: Real>(f: &[T; Q]) -> (T, T, T) {
    let p = pair_sums(f);
    (p.rho, p.jx, p.jy)
}

/// What the high-Re operators need of one cell: density, `1/rho`, `rho u` (Guo: `j + F/2`),
/// `u`, and the non-equilibrium momentum flux `Pi_neq = sum c c f - rho (u u + delta/3)`, with
/// Guo forcing shifted by the source's half step `(u F + F u)/2` (returned separately as `s`).
#[derive(Clone, Copy)]
struct CellMoments<T> {
    rho: T,
    inv_rho: T,
    rux: T,
    ruy: T,
    ux: T,
    uy: T,
    /// `Pi_neq` (xx, yy, xy), force-corrected when forced.
    q: [T; 3],
    /// `(u F + F u)/2` (xx, yy, xy); zero when unforced.
    s: [T; 3],
}

#[inline(always)]
fn cell_moments<T: Real, const FORCED: bool>(
    k: &Consts<T>,
    g: &GuoForce<T>,
    f: &[T; Q],
) -> CellMoments<T> {
    let p = pair_sums(f);
    let (rho, jx, jy) = (p.rho, p.jx, p.jy);
    let inv_rho = T::ONE / rho;
    let (rux, ruy) = if FORCED {
        (jx + g.half_fx, jy + g.half_fy)
    } else {
        (jx, jy)
    };
    let (ux, uy) = (rux * inv_rho, ruy * inv_rho);
    let pxx = p.s13 + p.diag;
    let pyy = p.s24 + p.diag;
    let pxy = p.s57 - p.s68;
    let third_rho = k.third * rho;
    let mut q = [
        pxx - third_rho - rux * ux,
        pyy - third_rho - ruy * uy,
        pxy - rux * uy,
    ];
    let mut s = [T::ZERO; 3];
    if FORCED {
        s = [ux * g.fx, uy * g.fy, k.half * (ux * g.fy + uy * g.fx)];
        q = [q[0] + s[0], q[1] + s[1], q[2] + s[2]];
    }
    CellMoments {
        rho,
        inv_rho,
        rux,
        ruy,
        ux,
        uy,
        q,
        s,
    }
}

/// The Smagorinsky relaxation rate `1/tau_eff = 2 / (tau + sqrt(tau^2 + c |q| / rho))` (Hou et
/// al. 1996) with `c = 18 sqrt(2) C_s^2` and `|q| = sqrt(q_xx^2 + q_yy^2 + 2 q_xy^2)`.
#[inline(always)]
fn smagorinsky_omega<T: Real>(k: &Consts<T>, les: &Les<T>, q: [T; 3], inv_rho: T) -> T {
    let q2 = q[0] * q[0] + q[1] * q[1] + k.two * (q[2] * q[2]);
    let s = les.tau_sq + les.eddy * sqrt_t(q2) * inv_rho;
    k.two / (les.tau + sqrt_t(s))
}

/// Smagorinsky parameters in `T`.
#[derive(Debug, Clone, Copy)]
struct Les<T> {
    tau: T,
    tau_sq: T,
    /// `18 sqrt(2) C_s^2`.
    eddy: T,
}

impl<T: Real> Les<T> {
    fn new(tau: f64, smagorinsky_constant: f64) -> Self {
        Self {
            tau: T::from_f64(tau),
            tau_sq: T::from_f64(tau * tau),
            eddy: T::from_f64(eddy_coefficient(smagorinsky_constant)),
        }
    }
}

/// `18 sqrt(2) C_s^2`: the lattice-unit coefficient of `|Pi_neq| / rho` in the Smagorinsky
/// `tau_eff` (Hou et al. 1996, with `c_s^2 = 1/3` and the filter width one cell).
fn eddy_coefficient(smagorinsky_constant: f64) -> f64 {
    18.0 * core::f64::consts::SQRT_2 * smagorinsky_constant * smagorinsky_constant
}

/// BGK relaxation with rate `omega` (and the Guo source with `(1 - omega/2)` when `FORCED`),
/// by opposite pairs: `f_i,opp <- (1 - omega) f + omega w rho (1 - 1.5 u^2 + 4.5 (c.u)^2 +- 3
/// c.u)`, the source split likewise into `w (9 (c.u)(c.F) - 3 u.F) +- 3 w c.F`. About half the
/// arithmetic of the direction-by-direction form, which matters where the kernel is
/// compute-bound (one core, or the Smagorinsky square roots).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn relax_pairs<T: Real, const FORCED: bool>(
    k: &Consts<T>,
    g: &GuoForce<T>,
    f: &mut [T; Q],
    rho: T,
    ux: T,
    uy: T,
    omega: T,
) {
    let (uxx, uyy) = (ux * ux, uy * uy);
    let base = T::ONE - k.one_half * (uxx + uyy);
    let keep = T::ONE - omega;
    let orho = omega * rho;
    let (a0, a1, a2) = (orho * k.w[0], orho * k.w[1], orho * k.w[5]);
    // Guo source: (1 - omega/2) w_i, and -3 u.F
    let factor = T::ONE - k.half * omega;
    let (g0, g1, g2) = (factor * k.w[0], factor * k.w[1], factor * k.w[5]);
    let m3uf = -(k.three * (ux * g.fx + uy * g.fy));
    f[0] = if FORCED {
        keep * f[0] + a0 * base + g0 * m3uf
    } else {
        keep * f[0] + a0 * base
    };
    let pair = |f: &mut [T; Q], i: usize, o: usize, a: T, gw: T, cu: T, cu2: T, cf: T| {
        let sym = base + k.four_half * cu2;
        let anti = k.three * cu;
        if FORCED {
            let ssym = gw * (k.nine * cu * cf + m3uf);
            let santi = gw * (k.three * cf);
            f[i] = keep * f[i] + a * (sym + anti) + (ssym + santi);
            f[o] = keep * f[o] + a * (sym - anti) + (ssym - santi);
        } else {
            f[i] = keep * f[i] + a * (sym + anti);
            f[o] = keep * f[o] + a * (sym - anti);
        }
    };
    pair(f, 1, 3, a1, g1, ux, uxx, g.fx);
    pair(f, 2, 4, a1, g1, uy, uyy, g.fy);
    let (upv, umv) = (ux + uy, uy - ux);
    pair(f, 5, 7, a2, g2, upv, upv * upv, g.fx + g.fy);
    pair(f, 6, 8, a2, g2, umv, umv * umv, g.fy - g.fx);
}

/// BGK, optionally with Guo forcing (`fx`, `fy`: force density, lattice units).
#[derive(Debug, Clone, Copy)]
pub struct Bgk<T, const FORCED: bool> {
    omega: T,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> Bgk<T, FORCED> {
    /// From the relaxation time and the force density.
    #[must_use]
    pub fn new(tau: f64, force: [f64; 2]) -> Self {
        Self {
            omega: T::from_f64(1.0 / tau),
            g: GuoForce::new(force),
            k: Consts::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> Collide<T> for Bgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let (rho, jx, jy) = density_flux(f);
        let inv = T::ONE / rho;
        let (ux, uy) = if FORCED {
            ((jx + self.g.half_fx) * inv, (jy + self.g.half_fy) * inv)
        } else {
            (jx * inv, jy * inv)
        };
        relax_pairs::<T, FORCED>(&self.k, &self.g, f, rho, ux, uy, self.omega);
    }
}

/// TRT, optionally with Guo forcing.
#[derive(Debug, Clone, Copy)]
///
/// With `INCOMPRESSIBLE` the equilibrium is He & Luo's (J. Stat. Phys. 88, 927, 1997):
/// `f_i^eq = w_i [rho + rho_0 (3 c.u + 9/2 (c.u)^2 - 3/2 u^2)]`, `rho_0 = 1`, with
/// `u = sum_i c_i f_i (+ F/2)` not divided by the density ([`Operator::IncompressibleTrt`]).
pub struct Trt<T, const FORCED: bool, const INCOMPRESSIBLE: bool = false> {
    omega_plus: T,
    omega_minus: T,
    factor_plus: T,
    factor_minus: T,
    fx: T,
    fy: T,
    half_fx: T,
    half_fy: T,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool, const INCOMPRESSIBLE: bool> Trt<T, FORCED, INCOMPRESSIBLE> {
    /// From `(omega+, omega-)` and the force density.
    #[must_use]
    pub fn new(omegas: (f64, f64), force: [f64; 2]) -> Self {
        Self {
            omega_plus: T::from_f64(omegas.0),
            omega_minus: T::from_f64(omegas.1),
            factor_plus: T::from_f64(1.0 - 0.5 * omegas.0),
            factor_minus: T::from_f64(1.0 - 0.5 * omegas.1),
            fx: T::from_f64(force[0]),
            fy: T::from_f64(force[1]),
            half_fx: T::from_f64(0.5 * force[0]),
            half_fy: T::from_f64(0.5 * force[1]),
            k: Consts::new(),
        }
    }
}

impl<T: Real, const FORCED: bool, const INCOMPRESSIBLE: bool> Collide<T>
    for Trt<T, FORCED, INCOMPRESSIBLE>
{
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let k = &self.k;
        let half = T::from_f64(0.5);
        let (rho, ux, uy) = if INCOMPRESSIBLE {
            // momentum rho_0 u with rho_0 = 1
            let rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
            let mut jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
            let mut jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
            if FORCED {
                jx += self.half_fx;
                jy += self.half_fy;
            }
            (rho, jx, jy)
        } else {
            moments::<T, FORCED>(f, self.half_fx, self.half_fy)
        };
        let usq = k.one_half * (ux * ux + uy * uy);
        let cu = dots(ux, uy);
        let cf = dots(self.fx, self.fy);
        let uf = ux * self.fx + uy * self.fy;
        let mut out = *f;
        // rest population: even only
        let feq0 = if INCOMPRESSIBLE {
            k.w[0] * (rho - usq)
        } else {
            k.w[0] * rho * (T::ONE - usq)
        };
        out[0] = f[0] - self.omega_plus * (f[0] - feq0);
        if FORCED {
            out[0] += self.factor_plus * k.w[0] * (-(k.three * uf));
        }
        for i in [1usize, 2, 5, 6] {
            let o = OPP[i];
            let fp = half * (f[i] + f[o]);
            let fm = half * (f[i] - f[o]);
            let (eqp, eqm) = if INCOMPRESSIBLE {
                (
                    k.w[i] * (rho + k.four_half * cu[i] * cu[i] - usq),
                    k.w[i] * k.three * cu[i],
                )
            } else {
                (
                    k.w[i] * rho * (T::ONE + k.four_half * cu[i] * cu[i] - usq),
                    k.w[i] * rho * k.three * cu[i],
                )
            };
            let dp = self.omega_plus * (fp - eqp);
            let dm = self.omega_minus * (fm - eqm);
            out[i] = f[i] - dp - dm;
            out[o] = f[o] - dp + dm;
            if FORCED {
                let sp =
                    self.factor_plus * k.w[i] * (k.three * k.three * cu[i] * cf[i] - k.three * uf);
                let sm = self.factor_minus * k.w[i] * k.three * cf[i];
                out[i] += sp + sm;
                out[o] += sp - sm;
            }
        }
        *f = out;
    }
}

/// Smagorinsky LES-BGK (see [`Operator::SmagorinskyBgk`]), optionally with Guo forcing,
/// computed in `T` by opposite pairs (the BGK relaxation of [`Bgk`] with a per-cell rate; two
/// square roots and two divisions per cell).
///
/// With Guo forcing the strain-rate estimate uses the force-corrected flux
/// `Pi_neq + (u F + F u) / 2` (the second moment of the source's `(1 - omega/2)` half-step
/// correction, Krueger et al., "The Lattice Boltzmann Method", 2017, sec. 6.3), so a uniform
/// body force on fluid at rest produces no eddy viscosity.
#[derive(Debug, Clone, Copy)]
pub struct SmagorinskyBgk<T, const FORCED: bool> {
    tau: f64,
    eddy_coefficient: f64,
    les: Les<T>,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> SmagorinskyBgk<T, FORCED> {
    /// From the molecular relaxation time, the Smagorinsky constant and the force density.
    #[must_use]
    pub fn new(tau: f64, smagorinsky_constant: f64, force: [f64; 2]) -> Self {
        Self {
            tau,
            eddy_coefficient: eddy_coefficient(smagorinsky_constant),
            les: Les::new(tau, smagorinsky_constant),
            g: GuoForce::new(force),
            k: Consts::new(),
        }
    }

    /// The effective relaxation time of a cell with density `rho` and non-equilibrium
    /// momentum-flux norm `pi_norm = sqrt(Pi:Pi)` (Hou et al. 1996, lattice units; in f64, for
    /// reference: the kernel evaluates the same formula in `T`).
    #[must_use]
    pub fn tau_eff(&self, rho: f64, pi_norm: f64) -> f64 {
        0.5 * (self.tau + (self.tau * self.tau + self.eddy_coefficient * pi_norm / rho).sqrt())
    }
}

impl<T: Real, const FORCED: bool> Collide<T> for SmagorinskyBgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let m = cell_moments::<T, FORCED>(&self.k, &self.g, f);
        let omega = smagorinsky_omega(&self.k, &self.les, m.q, m.inv_rho);
        relax_pairs::<T, FORCED>(&self.k, &self.g, f, m.rho, m.ux, m.uy, omega);
    }
}

/// The recursive-regularised collision of one cell with relaxation rate `omega` (see
/// [`Operator::RegularizedBgk`] for the formulas), written as the post-collision Hermite
/// coefficients
///
/// - `J = j + F` (Guo; `j` unforced),
/// - `A = rho u u + (1 - omega) a2 + (u F + F u)/2` (`a2` force-corrected `Pi_neq`),
/// - `B_xxy = rho u_x^2 u_y + (1 - omega)(2 u_x a2_xy + u_y a2_xx)`,
///   `B_xyy = rho u_x u_y^2 + (1 - omega)(2 u_y a2_xy + u_x a2_yy)`,
///
/// expanded per opposite pair: `f_i = w_i [rho + 3 c.J + 9/2 H2:A + 27/2 (H3_xxy B_xxy +
/// H3_xyy B_xyy)]`, e.g. `f_1,3 = w_1 [rho + 3 A_xx - 3/2 A_yy +- (3 J_x - 9/2 B_xyy)]`,
/// `f_5,7 = w_5 [rho + 3 (A_xx + A_yy) + 9 A_xy +- (3 (J_x + J_y) + 9 (B_xxy + B_xyy))]`, with
/// the weights folded into the coefficients (two operations per population; the moments come
/// from the pair sums). About 100 floating-point operations per cell, one of them a division.
#[inline(always)]
fn regularized_collide<T: Real, const FORCED: bool>(
    k: &Consts<T>,
    g: &GuoForce<T>,
    f: &mut [T; Q],
    m: &CellMoments<T>,
    omega: T,
) {
    let keep = T::ONE - omega;
    let (ux, uy) = (m.ux, m.uy);
    let [qxx, qyy, qxy] = m.q;
    // rho u u
    let (rxx, ryy, rxy) = (m.rux * ux, m.ruy * uy, m.rux * uy);
    let (mut axx, mut ayy, mut axy) = (rxx + keep * qxx, ryy + keep * qyy, rxy + keep * qxy);
    if FORCED {
        axx += m.s[0];
        ayy += m.s[1];
        axy += m.s[2];
    }
    let two_qxy = k.two * qxy;
    let bxxy = rxx * uy + keep * (two_qxy * ux + uy * qxx);
    let bxyy = ryy * ux + keep * (two_qxy * uy + ux * qyy);
    // j + F = rho u + F/2
    let (jx, jy) = if FORCED {
        (m.rux + g.half_fx, m.ruy + g.half_fy)
    } else {
        (m.rux, m.ruy)
    };
    // the weights folded in: w_1 (3, 3/2, 9/2) = (1/3, 1/6, 1/2), w_5 (3, 9) = (1/12, 1/4)
    let rho = m.rho;
    let a = k.third * axx;
    let b = k.third * ayy;
    let t = a + b;
    f[0] = k.w[0] * rho - k.two * t;
    let r1 = k.w[1] * rho;
    let (jx3, jy3) = (k.third * jx, k.third * jy);
    let (hxxy, hxyy) = (k.half * bxxy, k.half * bxyy);
    let sym = r1 + a - k.half * b;
    let anti = jx3 - hxyy;
    f[1] = sym + anti;
    f[3] = sym - anti;
    let sym = r1 + b - k.half * a;
    let anti = jy3 - hxxy;
    f[2] = sym + anti;
    f[4] = sym - anti;
    let d = k.w[5] * rho + k.quarter * t;
    let e = k.quarter * axy;
    let sym = d + e;
    let anti = k.quarter * (jx3 + jy3) + k.half * (hxxy + hxyy);
    f[5] = sym + anti;
    f[7] = sym - anti;
    let sym = d - e;
    let anti = k.quarter * (jy3 - jx3) + k.half * (hxxy - hxyy);
    f[6] = sym + anti;
    f[8] = sym - anti;
}

/// Recursive-regularised BGK (see [`Operator::RegularizedBgk`]), optionally with Guo forcing,
/// computed in `T` from the Hermite coefficients (one division per cell, no square root).
#[derive(Debug, Clone, Copy)]
pub struct RegularizedBgk<T, const FORCED: bool> {
    omega: T,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> RegularizedBgk<T, FORCED> {
    /// From the relaxation time and the force density.
    #[must_use]
    pub fn new(tau: f64, force: [f64; 2]) -> Self {
        Self {
            omega: T::from_f64(1.0 / tau),
            g: GuoForce::new(force),
            k: Consts::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> Collide<T> for RegularizedBgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let m = cell_moments::<T, FORCED>(&self.k, &self.g, f);
        regularized_collide::<T, FORCED>(&self.k, &self.g, f, &m, self.omega);
    }
}

/// Recursive-regularised BGK with the Smagorinsky eddy viscosity (see
/// [`Operator::RegularizedSmagorinskyBgk`]), optionally with Guo forcing, in `T`.
#[derive(Debug, Clone, Copy)]
pub struct RegularizedSmagorinskyBgk<T, const FORCED: bool> {
    les: Les<T>,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> RegularizedSmagorinskyBgk<T, FORCED> {
    /// From the molecular relaxation time, the Smagorinsky constant and the force density.
    #[must_use]
    pub fn new(tau: f64, smagorinsky_constant: f64, force: [f64; 2]) -> Self {
        Self {
            les: Les::new(tau, smagorinsky_constant),
            g: GuoForce::new(force),
            k: Consts::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> Collide<T> for RegularizedSmagorinskyBgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let m = cell_moments::<T, FORCED>(&self.k, &self.g, f);
        let omega = smagorinsky_omega(&self.k, &self.les, m.q, m.inv_rho);
        regularized_collide::<T, FORCED>(&self.k, &self.g, f, &m, omega);
    }
}
