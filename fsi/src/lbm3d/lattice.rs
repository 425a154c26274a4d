//! The D3Q19 velocity set: directions, weights, opposites, mirrors, equilibrium.
//!
//! The velocity set and weights are those of Krüger et al. 2017, "The Lattice Boltzmann
//! Method", ch. 3 (velocity sets); the ordering is this module's own: 0 rest; then nine opposite pairs `(2k - 1, 2k)`, `k = 1..=9`: the axis
//! directions `+-x`, `+-y`, `+-z` (1..=6, weight 1/18) and the face diagonals `+-(1, 1, 0)`,
//! `+-(1, -1, 0)`, `+-(1, 0, 1)`, `+-(1, 0, -1)`, `+-(0, 1, 1)`, `+-(0, 1, -1)` (7..=18, weight
//! 1/36). The odd index of each pair is its representative ([`PAIRS`]): the collision operators
//! treat the populations by opposite pairs, one symmetric and one antisymmetric part each.
//! `x` is the fastest storage index, then `y`, then `z`.

/// Number of discrete velocities.
pub const Q: usize = 19;

/// The lattice velocities `c_i = (c_x, c_y, c_z)`.
pub const C: [[i32; 3]; Q] = [
    [0, 0, 0],
    [1, 0, 0],
    [-1, 0, 0],
    [0, 1, 0],
    [0, -1, 0],
    [0, 0, 1],
    [0, 0, -1],
    [1, 1, 0],
    [-1, -1, 0],
    [1, -1, 0],
    [-1, 1, 0],
    [1, 0, 1],
    [-1, 0, -1],
    [1, 0, -1],
    [-1, 0, 1],
    [0, 1, 1],
    [0, -1, -1],
    [0, 1, -1],
    [0, -1, 1],
];

/// Rest weight.
pub const W0: f64 = 1.0 / 3.0;
/// Weight of the six axis directions.
pub const W_AXIS: f64 = 1.0 / 18.0;
/// Weight of the twelve face diagonals.
pub const W_DIAGONAL: f64 = 1.0 / 36.0;

/// Quadrature weights (sum to one).
pub const W: [f64; Q] = [
    W0, W_AXIS, W_AXIS, W_AXIS, W_AXIS, W_AXIS, W_AXIS, W_DIAGONAL, W_DIAGONAL, W_DIAGONAL,
    W_DIAGONAL, W_DIAGONAL, W_DIAGONAL, W_DIAGONAL, W_DIAGONAL, W_DIAGONAL, W_DIAGONAL, W_DIAGONAL,
    W_DIAGONAL,
];

/// Index of the opposite direction: `c[OPP[i]] = -c[i]`.
pub const OPP: [usize; Q] = [
    0, 2, 1, 4, 3, 6, 5, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15, 18, 17,
];

/// The nine opposite pairs `(i, OPP[i])`, representative first.
pub const PAIRS: [(usize, usize); 9] = [
    (1, 2),
    (3, 4),
    (5, 6),
    (7, 8),
    (9, 10),
    (11, 12),
    (13, 14),
    (15, 16),
    (17, 18),
];

/// Squared lattice speed of sound, `c_s^2 = 1/3`.
pub const CS2: f64 = 1.0 / 3.0;

/// The direction whose velocity is `c_i` with component `axis` reversed (the specular
/// reflection at a wall normal to `axis`), for each axis: `MIRROR[axis][i]`.
pub const MIRROR: [[usize; Q]; 3] = [mirror_table(0), mirror_table(1), mirror_table(2)];

/// The index of velocity `c`, or `Q` if `c` is not a lattice velocity (compile-time helper).
const fn index_of(c: [i32; 3]) -> usize {
    let mut i = 0;
    while i < Q {
        if C[i][0] == c[0] && C[i][1] == c[1] && C[i][2] == c[2] {
            return i;
        }
        i += 1;
    }
    Q
}

const fn mirror_table(axis: usize) -> [usize; Q] {
    let mut out = [0; Q];
    let mut i = 0;
    while i < Q {
        let mut c = C[i];
        c[axis] = -c[axis];
        // D3Q19 is closed under reflections: `index_of` never returns Q here (checked by the
        // tests; an out-of-range index would also fail every lookup at run time)
        out[i] = index_of(c);
        i += 1;
    }
    out
}

/// `c_i . v` for a vector `v` in f64.
#[must_use]
#[inline]
pub fn dot(i: usize, v: [f64; 3]) -> f64 {
    f64::from(C[i][0]) * v[0] + f64::from(C[i][1]) * v[1] + f64::from(C[i][2]) * v[2]
}

