//! Cross-section properties per unit length, and builders for the flat, anisotropic sections of
//! the fish (foil strip, silicone chamber walls, cuff blocks, fin plate).
//!
//! Material axes: d1 = lateral (the foil's thickness direction), d2 = vertical (the foil's
//! width, or height, direction), d3 = the rod tangent. "Lateral bending" (the swimming motion)
//! is a rotation about d2 and is governed by `bending_stiffness_n_m2[1]`; it is the soft axis of
//! a foil. Composite sections add their layers (perfect bonding, transformed-section beam
//! theory: EA, EI about the common centroidal axis, κGA and GJ add).

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use serde::{Deserialize, Serialize};

use super::math::Vec3;
use crate::SimError;

/// Timoshenko shear coefficient of a solid rectangle, κ = 5/6 (Cowper 1966 gives
/// 10(1+ν)/(12+11ν) ≈ 0.85 at ν = 0.3; 5/6 is the common energy-consistent value).
pub const RECTANGLE_SHEAR_COEFFICIENT: f64 = 5.0 / 6.0;

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
}

impl Material {
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Rejects non-physical values, naming the field under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        positive(
            &format!("{prefix}.youngs_modulus_pa"),
            self.youngs_modulus_pa,
        )?;
        positive(&format!("{prefix}.density_kg_m3"), self.density_kg_m3)?;
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(SimError::invalid(
                &format!("{prefix}.poisson_ratio"),
                nu,
                "in (-1, 0.5)",
            ));
        }
        Ok(())
    }
}

/// Per-unit-length properties of a cross-section, in the material axes (d1, d2, d3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SectionProperties {
    /// ρA [kg/m].
    pub mass_per_length_kg_m: f64,
    /// Volume displaced per unit length [m²] (outer contour, air cavities included): buoyancy.
    pub displaced_area_m2: f64,
    /// ρ(I1, I2, I1 + I2) [kg m]: rotary inertia per unit length about d1, d2, d3.
    pub mass_moment_per_length_kg_m: Vec3,
    /// B = (E I1, E I2, G J) [N m²]: bending about d1 (vertical bending), about d2 (lateral
    /// bending, soft for a foil) and torsion.
    pub bending_stiffness_n_m2: Vec3,
    /// S = (κ G A, κ G A, E A) [N]: shear along d1, d2 and stretch along d3.
    pub shear_stiffness_n: Vec3,
}

/// Saint-Venant torsion constant of a solid rectangle with sides `a` and `b` (Roark, Table 10.7
/// case 4): J = a b³ (1/3 − 0.21 (b/a)(1 − b⁴/(12 a⁴))) with a ≥ b; exact to ~4 % at worst.
pub fn rectangle_torsion_constant_m4(a: f64, b: f64) -> f64 {
    let (long, short) = if a >= b { (a, b) } else { (b, a) };
    let r = short / long;
    long * short.powi(3) * (1.0 / 3.0 - 0.21 * r * (1.0 - r.powi(4) / 12.0))
}

impl SectionProperties {
    /// The zero section (neutral element of [`Self::plus`]).
    pub const EMPTY: SectionProperties = SectionProperties {
        mass_per_length_kg_m: 0.0,
        displaced_area_m2: 0.0,
        mass_moment_per_length_kg_m: [0.0; 3],
        bending_stiffness_n_m2: [0.0; 3],
        shear_stiffness_n: [0.0; 3],
    };

    /// A solid rectangle of extent `lateral_m` along d1 and `vertical_m` along d2, centred at
    /// lateral offset `offset_m` (parallel-axis term for lateral bending).
    pub fn rectangle(material: &Material, lateral_m: f64, vertical_m: f64, offset_m: f64) -> Self {
        let area = lateral_m * vertical_m;
        // I1 about d1: extent along d2 matters; I2 about d2: extent along d1 (+ offset²).
        let i1 = lateral_m * vertical_m.powi(3) / 12.0;
        let i2 = vertical_m * lateral_m.powi(3) / 12.0 + area * offset_m * offset_m;
        let e = material.youngs_modulus_pa;
        let g = material.shear_modulus_pa();
        let rho = material.density_kg_m3;
        let k = RECTANGLE_SHEAR_COEFFICIENT;
        SectionProperties {
            mass_per_length_kg_m: rho * area,
            displaced_area_m2: area,
            mass_moment_per_length_kg_m: [rho * i1, rho * i2, rho * (i1 + i2)],
            bending_stiffness_n_m2: [
                e * i1,
                e * i2,
                g * rectangle_torsion_constant_m4(lateral_m, vertical_m),
            ],
            shear_stiffness_n: [k * g * area, k * g * area, e * area],
        }
    }

    /// A closed thin-walled box (a pneumatic chamber) of outer extent `lateral_m` × `vertical_m`
    /// and wall thickness `wall_m`, centred at lateral offset `offset_m`. The cavity (air)
    /// displaces water but has no mass or stiffness; torsion from Bredt's formula
    /// J = 4 A_m² t / p_m (Roark, Table 10.7 case 16).
    pub fn hollow_box(
        material: &Material,
        lateral_m: f64,
        vertical_m: f64,
        wall_m: f64,
        offset_m: f64,
    ) -> Self {
        let outer = Self::rectangle(material, lateral_m, vertical_m, offset_m);
        let inner = Self::rectangle(
            material,
            lateral_m - 2.0 * wall_m,
            vertical_m - 2.0 * wall_m,
            offset_m,
        );
        let mut s = outer.minus_solid(&inner);
        let (am, pm) = (
            (lateral_m - wall_m) * (vertical_m - wall_m),
            2.0 * ((lateral_m - wall_m) + (vertical_m - wall_m)),
        );
        s.bending_stiffness_n_m2[2] = material.shear_modulus_pa() * 4.0 * am * am * wall_m / pm;
        s.displaced_area_m2 = outer.displaced_area_m2;
        s
    }

