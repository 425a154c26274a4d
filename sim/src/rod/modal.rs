//! Linearised free vibration: the lowest modes of K φ = ω² M φ about the current (static)
//! configuration, with the rod's own tangent K and its lumped mass M (node masses, element
//! rotary inertias).
//!
//! The thin foil's rotary inertia about its soft axis is tiny, so the spectrum spans ~12
//! decades (shear-rotation modes near 1e7 rad/s, bending modes near 1e1): a dense symmetric
//! eigensolver then loses the lowest eigenvalues to round-off (absolute error ~ε‖M^{-1/2}KM^{-1/2}‖).
//! Subspace iteration (Bathe & Wilson 1972; Bathe, Finite Element Procedures §11.6) works with
//! K⁻¹M instead, whose largest eigenvalues are the wanted ones: each iteration solves with the
//! block-tridiagonal factorisation of K and does a Rayleigh-Ritz projection with faer's
//! self-adjoint eigensolver on the small projected matrix.

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use faer::{Mat, Side};

use super::blocktri::{BlockTridiagonal, Vec6};
use super::forces::EvalOptions;
use super::math::Vec3;
use super::model::Rod;
use crate::SimError;

/// One natural mode of the clamped rod.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    pub angular_frequency_rad_s: f64,
    pub frequency_hz: f64,
    /// Share of the mode's kinetic-energy norm in node translations along world x, y, z.
    pub translational_share: Vec3,
    /// Share in element rotations (material axes d1, d2, d3).
    pub rotational_share: Vec3,
}

fn matvec(k: &BlockTridiagonal, x: &[Vec6], out: &mut [Vec6]) {
    let n = k.blocks();
    for b in 0..n {
        let mut acc = [0.0; 6];
        for i in 0..6 {
            let mut s = 0.0;
            for j in 0..6 {
                s += k.diag[b][i][j] * x[b][j];
                if b > 0 {
                    s += k.lower[b][i][j] * x[b - 1][j];
                }
                if b + 1 < n {
                    s += k.upper[b][i][j] * x[b + 1][j];
                }
            }
            acc[i] = s;
        }
        out[b] = acc;
    }
}

