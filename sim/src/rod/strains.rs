//! Strains of the discrete Cosserat rod (Gazzola et al. 2018 §2.2, Simo 1985): shear/stretch
//! per element and bend/twist (curvature) per Voronoi region, both in material components.
//!
//! * Element k: σ_k = Q_kᵀ (x_{k+1} − x_k)/l̂_k − d3, zero for an unstretched, unsheared
//!   element whose tangent is its director d3.
//! * Voronoi j between elements j−1 and j: κ_j = Log(Q_{j−1}ᵀ Q_j)/D̂_j (the rotation vector of
//!   the relative rotation per rest length). Voronoi 0 sits between the clamp frame and
//!   element 0 with D̂_0 = l̂_0/2, which places the clamp exactly at s = 0 (no half-element
//!   offset, unlike clamping element 0's director: see docs/rod.md §1).

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::math::{Mat3, Quat, Vec3, mat_t_vec, scale, sub};

/// Shear/stretch strain σ = Qᵀ t − e3 with t = (x1 − x0)/l̂ (material).
#[inline]
pub fn shear_strain(rotation: &Mat3, x0: Vec3, x1: Vec3, rest_length_m: f64) -> Vec3 {
    let t = mat_t_vec(rotation, scale(sub(x1, x0), 1.0 / rest_length_m));
    [t[0], t[1], t[2] - 1.0]
}

/// Rotation vector ψ = Log(Q_aᵀ Q_b) (material components, same in frame a and b).
#[inline]
pub fn relative_rotation(a: Quat, b: Quat) -> Vec3 {
    a.conjugate().compose(b).to_rotation_vector()
}

/// Curvature/twist κ = ψ / D̂ [1/m].
#[inline]
pub fn curvature(a: Quat, b: Quat, voronoi_length_m: f64) -> Vec3 {
    scale(relative_rotation(a, b), 1.0 / voronoi_length_m)
}

#[cfg(test)]
mod tests {
    use super::super::math::{Quat, mat_vec, norm};
    use super::*;

    #[test]
    fn straight_unstretched_rod_has_zero_strain() {
        let q = Quat::from_directors([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let s = shear_strain(&q.to_matrix(), [0.1, 0.2, 0.3], [0.15, 0.2, 0.3], 0.05);
        assert!(norm(s) < 1e-15);
        assert!(norm(curvature(q, q, 0.05)) < 1e-15);
    }

    #[test]
    fn strains_are_invariant_under_a_rigid_rotation() {
        let qa = Quat::from_rotation_vector([0.1, 0.2, -0.3]);
        let qb = Quat::from_rotation_vector([0.15, 0.1, -0.2]);
        let (x0, x1) = ([0.0, 0.0, 0.0], [0.01, 0.02, 0.05]);
        let g = Quat::from_rotation_vector([1.0, -2.0, 0.5]);
        let gm = g.to_matrix();
        let s = shear_strain(&qa.to_matrix(), x0, x1, 0.05);
        let s_rot = shear_strain(
            &g.compose(qa).to_matrix(),
            mat_vec(&gm, x0),
            mat_vec(&gm, x1),
            0.05,
        );
        let k = curvature(qa, qb, 0.05);
        let k_rot = curvature(g.compose(qa), g.compose(qb), 0.05);
        for i in 0..3 {
            assert!((s[i] - s_rot[i]).abs() < 1e-14);
            assert!((k[i] - k_rot[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn uniform_bend_gives_the_circle_curvature() {
        // Two frames rotated by 0.1 rad about d2 over D̂ = 0.05 m: κ2 = 2 1/m.
        let a = Quat::IDENTITY;
        let b = Quat::from_rotation_vector([0.0, 0.1, 0.0]);
        let k = curvature(a, b, 0.05);
        assert!((k[1] - 2.0).abs() < 1e-12 && k[0].abs() < 1e-15 && k[2].abs() < 1e-15);
    }

    #[test]
    fn stretch_is_measured_along_d3() {
        let q = Quat::IDENTITY;
        let s = shear_strain(&q.to_matrix(), [0.0; 3], [0.0, 0.0, 0.0505], 0.05);
        assert!((s[2] - 0.01).abs() < 1e-12);
    }
}
