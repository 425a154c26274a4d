//! A channel's resolved field in physical units, and its neutral form for recording.

use flowtank_seam::{FieldChannel, FieldFrame, FieldGrid};

/// A velocity/vorticity snapshot in physical units (row-major, x fastest; zero in solids).
#[derive(Debug, Clone, PartialEq)]
pub struct FlowSnapshot {
    /// Time [s].
    pub time_s: f64,
    /// Cells along the flow.
    pub nx: usize,
    /// Cells across.
    pub ny: usize,
    /// Cell size [m].
    pub dx_m: f64,
    /// Position of cell (0, 0)'s lower-left corner (not its centre) in the frame the body uses
    /// (x downstream from the mast's head clamp, y lateral) [m]: where a recording places the
    /// grid beside the body midline. `[0, 0]` for the plain channel study (its inlet and lower
    /// wall).
    pub origin_m: [f64; 2],
    /// Streamwise velocity [m/s].
    pub ux_m_s: Vec<f32>,
    /// Cross-stream velocity [m/s].
    pub uy_m_s: Vec<f32>,
    /// Vorticity `d uy/dx - d ux/dy` [1/s].
    pub vorticity_1_s: Vec<f32>,
    /// Pressure relative to the outlet's, `c_s^2 (rho - 1)` scaled [Pa].
    pub pressure_pa: Vec<f32>,
}

/// The snapshot's channel names, with their units.
pub mod channel_names {
    pub const UX: &str = "ux_m_s";
    pub const UY: &str = "uy_m_s";
    pub const VORTICITY: &str = "vorticity_1_s";
    pub const PRESSURE: &str = "pressure_pa";
}

impl From<FlowSnapshot> for FieldFrame {
    /// The snapshot as the seam's neutral field (one plane, named channels).
    fn from(s: FlowSnapshot) -> Self {
        use channel_names::{PRESSURE, UX, UY, VORTICITY};
        let channel = |name, values| FieldChannel { name, values };
        FieldFrame {
            time_s: s.time_s,
            grid: FieldGrid {
                cells: [s.nx, s.ny, 1],
                spacing_m: s.dx_m,
                origin_m: [s.origin_m[0], s.origin_m[1], 0.0],
            },
            channels: vec![
                channel(UX, s.ux_m_s),
                channel(UY, s.uy_m_s),
                channel(VORTICITY, s.vorticity_1_s),
                channel(PRESSURE, s.pressure_pa),
            ],
        }
    }
}
