//! Regularised delta functions of the immersed-boundary method (lattice units, dx = 1).
//!
//! A Lagrangian quantity at `X` talks to the grid through `delta_h(x - X) = phi(x - X)
//! phi(y - Y)` (the 2D tensor product, `/dx^2` with dx = 1). The kernels satisfy, for every shift
//! `r` (Peskin 2002, Acta Numerica 11, sec. 6):
//!
//! - partition of unity, `sum_j phi(r - j) = 1`: spreading conserves the total force and
//!   interpolation reproduces constants;
//! - zero first moment, `sum_j (r - j) phi(r - j) = 0`: spreading conserves the torque and
//!   interpolation reproduces linear fields;
//! - a constant sum of squares, `sum_j phi(r - j)^2 = C` (3/8 for the 4-point kernel, 1/2 for
//!   the 3-point one): the coupling strength of a marker with itself does not depend on where it
//!   lies relative to the cells, which sets the convergence rate of direct forcing
//!   ([`super::forcing`]).

/// A regularised delta function, by its number of cells per direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum DeltaKernel {
    /// Roma, Peskin & Berger (J. Comput. Phys. 153, 1999): 3 cells, support |r| < 3/2, with
    /// the three properties above (C = 1/2).
    ThreePoint,
    /// Peskin's 4-point cosine-free kernel (Acta Numerica 11, 2002, eq. 6.27): 4 cells, support
    /// |r| < 2; also splits its weight evenly between even and odd cells (C = 3/8).
    #[default]
    FourPoint,
}

impl DeltaKernel {
    /// The 1D kernel `phi(r)`, `r` in lattice cells; 0 outside the support (and for NaN).
    #[must_use]
    pub fn phi(self, r: f64) -> f64 {
        let a = r.abs();
        match self {
            // Roma, Peskin & Berger 1999
            Self::ThreePoint => {
                if a <= 0.5 {
                    (1.0 + (1.0 - 3.0 * a * a).sqrt()) / 3.0
                } else if a < 1.5 {
                    // 1 - 3 (1 - a)^2 >= 1/4 on this branch: the root is real
                    (5.0 - 3.0 * a - (1.0 - 3.0 * (1.0 - a) * (1.0 - a)).sqrt()) / 6.0
                } else {
                    0.0
                }
            }
            // Peskin 2002, eq. 6.27
            Self::FourPoint => {
                if a <= 1.0 {
                    // 1 + 4a - 4a^2 = 2 - (2a - 1)^2 >= 1 here
                    (3.0 - 2.0 * a + (1.0 + 4.0 * a - 4.0 * a * a).sqrt()) / 8.0
                } else if a < 2.0 {
                    // -7 + 12a - 4a^2 = 2 - (2a - 3)^2 >= 1 here
                    (5.0 - 2.0 * a - (-7.0 + 12.0 * a - 4.0 * a * a).sqrt()) / 8.0
                } else {
                    0.0
                }
            }
        }
    }

    /// Half-width of the support in lattice cells: `phi(r) = 0` for `|r| >= support()`.
    #[must_use]
    pub fn support(self) -> f64 {
        match self {
            Self::ThreePoint => 1.5,
            Self::FourPoint => 2.0,
        }
    }

    /// Number of cells per direction a point talks to (the stencil width, `2 support()`).
    #[must_use]
    pub fn width(self) -> usize {
        match self {
            Self::ThreePoint => 3,
            Self::FourPoint => 4,
        }
    }

    /// The constant `sum_j phi(r - j)^2` (independent of `r`): 1/2 (3-point, Roma et al. 1999)
    /// or 3/8 (4-point, Peskin 2002, sec. 6).
    #[must_use]
    pub fn sum_of_squares(self) -> f64 {
        match self {
            Self::ThreePoint => 0.5,
            Self::FourPoint => 0.375,
        }
    }

