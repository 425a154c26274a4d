//! Interpolation of grid velocities to the markers and spreading of marker forces onto the
//! grid, through the regularised delta (Peskin 2002, sec. 4, discretised; dx = 1):
//!
//! - interpolation `U(X_k) = sum_x u(x) delta_h(x - X_k)`,
//! - spreading `f(x) = sum_k F_k ds delta_h(x - X_k)`, `F_k` a force per unit length of curve
//!   and `f` a force density per unit area (per cell).
//!
//! Both use the same weights, so they are adjoint: `sum_k ds U_k . F_k = sum_x u(x) . f(x)`.
//! With the kernel's moment conditions, spreading conserves the total force and torque and
//! interpolation is exact for linear fields, away from closed edges (see
//! [`GridEdge::Closed`](super::GridEdge::Closed)).

use super::stencils::Stencils;
use super::{DeltaKernel, Grid, IbmError, Markers};

/// Cells one marker talks to (at most 4 x 4).
const MAX_STENCIL: usize = 16;

/// The interpolation/spreading operator of a fixed set of marker positions.
///
/// The weights of every marker are computed once and reused by every interpolation and
/// spreading (the multi-direct forcing applies both several times per step). The cells are
/// stored as indices into the list of distinct cells the markers touch, so that the forcing
/// works on that compact set instead of the whole grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Transfer {
    kernel: DeltaKernel,
    grid: Grid,
    ds: f64,
    /// Per marker: the kept (touched cell, weight `delta_h`) pairs.
    stencils: Stencils<MAX_STENCIL>,
}

impl Transfer {
    /// The operator of `markers` on `grid` with `kernel`.
    ///
    /// # Errors
    /// [`IbmError::MarkerOutsideGrid`] for a marker outside `[0, n]` along a closed direction;
    /// [`IbmError::TooManyMarkers`] if the touched cells do not fit 32-bit indices.
    pub fn new(kernel: DeltaKernel, grid: Grid, markers: &Markers) -> Result<Self, IbmError> {
        let (nx, ny) = (grid.nx(), grid.ny());
        let mut raw: Vec<(usize, f64)> = Vec::with_capacity(markers.len() * MAX_STENCIL);
        let mut counts = Vec::with_capacity(markers.len());
        for (index, &[x, y]) in markers.positions().iter().enumerate() {
            if !grid.contains([x, y]) {
                return Err(IbmError::MarkerOutsideGrid {
                    index,
                    x,
                    y,
                    nx,
                    ny,
                });
            }
            let (x0, wx) = kernel.stencil(x);
            let (y0, wy) = kernel.stencil(y);
            let mut count = 0_u8;
            for (j, &wyj) in wy.iter().enumerate().take(kernel.width()) {
                let Some(cy) = Grid::wrap(y0.saturating_add(j as i64), ny, grid.y_edge()) else {
                    continue;
                };
                for (i, &wxi) in wx.iter().enumerate().take(kernel.width()) {
                    let Some(cx) = Grid::wrap(x0.saturating_add(i as i64), nx, grid.x_edge())
                    else {
                        continue;
                    };
                    raw.push((cy * nx + cx, wxi * wyj));
                    count += 1;
                }
            }
            counts.push(count);
        }
        let stencils = Stencils::pack(&raw, counts).ok_or(IbmError::TooManyMarkers {
            length: markers.length(),
            spacing: markers.spacing(),
            count: markers.len() as f64,
            max: super::MAX_MARKERS,
        })?;
        Ok(Self {
            kernel,
            grid,
            ds: markers.ds(),
            stencils,
        })
    }

    /// Number of markers.
    #[must_use]
    pub fn len(&self) -> usize {
        self.stencils.len()
    }

