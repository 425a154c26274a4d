//! The Eulerian box the surface markers talk to: `nx x ny x nz` cells (lattice units, dx = 1),
//! cell `(x, y, z)` centred at `(x + 1/2, y + 1/2, z + 1/2)`, each axis periodic or closed (a
//! closed axis ends half a cell outside its first and last cell, the half-way wall of
//! [`crate::lbm3d::boundaries`]; the open x ends of a channel count as closed).

use crate::ibm::{GridEdge, IbmError};
use crate::lbm3d::{AxisBoundary, Walls3};

/// The shape and the faces of the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Grid3 {
    dims: [usize; 3],
    edges: [GridEdge; 3],
}

impl Grid3 {
    /// A box of `dims` cells with the given faces per axis.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for an empty axis or a cell count that overflows.
    pub fn new(dims: [usize; 3], edges: [GridEdge; 3]) -> Result<Self, IbmError> {
        for (name, n) in ["nx", "ny", "nz"].into_iter().zip(dims) {
            if n == 0 || n > i64::MAX as usize / 4 {
                return Err(IbmError::InvalidParameter {
                    name,
                    value: n as f64,
                    expected: "a positive number of cells",
                });
            }
        }
        if dims[0]
            .checked_mul(dims[1])
            .and_then(|c| c.checked_mul(dims[2]))
            .is_none()
        {
            return Err(IbmError::InvalidParameter {
                name: "nx * ny * nz",
                value: dims.iter().map(|&n| n as f64).product(),
                expected: "a cell count that fits in memory",
            });
        }
        Ok(Self { dims, edges })
    }

    /// The box of a D3Q19 lattice with `walls` (`open_x`: the x ends are an inlet and an
    /// outlet, closed for the kernel).
    ///
    /// # Errors
    /// As [`Grid3::new`].
    pub fn for_walls(dims: [usize; 3], walls: Walls3, open_x: bool) -> Result<Self, IbmError> {
        let edge = |b: AxisBoundary| match b {
            AxisBoundary::Periodic => GridEdge::Periodic,
            AxisBoundary::Walls { .. } => GridEdge::Closed,
        };
        let mut edges = [edge(walls.x), edge(walls.y), edge(walls.z)];
        if open_x {
            edges[0] = GridEdge::Closed;
        }
        Self::new(dims, edges)
    }

    /// `[nx, ny, nz]`.
    #[must_use]
    pub const fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// The faces per axis.
    #[must_use]
    pub const fn edges(&self) -> [GridEdge; 3] {
        self.edges
    }

    /// Number of cells.
    #[must_use]
    pub const fn cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Whether a point lies in the fluid along the closed axes (`[0, n]`) and is finite.
    #[must_use]
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|a| match self.edges[a] {
            GridEdge::Periodic => p[a].is_finite(),
            GridEdge::Closed => (0.0..=self.dims[a] as f64).contains(&p[a]),
        })
    }
}
