//! Discretisation uncertainty from three grids: the observed order of convergence, the
//! Richardson-extrapolated value and the grid convergence index (GCI), as the procedure of
//! Celik, Ghia, Roache & Freitas, "Procedure for estimation and reporting of uncertainty due to
//! discretization in CFD applications", J. Fluids Eng. 130, 078001 (2008), following Roache,
//! "Quantification of uncertainty in computational fluid dynamics", Annu. Rev. Fluid Mech. 29,
//! 123-160 (1997). A case whose error is a discretisation error takes its tolerance from this
//! estimate, not from the error it happened to measure.

/// The three-grid estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridConvergence {
    /// Observed order `p`.
    pub observed_order: f64,
    /// Richardson-extrapolated value (`h -> 0`) from the two finest grids at order `p`.
    pub extrapolated: f64,
    /// The fine grid's GCI, relative to its value: `1.25 |(f1 - f2) / f1| / (r21^p - 1)`
    /// (the safety factor 1.25 of a three-grid study).
    pub gci_fine: f64,
}

/// Safety factor of the GCI for a three-grid study (Roache 1997).
pub const GCI_SAFETY_FACTOR: f64 = 1.25;

/// The observed orders an immersed-boundary lattice-Boltzmann quantity may show in the
/// asymptotic range: within half an order of the method's formal orders, first (the diffuse
/// interface of the 4-point kernel, Peskin, Acta Numer. 11, 479-517, 2002) to second (the
/// lattice). Outside it the grids are not asymptotic and the extrapolation is not to be
/// trusted (Celik et al. 2008).
pub const IB_LBM_ORDER_RANGE: [f64; 2] = [0.5, 2.5];

/// The estimate from values `f` on grids of spacing `h` (finest first: `h[0] < h[1] < h[2]`).
/// None where the grids do not converge monotonically enough to estimate an order (the
/// differences vanish, or the fixed-point iteration for `p` does not settle).
#[must_use]
pub fn three_grids(h: [f64; 3], f: [f64; 3]) -> Option<GridConvergence> {
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    let (e21, e32) = (f[1] - f[0], f[2] - f[1]);
    if !(r21 > 1.0 && r32 > 1.0) || e21 == 0.0 || e32 == 0.0 {
        return None;
    }
    let s = (e32 / e21).signum();
    // p = |ln|e32 / e21| + q(p)| / ln r21, q(p) = ln((r21^p - s) / (r32^p - s)) (eq. 3-5)
    let mut p = (e32 / e21).abs().ln().abs() / r21.ln();
    let mut settled = false;
    for _ in 0..200 {
        let q = ((r21.powf(p) - s) / (r32.powf(p) - s)).ln();
        let next = ((e32 / e21).abs().ln() + q).abs() / r21.ln();
        if !next.is_finite() {
            return None;
        }
        if (next - p).abs() < 1e-12 {
            p = next;
            settled = true;
            break;
        }
        p = next;
    }
    if !settled || p <= 0.0 {
        return None;
    }
    let rp = r21.powf(p);
    Some(GridConvergence {
        observed_order: p,
        extrapolated: (rp * f[0] - f[1]) / (rp - 1.0),
        gci_fine: GCI_SAFETY_FACTOR * (e21 / f[0]).abs() / (rp - 1.0),
    })
}

/// A quantity's value and discretisation uncertainty from three grids, however they converge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridEstimate {
    /// The Richardson extrapolation where the grids are in the asymptotic range, otherwise the
    /// finest grid's value.
    pub value: f64,
    /// Its uncertainty relative to the finest grid's value: the GCI, or half the three values'
    /// range.
    pub uncertainty: f64,
    /// How the grids converge.
    pub kind: ConvergenceKind,
}

/// How three grids converge (Stern, Wilson, Coleman & Paterson, "Comprehensive approach to
/// verification and validation of CFD simulations - part 1", J. Fluids Eng. 123, 793-802,
/// 2001: the convergence ratio `R = e21 / e32` of the changes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConvergenceKind {
    /// `0 < R < 1` with an observed order in `order_range`: Richardson extrapolation and GCI.
    Asymptotic {
        /// The three-grid estimate.
        estimate: GridConvergence,
    },
    /// Monotone (`0 < R < 1`) but with an order outside `order_range`: not yet asymptotic, so
    /// the extrapolation is not trusted.
    MonotoneOutsideRange {
        /// The observed order.
        observed_order: f64,
    },
    /// `R < 0`: the changes alternate in sign.
    Oscillatory,
    /// `R >= 1`, or no change at all: the grids do not converge.
    Divergent,
}

