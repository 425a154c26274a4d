//! Small fixed-size linear algebra and SO(3) helpers for the rod (kinematics).
//!
//! Conventions: `Mat3` is row-major (`m[row][col]`); an orientation `Quat` maps material
//! (director) components to world components, so the directors d1, d2, d3 are the columns of
//! its rotation matrix. The exponential/logarithm and the right/left Jacobians of SO(3) follow
//! Solà, Deray & Atchuthan, "A micro Lie theory for state estimation in robotics" (2018),
//! eqs. (143)-(146): `Exp(ψ + δψ) ≈ Exp(ψ) Exp(J_r(ψ) δψ)`.

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use serde::{Deserialize, Serialize};

/// A 3-vector (world or material components, as the name of the variable says): the seam's one
/// definition.
pub use flowtank_seam::Vec3;
/// A 3x3 matrix, row-major.
pub type Mat3 = [[f64; 3]; 3];

pub const ZERO3: Vec3 = [0.0; 3];
pub const IDENTITY3: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}
/// Component-wise product (a diagonal matrix times a vector).
#[inline]
pub fn hadamard(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}
#[inline]
pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}
/// `mᵀ v`.
#[inline]
pub fn mat_t_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}
#[inline]
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}
#[inline]
pub fn transpose(a: &Mat3) -> Mat3 {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}
#[inline]
pub fn mat_add(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = *a;
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] += b[i][j];
        }
    }
    c
}
#[inline]
pub fn mat_scale(a: &Mat3, s: f64) -> Mat3 {
    let mut c = *a;
    for row in c.iter_mut() {
        for x in row.iter_mut() {
            *x *= s;
        }
    }
    c
}
/// `a · diag(d)` (scales the columns).
#[inline]
pub fn mat_diag(a: &Mat3, d: Vec3) -> Mat3 {
    let mut c = *a;
    for row in c.iter_mut() {
        for j in 0..3 {
            row[j] *= d[j];
        }
    }
    c
}
/// `diag(d)` as a matrix.
#[inline]
pub fn diag(d: Vec3) -> Mat3 {
    [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
}
/// The cross-product matrix: `skew(a) b = a × b`.
#[inline]
pub fn skew(a: Vec3) -> Mat3 {
    [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
}

/// Horner evaluation of Σ c_i x^i.
#[inline(always)]
fn horner<const N: usize>(x: f64, c: &[f64; N]) -> f64 {
    let mut acc = c[N - 1];
    for i in (0..N - 1).rev() {
        acc = acc * x + c[i];
    }
    acc
}

/// Coefficient of `[ψ]×²` in the inverse SO(3) Jacobians: `1/θ² − (1 + cos θ)/(2 θ sin θ)`.
/// Below θ = 0.5 (the relative rotations of neighbouring elements) its Taylor series
/// Σ a_n θ^{2n}, a_n = −(−1)^{n+1} B_{2n+2}/(2n+2)! (Bernoulli numbers), truncated after
/// θ^16 (remainder < 1e-18 relative): cheaper than sin/cos and free of the cancellation
/// (~1e-16/θ² relative) of the closed form.
#[inline]
fn jacobian_inverse_coefficient(theta: f64) -> f64 {
    if theta < 0.5 {
        const A: [f64; 9] = [
            1.0 / 12.0,
            1.0 / 720.0,
            1.0 / 30240.0,
            1.0 / 1209600.0,
            1.0 / 47900160.0,
            691.0 / 1307674368000.0,
            1.0 / 74724249600.0,
            3617.0 / 10670622842880000.0,
            43867.0 / 5109094217170944000.0,
        ];
        horner(theta * theta, &A)
    } else {
        1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    }
}

/// Inverse right Jacobian of SO(3): `Log(Exp(ψ) Exp(δ)) ≈ ψ + J_r⁻¹(ψ) δ`.
pub fn right_jacobian_inverse(psi: Vec3) -> Mat3 {
    inverse_jacobians(psi).1
}

/// Inverse left Jacobian of SO(3): `Log(Exp(δ) Exp(ψ)) ≈ ψ + J_l⁻¹(ψ) δ`; `J_l⁻¹(ψ) = J_r⁻¹(−ψ)`.
pub fn left_jacobian_inverse(psi: Vec3) -> Mat3 {
    inverse_jacobians(psi).0
}

/// Both inverse Jacobians (J_l⁻¹(ψ), J_r⁻¹(ψ)) = (I − ½[ψ]× + c[ψ]×², I + ½[ψ]× + c[ψ]×²),
/// sharing [ψ]×² and c.
#[inline]
pub fn inverse_jacobians(psi: Vec3) -> (Mat3, Mat3) {
    let c = jacobian_inverse_coefficient(norm(psi));
    let s = skew(psi);
    let s2 = mat_mul(&s, &s);
    let mut sym = IDENTITY3;
    for i in 0..3 {
        for j in 0..3 {
            sym[i][j] += c * s2[i][j];
        }
    }
    let mut jl = sym;
    let mut jr = sym;
    for i in 0..3 {
        for j in 0..3 {
            jl[i][j] -= 0.5 * s[i][j];
            jr[i][j] += 0.5 * s[i][j];
        }
    }
    (jl, jr)
}

/// (cos(θ/2), sin(θ/2)/θ) from θ² (the scalar part and the vector factor of Exp(φ), θ = |φ|).
/// Below θ = 0.5 (every step rotation) by their Taylor series in θ² up to θ^12 (remainder
/// < 1e-19), otherwise with sin/cos.
#[inline]
pub fn half_angle_terms(theta2: f64) -> (f64, f64) {
    if theta2 < 0.25 {
        // cos h = Σ (−1)^n h^{2n}/(2n)!, sin h/θ = ½ Σ (−1)^n h^{2n}/(2n+1)!, h² = θ²/4.
        const C: [f64; 7] = [
            1.0,
            -1.0 / (4.0 * 2.0),
            1.0 / (16.0 * 24.0),
            -1.0 / (64.0 * 720.0),
            1.0 / (256.0 * 40320.0),
            -1.0 / (1024.0 * 3628800.0),
            1.0 / (4096.0 * 479001600.0),
        ];
        const K: [f64; 7] = [
            0.5,
            -0.5 / (4.0 * 6.0),
            0.5 / (16.0 * 120.0),
            -0.5 / (64.0 * 5040.0),
            0.5 / (256.0 * 362880.0),
            -0.5 / (1024.0 * 39916800.0),
            0.5 / (4096.0 * 6227020800.0),
        ];
        (horner(theta2, &C), horner(theta2, &K))
    } else {
        let theta = theta2.sqrt();
        let (s, c) = (0.5 * theta).sin_cos();
        (c, s / theta)
    }
}

/// A unit quaternion (w, x, y, z) mapping material components to world components.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quat {
    pub w: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Quat {
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// `Exp(φ)`: rotation by |φ| about φ/|φ| (Rodrigues), exact for any angle.
    #[inline]
    pub fn from_rotation_vector(phi: Vec3) -> Quat {
        let (w, k) = half_angle_terms(dot(phi, phi));
        Quat {
            w,
            x: k * phi[0],
            y: k * phi[1],
            z: k * phi[2],
        }
    }

    /// `Log(q)`: the rotation vector in (−π, π], shortest rotation (q and −q are the same).
    #[inline]
    pub fn to_rotation_vector(self) -> Vec3 {
        let (w, v) = if self.w < 0.0 {
            (-self.w, [-self.x, -self.y, -self.z])
        } else {
            (self.w, [self.x, self.y, self.z])
        };
        let s2 = dot(v, v);
        // θ = 2 atan2(|v|, w), so θ/|v| = 2 atan(x)/(x w) with x = |v|/w. For x ≤ 0.25
        // (θ ≤ 0.49 rad: relative rotations of neighbouring elements) by the series
        // atan(x)/x = Σ (−1)^n x^{2n}/(2n+1) up to x^26 (remainder < 1e-17), else atan2.
        let k = if s2 < 0.0625 * w * w {
            const A: [f64; 14] = [
                1.0,
                -1.0 / 3.0,
                1.0 / 5.0,
                -1.0 / 7.0,
                1.0 / 9.0,
                -1.0 / 11.0,
                1.0 / 13.0,
                -1.0 / 15.0,
                1.0 / 17.0,
                -1.0 / 19.0,
                1.0 / 21.0,
                -1.0 / 23.0,
                1.0 / 25.0,
                -1.0 / 27.0,
            ];
            let inv_w = 1.0 / w;
            2.0 * inv_w * horner(s2 * inv_w * inv_w, &A)
        } else {
            let s = s2.sqrt();
            2.0 * s.atan2(w) / s
        };
        scale(v, k)
    }

    /// Hamilton product `self ⊗ other` (apply `other` first, in the material frame of `self`).
    #[inline]
    pub fn compose(self, o: Quat) -> Quat {
        Quat {
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        }
    }

    pub fn conjugate(self) -> Quat {
        Quat {
            w: self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    pub fn norm(self) -> f64 {
        (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt()
    }

    /// Re-projects onto the unit sphere (round-off control after many updates).
    pub fn normalized(self) -> Quat {
        let n = self.norm();
        Quat {
            w: self.w / n,
            x: self.x / n,
            y: self.y / n,
            z: self.z / n,
        }
    }

    /// Rotation matrix; its columns are the directors d1, d2, d3 in world components.
    #[inline]
    pub fn to_matrix(self) -> Mat3 {
        let Quat { w, x, y, z } = self;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// The orientation whose directors (d1, d2, d3) are the given orthonormal, right-handed
    /// world vectors (Shepperd's method).
    pub fn from_directors(d1: Vec3, d2: Vec3, d3: Vec3) -> Quat {
        let m = [
            [d1[0], d2[0], d3[0]],
            [d1[1], d2[1], d3[1]],
            [d1[2], d2[2], d3[2]],
        ];
        let tr = m[0][0] + m[1][1] + m[2][2];
        let q = if tr > 0.0 {
            let s = 2.0 * (1.0 + tr).sqrt();
            Quat {
                w: 0.25 * s,
                x: (m[2][1] - m[1][2]) / s,
                y: (m[0][2] - m[2][0]) / s,
                z: (m[1][0] - m[0][1]) / s,
            }
        } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
            let s = 2.0 * (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt();
            Quat {
                w: (m[2][1] - m[1][2]) / s,
                x: 0.25 * s,
                y: (m[0][1] + m[1][0]) / s,
                z: (m[0][2] + m[2][0]) / s,
            }
        } else if m[1][1] > m[2][2] {
            let s = 2.0 * (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt();
            Quat {
                w: (m[0][2] - m[2][0]) / s,
                x: (m[0][1] + m[1][0]) / s,
                y: 0.25 * s,
                z: (m[1][2] + m[2][1]) / s,
            }
        } else {
            let s = 2.0 * (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt();
            Quat {
                w: (m[1][0] - m[0][1]) / s,
                x: (m[0][2] + m[2][0]) / s,
                y: (m[1][2] + m[2][1]) / s,
                z: 0.25 * s,
            }
        };
        q.normalized()
    }

    /// World components of a material vector.
    pub fn rotate(self, v: Vec3) -> Vec3 {
        mat_vec(&self.to_matrix(), v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() <= tol)
    }

    #[test]
    fn exp_log_round_trip_for_small_and_large_angles() {
        for phi in [
            [1e-9, -2e-9, 3e-9],
            [0.1, -0.2, 0.3],
            [2.0, 1.0, -0.5],
            [0.0, 3.1, 0.0],
        ] {
            let back = Quat::from_rotation_vector(phi).to_rotation_vector();
            assert!(close(phi, back, 1e-12), "{phi:?} -> {back:?}");
        }
    }

    #[test]
    fn rotation_matrix_is_orthonormal_and_rotates_about_the_axis() {
        let q = Quat::from_rotation_vector([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let m = q.to_matrix();
        assert!(close(mat_vec(&m, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], 1e-15));
        let mtm = mat_mul(&transpose(&m), &m);
        for i in 0..3 {
            assert!(close(mtm[i], IDENTITY3[i], 1e-15));
        }
    }

    #[test]
    fn quaternion_product_composes_rotations() {
        let a = Quat::from_rotation_vector([0.3, -0.1, 0.7]);
        let b = Quat::from_rotation_vector([-0.5, 0.4, 0.2]);
        let ab = a.compose(b).to_matrix();
        let prod = mat_mul(&a.to_matrix(), &b.to_matrix());
        for i in 0..3 {
            assert!(close(ab[i], prod[i], 1e-14));
        }
    }

    #[test]
    fn from_directors_inverts_to_matrix() {
        for phi in [
            [0.3, -0.1, 0.7],
            [3.0, 0.1, 0.0],
            [0.0, -3.1, 0.2],
            [0.0, 0.1, 3.1],
        ] {
            let q = Quat::from_rotation_vector(phi);
            let m = q.to_matrix();
            let col = |j: usize| [m[0][j], m[1][j], m[2][j]];
            let back = Quat::from_directors(col(0), col(1), col(2)).to_matrix();
            for i in 0..3 {
                assert!(close(back[i], m[i], 1e-13));
            }
        }
    }

    #[test]
    fn inverse_jacobians_match_finite_differences_of_the_logarithm() {
        let psi = [0.4, -0.9, 0.3];
        let q = Quat::from_rotation_vector(psi);
        let jr = right_jacobian_inverse(psi);
        let jl = left_jacobian_inverse(psi);
        let h = 1e-6;
        for j in 0..3 {
            let mut e = ZERO3;
            e[j] = h;
            let right = q
                .compose(Quat::from_rotation_vector(e))
                .to_rotation_vector();
            let left = Quat::from_rotation_vector(e)
                .compose(q)
                .to_rotation_vector();
            for i in 0..3 {
                assert!(((right[i] - psi[i]) / h - jr[i][j]).abs() < 1e-5);
                assert!(((left[i] - psi[i]) / h - jl[i][j]).abs() < 1e-5);
            }
        }
    }
}