    /// The 2D regularised delta `phi(rx) phi(ry)` (per unit area in lattice units, dx = 1).
    #[must_use]
    pub fn delta_2d(self, rx: f64, ry: f64) -> f64 {
        self.phi(rx) * self.phi(ry)
    }

    /// The cells a point at coordinate `x` (lattice units; cell `i` has its centre at
    /// `i + 1/2`) talks to along one direction: the first cell index and the weights of the
    /// `width()` consecutive cells from it (the unused fourth weight of the 3-point kernel is 0).
    ///
    /// The weights come from the fractional part only, so a huge coordinate gives a saturated
    /// index, never a panic.
    #[must_use]
    pub fn stencil(self, x: f64) -> (i64, [f64; 4]) {
        // s: the position in cell-index coordinates (centre of cell i at s = i); an odd width
        // centres the stencil on the nearest cell, an even one on the two neighbours
        let centre_shift = match self {
            Self::ThreePoint => 0.5,
            Self::FourPoint => 0.0,
        };
        let t = x - 0.5 + centre_shift;
        let floor = t.floor();
        let frac = t - floor;
        // `as` saturates for out-of-range floats
        let first = (floor as i64).saturating_sub(1);
        let mut weights = [0.0; 4];
        for (j, w) in weights.iter_mut().enumerate().take(self.width()) {
            // r = (first + j) - s
            *w = self.phi(j as f64 - 1.0 + centre_shift - frac);
        }
        (first, weights)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KERNELS: [DeltaKernel; 2] = [DeltaKernel::ThreePoint, DeltaKernel::FourPoint];

    /// Shifts r in [0, 1) (the properties are 1-periodic in r), the branch points included.
    fn shifts() -> impl Iterator<Item = f64> {
        (0..1000)
            .map(|i| f64::from(i) / 1000.0)
            .chain([0.5, 1e-12, 1.0 - 1e-12])
    }

    /// Moments `sum_j (r - j)^p phi(r - j)` over every j the support can reach.
    fn moment(phi: impl Fn(f64) -> f64, r: f64, power: i32) -> f64 {
        (-4..=4)
            .map(|j| {
                let d = r - f64::from(j);
                d.powi(power) * phi(d)
            })
            .sum()
    }

    /// Largest defect of partition of unity over the shifts.
    fn partition_defect(phi: impl Fn(f64) -> f64) -> f64 {
        shifts()
            .map(|r| (moment(&phi, r, 0) - 1.0).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn kernels_are_partitions_of_unity_for_every_shift() {
        for k in KERNELS {
            let defect = partition_defect(|r| k.phi(r));
            assert!(defect < 1e-14, "{k:?}: {defect}");
        }
    }

    #[test]
    fn partition_check_rejects_a_kernel_without_partition_of_unity() {
        // the classical 4-point cosine kernel (1 + cos(pi r / 2)) / 4 is a partition of unity;
        // the same shape with the wrong width (pi r / 1.8) is not, and the check must say so
        let cosine = |r: f64| {
            if r.abs() < 2.0 {
                (1.0 + (std::f64::consts::PI * r / 2.0).cos()) / 4.0
            } else {
                0.0
            }
        };
        assert!(partition_defect(cosine) < 1e-14);
        let wrong = |r: f64| {
            if r.abs() < 1.8 {
                (1.0 + (std::f64::consts::PI * r / 1.8).cos()) / 4.0
            } else {
                0.0
            }
        };
        assert!(
            partition_defect(wrong) > 1e-2,
            "{}",
            partition_defect(wrong)
        );
        // and the 4-point kernel scaled by 1 % fails it too
        let scaled = |r: f64| 1.01 * DeltaKernel::FourPoint.phi(r);
        assert!(partition_defect(scaled) > 5e-3);
    }

    #[test]
    fn kernels_have_zero_first_moment_for_every_shift() {
        for k in KERNELS {
            for r in shifts() {
                let m1 = moment(|d| k.phi(d), r, 1);
                assert!(m1.abs() < 1e-14, "{k:?} r = {r}: {m1}");
            }
        }
        // an asymmetric kernel (the 4-point one shifted by 0.1 cell) has a first moment of 0.1
        let shifted = |d: f64| DeltaKernel::FourPoint.phi(d - 0.1);
        assert!((moment(shifted, 0.3, 1) - 0.1).abs() < 1e-14);
    }

    #[test]
    fn sum_of_squares_is_the_constant_of_each_kernel() {
        for k in KERNELS {
            for r in shifts() {
                let squares: f64 = (-4..=4).map(|j| k.phi(r - f64::from(j)).powi(2)).sum();
                assert!(
                    (squares - k.sum_of_squares()).abs() < 1e-14,
                    "{k:?} r = {r}"
                );
            }
        }
        assert_eq!(DeltaKernel::FourPoint.sum_of_squares(), 3.0 / 8.0);
        // the 4-point kernel's even and odd cells each carry half (Peskin 2002, sec. 6)
        for r in shifts() {
            let even: f64 = (-2..=2)
                .map(|j| DeltaKernel::FourPoint.phi(r - f64::from(2 * j)))
                .sum();
            assert!((even - 0.5).abs() < 1e-14, "r = {r}: {even}");
        }
    }

    #[test]
    fn kernels_are_symmetric_with_compact_support_and_known_values() {
        for k in KERNELS {
            let a = k.support();
            assert_eq!(k.width() as f64, 2.0 * a);
            for i in 0..=400 {
                let r = f64::from(i) / 100.0;
                assert_eq!(k.phi(r), k.phi(-r), "{k:?} r = {r}");
                let v = k.phi(r);
                assert!(v >= 0.0 && v.is_finite());
                if r >= a {
                    assert_eq!(v, 0.0, "{k:?} r = {r}");
                } else {
                    assert!(v > 0.0, "{k:?} r = {r}");
                }
            }
            assert_eq!(k.phi(f64::NAN), 0.0);
            // continuity at the branch point and at the edge of the support
            let b = a - 1.0;
            assert!((k.phi(b - 1e-9) - k.phi(b + 1e-9)).abs() < 1e-8, "{k:?}");
            assert!(k.phi(a - 1e-9) < 1e-4, "{k:?}");
        }
        // closed-form values: phi4(0) = 1/2, phi4(1) = 1/4; phi3(0) = 2/3, phi3(1) = 1/6
        assert!((DeltaKernel::FourPoint.phi(0.0) - 0.5).abs() < 1e-15);
        assert!((DeltaKernel::FourPoint.phi(1.0) - 0.25).abs() < 1e-15);
        assert!((DeltaKernel::ThreePoint.phi(0.0) - 2.0 / 3.0).abs() < 1e-15);
        assert!((DeltaKernel::ThreePoint.phi(1.0) - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(
            DeltaKernel::FourPoint.delta_2d(0.0, 1.0),
            DeltaKernel::FourPoint.phi(0.0) * DeltaKernel::FourPoint.phi(1.0)
        );
    }

    #[test]
    fn stencil_covers_every_cell_in_the_support() {
        for k in KERNELS {
            for i in 0..997 {
                let x = -3.0 + f64::from(i) * 0.0137;
                let (first, w) = k.stencil(x);
                // the same weights, directly from the cell centres
                for j in -10..10_i64 {
                    let cell = first + j;
                    let direct = k.phi(cell as f64 + 0.5 - x);
                    let from_stencil = if (0..k.width() as i64).contains(&j) {
                        w[j as usize]
                    } else {
                        0.0
                    };
                    assert!((direct - from_stencil).abs() < 1e-14, "{k:?} x {x} j {j}");
                }
            }
            // huge coordinates saturate instead of panicking
            let (first, w) = k.stencil(1e300);
            assert!(first > i64::MAX / 2);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        }
    }
}
