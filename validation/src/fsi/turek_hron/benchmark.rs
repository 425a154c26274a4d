//! The benchmark's parameters (FSI2: beta = 10, Re = 100; FSI3: beta = 1, Re = 200), its
//! published values, and the bar's section per unit depth.

use super::{POISSON, THICKNESS_M, VISCOSITY_M2_S};
use crate::lbm::schafer_turek::DIAMETER_M;
use flowtank_sim::rod::SectionProperties;

/// Which benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Benchmark {
    /// beta = 10, Re = 100.
    Fsi2,
    /// beta = 1, Re = 200.
    Fsi3,
}

/// The published values (docs/fsi-benchmarks.md §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Mean of u_x(A) [m].
    pub ux_mean_m: f64,
    /// Amplitude of u_y(A) [m].
    pub uy_amplitude_m: f64,
    /// Frequency of u_y(A) [Hz].
    pub uy_frequency_hz: f64,
    /// Mean drag [N/m].
    pub drag_mean_n: f64,
    /// Amplitude of the lift [N/m].
    pub lift_amplitude_n: f64,
}

impl Benchmark {
    /// Solid density [kg/m^3].
    #[must_use]
    pub const fn solid_density_kg_m3(self) -> f64 {
        match self {
            Self::Fsi2 => 1e4,
            Self::Fsi3 => 1e3,
        }
    }

    /// Shear modulus [Pa].
    #[must_use]
    pub const fn shear_modulus_pa(self) -> f64 {
        match self {
            Self::Fsi2 => 0.5e6,
            Self::Fsi3 => 2.0e6,
        }
    }

    /// Mean inflow speed U_bar [m/s].
    #[must_use]
    pub const fn mean_velocity_m_s(self) -> f64 {
        match self {
            Self::Fsi2 => 1.0,
            Self::Fsi3 => 2.0,
        }
    }

    /// Reynolds number `U_bar D / nu_f`.
    #[must_use]
    pub fn reynolds(self) -> f64 {
        self.mean_velocity_m_s() * DIAMETER_M / VISCOSITY_M2_S
    }

    /// Where the reference values come from.
    #[must_use]
    pub const fn source(self) -> &'static str {
        match self {
            Self::Fsi2 => {
                "Turek & Hron 2006 (LNCSE 53, 371-385) FSI2: -14.58e-3 +- 12.44e-3 [3.8], \
                 1.23e-3 +- 80.6e-3 [2.0], drag 208.83 +- 73.75, lift 0.88 +- 234.2, as quoted \
                 by pyfsi/CoCoNuT evaluate_benchmark.py and the NREL PVade docs (docs/fsi-benchmarks.md §2)"
            }
            Self::Fsi3 => {
                "Turek & Hron 2006 (LNCSE 53, 371-385) FSI3: -2.69e-3 +- 2.53e-3 [10.9], \
                 1.48e-3 +- 34.38e-3 [5.3], drag 457.3 +- 22.66, lift 2.22 +- 149.78, as quoted \
                 by the solids4foam HronTurekFsi3 tutorial (docs/fsi-benchmarks.md §2)"
            }
        }
    }

    /// The reference values.
    #[must_use]
    pub const fn reference(self) -> Reference {
        match self {
            Self::Fsi2 => Reference {
                ux_mean_m: -14.58e-3,
                uy_amplitude_m: 80.6e-3,
                uy_frequency_hz: 2.0,
                drag_mean_n: 208.83,
                lift_amplitude_n: 234.2,
            },
            Self::Fsi3 => Reference {
                ux_mean_m: -2.69e-3,
                uy_amplitude_m: 34.38e-3,
                uy_frequency_hz: 5.3,
                drag_mean_n: 457.3,
                lift_amplitude_n: 149.78,
            },
        }
    }

    /// The bar's section per unit depth (plane strain, as `body::rod`'s CSM cases), with
    /// `added_mass_kg_m` per length added to its translational inertia.
    #[must_use]
    pub fn section(self, added_mass_kg_m: f64) -> SectionProperties {
        let (h, rho, nu) = (THICKNESS_M, self.solid_density_kg_m3(), POISSON);
        let mu = self.shear_modulus_pa();
        let e = 2.0 * mu * (1.0 + nu);
        let e_ps = e / (1.0 - nu * nu);
        let i = h.powi(3) / 12.0;
        let k = 5.0 / 6.0;
        SectionProperties {
            mass_per_length_kg_m: rho * h + added_mass_kg_m,
            displaced_area_m2: h,
            mass_moment_per_length_kg_m: [rho * h / 12.0, rho * i, rho * (i + h / 12.0)],
            bending_stiffness_n_m2: [e_ps * h / 12.0, e_ps * i, mu * h.powi(3) / 3.0],
            shear_stiffness_n: [k * mu * h, k * mu * h, e_ps * h],
        }
    }
}
