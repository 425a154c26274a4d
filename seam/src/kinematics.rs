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
    /// Each element's orientation and spin, where the body has them (a Cosserat rod): a flow
    /// model that moves a surface with the body's sections (the 3D tank) needs the twist,
    /// which the midline alone does not carry. `None`: a midline-only body.
    pub frames: Option<&'a [ElementFrame]>,
}

/// One element's orientation and angular velocity, world components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementFrame {
    /// The directors `[d1, d2, d3]`: lateral (the bending direction at rest), vertical (the
    /// section's height), tangent (along the body, head to tail); orthonormal.
    pub directors: [Vec3; 3],
    /// Angular velocity [rad/s].
    pub angular_velocity_rad_s: Vec3,
}

impl BodyView<'_> {
    /// Number of midline nodes.
    #[must_use]
    pub fn nodes(&self) -> usize {
        self.positions_m.len()
    }
}