impl Rod {
    /// The `count` lowest natural modes of the linearisation about the current state (gravity
    /// and loads enter through the geometric stiffness), sorted by frequency.
    pub fn linear_modes(&mut self, count: usize) -> Result<Vec<Mode>, SimError> {
        let n = self.element_count();
        let dim = 6 * n;
        if count == 0 || count > dim {
            return Err(SimError::invalid(
                "mode count",
                count as f64,
                "between 1 and 6 x elements",
            ));
        }
        self.ws.positions.clone_from(&self.state.positions_m);
        self.ws.orientations.clone_from(&self.state.orientations);
        self.evaluate(EvalOptions::statics(1.0, true));
        // Symmetric part of K (exactly symmetric at an unloaded configuration).
        let mut k_sym = self.ws.jacobian.clone();
        for b in 0..n {
            let d = k_sym.diag[b];
            for i in 0..6 {
                for j in 0..6 {
                    k_sym.diag[b][i][j] = 0.5 * (d[i][j] + d[j][i]);
                }
            }
            if b + 1 < n {
                let (u, l) = (self.ws.jacobian.upper[b], self.ws.jacobian.lower[b + 1]);
                for i in 0..6 {
                    for j in 0..6 {
                        k_sym.upper[b][i][j] = 0.5 * (u[i][j] + l[j][i]);
                        k_sym.lower[b + 1][j][i] = k_sym.upper[b][i][j];
                    }
                }
            }
        }
        let mut factor = k_sym.clone();
        factor.factor().map_err(|s| SimError::Diverged {
            time_s: self.time_s,
            cause: format!("singular stiffness block {} in the modal analysis", s.block),
        })?;
        let mass: Vec<Vec6> = (0..n)
            .map(|k| {
                let j = self.elements[k].rotary_inertia_kg_m2;
                let m = self.node_mass_kg[k + 1];
                [j[0], j[1], j[2], m, m, m]
            })
            .collect();
        let p = (2 * count + 8).min(dim);
        // Deterministic start vectors with content in every degree of freedom.
        let mut x: Vec<Vec<Vec6>> = (0..p)
            .map(|c| {
                (0..n)
                    .map(|b| {
                        std::array::from_fn(|i| {
                            ((1 + c) as f64 * (6 * b + i + 1) as f64 * 0.618_033_988_75).sin()
                        })
                    })
                    .collect()
            })
            .collect();
        let m_dot = |a: &[Vec6], b: &[Vec6]| -> f64 {
            let mut s = 0.0;
            for blk in 0..n {
                for i in 0..6 {
                    s += a[blk][i] * mass[blk][i] * b[blk][i];
                }
            }
            s
        };
        let mut previous = vec![f64::INFINITY; count];
        let mut eigenvalues = vec![0.0; p];
        let mut kx = vec![[0.0; 6]; n];
        for _ in 0..200 {
            // Y = K⁻¹ M X.
            for col in x.iter_mut() {
                for blk in 0..n {
                    for i in 0..6 {
                        col[blk][i] *= mass[blk][i];
                    }
                }
                factor.solve(col);
            }
            // M-orthonormalise (modified Gram-Schmidt, twice for stability).
            for _ in 0..2 {
                for c in 0..p {
                    for prev in 0..c {
                        let proj = m_dot(&x[c], &x[prev]);
                        let (head, tail) = x.split_at_mut(c);
                        for blk in 0..n {
                            for i in 0..6 {
                                tail[0][blk][i] -= proj * head[prev][blk][i];
                            }
                        }
                    }
                    let norm = m_dot(&x[c], &x[c]).sqrt();
                    if !(norm.is_finite() && norm > 0.0) {
                        return Err(SimError::Diverged {
                            time_s: self.time_s,
                            cause: "subspace iteration lost rank".into(),
                        });
                    }
                    for v in x[c].iter_mut().flatten() {
                        *v /= norm;
                    }
                }
            }
            // Rayleigh-Ritz: A = Xᵀ K X (X is M-orthonormal).
            let mut a = Mat::<f64>::zeros(p, p);
            for c in 0..p {
                matvec(&k_sym, &x[c], &mut kx);
                for r in 0..p {
                    let mut s = 0.0;
                    for blk in 0..n {
                        for i in 0..6 {
                            s += x[r][blk][i] * kx[blk][i];
                        }
                    }
                    a[(r, c)] = s;
                }
            }
            let a = Mat::<f64>::from_fn(p, p, |r, c| 0.5 * (a[(r, c)] + a[(c, r)]));
            let eig = a
                .self_adjoint_eigen(Side::Lower)
                .map_err(|e| SimError::Diverged {
                    time_s: self.time_s,
                    cause: format!("eigensolver failed: {e:?}"),
                })?;
            let z = eig.U();
            for (i, ev) in eigenvalues.iter_mut().enumerate() {
                *ev = eig.S()[i];
            }
            let rotated: Vec<Vec<Vec6>> = (0..p)
                .map(|c| {
                    (0..n)
                        .map(|blk| {
                            std::array::from_fn(|i| {
                                (0..p).map(|r| x[r][blk][i] * z[(r, c)]).sum::<f64>()
                            })
                        })
                        .collect()
                })
                .collect();
            x = rotated;
            let converged = (0..count)
                .all(|i| (eigenvalues[i] - previous[i]).abs() <= 1e-12 * eigenvalues[i].abs());
            previous.copy_from_slice(&eigenvalues[..count]);
            if converged {
                break;
            }
        }
        Ok((0..count)
            .map(|c| {
                let omega = eigenvalues[c].max(0.0).sqrt();
                let mut trans = [0.0; 3];
                let mut rot = [0.0; 3];
                for blk in 0..n {
                    for ax in 0..3 {
                        rot[ax] += mass[blk][ax] * x[c][blk][ax].powi(2);
                        trans[ax] += mass[blk][3 + ax] * x[c][blk][3 + ax].powi(2);
                    }
                }
                Mode {
                    angular_frequency_rad_s: omega,
                    frequency_hz: omega / (2.0 * std::f64::consts::PI),
                    translational_share: trans,
                    rotational_share: rot,
                }
            })
            .collect())
    }
}
