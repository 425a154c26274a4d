//! The Eulerian grid the markers talk to: `nx x ny` cells (lattice units, dx = 1), cell
//! `(x, y)` centred at `(x + 1/2, y + 1/2)` and stored at `y * nx + x` (x fastest, as
//! [`crate::lbm::Fields`]). Each direction is periodic or closed; a closed direction ends half a
//! cell outside its first and last cell (the half-way bounce-back convention of
//! [`crate::lbm::boundaries`]: walls at y = 0 and y = ny).

use super::IbmError;
use crate::lbm::Boundaries;

/// How a direction of the grid ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum GridEdge {
    /// Periodic: kernel cells beyond one end wrap to the other.
    Periodic,
    /// Closed (walls, inlet, outlet): the fluid lies in `[0, n]`; kernel cells beyond it are
    /// dropped, so a marker closer than the kernel's support to the edge spreads only part of
    /// its force into the fluid and interpolates from fewer cells (the interpolation and the
    /// spreading drop the same cells, so they stay adjoint). Keep bodies at least
    /// `support()` cells away from closed edges for exact conservation.
    Closed,
}

/// The shape and edges of the Eulerian grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    nx: usize,
    ny: usize,
    x_edge: GridEdge,
    y_edge: GridEdge,
}

impl Grid {
    /// A grid of `nx x ny` cells.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for an empty grid or one whose cell count overflows.
    pub fn new(nx: usize, ny: usize, x_edge: GridEdge, y_edge: GridEdge) -> Result<Self, IbmError> {
        for (name, n) in [("nx", nx), ("ny", ny)] {
            if n == 0 || n > i64::MAX as usize / 4 {
                return Err(IbmError::InvalidParameter {
                    name,
                    value: n as f64,
                    expected: "a positive number of cells",
                });
            }
        }
        if nx.checked_mul(ny).is_none() {
            return Err(IbmError::InvalidParameter {
                name: "nx * ny",
                value: nx as f64 * ny as f64,
                expected: "a cell count that fits in memory",
            });
        }
        Ok(Self {
            nx,
            ny,
            x_edge,
            y_edge,
        })
    }

    /// The grid of a lattice-Boltzmann box with the given [`Boundaries`] and no inlet/outlet:
    /// periodic in x; in y periodic or closed by the walls.
    ///
    /// # Errors
    /// As [`Grid::new`].
    pub fn for_boundaries(nx: usize, ny: usize, boundaries: Boundaries) -> Result<Self, IbmError> {
        let y_edge = match boundaries {
            Boundaries::Periodic => GridEdge::Periodic,
            Boundaries::ChannelWalls | Boundaries::FreeSlipWalls => GridEdge::Closed,
        };
        Self::new(nx, ny, GridEdge::Periodic, y_edge)
    }

    /// Cells along x.
    #[must_use]
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Cells along y.
    #[must_use]
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// The x edges.
    #[must_use]
    pub fn x_edge(&self) -> GridEdge {
        self.x_edge
    }

    /// The y edges.
    #[must_use]
    pub fn y_edge(&self) -> GridEdge {
        self.y_edge
    }

    /// Number of cells, `nx * ny`.
    #[must_use]
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }

    /// The index along one direction of kernel cell `i` (possibly outside `0..n`), or `None`
    /// when a closed edge drops it.
    #[must_use]
    pub(crate) fn wrap(i: i64, n: usize, edge: GridEdge) -> Option<usize> {
        let n = n as i64;
        match edge {
            GridEdge::Periodic => Some(i.rem_euclid(n) as usize),
            GridEdge::Closed => (0..n).contains(&i).then_some(i as usize),
        }
    }

    /// Whether a point lies in the fluid along the closed directions (`[0, n]`).
    #[must_use]
    pub fn contains(&self, position: [f64; 2]) -> bool {
        let inside = |v: f64, n: usize, edge: GridEdge| match edge {
            GridEdge::Periodic => v.is_finite(),
            GridEdge::Closed => (0.0..=n as f64).contains(&v),
        };
        inside(position[0], self.nx, self.x_edge) && inside(position[1], self.ny, self.y_edge)
    }
}