    fn minus_solid(&self, o: &Self) -> Self {
        let mut s = *self;
        s.mass_per_length_kg_m -= o.mass_per_length_kg_m;
        s.displaced_area_m2 -= o.displaced_area_m2;
        for i in 0..3 {
            s.mass_moment_per_length_kg_m[i] -= o.mass_moment_per_length_kg_m[i];
            s.bending_stiffness_n_m2[i] -= o.bending_stiffness_n_m2[i];
            s.shear_stiffness_n[i] -= o.shear_stiffness_n[i];
        }
        s
    }

    /// Two bonded layers acting together (all per-length quantities add).
    pub fn plus(&self, o: &Self) -> Self {
        let mut s = *self;
        s.mass_per_length_kg_m += o.mass_per_length_kg_m;
        s.displaced_area_m2 += o.displaced_area_m2;
        for i in 0..3 {
            s.mass_moment_per_length_kg_m[i] += o.mass_moment_per_length_kg_m[i];
            s.bending_stiffness_n_m2[i] += o.bending_stiffness_n_m2[i];
            s.shear_stiffness_n[i] += o.shear_stiffness_n[i];
        }
        s
    }

    /// Rejects non-physical values (every stiffness and inertia strictly positive, finite).
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        positive(
            &format!("{prefix}.mass_per_length_kg_m"),
            self.mass_per_length_kg_m,
        )?;
        let d = self.displaced_area_m2;
        if !(d.is_finite() && d >= 0.0) {
            return Err(SimError::invalid(
                &format!("{prefix}.displaced_area_m2"),
                d,
                "finite and >= 0",
            ));
        }
        for i in 0..3 {
            positive(
                &format!("{prefix}.mass_moment_per_length_kg_m[{i}]"),
                self.mass_moment_per_length_kg_m[i],
            )?;
            positive(
                &format!("{prefix}.bending_stiffness_n_m2[{i}]"),
                self.bending_stiffness_n_m2[i],
            )?;
            positive(
                &format!("{prefix}.shear_stiffness_n[{i}]"),
                self.shear_stiffness_n[i],
            )?;
        }
        Ok(())
    }
}

/// `Ok` when `value` is finite and > 0, else `InvalidParameter` naming `name`.
pub(crate) fn positive(name: &str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::invalid(name, value, "finite and > 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foil_strip_reproduces_the_papers_flexural_stiffness() {
        // Paper: t = 0.52 mm, E = 1240 MPa, EI = 9.9e-4 N m² ⇒ w = 12 EI / (E t³).
        let foil = Material {
            youngs_modulus_pa: 1.24e9,
            poisson_ratio: 0.38,
            density_kg_m3: 1380.0,
        };
        let t = 0.52e-3;
        let w = 12.0 * 9.9e-4 / (1.24e9 * t * t * t);
        let s = SectionProperties::rectangle(&foil, t, w, 0.0);
        assert!((s.bending_stiffness_n_m2[1] - 9.9e-4).abs() < 1e-12);
        // Vertical bending is (w/t)² times stiffer: the section is strongly anisotropic.
        let ratio = s.bending_stiffness_n_m2[0] / s.bending_stiffness_n_m2[1];
        assert!((ratio - (w / t).powi(2)).abs() < 1e-6 * ratio);
        // Thin strip torsion tends to w t³ / 3.
        let j = s.bending_stiffness_n_m2[2] / foil.shear_modulus_pa();
        assert!((j / (w * t.powi(3) / 3.0) - 1.0).abs() < 0.01);
    }

    #[test]
    fn offset_layer_gains_the_parallel_axis_term() {
        let m = Material {
            youngs_modulus_pa: 1.0e6,
            poisson_ratio: 0.45,
            density_kg_m3: 1000.0,
        };
        let centred = SectionProperties::rectangle(&m, 0.002, 0.02, 0.0);
        let offset = SectionProperties::rectangle(&m, 0.002, 0.02, 0.01);
        let area = 0.002 * 0.02;
        let expected = centred.bending_stiffness_n_m2[1] + 1.0e6 * area * 1e-4;
        assert!((offset.bending_stiffness_n_m2[1] - expected).abs() < 1e-15);
        assert_eq!(
            offset.bending_stiffness_n_m2[0],
            centred.bending_stiffness_n_m2[0]
        );
    }

    #[test]
    fn hollow_box_keeps_displacement_but_loses_cavity_mass() {
        let m = Material {
            youngs_modulus_pa: 0.58e6,
            poisson_ratio: 0.45,
            density_kg_m3: 1080.0,
        };
        let b = SectionProperties::hollow_box(&m, 0.006, 0.02, 0.0015, 0.0033);
        assert!((b.displaced_area_m2 - 0.006 * 0.02).abs() < 1e-15);
        let wall_area = 0.006 * 0.02 - 0.003 * 0.017;
        assert!((b.mass_per_length_kg_m - 1080.0 * wall_area).abs() < 1e-12);
        assert!(b.validate("box").is_ok());
    }

    #[test]
    fn validation_names_the_bad_field() {
        let mut s = SectionProperties::rectangle(
            &Material {
                youngs_modulus_pa: 1e6,
                poisson_ratio: 0.3,
                density_kg_m3: 1000.0,
            },
            0.01,
            0.01,
            0.0,
        );
        s.shear_stiffness_n[2] = -1.0;
        match s.validate("fin") {
            Err(SimError::InvalidParameter { name, .. }) => {
                assert_eq!(name, "fin.shear_stiffness_n[2]")
            }
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }
}