/// Second-order equilibrium `f_i^eq(rho, u) = w_i rho [1 + 3 c.u + 9/2 (c.u)^2 - 3/2 u^2]`
/// (Krüger et al. 2017, ch. 3) in f64: initialisation and references.
#[must_use]
pub fn equilibrium(rho: f64, u: [f64; 3]) -> [f64; Q] {
    let usq = 1.5 * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    core::array::from_fn(|i| {
        let cu = 3.0 * dot(i, u);
        W[i] * rho * (1.0 + cu + 0.5 * cu * cu - usq)
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::needless_range_loop)] // tensor components read clearer by index
    use super::*;

    fn c(i: usize, a: usize) -> f64 {
        f64::from(C[i][a])
    }

    fn delta(a: usize, b: usize) -> f64 {
        if a == b { 1.0 } else { 0.0 }
    }

    #[test]
    fn weights_sum_to_one() {
        let s: f64 = W.iter().sum();
        assert!((s - 1.0).abs() < 1e-15, "{s}");
    }

    #[test]
    fn odd_moments_of_the_weights_vanish() {
        for a in 0..3 {
            let m1: f64 = (0..Q).map(|i| W[i] * c(i, a)).sum();
            assert!(m1.abs() < 1e-15);
            for b in 0..3 {
                for g in 0..3 {
                    let m3: f64 = (0..Q).map(|i| W[i] * c(i, a) * c(i, b) * c(i, g)).sum();
                    assert!(m3.abs() < 1e-15);
                }
            }
        }
    }

    #[test]
    fn second_order_isotropy() {
        // sum_i w_i c_ia c_ib = c_s^2 delta_ab
        for a in 0..3 {
            for b in 0..3 {
                let m: f64 = (0..Q).map(|i| W[i] * c(i, a) * c(i, b)).sum();
                assert!((m - CS2 * delta(a, b)).abs() < 1e-15, "({a}, {b}): {m}");
            }
        }
    }

    #[test]
    fn fourth_order_isotropy() {
        // sum_i w_i c_ia c_ib c_ig c_id = c_s^4 (d_ab d_gd + d_ag d_bd + d_ad d_bg): what the
        // Navier-Stokes viscous stress needs (Krüger et al. 2017, ch. 3: the isotropy conditions)
        for a in 0..3 {
            for b in 0..3 {
                for g in 0..3 {
                    for d in 0..3 {
                        let m: f64 = (0..Q)
                            .map(|i| W[i] * c(i, a) * c(i, b) * c(i, g) * c(i, d))
                            .sum();
                        let expected = CS2
                            * CS2
                            * (delta(a, b) * delta(g, d)
                                + delta(a, g) * delta(b, d)
                                + delta(a, d) * delta(b, g));
                        assert!((m - expected).abs() < 1e-15, "({a}{b}{g}{d}): {m}");
                    }
                }
            }
        }
    }

    #[test]
    fn opposites_and_pairs_are_consistent() {
        for i in 0..Q {
            assert_eq!(OPP[OPP[i]], i);
            for a in 0..3 {
                assert_eq!(C[OPP[i]][a], -C[i][a]);
            }
        }
        let mut seen = [false; Q];
        seen[0] = true;
        for (i, o) in PAIRS {
            assert_eq!(OPP[i], o);
            assert!(!seen[i] && !seen[o]);
            seen[i] = true;
            seen[o] = true;
        }
        assert!(
            seen.iter().all(|s| *s),
            "the pairs cover every moving direction"
        );
    }

    #[test]
    fn mirrors_reverse_one_component() {
        for (axis, table) in MIRROR.iter().enumerate() {
            for i in 0..Q {
                let m = table[i];
                assert!(m < Q);
                for a in 0..3 {
                    let expected = if a == axis { -C[i][a] } else { C[i][a] };
                    assert_eq!(C[m][a], expected);
                }
                assert_eq!(W[m], W[i]);
            }
        }
    }

    #[test]
    fn equilibrium_has_the_prescribed_moments() {
        let (rho, u) = (1.03, [0.02, -0.05, 0.03]);
        let f = equilibrium(rho, u);
        let m0: f64 = f.iter().sum();
        assert!((m0 - rho).abs() < 1e-15);
        for a in 0..3 {
            let j: f64 = (0..Q).map(|i| f[i] * c(i, a)).sum();
            assert!((j - rho * u[a]).abs() < 1e-15);
            for b in 0..3 {
                // Pi_eq = rho (u u + c_s^2 I)
                let p: f64 = (0..Q).map(|i| f[i] * c(i, a) * c(i, b)).sum();
                let expected = rho * (u[a] * u[b] + CS2 * delta(a, b));
                assert!((p - expected).abs() < 1e-15, "({a}, {b})");
            }
        }
    }
}
