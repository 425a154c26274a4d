//! A resolved flow field at one instant, as a recorder sees it: a regular grid and named
//! channels, whatever solver (2D or 3D lattice, another code) produced it.

use crate::Vec3;

/// A regular grid of cubic cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldGrid {
    /// Cells along x, y and z (1 along z for a plane).
    pub cells: [usize; 3],
    /// Cell size [m].
    pub spacing_m: f64,
    /// Position of cell (0, 0, 0)'s lower corner (not its centre) in the body frame (x
    /// downstream from the mast's head clamp, y lateral, z up) [m]: where a recording places
    /// the grid beside the body.
    pub origin_m: Vec3,
}

impl FieldGrid {
    /// Number of cells.
    #[must_use]
    pub fn len(&self) -> usize {
        self.cells.iter().product()
    }

    /// Whether the grid has no cell.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One quantity on every cell of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldChannel {
    /// The quantity with its unit, as a key (`ux_m_s`, `vorticity_1_s`, `pressure_pa`).
    pub name: &'static str,
    /// One value per cell, x fastest, then y, then z (zero in solids).
    pub values: Vec<f32>,
}

/// A resolved flow field at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldFrame {
    /// The flow model's own clock [s].
    pub time_s: f64,
    pub grid: FieldGrid,
    pub channels: Vec<FieldChannel>,
}

impl FieldFrame {
    /// The values of the channel called `name`, if the frame has it.
    #[must_use]
    pub fn channel(&self, name: &str) -> Option<&[f32]> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.values.as_slice())
    }

    /// The channels' names, in the frame's order.
    pub fn channel_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.channels.iter().map(|c| c.name)
    }
}