/// The value and uncertainty of a quantity from values `f` on grids `h` (finest first): where
/// the grids are in the asymptotic range (monotone, an observed order within `order_range`),
/// Richardson's extrapolation and the fine grid's GCI (Celik et al. 2008); where they are
/// monotone outside it or oscillate, the finest value and half the three values' range (Stern
/// et al. 2001's estimate for oscillatory convergence, applied to both); None where they
/// diverge.
#[must_use]
pub fn three_grid_estimate(
    h: [f64; 3],
    f: [f64; 3],
    order_range: [f64; 2],
) -> Option<GridEstimate> {
    let (e21, e32) = (f[1] - f[0], f[2] - f[1]);
    if !f.iter().all(|v| v.is_finite()) || e32 == 0.0 {
        return None;
    }
    let ratio = e21 / e32;
    let half_range = || {
        let (lo, hi) = f
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        0.5 * (hi - lo) / f[0].abs()
    };
    let kind = if ratio < 0.0 {
        ConvergenceKind::Oscillatory
    } else if ratio >= 1.0 {
        return None;
    } else {
        match three_grids(h, f) {
            Some(g) if (order_range[0]..=order_range[1]).contains(&g.observed_order) => {
                ConvergenceKind::Asymptotic { estimate: g }
            }
            Some(g) => ConvergenceKind::MonotoneOutsideRange {
                observed_order: g.observed_order,
            },
            None if e21 == 0.0 => ConvergenceKind::MonotoneOutsideRange {
                observed_order: f64::INFINITY,
            },
            None => ConvergenceKind::Divergent,
        }
    };
    Some(match kind {
        ConvergenceKind::Asymptotic { estimate } => GridEstimate {
            value: estimate.extrapolated,
            uncertainty: estimate.gci_fine,
            kind,
        },
        ConvergenceKind::Divergent => return None,
        _ => GridEstimate {
            value: f[0],
            uncertainty: half_range(),
            kind,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillating_grids_take_half_their_range_and_keep_the_finest_value() {
        let g = three_grid_estimate(
            [1.0 / 40.0, 1.0 / 36.0, 1.0 / 30.0],
            [35.0, 36.0, 34.0],
            [0.5, 2.5],
        )
        .unwrap();
        assert_eq!(g.kind, ConvergenceKind::Oscillatory);
        assert_eq!(g.value, 35.0);
        assert!((g.uncertainty - 1.0 / 35.0).abs() < 1e-15);
    }

    #[test]
    fn monotone_grids_in_the_asymptotic_range_are_extrapolated() {
        let h = [1.0 / 40.0, 1.0 / 30.0, 1.0 / 20.0];
        let f = h.map(|h: f64| 2.0 + 3.0 * h.powf(1.5));
        let g = three_grid_estimate(h, f, [0.5, 2.5]).unwrap();
        assert!(
            matches!(g.kind, ConvergenceKind::Asymptotic { .. }),
            "{g:?}"
        );
        assert!((g.value - 2.0).abs() < 1e-9);
        // the same grids judged against a range that excludes 1.5: not trusted
        let g = three_grid_estimate(h, f, [1.8, 2.5]).unwrap();
        assert!(matches!(
            g.kind,
            ConvergenceKind::MonotoneOutsideRange { .. }
        ));
        assert_eq!(g.value, f[0]);
    }

    #[test]
    fn diverging_grids_give_no_estimate() {
        assert!(three_grid_estimate([1.0, 2.0, 4.0], [3.0, 2.0, 1.5], [0.5, 2.5]).is_none());
        assert!(three_grid_estimate([1.0, 2.0, 4.0], [1.0, f64::NAN, 1.5], [0.5, 2.5]).is_none());
    }

    #[test]
    fn a_known_order_and_limit_are_recovered_on_uneven_grids() {
        // f(h) = 2 + 3 h^1.5 on h = 1/40, 1/30, 1/20
        let h = [1.0 / 40.0, 1.0 / 30.0, 1.0 / 20.0];
        let f = h.map(|h: f64| 2.0 + 3.0 * h.powf(1.5));
        let g = three_grids(h, f).unwrap();
        assert!((g.observed_order - 1.5).abs() < 1e-9, "{g:?}");
        assert!((g.extrapolated - 2.0).abs() < 1e-9, "{g:?}");
        // the GCI bounds the fine grid's true error (here 3 h^1.5 / f = 0.59 %)
        assert!(g.gci_fine * f[0] >= (f[0] - 2.0).abs(), "{g:?}");
    }

    #[test]
    fn celiks_worked_example_is_reproduced() {
        // Celik et al. (2008), Table 1, the reattachment length x_r/H: phi 6.063, 5.972,
        // 5.863 on grids of 18000, 8000 and 4500 cells (2D, h = N^(-1/2)); p = 1.53,
        // phi_ext = 6.1685, GCI_fine = 2.17 %
        let h = [18000.0f64, 8000.0, 4500.0].map(|n| n.powf(-0.5));
        let g = three_grids(h, [6.063, 5.972, 5.863]).unwrap();
        assert!((g.observed_order - 1.53).abs() < 0.01, "{g:?}");
        assert!((g.extrapolated - 6.1685).abs() < 1e-3, "{g:?}");
        assert!((g.gci_fine - 0.0217).abs() < 2e-4, "{g:?}");
    }

    #[test]
    fn grids_that_do_not_converge_give_no_estimate() {
        assert!(three_grids([1.0, 2.0, 4.0], [1.0, 1.0, 1.0]).is_none());
        assert!(three_grids([1.0, 1.0, 2.0], [1.0, 2.0, 3.0]).is_none());
    }
}
