//! Interpolation of lattice velocities to the surface markers and spreading of their forces
//! onto the lattice through `delta_h(r) = phi(rx) phi(ry) phi(rz)` (Peskin 2002, sec. 4;
//! dx = 1):
//!
//! - interpolation `U(X_k) = sum_x u(x) delta_h(x - X_k)`,
//! - spreading `f(x) = sum_k F_k dA_k delta_h(x - X_k)`, `F_k` a force per unit area of the
//!   surface and `f` a force density per cell.
//!
//! Both use the same weights, so they are adjoint (`sum_k dA_k U_k . F_k = sum_x u . f`); the
//! 1D kernel's moment conditions make spreading conserve the total force and torque and
//! interpolation exact for linear fields, away from closed faces (the 2D
//! [`crate::ibm::Transfer`]'s rules, per axis).

use super::{Grid3, Surface};
use crate::ibm::stencils::Stencils;
use crate::ibm::{DeltaKernel, IbmError, grid::Grid};

/// Cells one marker talks to (at most 4 x 4 x 4).
const MAX_STENCIL: usize = 64;

/// The interpolation/spreading operator of a fixed set of marker positions: each marker's
/// weights computed once, the cells stored as indices into the distinct cells the markers
/// touch (the forcing works on that compact set, never the whole box).
#[derive(Debug, Clone, PartialEq)]
pub struct Transfer3 {
    kernel: DeltaKernel,
    grid: Grid3,
    areas: Vec<f64>,
    /// Per marker: the kept (touched cell, weight `delta_h`) pairs.
    stencils: Stencils<MAX_STENCIL>,
}

impl Transfer3 {
    /// The operator of `surface` on `grid` with `kernel`.
    ///
    /// # Errors
    /// [`IbmError::MarkerOutsideGrid3`] for a marker outside `[0, n]` along a closed axis;
    /// [`IbmError::TooManyMarkers`] if the touched cells do not fit 32-bit indices.
    pub fn new(kernel: DeltaKernel, grid: Grid3, surface: &Surface) -> Result<Self, IbmError> {
        let dims = grid.dims();
        let edges = grid.edges();
        let width = kernel.width();
        let mut raw: Vec<(usize, f64)> = Vec::with_capacity(surface.len() * width.pow(3));
        let mut counts = Vec::with_capacity(surface.len());
        for (index, &p) in surface.positions().iter().enumerate() {
            if !grid.contains(p) {
                return Err(IbmError::MarkerOutsideGrid3 {
                    index,
                    position: p,
                    dims,
                });
            }
            let st: [(i64, [f64; 4]); 3] = core::array::from_fn(|a| kernel.stencil(p[a]));
            let mut count = 0_u8;
            for (k, &wz) in st[2].1.iter().enumerate().take(width) {
                let Some(cz) = Grid::wrap(st[2].0.saturating_add(k as i64), dims[2], edges[2])
                else {
                    continue;
                };
                for (j, &wy) in st[1].1.iter().enumerate().take(width) {
                    let Some(cy) = Grid::wrap(st[1].0.saturating_add(j as i64), dims[1], edges[1])
                    else {
                        continue;
                    };
                    for (i, &wx) in st[0].1.iter().enumerate().take(width) {
                        let Some(cx) =
                            Grid::wrap(st[0].0.saturating_add(i as i64), dims[0], edges[0])
                        else {
                            continue;
                        };
                        raw.push(((cz * dims[1] + cy) * dims[0] + cx, wx * wy * wz));
                        count += 1;
                    }
                }
            }
            counts.push(count);
        }
        let stencils = Stencils::pack(&raw, counts).ok_or(IbmError::TooManyMarkers {
            length: f64::NAN,
            spacing: f64::NAN,
            count: surface.len() as f64,
            max: super::surface::MAX_SURFACE_MARKERS,
        })?;
        Ok(Self {
            kernel,
            grid,
            areas: surface.areas().to_vec(),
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

    /// The box.
    #[must_use]
    pub fn grid(&self) -> Grid3 {
        self.grid
    }

    /// The area each marker stands for.
    #[must_use]
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// The distinct cells (linear indices) the markers touch, ascending.
    #[must_use]
    pub fn cells(&self) -> &[usize] {
        self.stencils.cells()
    }

    /// The kept stencil of marker `k`: (index into [`Transfer3::cells`], weight).
    pub(crate) fn stencil(&self, k: usize) -> impl Iterator<Item = &(u32, f64)> {
        self.stencils.stencil(k)
    }

    /// The kernel weight marker `k` keeps in the fluid: 1 away from closed faces.
    #[must_use]
    pub fn kept_weight(&self, k: usize) -> f64 {
        self.stencil(k).map(|&(_, w)| w).sum()
    }

    /// Interpolates a vector field given on the touched cells (`values[i]` at `cells()[i]`)
    /// at marker `k`.
    pub(crate) fn interpolate_local(&self, values: &[[f64; 3]], k: usize) -> [f64; 3] {
        self.stencil(k).fold([0.0; 3], |acc, &(c, w)| {
            let v = values[c as usize];
            [acc[0] + w * v[0], acc[1] + w * v[1], acc[2] + w * v[2]]
        })
    }

    /// Interpolates a scalar given on the touched cells at marker `k`.
    pub(crate) fn interpolate_scalar_local(&self, values: &[f64], k: usize) -> f64 {
        self.stencil(k).map(|&(c, w)| w * values[c as usize]).sum()
    }

    /// A vector field on the whole box (`field[c]`, linear index) at every marker.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] unless the field has one entry per cell.
    pub fn interpolate(&self, field: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, IbmError> {
        if field.len() != self.grid.cells() {
            return Err(IbmError::LengthMismatch {
                what: "velocity field",
                expected: self.grid.cells(),
                actual: field.len(),
            });
        }
        let local: Vec<[f64; 3]> = self.stencils.cells().iter().map(|&c| field[c]).collect();
        Ok((0..self.len())
            .map(|k| self.interpolate_local(&local, k))
            .collect())
    }

    /// Spreads the marker forces per unit area onto the touched cells (`out[i]` at
    /// `cells()[i]`, added): `F_k dA_k delta_h`.
    pub(crate) fn spread_local(&self, force_per_area: &[[f64; 3]], out: &mut [[f64; 3]]) {
        for (k, f) in force_per_area.iter().enumerate() {
            let a = self.areas[k];
            for &(c, w) in self.stencil(k) {
                let cell = &mut out[c as usize];
                for d in 0..3 {
                    cell[d] += w * f[d] * a;
                }
            }
        }
    }

    /// The force density on the touched cells (in the order of [`Transfer3::cells`]) spread
    /// from the marker forces per unit area.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] for a slice of the wrong length.
    pub fn spread(&self, force_per_area: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, IbmError> {
        if force_per_area.len() != self.len() {
            return Err(IbmError::LengthMismatch {
                what: "marker forces",
                expected: self.len(),
                actual: force_per_area.len(),
            });
        }
        let mut out = vec![[0.0; 3]; self.stencils.cells().len()];
        self.spread_local(force_per_area, &mut out);
        Ok(out)
    }
}
