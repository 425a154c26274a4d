//! Block-tridiagonal linear solve with 6x6 blocks (block Thomas algorithm), O(n) in the number
//! of elements. The rod's tangent couples each element's (rotation, distal node) unknowns only
//! with its neighbours, so its Jacobian is block tridiagonal (Golub & Van Loan, Matrix
//! Computations, §4.5.1). Each Schur-complement diagonal block is inverted by Gauss–Jordan
//! elimination with partial pivoting on the augmented rows [D | U | I], which yields D⁻¹ and
//! G = D⁻¹U in one pass of whole-row operations on fixed-size arrays (vectorised, no
//! triangular loops). The factorisation is kept, so that chord-Newton iterations re-solve with
//! new right-hand sides by two sweeps of dense 6x6 matrix-vector products (no divisions and no
//! triangular-substitution latency chains).

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub type Mat6 = [[f64; 6]; 6];
pub type Vec6 = [f64; 6];

pub const ZERO6: Mat6 = [[0.0; 6]; 6];

/// A block-tridiagonal matrix: row block k is `lower[k]` (column block k−1), `diag[k]`,
/// `upper[k]` (column block k+1). `lower[0]` and `upper[n−1]` are unused.
///
/// After [`Self::factor`], `diag[k]` holds the inverse of the k-th Schur complement
/// D̃_k = D_k − L_k G_{k−1} and `upper[k]` holds G_k = D̃_k⁻¹ U_k; `lower` is unchanged.
#[derive(Debug, Clone)]
pub struct BlockTridiagonal {
    pub diag: Vec<Mat6>,
    pub lower: Vec<Mat6>,
    pub upper: Vec<Mat6>,
    factored: bool,
}

/// The factorisation met a (numerically) singular pivot in block `block`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularBlock {
    pub block: usize,
}

/// One augmented row [D | U | I] of the Gauss–Jordan elimination.
type AugRow = [f64; 18];

#[inline(always)]
fn sub_scaled<const W: usize>(dst: &mut [f64; W], f: f64, src: &[f64; W]) {
    for j in 0..W {
        dst[j] -= f * src[j];
    }
}

/// `y = a x`.
#[inline(always)]
fn mat_vec6(a: &Mat6, x: &Vec6) -> Vec6 {
    let mut y = [0.0; 6];
    for i in 0..6 {
        let r = &a[i];
        // Two partial sums shorten the dependency chain.
        y[i] =
            (r[0] * x[0] + r[1] * x[1] + r[2] * x[2]) + (r[3] * x[3] + r[4] * x[4] + r[5] * x[5]);
    }
    y
}

impl BlockTridiagonal {
    pub fn zeros(blocks: usize) -> Self {
        BlockTridiagonal {
            diag: vec![ZERO6; blocks],
            lower: vec![ZERO6; blocks],
            upper: vec![ZERO6; blocks],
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

    /// Block LU in place: diag[k] ← (D_k − L_k G_{k−1})⁻¹, upper[k] ← G_k = (that) U_k.
    /// `lower` is kept for the forward sweep.
    pub fn factor(&mut self) -> Result<(), SingularBlock> {
        let n = self.blocks();
        for k in 0..n {
            if k > 0 {
                let g = &self.upper[k - 1];
                let l = &self.lower[k];
                let d = &mut self.diag[k];
                for i in 0..6 {
                    let mut row = d[i];
                    for m in 0..6 {
                        sub_scaled(&mut row, l[i][m], &g[m]);
                    }
                    d[i] = row;
                }
            }
            let mut aug: [AugRow; 6] = [[0.0; 18]; 6];
            let has_upper = k + 1 < n;
            for i in 0..6 {
                aug[i][..6].copy_from_slice(&self.diag[k][i]);
                if has_upper {
                    aug[i][6..12].copy_from_slice(&self.upper[k][i]);
                }
                aug[i][12 + i] = 1.0;
            }
            gauss_jordan(&mut aug).ok_or(SingularBlock { block: k })?;
            for i in 0..6 {
                self.diag[k][i].copy_from_slice(&aug[i][12..18]);
                if has_upper {
                    self.upper[k][i].copy_from_slice(&aug[i][6..12]);
                }
            }
        }
        self.factored = true;
        Ok(())
    }

    /// Solves A x = rhs in place with the stored factorisation (call [`Self::factor`] first):
    /// y_k = D̃_k⁻¹ (r_k − L_k y_{k−1}), then x_k = y_k − G_k x_{k+1}.
    pub fn solve(&self, rhs: &mut [Vec6]) {
        let n = self.blocks();
        debug_assert!(self.factored && rhs.len() == n);
        let mut prev = [0.0; 6];
        for k in 0..n {
            let mut t = rhs[k];
            if k > 0 {
                let lp = mat_vec6(&self.lower[k], &prev);
                for i in 0..6 {
                    t[i] -= lp[i];
                }
            }
            prev = mat_vec6(&self.diag[k], &t);
            rhs[k] = prev;
        }
        let mut next = prev;
        for k in (0..n.saturating_sub(1)).rev() {
            let gx = mat_vec6(&self.upper[k], &next);
            let mut x = rhs[k];
            for i in 0..6 {
                x[i] -= gx[i];
            }
            rhs[k] = x;
            next = x;
        }
    }
}

/// Gauss–Jordan elimination with partial pivoting of the rows [D | U | I] in place: on success
/// they hold [I | D⁻¹U | D⁻¹]. `None` when a pivot is zero or its magnitude falls below 1e-14
/// of the largest entry of D.
#[inline(always)]
fn gauss_jordan(a: &mut [AugRow; 6]) -> Option<()> {
    // Plain comparisons (no NaN-aware max): a NaN or infinite entry fails the pivot test below.
    let mut scale = 0.0_f64;
    for row in a.iter() {
        for x in &row[..6] {
            let m = x.abs();
            if m > scale {
                scale = m;
            }
        }
    }
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let tiny = 1e-14 * scale;
    for c in 0..6 {
        let mut p = c;
        for r in c + 1..6 {
            if a[r][c].abs() > a[p][c].abs() {
                p = r;
            }
        }
        let pivot = a[p][c].abs();
        if pivot.is_nan() || pivot <= tiny {
            return None;
        }
        if p != c {
            a.swap(p, c);
        }
        let inv = 1.0 / a[c][c];
        let mut pivot_row = a[c];
        for x in pivot_row.iter_mut() {
            *x *= inv;
        }
        for r in 0..6 {
            if r != c {
                let f = a[r][c];
                sub_scaled(&mut a[r], f, &pivot_row);
            }
        }
        a[c] = pivot_row;
    }
    Some(())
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