    /// Whether there are no markers.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.stencils.len() == 0
    }

    /// The kernel.
    #[must_use]
    pub fn kernel(&self) -> DeltaKernel {
        self.kernel
    }

    /// The grid.
    #[must_use]
    pub fn grid(&self) -> Grid {
        self.grid
    }

    /// The arc length each marker stands for.
    #[must_use]
    pub fn ds(&self) -> f64 {
        self.ds
    }

    /// The distinct grid cells (row-major indices) the markers touch, ascending.
    #[must_use]
    pub fn cells(&self) -> &[usize] {
        self.stencils.cells()
    }

    /// The kernel weight marker `k` keeps in the fluid: 1 away from closed edges, less where
    /// a closed edge drops cells (0 for `k` out of range).
    #[must_use]
    pub fn kept_weight(&self, k: usize) -> f64 {
        self.stencil(k).map(|&(_, w)| w).sum()
    }

    /// The kept stencil of marker `k`: (index into [`Transfer::cells`], weight).
    pub(crate) fn stencil(&self, k: usize) -> impl Iterator<Item = &(u32, f64)> {
        self.stencils.stencil(k)
    }

    /// Interpolates a scalar given on the touched cells (`values[i]` at `cells()[i]`).
    pub(crate) fn interpolate_local(&self, values: &[f64], k: usize) -> f64 {
        self.stencil(k).map(|&(c, w)| w * values[c as usize]).sum()
    }

    pub(crate) fn check_field(&self, what: &'static str, len: usize) -> Result<(), IbmError> {
        if len == self.grid.cells() {
            Ok(())
        } else {
            Err(IbmError::LengthMismatch {
                what,
                expected: self.grid.cells(),
                actual: len,
            })
        }
    }

    /// The velocity `(ux, uy)` (row-major, x fastest) at every marker.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] unless both fields have `nx * ny` entries.
    pub fn interpolate(&self, ux: &[f64], uy: &[f64]) -> Result<Vec<[f64; 2]>, IbmError> {
        self.check_field("ux", ux.len())?;
        self.check_field("uy", uy.len())?;
        Ok((0..self.len())
            .map(|k| {
                self.stencil(k).fold([0.0; 2], |[a, b], &(c, w)| {
                    let cell = self.stencils.cells()[c as usize];
                    [a + w * ux[cell], b + w * uy[cell]]
                })
            })
            .collect())
    }

    /// A scalar field (row-major, e.g. the density) at every marker.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] unless the field has `nx * ny` entries.
    pub fn interpolate_scalar(&self, field: &[f64]) -> Result<Vec<f64>, IbmError> {
        self.check_field("scalar field", field.len())?;
        Ok((0..self.len())
            .map(|k| {
                self.stencil(k)
                    .map(|&(c, w)| w * field[self.stencils.cells()[c as usize]])
                    .sum()
            })
            .collect())
    }

    /// Adds the spread force density of the marker forces per unit length
    /// `force_per_length` (times `ds`) to `force_density` (`nx * ny`, row-major): several
    /// bodies can spread into one field.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] for a slice of the wrong length.
    pub fn spread_into(
        &self,
        force_per_length: &[[f64; 2]],
        force_density: &mut [[f64; 2]],
    ) -> Result<(), IbmError> {
        if force_per_length.len() != self.len() {
            return Err(IbmError::LengthMismatch {
                what: "marker forces",
                expected: self.len(),
                actual: force_per_length.len(),
            });
        }
        self.check_field("force density", force_density.len())?;
        for (k, f) in force_per_length.iter().enumerate() {
            for &(c, w) in self.stencil(k) {
                let cell = &mut force_density[self.stencils.cells()[c as usize]];
                cell[0] += w * f[0] * self.ds;
                cell[1] += w * f[1] * self.ds;
            }
        }
        Ok(())
    }

    /// The force density (`nx * ny`, row-major) spread from the marker forces per unit length.
    ///
    /// # Errors
    /// As [`Transfer::spread_into`].
    pub fn spread(&self, force_per_length: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, IbmError> {
        let mut out = vec![[0.0; 2]; self.grid.cells()];
        self.spread_into(force_per_length, &mut out)?;
        Ok(out)
    }

    /// Spreads onto the touched cells only (`out[i]` at `cells()[i]`, added).
    pub(crate) fn spread_local(&self, force_per_length: &[[f64; 2]], out: &mut [[f64; 2]]) {
        for (k, f) in force_per_length.iter().enumerate() {
            for &(c, w) in self.stencil(k) {
                let cell = &mut out[c as usize];
                cell[0] += w * f[0] * self.ds;
                cell[1] += w * f[1] * self.ds;
            }
        }
    }
}
