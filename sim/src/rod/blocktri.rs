//! Block-tridiagonal linear solve with 6x6 blocks (block Thomas algorithm), O(n) in the number
//! of elements. The rod's tangent couples each element's (rotation, distal node) unknowns only
//! with its neighbours, so its Jacobian is block tridiagonal. Each diagonal block is LU
//! factorised with partial pivoting (Golub & Van Loan, Matrix Computations, §4.5.1 for the block
//! algorithm, §3.4 for pivoting); the factorisation is kept so that chord-Newton iterations can
//! re-solve with new right-hand sides at the cost of two sweeps.

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub type Mat6 = [[f64; 6]; 6];
pub type Vec6 = [f64; 6];

pub const ZERO6: Mat6 = [[0.0; 6]; 6];

/// A block-tridiagonal matrix: row block k is `lower[k]` (column block k−1), `diag[k]`,
/// `upper[k]` (column block k+1). `lower[0]` and `upper[n−1]` are unused.
#[derive(Debug, Clone)]
pub struct BlockTridiagonal {
    pub diag: Vec<Mat6>,
    pub lower: Vec<Mat6>,
    pub upper: Vec<Mat6>,
    pivots: Vec<[usize; 6]>,
    factored: bool,
}

/// The factorisation met a (numerically) singular pivot in block `block`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularBlock {
    pub block: usize,
}

impl BlockTridiagonal {
    pub fn zeros(blocks: usize) -> Self {
        BlockTridiagonal {
            diag: vec![ZERO6; blocks],
            lower: vec![ZERO6; blocks],
            upper: vec![ZERO6; blocks],
            pivots: vec![[0; 6]; blocks],
            factored: false,
        }
    }

    pub fn blocks(&self) -> usize {
        self.diag.len()
    }

    pub fn clear(&mut self) {
        for k in 0..self.blocks() {
            self.diag[k] = ZERO6;
            self.lower[k] = ZERO6;
            self.upper[k] = ZERO6;
        }
        self.factored = false;
    }

    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// Block LU in place: diag[k] ← LU of the Schur complement D_k − L_k G_{k−1}, upper[k] ←
    /// G_k = (that)⁻¹ U_k. `lower` is kept for the forward sweep.
    pub fn factor(&mut self) -> Result<(), SingularBlock> {
        let n = self.blocks();
        for k in 0..n {
            if k > 0 {
                let (l, g) = (self.lower[k], self.upper[k - 1]);
                let d = &mut self.diag[k];
                for i in 0..6 {
                    for m in 0..6 {
                        let lim = l[i][m];
                        for j in 0..6 {
                            d[i][j] -= lim * g[m][j];
                        }
                    }
                }
            }
            let piv = lu_in_place(&mut self.diag[k]).ok_or(SingularBlock { block: k })?;
            self.pivots[k] = piv;
            if k + 1 < n {
                // G = D⁻¹ U with whole-row operations (all six right-hand sides at once).
                let lu = self.diag[k];
                let u = &mut self.upper[k];
                for c in 0..6 {
                    u.swap(c, piv[c]);
                }
                for c in 0..6 {
                    let row_c = u[c];
                    for r in c + 1..6 {
                        let f = lu[r][c];
                        for j in 0..6 {
                            u[r][j] -= f * row_c[j];
                        }
                    }
                }
                for c in (0..6).rev() {
                    let inv = 1.0 / lu[c][c];
                    for j in 0..6 {
                        u[c][j] *= inv;
                    }
                    let row_c = u[c];
                    for r in 0..c {
                        let f = lu[r][c];
                        for j in 0..6 {
                            u[r][j] -= f * row_c[j];
                        }
                    }
                }
            }
        }
        self.factored = true;
        Ok(())
    }

