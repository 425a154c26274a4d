//! The dynamic state of a discrete Cosserat rod (Gazzola et al. 2018, R. Soc. open sci.
//! 5:171628, §2): node positions and velocities, element orientations and angular velocities.

use serde::{Deserialize, Serialize};

use super::math::{Quat, Vec3};

/// State of a rod with `n` elements and `n + 1` nodes. Node 0 is the clamped node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RodState {
    /// Node positions (world) [m], `n + 1`.
    pub positions_m: Vec<Vec3>,
    /// Node velocities (world) [m/s], `n + 1`.
    pub velocities_m_s: Vec<Vec3>,
    /// Element orientations (material → world; directors = matrix columns), `n`.
    pub orientations: Vec<Quat>,
    /// Element angular velocities in the element's material frame [rad/s], `n`
    /// (Q̇ = Q [ω]×, as in Gazzola et al. 2018 eq. 2.5).
    pub angular_velocities_rad_s: Vec<Vec3>,
}

impl RodState {
    pub fn elements(&self) -> usize {
        self.orientations.len()
    }

    /// True when every number is finite (a cheap divergence check).
    pub fn is_finite(&self) -> bool {
        let v = |a: &[Vec3]| a.iter().all(|x| x.iter().all(|c| c.is_finite()));
        v(&self.positions_m)
            && v(&self.velocities_m_s)
            && v(&self.angular_velocities_rad_s)
            && self.orientations.iter().all(|q| q.norm().is_finite())
    }
}
