//! The body's kinematics as a flow model sees them.

use crate::Vec3;

/// What a flow model sees of the body at one instant: its midline, a chain of nodes.
#[derive(Debug, Clone, Copy)]
pub struct BodyView<'a> {
    /// Time [s].
    pub time_s: f64,
    /// Midline node positions [m], head first.
    pub positions_m: &'a [Vec3],
    /// Node velocities [m/s].
    pub velocities_m_s: &'a [Vec3],
    /// Local body height (span in z) at each node [m].
    pub heights_m: &'a [f64],
}

impl BodyView<'_> {
    /// Number of midline nodes.
    #[must_use]
    pub fn nodes(&self) -> usize {
        self.positions_m.len()
    }
}