    /// Solves A x = rhs in place with the stored factorisation (call [`Self::factor`] first).
    pub fn solve(&self, rhs: &mut [Vec6]) {
        let n = self.blocks();
        debug_assert!(self.factored && rhs.len() == n);
        for k in 0..n {
            if k > 0 {
                let prev = rhs[k - 1];
                let l = &self.lower[k];
                for i in 0..6 {
                    let mut s = 0.0;
                    for m in 0..6 {
                        s += l[i][m] * prev[m];
                    }
                    rhs[k][i] -= s;
                }
            }
            lu_solve(&self.diag[k], &self.pivots[k], &mut rhs[k]);
        }
        for k in (0..n.saturating_sub(1)).rev() {
            let next = rhs[k + 1];
            let g = &self.upper[k];
            for i in 0..6 {
                let mut s = 0.0;
                for m in 0..6 {
                    s += g[i][m] * next[m];
                }
                rhs[k][i] -= s;
            }
        }
    }
}

/// LU with partial pivoting of a 6x6 matrix in place (unit lower L below the diagonal).
/// `None` when a pivot is zero or its magnitude falls below 1e-14 of the largest entry.
fn lu_in_place(a: &mut Mat6) -> Option<[usize; 6]> {
    let scale = a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let mut piv = [0usize; 6];
    for c in 0..6 {
        let mut p = c;
        for r in c + 1..6 {
            if a[r][c].abs() > a[p][c].abs() {
                p = r;
            }
        }
        if a[p][c].abs() <= 1e-14 * scale {
            return None;
        }
        piv[c] = p;
        if p != c {
            a.swap(p, c);
        }
        let inv = 1.0 / a[c][c];
        let row_c = a[c];
        for r in c + 1..6 {
            let f = a[r][c] * inv;
            a[r][c] = f;
            for j in c + 1..6 {
                a[r][j] -= f * row_c[j];
            }
        }
    }
    Some(piv)
}

fn lu_solve(lu: &Mat6, piv: &[usize; 6], b: &mut Vec6) {
    // Rows were swapped whole during the factorisation, so apply every interchange first.
    for c in 0..6 {
        b.swap(c, piv[c]);
    }
    for c in 0..6 {
        for r in c + 1..6 {
            b[r] -= lu[r][c] * b[c];
        }
    }
    for c in (0..6).rev() {
        b[c] /= lu[c][c];
        for r in 0..c {
            b[r] -= lu[r][c] * b[c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn block_thomas_matches_the_dense_product() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let n = 5;
        let mut a = BlockTridiagonal::zeros(n);
        for k in 0..n {
            for i in 0..6 {
                for j in 0..6 {
                    a.diag[k][i][j] = rng.random_range(-1.0..1.0) + if i == j { 8.0 } else { 0.0 };
                    a.lower[k][i][j] = rng.random_range(-1.0..1.0);
                    a.upper[k][i][j] = rng.random_range(-1.0..1.0);
                }
            }
        }
        // Put a zero on one diagonal entry so that pivoting is exercised.
        a.diag[2][0][0] = 0.0;
        let orig = a.clone();
        let x: Vec<Vec6> = (0..n)
            .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
            .collect();
        let mut b = vec![[0.0; 6]; n];
        for k in 0..n {
            for i in 0..6 {
                for j in 0..6 {
                    b[k][i] += orig.diag[k][i][j] * x[k][j];
                    if k > 0 {
                        b[k][i] += orig.lower[k][i][j] * x[k - 1][j];
                    }
                    if k + 1 < n {
                        b[k][i] += orig.upper[k][i][j] * x[k + 1][j];
                    }
                }
            }
        }
        a.factor().expect("non-singular");
        a.solve(&mut b);
        for k in 0..n {
            for i in 0..6 {
                assert!((b[k][i] - x[k][i]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn singular_block_is_reported() {
        let mut a = BlockTridiagonal::zeros(2);
        a.diag[0] = [[1.0; 6]; 6];
        assert_eq!(a.factor(), Err(SingularBlock { block: 0 }));
    }
}
